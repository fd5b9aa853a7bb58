//! Typed node parameters from ROS 2 YAML parameter files and `-p` overrides.
//!
//! Merge order (later wins), as in rcl: the struct's `Default` → each `--params-file` in
//! command-line order, within one file the wildcard sections (`/**`, `/**/node`, `/*/node`)
//! before the exact ones (`node`, `/node`, `/ns/node`, or nested `ns: {node: ...}`) → the
//! `-p` overrides in order. Nested dictionaries below `ros__parameters` flatten to dotted
//! names (`a: {b: 1}` is parameter `a.b`). `-p` values are read as YAML scalars like rcl
//! (`3` is an integer, `3.0` a double, `true` a bool, `[1, 2]` an integer array, anything
//! else a string).
//!
//! Every value is checked against the type of its default before the struct is built; then
//! [`NodeParameters::validate`] runs. Each failure is a [`ParamLoadError`] that names where the
//! value came from (file, command line, default), the node, the parameter and the reason.
//!
//! `use_sim_time` is ROS's own parameter: unless the node's struct has a field of that name,
//! it is taken out of the merge and returned in [`LoadedParams::use_sim_time`].
//!
//! Deviation from rcl: an integer is accepted where the default is a double (`v_max: 1`), since
//! YAML writers drop the `.0` so often; rcl would refuse it.
//!
//! This module has no DDS in it, so the headless runner calls [`merge_parameters`] directly.

use std::{collections::BTreeMap, fmt, path::Path};

use folla_types::NodeParameters;
use serde_yaml_ng::{Mapping, Value};
use thiserror::Error;

use crate::args::ParamArg;

/// The name of ROS's simulated-time parameter.
pub const USE_SIM_TIME: &str = "use_sim_time";

/// Where a parameter value came from.
#[derive(Debug, Clone, PartialEq, Eq)]
pub enum Origin {
    /// The params struct's `Default`.
    Default,
    /// A parameter file (path or label as given).
    File(String),
    /// A `-p name:=value` on the command line (the text as typed).
    CommandLine(String),
    /// Another override source, e.g. a scenario file's `parameters:` section.
    Other(String),
}

impl fmt::Display for Origin {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            Origin::Default => write!(f, "default value"),
            Origin::File(p) => write!(f, "parameter file `{p}`"),
            Origin::CommandLine(a) => write!(f, "command line `-p {a}`"),
            Origin::Other(s) => write!(f, "{s}"),
        }
    }
}

/// Why the parameters could not be loaded. The node prints it and exits with code 2.
#[derive(Debug, Clone, PartialEq, Error)]
#[non_exhaustive]
pub enum ParamLoadError {
    /// A parameter file could not be read.
    #[error("cannot read parameter file `{path}`: {reason}")]
    Read {
        /// The file.
        path: String,
        /// The I/O error.
        reason: String,
    },
    /// A parameter file is not YAML, or not in the ROS 2 layout.
    #[error("{origin}: {reason}")]
    Layout {
        /// The file.
        origin: Origin,
        /// What is wrong.
        reason: String,
    },
    /// A parameter the node does not have.
    #[error("{origin}: node `{node}`: unknown parameter `{name}`")]
    Unknown {
        /// Where it was set.
        origin: Origin,
        /// Fully-qualified node name.
        node: String,
        /// Parameter name.
        name: String,
    },
    /// A value of the wrong type.
    #[error("{origin}: node `{node}`: parameter `{name}`: wrong type: {detail}")]
    WrongType {
        /// Where it was set.
        origin: Origin,
        /// Fully-qualified node name.
        node: String,
        /// Parameter name.
        name: String,
        /// `expected <type>, got <type> <value>`.
        detail: String,
    },
    /// A well-typed value that `validate()` refused (out of range, inconsistent).
    #[error("{origin}: node `{node}`: parameter `{name}`: {reason}")]
    Invalid {
        /// Where the refused value was set.
        origin: Origin,
        /// Fully-qualified node name.
        node: String,
        /// Parameter name.
        name: String,
        /// Why, from `validate()`.
        reason: String,
    },
}

impl ParamLoadError {
    /// The parameter the error is about, if it is about one.
    pub fn parameter(&self) -> Option<&str> {
        match self {
            ParamLoadError::Unknown { name, .. }
            | ParamLoadError::WrongType { name, .. }
            | ParamLoadError::Invalid { name, .. } => Some(name),
            _ => None,
        }
    }
}

/// One parameter document: YAML text in the ROS 2 layout and where it came from.
#[derive(Debug, Clone)]
pub struct ParamDoc {
    /// Shown in errors (usually the path).
    pub origin: String,
    /// The YAML text.
    pub text: String,
}

impl ParamDoc {
    /// Reads a parameter file.
    pub fn read(path: &Path) -> Result<Self, ParamLoadError> {
        let origin = path.display().to_string();
        let text = std::fs::read_to_string(path).map_err(|e| ParamLoadError::Read {
            path: origin.clone(),
            reason: e.to_string(),
        })?;
        Ok(Self { origin, text })
    }

    /// A document from text (tests, embedded defaults).
    pub fn from_text(origin: impl Into<String>, text: impl Into<String>) -> Self {
        Self {
            origin: origin.into(),
            text: text.into(),
        }
    }
}

/// One override (`-p`, or a scenario's per-node value).
#[derive(Debug, Clone, PartialEq)]
pub struct ParamOverride {
    /// Parameter name, nested names joined with `.`.
    pub name: String,
    /// The value.
    pub value: Value,
    /// Where it came from.
    pub origin: Origin,
}

impl ParamOverride {
    /// An override from a `-p name:=text` argument; the text is read as a YAML scalar.
    pub fn from_cli(name: &str, text: &str) -> Self {
        Self {
            name: name.to_string(),
            value: parse_scalar(text),
            origin: Origin::CommandLine(format!("{name}:={text}")),
        }
    }

    /// An override with an already-typed value.
    pub fn new(name: impl Into<String>, value: Value, origin: Origin) -> Self {
        Self {
            name: name.into(),
            value,
            origin,
        }
    }
}

/// Reads `-p` text the way rcl does: YAML, falling back to a plain string.
pub fn parse_scalar(text: &str) -> Value {
    if text.is_empty() {
        return Value::String(String::new());
    }
    match serde_yaml_ng::from_str::<Value>(text) {
        Ok(Value::Mapping(_)) | Ok(Value::Tagged(_)) | Err(_) => Value::String(text.to_string()),
        Ok(Value::Null) if text != "null" && text != "~" => Value::String(text.to_string()),
        Ok(v) => v,
    }
}

/// The `-p` overrides of a command line that apply to node `fqn` (base name `base`).
pub fn cli_overrides(args: &[ParamArg], fqn: &str, base: &str) -> Vec<ParamOverride> {
    args.iter()
        .filter(|a| match &a.node {
            None => true,
            Some(n) => {
                n == base || n == fqn || n.trim_start_matches('/') == fqn.trim_start_matches('/')
            }
        })
        .map(|a| ParamOverride::from_cli(&a.name, &a.value))
        .collect()
}

/// The result of a successful load.
#[derive(Debug, Clone)]
pub struct LoadedParams<P> {
    /// The typed, validated parameters.
    pub params: P,
    /// ROS's `use_sim_time` (false unless set).
    pub use_sim_time: bool,
    /// Where every flattened parameter's final value came from.
    pub origins: BTreeMap<String, Origin>,
}

/// Flattens a nested mapping into `a.b.c` → leaf value.
fn flatten_into(
    prefix: &str,
    map: &Mapping,
    out: &mut Vec<(String, Value)>,
    origin: &Origin,
) -> Result<(), ParamLoadError> {
    for (k, v) in map {
        let key = match k {
            Value::String(s) => s.clone(),
            Value::Number(n) => n.to_string(),
            Value::Bool(b) => b.to_string(),
            other => {
                return Err(ParamLoadError::Layout {
                    origin: origin.clone(),
                    reason: format!("parameter name is not a string: {other:?}"),
                })
            }
        };
        let name = if prefix.is_empty() {
            key
        } else {
            format!("{prefix}.{key}")
        };
        match v {
            Value::Mapping(m) => flatten_into(&name, m, out, origin)?,
            Value::Tagged(t) => out.push((name, t.value.clone())),
            leaf => out.push((name, leaf.clone())),
        }
    }
    Ok(())
}

/// Flattens any serialisable value (a params struct) to dotted names; `Null` leaves are kept.
pub fn flatten_value(v: &Value) -> BTreeMap<String, Value> {
    let mut out = Vec::new();
    if let Value::Mapping(m) = v {
        // A struct's keys are strings, so this cannot fail.
        let _ = flatten_into("", m, &mut out, &Origin::Default);
    }
    out.into_iter().collect()
}

/// Is this node-name key a wildcard pattern?
fn is_wildcard(pattern: &str) -> bool {
    pattern.split('/').any(|t| t == "*" || t == "**")
}

/// Matches a node key of a parameter file against a fully-qualified node name. `*` matches
/// one token, `**` any number (also zero); the leading `/` is optional, as in rcl.
fn node_key_matches(pattern: &str, fqn: &str) -> bool {
    fn go(p: &[&str], n: &[&str]) -> bool {
        match (p.first(), n.first()) {
            (None, None) => true,
            (Some(&"**"), _) => go(&p[1..], n) || (!n.is_empty() && go(p, &n[1..])),
            (Some(&"*"), Some(_)) => go(&p[1..], &n[1..]),
            (Some(a), Some(b)) if a == b => go(&p[1..], &n[1..]),
            _ => false,
        }
    }
    let p: Vec<&str> = pattern.trim_start_matches('/').split('/').collect();
    let n: Vec<&str> = fqn.trim_start_matches('/').split('/').collect();
    go(&p, &n)
}

/// Collects the `ros__parameters` sections of a document: (node pattern, mapping).
fn sections(
    prefix: &str,
    map: &Mapping,
    origin: &Origin,
    out: &mut Vec<(String, Mapping)>,
) -> Result<(), ParamLoadError> {
    for (k, v) in map {
        let Value::String(key) = k else {
            return Err(ParamLoadError::Layout {
                origin: origin.clone(),
                reason: format!("node name key is not a string: {k:?}"),
            });
        };
        if key == "ros__parameters" {
            match v {
                Value::Mapping(m) => out.push((prefix.to_string(), m.clone())),
                Value::Null => out.push((prefix.to_string(), Mapping::new())),
                _ => {
                    return Err(ParamLoadError::Layout {
                        origin: origin.clone(),
                        reason: format!("`{prefix}: ros__parameters` is not a mapping"),
                    })
                }
            }
            continue;
        }
        let path = if prefix.is_empty() {
            key.trim_end_matches('/').to_string()
        } else {
            format!(
                "{}/{}",
                prefix,
                key.trim_start_matches('/').trim_end_matches('/')
            )
        };
        match v {
            Value::Mapping(m) => sections(&path, m, origin, out)?,
            _ => {
                return Err(ParamLoadError::Layout {
                    origin: origin.clone(),
                    reason: format!(
                    "`{path}` is not in the ROS 2 layout `node_name: {{ros__parameters: {{...}}}}`"
                ),
                })
            }
        }
    }
    Ok(())
}

/// The (name, value) pairs a document gives node `fqn`, wildcard sections first.
fn doc_entries(doc: &ParamDoc, fqn: &str) -> Result<Vec<(String, Value)>, ParamLoadError> {
    let origin = Origin::File(doc.origin.clone());
    let root: Value = serde_yaml_ng::from_str(&doc.text).map_err(|e| ParamLoadError::Layout {
        origin: origin.clone(),
        reason: format!("not valid YAML: {e}"),
    })?;
    let map = match root {
        Value::Mapping(m) => m,
        Value::Null => return Ok(Vec::new()),
        _ => {
            return Err(ParamLoadError::Layout {
                origin,
                reason: "top level is not a mapping of node names".into(),
            })
        }
    };
    let mut secs = Vec::new();
    sections("", &map, &origin, &mut secs)?;
    let mut out = Vec::new();
    for wildcard_pass in [true, false] {
        for (pattern, m) in &secs {
            if is_wildcard(pattern) == wildcard_pass && node_key_matches(pattern, fqn) {
                flatten_into("", m, &mut out, &origin)?;
            }
        }
    }
    Ok(out)
}

/// A short name of a YAML value's type, for messages.
fn kind(v: &Value) -> String {
    match v {
        Value::Null => "null".into(),
        Value::Bool(_) => "bool".into(),
        Value::Number(n) if n.is_f64() => "double".into(),
        Value::Number(_) => "integer".into(),
        Value::String(_) => "string".into(),
        Value::Sequence(s) => match s.first() {
            Some(e) => format!("{} array", kind(e)),
            None => "empty array".into(),
        },
        Value::Mapping(_) => "mapping".into(),
        Value::Tagged(t) => kind(&t.value),
    }
}

/// Checks `given` against the type of `default`; returns the value to store (an integer
/// given for a double becomes a double).
fn coerce(default: &Value, given: &Value) -> Result<Value, String> {
    let mismatch = || {
        format!(
            "expected {}, got {} `{}`",
            kind(default),
            kind(given),
            show(given)
        )
    };
    match (default, given) {
        (Value::Null, g) => Ok(g.clone()),
        (Value::Bool(_), Value::Bool(_)) => Ok(given.clone()),
        (Value::String(_), Value::String(_)) => Ok(given.clone()),
        (Value::Number(d), Value::Number(g)) => {
            if d.is_f64() {
                g.as_f64().map(Value::from).ok_or_else(mismatch)
            } else if g.is_f64() {
                Err(mismatch())
            } else {
                Ok(given.clone())
            }
        }
        (Value::Sequence(d), Value::Sequence(g)) => match d.first() {
            None => Ok(given.clone()),
            Some(proto) => g
                .iter()
                .map(|e| coerce(proto, e))
                .collect::<Result<Vec<_>, _>>()
                .map(Value::Sequence)
                .map_err(|_| mismatch()),
        },
        _ => Err(mismatch()),
    }
}

fn show(v: &Value) -> String {
    serde_yaml_ng::to_string(v)
        .map(|s| s.trim_end().to_string())
        .unwrap_or_else(|_| format!("{v:?}"))
}

/// Rebuilds the nested mapping from dotted names.
fn unflatten(flat: &BTreeMap<String, Value>) -> Value {
    let mut root = Mapping::new();
    for (name, v) in flat {
        let mut cur = &mut root;
        let parts: Vec<&str> = name.split('.').collect();
        for (i, p) in parts.iter().enumerate() {
            let key = Value::String((*p).to_string());
            if i + 1 == parts.len() {
                cur.insert(key, v.clone());
            } else {
                let entry = cur
                    .entry(key)
                    .or_insert_with(|| Value::Mapping(Mapping::new()));
                if !entry.is_mapping() {
                    *entry = Value::Mapping(Mapping::new());
                }
                match entry {
                    Value::Mapping(m) => cur = m,
                    _ => unreachable!("just made a mapping"),
                }
            }
        }
    }
    Value::Mapping(root)
}

/// Merges defaults, documents and overrides into `P` for node `fqn` (e.g. `/perception`).
pub fn merge_parameters<P: NodeParameters>(
    fqn: &str,
    docs: &[ParamDoc],
    overrides: &[ParamOverride],
) -> Result<LoadedParams<P>, ParamLoadError> {
    let defaults_value =
        serde_yaml_ng::to_value(P::default()).map_err(|e| ParamLoadError::Layout {
            origin: Origin::Default,
            reason: format!("the params struct does not serialise: {e}"),
        })?;
    let defaults = flatten_value(&defaults_value);
    let struct_has_sim_time = defaults.contains_key(USE_SIM_TIME);
    let mut flat = defaults.clone();
    let mut origins: BTreeMap<String, Origin> = defaults
        .keys()
        .map(|k| (k.clone(), Origin::Default))
        .collect();
    let mut use_sim_time = false;

    let mut entries: Vec<(String, Value, Origin)> = Vec::new();
    for doc in docs {
        let origin = Origin::File(doc.origin.clone());
        for (n, v) in doc_entries(doc, fqn)? {
            entries.push((n, v, origin.clone()));
        }
    }
    for o in overrides {
        entries.push((o.name.clone(), o.value.clone(), o.origin.clone()));
    }

    for (name, value, origin) in entries {
        if name == USE_SIM_TIME && !struct_has_sim_time {
            match value {
                Value::Bool(b) => use_sim_time = b,
                other => {
                    return Err(ParamLoadError::WrongType {
                        origin,
                        node: fqn.into(),
                        name,
                        detail: format!("expected bool, got {} `{}`", kind(&other), show(&other)),
                    })
                }
            }
            continue;
        }
        let Some(default) = defaults.get(&name) else {
            return Err(ParamLoadError::Unknown {
                origin,
                node: fqn.into(),
                name,
            });
        };
        let stored = coerce(default, &value).map_err(|detail| ParamLoadError::WrongType {
            origin: origin.clone(),
            node: fqn.into(),
            name: name.clone(),
            detail,
        })?;
        flat.insert(name.clone(), stored);
        origins.insert(name, origin);
    }

    let params: P = match serde_yaml_ng::from_value(unflatten(&flat)) {
        Ok(p) => p,
        Err(e) => return Err(blame_serde_error::<P>(fqn, &defaults, &flat, &origins, e)),
    };
    if let Err(pe) = params.validate() {
        let origin = origins.get(&pe.name).cloned().unwrap_or(Origin::Default);
        return Err(ParamLoadError::Invalid {
            origin,
            node: fqn.into(),
            name: pe.name,
            reason: pe.reason,
        });
    }
    Ok(LoadedParams {
        params,
        use_sim_time: if struct_has_sim_time {
            matches!(flat.get(USE_SIM_TIME), Some(Value::Bool(true)))
        } else {
            use_sim_time
        },
        origins,
    })
}

/// The struct refused the merged values (e.g. an unknown enum variant in a string): find the
/// one value that alone makes it fail, so the error can name it.
fn blame_serde_error<P: NodeParameters>(
    fqn: &str,
    defaults: &BTreeMap<String, Value>,
    flat: &BTreeMap<String, Value>,
    origins: &BTreeMap<String, Origin>,
    e: serde_yaml_ng::Error,
) -> ParamLoadError {
    for (name, v) in flat {
        if defaults.get(name) == Some(v) {
            continue;
        }
        let mut trial = defaults.clone();
        trial.insert(name.clone(), v.clone());
        if let Err(e1) = serde_yaml_ng::from_value::<P>(unflatten(&trial)) {
            return ParamLoadError::WrongType {
                origin: origins.get(name).cloned().unwrap_or(Origin::Default),
                node: fqn.into(),
                name: name.clone(),
                detail: format!("`{}` is not accepted: {e1}", show(v)),
            };
        }
    }
    ParamLoadError::Layout {
        origin: Origin::Default,
        reason: format!("node `{fqn}`: the parameters do not fit the node's struct: {e}"),
    }
}

/// Reads the files and merges them with the overrides (see [`merge_parameters`]).
pub fn load_parameters<P: NodeParameters>(
    fqn: &str,
    files: &[impl AsRef<Path>],
    overrides: &[ParamOverride],
) -> Result<LoadedParams<P>, ParamLoadError> {
    let docs = files
        .iter()
        .map(|f| ParamDoc::read(f.as_ref()))
        .collect::<Result<Vec<_>, _>>()?;
    merge_parameters(fqn, &docs, overrides)
}

#[cfg(test)]
mod tests {
    use super::*;
    use folla_types::{check_range, ParamError};
    use serde::{Deserialize, Serialize};

    #[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
    #[serde(deny_unknown_fields, default)]
    struct Inner {
        c: f64,
        flag: bool,
    }
    impl Default for Inner {
        fn default() -> Self {
            Self {
                c: 0.5,
                flag: false,
            }
        }
    }

    #[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
    #[serde(rename_all = "snake_case")]
    enum Mode {
        Fast,
        Slow,
    }

    #[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
    #[serde(deny_unknown_fields, default)]
    struct TestParams {
        a: i64,
        b: f64,
        name: String,
        list: Vec<f64>,
        inner: Inner,
        mode: Mode,
    }
    impl Default for TestParams {
        fn default() -> Self {
            Self {
                a: 1,
                b: 2.0,
                name: "x".into(),
                list: vec![1.0],
                inner: Inner::default(),
                mode: Mode::Fast,
            }
        }
    }
    impl NodeParameters for TestParams {
        fn validate(&self) -> Result<(), ParamError> {
            check_range("b", self.b, 0.0, 10.0)?;
            check_range("inner.c", self.inner.c, 0.0, 1.0)
        }
    }

    fn doc(text: &str) -> ParamDoc {
        ParamDoc::from_text("f.yaml", text)
    }

    fn merge(docs: &[ParamDoc], ov: &[ParamOverride]) -> Result<TestParams, ParamLoadError> {
        merge_parameters::<TestParams>("/perception", docs, ov).map(|l| l.params)
    }

    #[test]
    fn defaults_when_nothing_given() {
        assert_eq!(merge(&[], &[]).unwrap(), TestParams::default());
    }

    #[test]
    fn order_is_defaults_wildcard_exact_then_overrides() {
        let d = doc("perception:\n  ros__parameters:\n    a: 5\n    b: 3\n\
             /**:\n  ros__parameters:\n    a: 4\n    b: 7.5\n    name: wild\n\
             other:\n  ros__parameters:\n    a: 99\n");
        let p = merge(std::slice::from_ref(&d), &[]).unwrap();
        assert_eq!((p.a, p.b, p.name.as_str()), (5, 3.0, "wild"));
        let p = merge(&[d], &[ParamOverride::from_cli("a", "3")]).unwrap();
        assert_eq!(p.a, 3);
    }

    #[test]
    fn later_files_win_and_origins_are_tracked() {
        let d1 = ParamDoc::from_text("one.yaml", "/perception:\n  ros__parameters: {a: 2, b: 1}");
        let d2 = ParamDoc::from_text("two.yaml", "/perception:\n  ros__parameters: {a: 7}");
        let l = merge_parameters::<TestParams>("/perception", &[d1, d2], &[]).unwrap();
        assert_eq!((l.params.a, l.params.b), (7, 1.0));
        assert_eq!(l.origins["a"], Origin::File("two.yaml".into()));
        assert_eq!(l.origins["b"], Origin::File("one.yaml".into()));
        assert_eq!(l.origins["name"], Origin::Default);
    }

    #[test]
    fn nested_dicts_flatten_and_namespaced_keys_match() {
        let d = doc(
            "/robot/perception:\n  ros__parameters:\n    inner:\n      c: 0.25\n      flag: true\n",
        );
        let l = merge_parameters::<TestParams>("/robot/perception", std::slice::from_ref(&d), &[])
            .unwrap();
        assert_eq!(
            l.params.inner,
            Inner {
                c: 0.25,
                flag: true
            }
        );
        // Same layout nested by namespace.
        let d2 = doc("robot:\n  perception:\n    ros__parameters:\n      inner.c: 0.75\n");
        let l = merge_parameters::<TestParams>("/robot/perception", &[d2], &[]).unwrap();
        assert_eq!(l.params.inner.c, 0.75);
        // A key for the root-namespace node does not apply to /robot/perception.
        let d3 = doc("perception:\n  ros__parameters:\n    a: 9\n");
        let l = merge_parameters::<TestParams>("/robot/perception", &[d3], &[]).unwrap();
        assert_eq!(l.params.a, 1);
        // `/**/perception` does.
        let d4 = doc("/**/perception:\n  ros__parameters:\n    a: 9\n");
        let l = merge_parameters::<TestParams>("/robot/perception", &[d4], &[]).unwrap();
        assert_eq!(l.params.a, 9);
    }

    #[test]
    fn cli_values_are_yaml_scalars() {
        assert_eq!(parse_scalar("3"), Value::from(3));
        assert_eq!(parse_scalar("3.5"), Value::from(3.5));
        assert_eq!(parse_scalar("true"), Value::Bool(true));
        assert_eq!(parse_scalar("hello"), Value::String("hello".into()));
        assert_eq!(parse_scalar("a: b"), Value::String("a: b".into()));
        assert_eq!(parse_scalar(""), Value::String(String::new()));
        let p = merge(
            &[],
            &[
                ParamOverride::from_cli("list", "[1, 2.5]"),
                ParamOverride::from_cli("b", "4"),
                ParamOverride::from_cli("inner.flag", "true"),
                ParamOverride::from_cli("mode", "slow"),
            ],
        )
        .unwrap();
        assert_eq!(p.list, vec![1.0, 2.5]);
        assert_eq!(p.b, 4.0);
        assert!(p.inner.flag);
        assert_eq!(p.mode, Mode::Slow);
    }

    #[test]
    fn use_sim_time_is_taken_out() {
        let d = doc("/**:\n  ros__parameters:\n    use_sim_time: true\n");
        let l = merge_parameters::<TestParams>("/perception", &[d], &[]).unwrap();
        assert!(l.use_sim_time);
        let e = merge(&[], &[ParamOverride::from_cli("use_sim_time", "1")]).unwrap_err();
        assert!(matches!(e, ParamLoadError::WrongType { .. }), "{e}");
    }

    #[test]
    fn unknown_parameter_names_file_node_and_parameter() {
        let d = doc("perception:\n  ros__parameters:\n    nope: 1\n");
        let e = merge(&[d], &[]).unwrap_err();
        let msg = e.to_string();
        assert!(matches!(e, ParamLoadError::Unknown { .. }));
        assert!(
            msg.contains("f.yaml") && msg.contains("/perception") && msg.contains("nope"),
            "{msg}"
        );
        assert!(msg.contains("unknown parameter"), "{msg}");
    }

    #[test]
    fn wrong_types_are_refused() {
        for (name, text) in [
            ("a", "2.5"),
            ("b", "fast"),
            ("name", "3"),
            ("inner.flag", "1"),
            ("list", "[a]"),
        ] {
            let e = merge(&[], &[ParamOverride::from_cli(name, text)]).unwrap_err();
            match &e {
                ParamLoadError::WrongType {
                    name: n, origin, ..
                } => {
                    assert_eq!(n, name);
                    assert!(matches!(origin, Origin::CommandLine(_)));
                }
                other => panic!("{name}:={text} gave {other}"),
            }
            assert!(e.to_string().contains("wrong type"), "{e}");
        }
        // A whole group set to a scalar is not a parameter.
        let e = merge(&[], &[ParamOverride::from_cli("inner", "3")]).unwrap_err();
        assert!(matches!(e, ParamLoadError::Unknown { .. }));
        // An integer where a double is wanted is accepted (documented deviation).
        assert_eq!(
            merge(&[], &[ParamOverride::from_cli("b", "3")]).unwrap().b,
            3.0
        );
    }

    #[test]
    fn bad_enum_text_is_blamed_on_the_parameter() {
        let d = doc("perception:\n  ros__parameters:\n    mode: medium\n");
        let e = merge(&[d], &[]).unwrap_err();
        assert_eq!(e.parameter(), Some("mode"), "{e}");
        assert!(e.to_string().contains("f.yaml"), "{e}");
    }

    #[test]
    fn out_of_range_names_where_the_value_came_from() {
        let d = doc("perception:\n  ros__parameters:\n    b: 11.0\n");
        let e = merge(&[d], &[]).unwrap_err();
        match &e {
            ParamLoadError::Invalid {
                origin,
                name,
                reason,
                node,
            } => {
                assert_eq!(origin, &Origin::File("f.yaml".into()));
                assert_eq!(name, "b");
                assert_eq!(node, "/perception");
                assert!(reason.contains("11"), "{reason}");
            }
            other => panic!("{other}"),
        }
        let e = merge(&[], &[ParamOverride::from_cli("inner.c", "2.0")]).unwrap_err();
        assert!(
            e.to_string().contains("command line `-p inner.c:=2.0`"),
            "{e}"
        );
    }

    #[test]
    fn malformed_files_are_layout_errors() {
        for text in [
            "perception: 3",
            "perception:\n  ros__parameters: [1]",
            "- a",
            "a: [",
        ] {
            let e = merge(&[doc(text)], &[]).unwrap_err();
            assert!(matches!(e, ParamLoadError::Layout { .. }), "{text:?}: {e}");
        }
        assert_eq!(merge(&[doc("")], &[]).unwrap(), TestParams::default());
        let e = load_parameters::<TestParams>("/p", &["/nonexistent/x.yaml"], &[]).unwrap_err();
        assert!(matches!(e, ParamLoadError::Read { .. }));
    }

    #[test]
    fn node_key_patterns() {
        assert!(node_key_matches("/**", "/a/b"));
        assert!(node_key_matches("**", "/b"));
        assert!(node_key_matches("/**/b", "/b"));
        assert!(node_key_matches("/**/b", "/x/y/b"));
        assert!(node_key_matches("/*/b", "/x/b"));
        assert!(!node_key_matches("/*/b", "/b"));
        assert!(node_key_matches("b", "/b"));
        assert!(!node_key_matches("b", "/x/b"));
    }

    #[test]
    fn node_targeted_cli_overrides() {
        let args = vec![
            ParamArg {
                node: None,
                name: "a".into(),
                value: "1".into(),
            },
            ParamArg {
                node: Some("perception".into()),
                name: "b".into(),
                value: "1".into(),
            },
            ParamArg {
                node: Some("planner".into()),
                name: "c".into(),
                value: "1".into(),
            },
        ];
        let o = cli_overrides(&args, "/perception", "perception");
        let names: Vec<_> = o.iter().map(|o| o.name.as_str()).collect();
        assert_eq!(names, vec!["a", "b"]);
    }
}
