#!/usr/bin/env python3
"""Writes the byte-exact CDR fixtures of folla_msgs with rosbags' ROS 2 Jazzy typestore.

    .venv/bin/python msgs/tools/make_fixtures.py [OUT_DIR]   # default: msgs/tests/fixtures

For every message type the Rust crate binds (TYPES below) it writes
`<pkg>__<Name>__<case>.cdr`, the bytes `typestore.serialize_cdr` produces (4-byte
encapsulation header included), for these cases:

* generated cases, whose values come from a deterministic generator walking the type's
  fields depth-first in declaration order. `msgs/tests/common/pattern.rs` is the same
  generator in Rust (a serde Deserializer), so both sides build the same values without
  listing them; keep the two in step.
    - `zero`: every number 0, strings and sequences empty.
    - `extreme`: numbers cycle through ±inf, NaNs (quiet, negative, with payload),
      subnormals, -0.0, the largest finite values and integer extremes; strings cycle
      through empty, non-ASCII and long ones; sequences have 1, 3, 0, 2 elements in turn.
    - `long`: as `extreme`, but each outermost sequence has 300 elements (inner ones 2).
    - `random1`, `random2`: splitmix64-seeded values (see Gen).
* hand-written `typical_*` cases with realistic values (an 811-ray scan, a 1600-point
  cloud, the static transforms, ...), written identically in `msgs/tests/fixtures.rs`.

Each generated case is also serialized with the ROS 2 Humble typestore and must give the
same bytes (these layouts did not change between Humble and Jazzy), except the types in
HUMBLE_DIFFERS (NavigateToPose's result: Humble's is empty).

It also writes `schema.json`: each type's field names and kinds in order, which the Rust
test compares with the Rust structs' serde field names.
"""

import json
import math
import struct
import sys
from pathlib import Path

import numpy as np
from rosbags.typesys import Stores, get_types_from_msg, get_typestore
from rosbags.typesys.base import Nodetype

HERE = Path(__file__).resolve().parent
ROS_PKG = HERE.parent / "ros" / "folla_msgs"

TYPES = [
    "builtin_interfaces/msg/Time",
    "builtin_interfaces/msg/Duration",
    "std_msgs/msg/Header",
    "std_msgs/msg/ColorRGBA",
    "geometry_msgs/msg/Point",
    "geometry_msgs/msg/Point32",
    "geometry_msgs/msg/Vector3",
    "geometry_msgs/msg/Quaternion",
    "geometry_msgs/msg/Pose",
    "geometry_msgs/msg/PoseStamped",
    "geometry_msgs/msg/PoseWithCovariance",
    "geometry_msgs/msg/Twist",
    "geometry_msgs/msg/TwistStamped",
    "geometry_msgs/msg/TwistWithCovariance",
    "geometry_msgs/msg/Transform",
    "geometry_msgs/msg/TransformStamped",
    "nav_msgs/msg/Odometry",
    "nav_msgs/msg/Path",
    "nav_msgs/msg/OccupancyGrid",
    "nav_msgs/msg/MapMetaData",
    "sensor_msgs/msg/LaserScan",
    "sensor_msgs/msg/PointCloud2",
    "sensor_msgs/msg/PointField",
    "sensor_msgs/msg/CompressedImage",
    "tf2_msgs/msg/TFMessage",
    "rosgraph_msgs/msg/Clock",
    "visualization_msgs/msg/Marker",
    "visualization_msgs/msg/MarkerArray",
    "visualization_msgs/msg/UVCoordinate",
    "visualization_msgs/msg/MeshFile",
    "diagnostic_msgs/msg/KeyValue",
    "diagnostic_msgs/msg/DiagnosticStatus",
    "diagnostic_msgs/msg/DiagnosticArray",
    "folla_msgs/msg/Obstacle",
    "folla_msgs/msg/ObstacleArray",
    "folla_msgs/msg/InputRecord",
    "folla_msgs/srv/Replan_Request",
    "folla_msgs/srv/Replan_Response",
    "std_msgs/msg/Empty",
    "unique_identifier_msgs/msg/UUID",
    "action_msgs/msg/GoalInfo",
    "action_msgs/msg/GoalStatus",
    "action_msgs/msg/GoalStatusArray",
    "nav2_msgs/action/NavigateToPose_Goal",
    "nav2_msgs/action/NavigateToPose_Result",
    "nav2_msgs/action/NavigateToPose_Feedback",
]

# nav2_msgs/action/NavigateToPose.action as Nav2 ships it (the typestores have no nav2_msgs);
# goal and feedback are the same in both distributions, the result is not.
NAVIGATE_TO_POSE_GOAL = "geometry_msgs/PoseStamped pose\nstring behavior_tree\n"
NAVIGATE_TO_POSE_RESULT = {
    Stores.ROS2_JAZZY: "uint16 NONE=0\nuint16 error_code\nstring error_msg\n",
    Stores.ROS2_HUMBLE: "std_msgs/Empty result\n",
}
NAVIGATE_TO_POSE_FEEDBACK = (
    "geometry_msgs/PoseStamped current_pose\n"
    "builtin_interfaces/Duration navigation_time\n"
    "builtin_interfaces/Duration estimated_time_remaining\n"
    "int16 number_of_recoveries\n"
    "float32 distance_remaining\n"
)
# Types whose Humble layout is not Jazzy's (no Humble equality check).
HUMBLE_DIFFERS = {"nav2_msgs/action/NavigateToPose_Result"}

# rosbags files the service parts of a .srv as "<pkg>/srv/msg/<Name>_Request".
ROSBAGS_NAME = {
    "folla_msgs/srv/Replan_Request": "folla_msgs/srv/msg/Replan_Request",
    "folla_msgs/srv/Replan_Response": "folla_msgs/srv/msg/Replan_Response",
}

GENERATED_CASES = ["zero", "extreme", "long", "random1", "random2"]

# ---------------------------------------------------------------- the value generator
F64_BITS = [
    0x7FF0000000000000,  # +inf
    0xFFF0000000000000,  # -inf
    0x7FF8000000000000,  # NaN
    0x0000000000000001,  # smallest subnormal
    0x8000000000000000,  # -0.0
    0x7FEFFFFFFFFFFFFF,  # largest finite
    0x8010000000000000,  # -smallest normal
    0x3FD5555555555555,  # 1/3
    0xFFF8000000000000,  # negative NaN
    0x7FF8000000000123,  # NaN with payload
    0x000FFFFFFFFFFFFF,  # largest subnormal
]
F32_BITS = [
    0x7F800000,  # +inf
    0xFF800000,  # -inf
    0x7FC00000,  # NaN
    0x00000001,  # smallest subnormal
    0x80000000,  # -0.0
    0x7F7FFFFF,  # largest finite
    0x80800000,  # -smallest normal
    0x3DCCCCCD,  # 0.1
    0xFFC00000,  # negative NaN
    0x7FC00123,  # NaN with payload
]
INTS = {
    "int8": [-128, 127, -1, 0, 1],
    "uint8": [0, 255, 1, 128, 127],
    "int16": [-32768, 32767, -1, 0, 1],
    "uint16": [0, 65535, 1, 32768],
    "int32": [-(2**31), 2**31 - 1, -1, 0, 1],
    "uint32": [0, 2**32 - 1, 1, 2**31],
    "int64": [-(2**63), 2**63 - 1, -1, 0, 1],
    "uint64": [0, 2**64 - 1, 1, 2**63],
}
WIDTH = {"int8": 8, "uint8": 8, "int16": 16, "uint16": 16, "int32": 32, "uint32": 32,
         "int64": 64, "uint64": 64}
STRINGS = ["", "ümlaut — 日本語 ✓ 🦀", "map", "x" * 300, "tab\t newline\n quote\" back\\slash"]
ALPHABET = ["a", "b", "Z", "0", " ", "é", "ß", "日", "🦀", "_", "/"]
SEQ_LENS = [1, 3, 0, 2]
LONG_LEN = 300
LONG_INNER_LEN = 2
MASK64 = 2**64 - 1


class Gen:
    """Deterministic values, one call per primitive, in field order (mirrored in Rust)."""

    def __init__(self, case):
        self.mode = "random" if case.startswith("random") else case
        self.state = int(case[len("random"):]) if self.mode == "random" else 0
        self.counters = {}

    def _next(self, kind, table):
        i = self.counters.get(kind, 0)
        self.counters[kind] = i + 1
        return table[i % len(table)]

    def _u64(self):  # splitmix64
        self.state = (self.state + 0x9E3779B97F4A7C15) & MASK64
        z = self.state
        z = ((z ^ (z >> 30)) * 0xBF58476D1CE4E5B9) & MASK64
        z = ((z ^ (z >> 27)) * 0x94D049BB133111EB) & MASK64
        return z ^ (z >> 31)

    def _unit(self):
        return float(self._u64() >> 11) * 2.0**-53 * 2000.0 - 1000.0

    def f64_bits(self):
        if self.mode == "zero":
            return 0
        if self.mode == "random":
            return struct.unpack("<Q", struct.pack("<d", self._unit()))[0]
        return self._next("f64", F64_BITS)

    def f32_bits(self):
        if self.mode == "zero":
            return 0
        if self.mode == "random":
            return struct.unpack("<I", struct.pack("<f", self._unit()))[0]
        return self._next("f32", F32_BITS)

    def integer(self, prim):
        # ROS 2 `byte` is an octet (Rust u8): it shares uint8's values and counter; rosbags
        # packs it as a signed char, so the same bit pattern is handed over as int8.
        if prim == "byte":
            v = self.integer("uint8")
            return v - 256 if v > 127 else v
        if self.mode == "zero":
            return 0
        if self.mode == "random":
            w = WIDTH[prim]
            v = self._u64() & ((1 << w) - 1)
            if not prim.startswith("u") and v >= 1 << (w - 1):
                v -= 1 << w
            return v
        return self._next(prim, INTS[prim])

    def boolean(self):
        if self.mode == "zero":
            return False
        if self.mode == "random":
            return self._u64() & 1 == 1
        return self._next("bool", [True, False])

    def string(self):
        if self.mode == "zero":
            return ""
        if self.mode == "random":
            n = self._u64() % 9
            return "".join(ALPHABET[self._u64() % len(ALPHABET)] for _ in range(n))
        return self._next("string", STRINGS)

    def seq_len(self, depth):
        if self.mode == "zero":
            return 0
        if self.mode == "random":
            return self._u64() % 4
        if self.mode == "long":
            return LONG_LEN if depth == 0 else LONG_INNER_LEN
        return self._next("seq", SEQ_LENS)


NUMPY = {"int8": np.int8, "uint8": np.uint8, "byte": np.int8, "int16": np.int16, "uint16": np.uint16,
         "int32": np.int32, "uint32": np.uint32, "int64": np.int64, "uint64": np.uint64}


def f64_of(bits):
    return struct.unpack("<d", struct.pack("<Q", bits))[0]


def f32_of(bits):
    return struct.unpack("<f", struct.pack("<I", bits))[0]


def scalar(gen, prim):
    if prim == "float64":
        return f64_of(gen.f64_bits())
    if prim == "float32":
        return f32_of(gen.f32_bits())
    if prim == "bool":
        return gen.boolean()
    if prim == "string":
        return gen.string()
    return gen.integer(prim)


def primitives(gen, prim, n):
    """n primitives as the numpy array rosbags wants (floats built from their bits)."""
    if prim == "float64":
        return np.array([gen.f64_bits() for _ in range(n)], dtype=np.uint64).view(np.float64)
    if prim == "float32":
        return np.array([gen.f32_bits() for _ in range(n)], dtype=np.uint32).view(np.float32)
    if prim == "bool":
        return np.array([gen.boolean() for _ in range(n)], dtype=np.bool_)
    return np.array([gen.integer(prim) for _ in range(n)], dtype=NUMPY[prim])


def build(ts, typename, gen, depth=0):
    typename = ROSBAGS_NAME.get(typename, typename)
    _, fields = ts.fielddefs[typename]
    return ts.types[typename](**{name: build_field(ts, d, gen, depth) for name, d in fields})


def build_many(ts, elem, n, gen, depth):
    nt, spec = elem
    if nt == Nodetype.BASE and spec[0] != "string":
        return primitives(gen, spec[0], n)
    return [build_field(ts, elem, gen, depth) for _ in range(n)]


def build_field(ts, desc, gen, depth):
    nt, spec = desc
    if nt == Nodetype.BASE:
        return scalar(gen, spec[0])
    if nt == Nodetype.NAME:
        return build(ts, spec, gen, depth)
    if nt == Nodetype.ARRAY:
        elem, n = spec
        return build_many(ts, elem, n, gen, depth)
    if nt == Nodetype.SEQUENCE:
        elem, _bound = spec
        return build_many(ts, elem, gen.seq_len(depth), gen, depth + 1)
    raise ValueError(f"unsupported field {desc}")


def kind(desc):
    nt, spec = desc
    if nt == Nodetype.BASE:
        return spec[0]
    if nt == Nodetype.NAME:
        return spec
    if nt == Nodetype.ARRAY:
        return f"{kind(spec[0])}[{spec[1]}]"
    return f"{kind(spec[0])}[]"


# ---------------------------------------------------------------- hand-written cases
def typical_cases(ts):
    """Realistic values; msgs/tests/fixtures.rs builds the same ones."""
    T = ts.types
    time = lambda s, n: T["builtin_interfaces/msg/Time"](sec=s, nanosec=n)
    header = lambda s, n, f: T["std_msgs/msg/Header"](stamp=time(s, n), frame_id=f)
    point = lambda x, y, z: T["geometry_msgs/msg/Point"](x=x, y=y, z=z)
    vec3 = lambda x, y, z: T["geometry_msgs/msg/Vector3"](x=x, y=y, z=z)
    quat = lambda x, y, z, w: T["geometry_msgs/msg/Quaternion"](x=x, y=y, z=z, w=w)
    pose = lambda p, q: T["geometry_msgs/msg/Pose"](position=p, orientation=q)
    ident = quat(0.0, 0.0, 0.0, 1.0)
    f32 = lambda x: struct.unpack("<f", struct.pack("<f", x))[0]
    cases = []

    # TiM561-like scan: 811 rays over 270°, some no-returns.
    n = 811
    ranges = np.array([1.0 + (i % 100) * 0.05 for i in range(n)], dtype=np.float32)
    ranges[10] = np.inf
    ranges[20] = np.nan
    ranges[30] = 0.01
    cases.append(("sensor_msgs/msg/LaserScan", "typical_tim561", T["sensor_msgs/msg/LaserScan"](
        header=header(1765620000, 123456789, "laser_front"),
        angle_min=f32(-2.356194490192345), angle_max=f32(2.356194490192345),
        angle_increment=f32(0.005817764173314432), time_increment=f32(0.0000205),
        scan_time=f32(0.0666), range_min=f32(0.05), range_max=f32(10.0),
        ranges=ranges, intensities=np.zeros(0, dtype=np.float32))))

    # 1600-point x,y,z,intensity float32 cloud (the /cloud layout of docs/interfaces.md).
    pts = 1600
    data = bytearray()
    for i in range(pts):
        data += struct.pack("<ffff", i * 0.01, -(i * 0.02), 0.0, float(i % 256))
    pf = T["sensor_msgs/msg/PointField"]
    cases.append(("sensor_msgs/msg/PointCloud2", "typical_xyzi_1600", T["sensor_msgs/msg/PointCloud2"](
        header=header(1765620000, 5, "base_link"), height=1, width=pts,
        fields=[pf(name="x", offset=0, datatype=7, count=1),
                pf(name="y", offset=4, datatype=7, count=1),
                pf(name="z", offset=8, datatype=7, count=1),
                pf(name="intensity", offset=12, datatype=7, count=1)],
        is_bigendian=False, point_step=16, row_step=16 * pts,
        data=np.frombuffer(bytes(data), dtype=np.uint8), is_dense=True)))

    # /tf_static of the simulated driver.
    tfs = T["geometry_msgs/msg/TransformStamped"]
    tr = lambda t, q: T["geometry_msgs/msg/Transform"](translation=t, rotation=q)
    cases.append(("tf2_msgs/msg/TFMessage", "typical_static", T["tf2_msgs/msg/TFMessage"](transforms=[
        tfs(header=header(0, 0, "map"), child_frame_id="odom", transform=tr(vec3(0.0, 0.0, 0.0), ident)),
        tfs(header=header(0, 0, "base_link"), child_frame_id="laser_front",
            transform=tr(vec3(0.35, 0.0, 0.3), ident)),
        tfs(header=header(0, 0, "base_link"), child_frame_id="laser_rear",
            transform=tr(vec3(-0.45, 0.0, 0.3), quat(0.0, 0.0, 1.0, 0.0))),
    ])))

    ob = T["folla_msgs/msg/Obstacle"]
    obstacles = [ob(id=1, position=point(3.0, 1.5, 0.0), velocity=vec3(0.1, 0.0, 0.0), radius=0.3),
                 ob(id=7, position=point(3.0, 2.5, 0.0), velocity=vec3(-0.4, 0.05, 0.0), radius=0.35),
                 ob(id=4294967295, position=point(-1.0, 0.0, 0.0), velocity=vec3(0.0, 0.0, 0.0), radius=0.25)]
    cases.append(("folla_msgs/msg/ObstacleArray", "typical_three", T["folla_msgs/msg/ObstacleArray"](
        header=header(12, 500000000, "map"), obstacles=obstacles)))

    ps = T["geometry_msgs/msg/PoseStamped"]
    path_poses = [ps(header=header(i // 10, (i % 10) * 100000000, "map"),
                     pose=pose(point(0.5 + i * 0.05, 2.0, 0.0), ident)) for i in range(200)]
    path = T["nav_msgs/msg/Path"](header=header(3, 0, "map"), poses=path_poses)
    cases.append(("nav_msgs/msg/Path", "typical_200", path))

    cases.append(("folla_msgs/srv/Replan_Request", "typical_tracking", T[ROSBAGS_NAME["folla_msgs/srv/Replan_Request"]](
        reason="tracking_error", tracking_error=1.25)))
    cases.append(("folla_msgs/srv/Replan_Response", "typical_ok", T[ROSBAGS_NAME["folla_msgs/srv/Replan_Response"]](
        success=True, message="replanned ✓",
        trajectory=T["nav_msgs/msg/Path"](header=header(3, 0, "map"), poses=path_poses[:3]))))

    w, h = 20, 10
    grid = np.array([(-1 if (i % 7 == 0) else (100 if i % 5 == 0 else 0)) for i in range(w * h)],
                    dtype=np.int8)
    cases.append(("nav_msgs/msg/OccupancyGrid", "typical_20x10", T["nav_msgs/msg/OccupancyGrid"](
        header=header(0, 0, "map"),
        info=T["nav_msgs/msg/MapMetaData"](map_load_time=time(0, 0), resolution=f32(0.05),
                                           width=w, height=h,
                                           origin=pose(point(-0.5, -0.25, 0.0), ident)),
        data=grid)))

    cov = np.zeros(36, dtype=np.float64)
    for i in range(6):
        cov[i * 7] = 0.01 * (i + 1)
    cases.append(("nav_msgs/msg/Odometry", "typical", T["nav_msgs/msg/Odometry"](
        header=header(100, 20000000, "odom"), child_frame_id="base_link",
        pose=T["geometry_msgs/msg/PoseWithCovariance"](
            pose=pose(point(1.0, 2.0, 0.0), quat(0.0, 0.0, 0.3826834323650898, 0.9238795325112867)),
            covariance=cov),
        twist=T["geometry_msgs/msg/TwistWithCovariance"](
            twist=T["geometry_msgs/msg/Twist"](linear=vec3(0.8, 0.0, 0.0), angular=vec3(0.0, 0.0, -0.3)),
            covariance=cov.copy()))))

    col = lambda r, g, b, a: T["std_msgs/msg/ColorRGBA"](r=f32(r), g=f32(g), b=f32(b), a=f32(a))
    dur = lambda s, n: T["builtin_interfaces/msg/Duration"](sec=s, nanosec=n)
    img = T["sensor_msgs/msg/CompressedImage"](header=header(0, 0, ""), format="",
                                                data=np.zeros(0, dtype=np.uint8))
    mesh = T["visualization_msgs/msg/MeshFile"](filename="", data=np.zeros(0, dtype=np.uint8))

    def marker(ns, mid, mtype, action, scale, color, points, text):
        return T["visualization_msgs/msg/Marker"](
            header=header(12, 500000000, "map"), ns=ns, id=mid, type=mtype, action=action,
            pose=pose(point(0.0, 0.0, 0.0), ident), scale=scale, color=color,
            lifetime=dur(0, 200000000), frame_locked=False, points=points, colors=[],
            texture_resource="", texture=img, uv_coordinates=[], text=text, mesh_resource="",
            mesh_file=mesh, mesh_use_embedded_materials=False)

    cases.append(("visualization_msgs/msg/MarkerArray", "typical", T["visualization_msgs/msg/MarkerArray"](markers=[
        marker("", 0, 0, 3, vec3(0.0, 0.0, 0.0), col(0.0, 0.0, 0.0, 0.0), [], ""),
        marker("obstacles", 1, 7, 0, vec3(0.6, 0.6, 0.1), col(1.0, 0.5, 0.0, 0.8),
               [point(3.0, 1.5, 0.0), point(3.0, 2.5, 0.0)], ""),
        marker("labels", 2, 9, 0, vec3(0.0, 0.0, 0.3), col(1.0, 1.0, 1.0, 1.0), [], "Fußgänger 1"),
    ])))

    cases.append(("rosgraph_msgs/msg/Clock", "typical", T["rosgraph_msgs/msg/Clock"](clock=time(1765620000, 5))))
    cases.append(("geometry_msgs/msg/PoseStamped", "typical_goal", ps(
        header=header(0, 0, "map"),
        pose=pose(point(7.0, 2.0, 0.0), quat(0.0, 0.0, 0.3826834323650898, 0.9238795325112867)))))
    cases.append(("geometry_msgs/msg/Twist", "typical_cmd", T["geometry_msgs/msg/Twist"](
        linear=vec3(0.8, 0.0, 0.0), angular=vec3(0.0, 0.0, -0.3))))
    return cases


# ---------------------------------------------------------------- main
def typestore(store=Stores.ROS2_JAZZY):
    ts = get_typestore(store)
    add = {}
    for name in ["Obstacle", "ObstacleArray", "InputRecord"]:
        text = (ROS_PKG / "msg" / f"{name}.msg").read_text(encoding="utf-8")
        add.update(get_types_from_msg(text, f"folla_msgs/msg/{name}"))
    srv = (ROS_PKG / "srv" / "Replan.srv").read_text(encoding="utf-8")
    request, response = srv.split("\n---\n")
    add.update(get_types_from_msg(request, "folla_msgs/srv/Replan_Request"))
    add.update(get_types_from_msg(response, "folla_msgs/srv/Replan_Response"))
    nav = "nav2_msgs/action/NavigateToPose"
    add.update(get_types_from_msg(NAVIGATE_TO_POSE_GOAL, f"{nav}_Goal"))
    add.update(get_types_from_msg(NAVIGATE_TO_POSE_RESULT[store], f"{nav}_Result"))
    add.update(get_types_from_msg(NAVIGATE_TO_POSE_FEEDBACK, f"{nav}_Feedback"))
    ts.register(add)
    return ts


def file_name(typename, case):
    pkg, _, name = typename.split("/")
    return f"{pkg}__{name}__{case}.cdr"


def main():
    out = Path(sys.argv[1]) if len(sys.argv) > 1 else HERE.parent / "tests" / "fixtures"
    out.mkdir(parents=True, exist_ok=True)
    for old in out.glob("*.cdr"):
        old.unlink()
    ts = typestore()
    # Humble's typestore must give the same bytes: its layouts of these types are Jazzy's
    # (Marker differs only by the constant ARROW_STRIP), so one build serves both.
    humble = typestore(Stores.ROS2_HUMBLE)
    written = 0
    for typename in TYPES:
        for case in GENERATED_CASES:
            msg = build(ts, typename, Gen(case))
            rb_name = ROSBAGS_NAME.get(typename, typename)
            data = bytes(ts.serialize_cdr(msg, rb_name))
            # The typestore must read its own bytes back (a sanity check of the script).
            ts.deserialize_cdr(data, rb_name)
            if typename not in HUMBLE_DIFFERS:
                again = bytes(humble.serialize_cdr(build(humble, typename, Gen(case)), rb_name))
                assert again == data, f"Humble layout of {typename} differs from Jazzy's"
            (out / file_name(typename, case)).write_bytes(data)
            written += 1
    for typename, case, msg in typical_cases(ts):
        rb_name = ROSBAGS_NAME.get(typename, typename)
        (out / file_name(typename, case)).write_bytes(bytes(ts.serialize_cdr(msg, rb_name)))
        written += 1
    schema = {t: [[n, kind(d)] for n, d in ts.fielddefs[ROSBAGS_NAME.get(t, t)][1]]
              for t in TYPES}
    lines = [f" {json.dumps(t)}: {json.dumps(f)}" for t, f in schema.items()]
    (out / "schema.json").write_text("{\n" + ",\n".join(lines) + "\n}\n", encoding="utf-8")
    print(f"wrote {written} fixtures and schema.json to {out}")


if __name__ == "__main__":
    main()
