#!/usr/bin/env python3
"""The per-node parameter tables of docs/interfaces.md, generated from the code.

For each node the table lists every field of its params struct, in declaration order:

- name and ROS type: from the struct (`pub name: f64` → double, integers → integer, ...);
- default: the value in `params/<node>.yaml` (the file the launch scripts load; tests load
  each file into its struct);
- unit: read from the field's doc comment (", m", ", s", ", m/s²", "per metre", ...);
- range: what `validate()` enforces (`check_range`, `check_count`, `check_positive`,
  "must be within [...]" messages);
- meaning: the doc comment, without its "Range ..." sentence.

Usage, from anywhere in the repository:

    python3 docs/tools/param_tables.py           # rewrite the generated blocks in place
    python3 docs/tools/param_tables.py --check   # exit 1 if the doc or a params file drifted

The generated blocks sit between `<!-- BEGIN GENERATED params:NODE -->` and
`<!-- END GENERATED params:NODE -->` lines; nothing else in the file is touched. `--check`
also fails when a params file does not name exactly the struct's fields. Standard library
only (no PyYAML), so it runs on a fresh machine.
"""

import re
import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parents[2]
DOC = ROOT / "docs" / "interfaces.md"

# node name → (params struct source, struct name, params file)
NODES = {
    "perception": ("nodes/perception/src/params.rs", "PerceptionParams", "params/perception.yaml"),
    "global_planner": ("nodes/planner/src/params.rs", "PlannerParams", "params/global_planner.yaml"),
    "mpc_controller": ("nodes/controller/src/params.rs", "ControllerParams", "params/mpc_controller.yaml"),
    "wheelchair_sim": ("sim_bridge/src/params.rs", "SimParams", "params/wheelchair_sim.yaml"),
    "collision_monitor": ("nodes/safety/src/params.rs", "MonitorParams", "params/collision_monitor.yaml"),
}

ROS_TYPES = {
    "f64": "double",
    "f32": "double",
    "bool": "bool",
    "String": "string",
    "Vec<String>": "string[]",
}
INTEGERS = {"u8", "u16", "u32", "u64", "usize", "i8", "i16", "i32", "i64", "isize"}

# Units as the doc comments write them, longest first so that "m/s²" wins over "m".
UNITS = ["m²/s³", "m/s²", "m/s", "m/cell", "rad/s", "1/s²", "1/m", "rad", "Hz", "steps",
         "count", "m", "s"]
UNIT_RE = re.compile(
    r"(?:^|, |\. )(" + "|".join(re.escape(u) for u in UNITS) + r"|Count)(?=[ ,.;:(—]|$)"
)


def struct_fields(source: str, struct: str):
    """[(name, rust type, doc)] of `pub struct <struct>`, in declaration order."""
    body = source[source.index(f"pub struct {struct} "):]
    body = body[body.index("{") + 1:]
    fields, doc = [], []
    for line in body.splitlines():
        s = line.strip()
        if s == "}":
            break
        if s.startswith("///"):
            doc.append(s[3:].strip())
            continue
        m = re.match(r"pub (\w+): (.+),$", s)
        if m:
            fields.append((m.group(1), m.group(2), " ".join(d for d in doc if d)))
        if not s.startswith("#"):
            doc = []
    return fields


def validate_body(source: str) -> str:
    """The text of `fn validate` (up to the next top-level item)."""
    start = source.find("fn validate(")
    if start < 0:
        return ""
    end = source.find("\n}\n", start)
    return source[start:end if end > 0 else len(source)]


def bound(expr: str, low: bool) -> str:
    expr = " ".join(expr.split())
    expr = re.sub(r"(?<=\d)_(?=\d)", "", expr)  # 10_000.0
    expr = expr.replace("self.", "").replace(" as usize", "").replace(" as f64", "")
    expr = re.sub(r"f64::from\((\w+)\)", r"\1", expr)
    expr = re.sub(r"^(\d+)\.0$", r"\1", expr)  # 60.0 → 60
    if low and expr == "f64::MIN_POSITIVE":
        return "(0"
    return ("[" + expr) if low else (expr + "]")


def ranges(source: str) -> dict:
    """Field name → the range `validate()` enforces, as text."""
    body = validate_body(source)
    out: dict = {}

    def add(name, text):
        out.setdefault(name, [])
        if text not in out[name]:
            out[name].append(text)

    for m in re.finditer(r"check_(range|count)\(\s*\"(\w+)\",\s*([^,]+?),\s*([^,]+?),\s*([^)]+?\)?)\s*,?\s*\)\?",
                         body, re.S):
        _, name, _, lo, hi = m.groups()
        hi = hi.strip().rstrip(",")
        if hi.count("(") < hi.count(")"):
            hi = hi[: hi.rfind(")")]
        add(name, f"{bound(lo, True)}, {bound(hi, False)}")
    for m in re.finditer(r"check_positive\(\s*\"(\w+)\"", body):
        add(m.group(1), "> 0")
    for m in re.finditer(r"ParamError::new\(\s*\"(\w+)\",\s*format!\(\s*\"must be within (\[[^\]]*\])", body):
        add(m.group(1), m.group(2))
    for m in re.finditer(r"ParamError::new\(\s*\"(\w+)\",\s*format!\(\s*\"must be \\\"(\w+)\\\"", body):
        add(m.group(1), f'"{m.group(2)}"')
    for m in re.finditer(r"ParamError::new\(\s*\"(\w+)\",\s*\"must not be empty\"", body):
        add(m.group(1), "non-empty")
    for m in re.finditer(r"ParamError::new\(\s*\"(\w+)\",\s*format!\(\s*\"must be finite and > (\w+)", body):
        add(m.group(1), f"> {m.group(2)}")
    # A positivity check next to a range: (0, hi] says both.
    for name, texts in out.items():
        if "> 0" in texts and len(texts) > 1:
            texts.remove("> 0")
            out[name] = [t.replace("[0,", "(0,", 1) for t in texts]
    return {k: "; ".join(v) for k, v in out.items()}


def yaml_values(path: Path, node: str) -> dict:
    """Name → value text of the `ros__parameters` of a params file (flat, one per line)."""
    values, inside = {}, False
    for line in path.read_text().splitlines():
        if re.match(r"^\s*ros__parameters:\s*$", line):
            inside = True
            continue
        if not inside or not line.strip() or line.strip().startswith("#"):
            continue
        m = re.match(r"^\s+(\w+):\s*(.*?)\s*(?:#.*)?$", line)
        if m:
            values[m.group(1)] = m.group(2)
    return values


def ros_type(rust: str) -> str:
    if rust in INTEGERS:
        return "integer"
    return ROS_TYPES.get(rust, rust)


def tidy(doc: str) -> str:
    doc = re.sub(r"\[`(?:crate::)?([^`\]]+)`\]", r"`\1`", doc)  # rustdoc links
    return doc


def meaning(doc: str) -> str:
    doc = re.sub(r"\s*(?:Count, r|R)ange [\[(][^\]\)]*[\])]\.?", "", doc)
    doc = re.sub(r"\s*m, range [\[(][^\]\)]*[\])]\.?", "", doc)
    return doc.replace("|", "\\|").strip()


def unit(doc: str) -> str:
    m = UNIT_RE.search(doc)
    if m:
        u = m.group(1)
        return "count" if u.lower() == "count" else u
    if "per metre" in doc:
        return "1/m"
    return "—"


def cell(text: str) -> str:
    return text.replace("|", "\\|")


def table(node: str) -> str:
    src_path, struct, params_file = NODES[node]
    source = (ROOT / src_path).read_text()
    fields = struct_fields(source, struct)
    values = yaml_values(ROOT / params_file, node)
    rng = ranges(source)
    names = [f[0] for f in fields]
    missing = [n for n in names if n not in values]
    extra = [n for n in values if n not in names]
    if missing or extra:
        raise SystemExit(f"{params_file}: missing {missing}, unknown {extra} (struct {struct} in {src_path})")
    lines = [
        f"<!-- BEGIN GENERATED params:{node} -->",
        f"<!-- from {src_path} ({struct}) and {params_file}; regenerate: python3 docs/tools/param_tables.py -->",
        "",
        "| name | type | default | unit | range | meaning |",
        "|---|---|---|---|---|---|",
    ]
    for name, rust, doc in fields:
        doc = tidy(doc)
        lines.append(
            f"| `{name}` | {ros_type(rust)} | `{cell(values[name])}` | {unit(doc)} | "
            f"{cell(rng.get(name, '—'))} | {meaning(doc)} |"
        )
    lines.append("")
    lines.append(f"<!-- END GENERATED params:{node} -->")
    return "\n".join(lines)


def render(text: str) -> str:
    for node in NODES:
        pat = re.compile(
            rf"<!-- BEGIN GENERATED params:{node} -->.*?<!-- END GENERATED params:{node} -->",
            re.S,
        )
        if not pat.search(text):
            raise SystemExit(f"{DOC}: no generated block for {node}")
        new = table(node)
        text = pat.sub(lambda _: new, text)
    return text


def main() -> None:
    check = "--check" in sys.argv[1:]
    old = DOC.read_text()
    new = render(old)
    if check:
        if new != old:
            print(f"{DOC.relative_to(ROOT)}: parameter tables are out of date; run "
                  "python3 docs/tools/param_tables.py", file=sys.stderr)
            sys.exit(1)
        print("parameter tables up to date")
        return
    if new != old:
        DOC.write_text(new)
        print(f"rewrote the parameter tables of {DOC.relative_to(ROOT)}")
    else:
        print("parameter tables already up to date")


if __name__ == "__main__":
    main()
