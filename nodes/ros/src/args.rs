//! The `--ros-args` subset of docs/interfaces.md ("ROS arguments"), parsed the way rcl parses
//! it.
//!
//! ```text
//! BINARY [user args] --ros-args [--params-file FILE]... [-p|--param [node:]name:=value]...
//!        [-r|--remap [node:]from:=to]... [-r __ns:=/ns] [-r __node:=name]
//!        [--log-level LEVEL] [--] [user args] [--ros-args ...]
//! ```
//!
//! Arguments outside a `--ros-args` section (before it, or after a `--` that closes it) are
//! returned to the binary untouched, in order. A second `--ros-args` opens a new section, as
//! in rcl. Anything inside a section that is not in the subset is refused with
//! [`ArgsError::Unsupported`] rather than silently ignored.

use std::path::PathBuf;

use thiserror::Error;

/// A problem in the command line; the binary prints it and exits with code 2.
#[derive(Debug, Clone, PartialEq, Eq, Error)]
#[non_exhaustive]
pub enum ArgsError {
    /// A flag that takes a value was the last argument.
    #[error("ROS argument `{flag}` needs a value")]
    MissingValue {
        /// The flag, e.g. `-p`.
        flag: String,
    },
    /// A `-p`/`-r` value without `:=`, or with an empty side.
    #[error("ROS argument `{flag} {value}`: expected `name:=value`")]
    BadRule {
        /// The flag, `-p` or `-r`.
        flag: String,
        /// The value given.
        value: String,
    },
    /// A ROS argument outside the supported subset.
    #[error("unsupported ROS argument `{0}` (supported: --params-file, -p/--param, -r/--remap, --log-level, --)")]
    Unsupported(String),
}

/// One `-p [node:]name:=value` override, value kept as text (parsed as a YAML scalar later,
/// like rcl).
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct ParamArg {
    /// Node the rule is restricted to (`node:name:=value`), if any.
    pub node: Option<String>,
    /// Parameter name, nested names joined with `.`.
    pub name: String,
    /// The value as typed.
    pub value: String,
}

/// One `-r [node:]from:=to` remapping rule (not `__ns`/`__node`, which are split off).
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Remap {
    /// Node the rule is restricted to (`node:from:=to`), if any.
    pub node: Option<String>,
    /// Name to match (relative, absolute or `~/` private; expanded before matching).
    pub from: String,
    /// Replacement name (expanded the same way).
    pub to: String,
}

/// The ROS part of a command line.
#[derive(Debug, Clone, Default, PartialEq, Eq)]
pub struct RosArgs {
    /// `--params-file` files, in command-line order.
    pub params_files: Vec<PathBuf>,
    /// `-p` overrides, in command-line order (later wins).
    pub params: Vec<ParamArg>,
    /// `-r` remapping rules, in command-line order (first match wins).
    pub remaps: Vec<Remap>,
    /// `-r __ns:=/ns`, the last one given.
    pub namespace: Option<String>,
    /// `-r __node:=name` (or rcl's synonym `__name`), the last one given.
    pub node_name: Option<String>,
    /// `--log-level LEVEL`: a `tracing` filter directive used when `RUST_LOG` is unset.
    pub log_level: Option<String>,
}

/// A parsed command line: the binary's own arguments and the ROS part.
#[derive(Debug, Clone, Default, PartialEq, Eq)]
pub struct ParsedArgs {
    /// Arguments outside `--ros-args` sections, in order (program name excluded).
    pub user: Vec<String>,
    /// Everything inside `--ros-args` sections.
    pub ros: RosArgs,
}

impl ParsedArgs {
    /// Parses `std::env::args()` without the program name.
    pub fn from_env() -> Result<Self, ArgsError> {
        parse_args(std::env::args().skip(1))
    }
}

/// Splits `from:=to` (or `node:from:=to`) into its parts.
fn split_rule(flag: &str, value: &str) -> Result<(Option<String>, String, String), ArgsError> {
    let bad = || ArgsError::BadRule {
        flag: flag.to_string(),
        value: value.to_string(),
    };
    let (lhs, rhs) = value.split_once(":=").ok_or_else(bad)?;
    // Names never contain ':', so a ':' on the left separates a node prefix.
    let (node, lhs) = match lhs.split_once(':') {
        Some((node, name)) => (Some(node.to_string()), name),
        None => (None, lhs),
    };
    if lhs.is_empty() || node.as_deref() == Some("") {
        return Err(bad());
    }
    Ok((node, lhs.to_string(), rhs.to_string()))
}

/// Parses a command line (program name excluded).
pub fn parse_args<I, S>(args: I) -> Result<ParsedArgs, ArgsError>
where
    I: IntoIterator<Item = S>,
    S: Into<String>,
{
    let mut out = ParsedArgs::default();
    let mut it = args.into_iter().map(Into::into);
    let mut in_ros = false;
    while let Some(arg) = it.next() {
        if arg == "--ros-args" {
            in_ros = true;
            continue;
        }
        if !in_ros {
            out.user.push(arg);
            continue;
        }
        let mut value_of = |flag: &str| {
            it.next().ok_or_else(|| ArgsError::MissingValue {
                flag: flag.to_string(),
            })
        };
        match arg.as_str() {
            "--" => in_ros = false,
            "--params-file" => {
                let f = value_of(&arg)?;
                out.ros.params_files.push(PathBuf::from(f));
            }
            "-p" | "--param" => {
                let v = value_of(&arg)?;
                let (node, name, value) = split_rule(&arg, &v)?;
                out.ros.params.push(ParamArg { node, name, value });
            }
            "-r" | "--remap" => {
                let v = value_of(&arg)?;
                let (node, from, to) = split_rule(&arg, &v)?;
                if to.is_empty() {
                    return Err(ArgsError::BadRule {
                        flag: arg.clone(),
                        value: v,
                    });
                }
                match (node, from.as_str()) {
                    (_, "__ns") => out.ros.namespace = Some(to),
                    (_, "__node") | (_, "__name") => out.ros.node_name = Some(to),
                    (node, _) => out.ros.remaps.push(Remap { node, from, to }),
                }
            }
            "--log-level" => {
                let v = value_of(&arg)?;
                out.ros.log_level = Some(v);
            }
            other => return Err(ArgsError::Unsupported(other.to_string())),
        }
    }
    Ok(out)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn parse(s: &str) -> Result<ParsedArgs, ArgsError> {
        parse_args(s.split_whitespace())
    }

    #[test]
    fn user_args_before_and_after_ros_section_are_kept_in_order() {
        let a = parse("scenario.yaml --out dir --ros-args -p a:=3 -- --headless").unwrap();
        assert_eq!(a.user, vec!["scenario.yaml", "--out", "dir", "--headless"]);
        assert_eq!(a.ros.params.len(), 1);
    }

    #[test]
    fn full_subset_is_parsed() {
        let a = parse(
            "--ros-args --params-file p1.yaml --params-file p2.yaml -p a:=3 --param b.c:=[1,2] \
             -r scan:=/scan_front --remap talker:chatter:=/x -r __ns:=/robot -r __node:=perc \
             --log-level debug",
        )
        .unwrap();
        assert!(a.user.is_empty());
        assert_eq!(
            a.ros.params_files,
            vec![PathBuf::from("p1.yaml"), PathBuf::from("p2.yaml")]
        );
        assert_eq!(
            a.ros.params,
            vec![
                ParamArg {
                    node: None,
                    name: "a".into(),
                    value: "3".into()
                },
                ParamArg {
                    node: None,
                    name: "b.c".into(),
                    value: "[1,2]".into()
                },
            ]
        );
        assert_eq!(
            a.ros.remaps,
            vec![
                Remap {
                    node: None,
                    from: "scan".into(),
                    to: "/scan_front".into()
                },
                Remap {
                    node: Some("talker".into()),
                    from: "chatter".into(),
                    to: "/x".into()
                },
            ]
        );
        assert_eq!(a.ros.namespace.as_deref(), Some("/robot"));
        assert_eq!(a.ros.node_name.as_deref(), Some("perc"));
        assert_eq!(a.ros.log_level.as_deref(), Some("debug"));
    }

    #[test]
    fn second_ros_args_section_reopens() {
        let a = parse("x --ros-args -p a:=1 -- y --ros-args -p b:=2").unwrap();
        assert_eq!(a.user, vec!["x", "y"]);
        let names: Vec<_> = a.ros.params.iter().map(|p| p.name.as_str()).collect();
        assert_eq!(names, vec!["a", "b"]);
    }

    #[test]
    fn double_dash_outside_ros_section_is_a_user_arg() {
        let a = parse("-- a").unwrap();
        assert_eq!(a.user, vec!["--", "a"]);
    }

    #[test]
    fn value_with_colon_equals_inside_is_kept() {
        let a = parse("--ros-args -p s:=a:=b").unwrap();
        assert_eq!(a.ros.params[0].value, "a:=b");
        let a = parse("--ros-args -p s:=").unwrap();
        assert_eq!(a.ros.params[0].value, "");
    }

    #[test]
    fn errors_are_typed() {
        assert_eq!(
            parse("--ros-args -p").unwrap_err(),
            ArgsError::MissingValue { flag: "-p".into() }
        );
        assert!(matches!(
            parse("--ros-args -p a=3").unwrap_err(),
            ArgsError::BadRule { .. }
        ));
        assert!(matches!(
            parse("--ros-args -r a:=").unwrap_err(),
            ArgsError::BadRule { .. }
        ));
        assert!(matches!(
            parse("--ros-args -p :=3").unwrap_err(),
            ArgsError::BadRule { .. }
        ));
        assert_eq!(
            parse("--ros-args --enclave /x").unwrap_err(),
            ArgsError::Unsupported("--enclave".into())
        );
    }
}
