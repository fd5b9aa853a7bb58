//! ROS 2 names: validation, expansion and remapping of topic and service names.
//!
//! Follows the ROS 2 design article "Topic and Service name mapping": a name is absolute
//! (`/a/b`), relative (`a/b`, prefixed by the node's namespace) or private (`~`, `~/a`,
//! prefixed by namespace and node name). Remapping rules are expanded the same way and then
//! matched against the fully-qualified name; the first matching rule wins (as in rcl).
//! Brace substitutions (`{node}`) are not supported.

use thiserror::Error;

use crate::args::Remap;

/// A name that is not a valid ROS 2 name.
#[derive(Debug, Clone, PartialEq, Eq, Error)]
#[error("invalid ROS name `{name}`: {reason}")]
pub struct NameError {
    /// The name as given.
    pub name: String,
    /// What rule it breaks.
    pub reason: &'static str,
}

fn err(name: &str, reason: &'static str) -> NameError {
    NameError {
        name: name.to_string(),
        reason,
    }
}

/// Checks one `/`-separated token: `[A-Za-z_][A-Za-z0-9_]*`.
fn check_token(full: &str, tok: &str) -> Result<(), NameError> {
    let mut chars = tok.chars();
    match chars.next() {
        None => return Err(err(full, "empty token (repeated or trailing `/`)")),
        Some(c) if c.is_ascii_digit() => return Err(err(full, "a token starts with a digit")),
        Some(c) if !(c.is_ascii_alphanumeric() || c == '_') => {
            return Err(err(full, "only letters, digits, `_` and `/` are allowed"))
        }
        Some(_) => {}
    }
    if chars.all(|c| c.is_ascii_alphanumeric() || c == '_') {
        Ok(())
    } else {
        Err(err(full, "only letters, digits, `_` and `/` are allowed"))
    }
}

/// Checks a fully-qualified name (`/` or `/a/b`).
pub fn validate_fqn(name: &str) -> Result<(), NameError> {
    let rest = name
        .strip_prefix('/')
        .ok_or_else(|| err(name, "not absolute"))?;
    if rest.is_empty() {
        return Ok(());
    }
    rest.split('/').try_for_each(|t| check_token(name, t))
}

/// Normalises a namespace: adds the leading `/` if missing, removes a trailing one; `""` and
/// `"/"` are the root namespace `/`.
pub fn normalize_namespace(ns: &str) -> Result<String, NameError> {
    let trimmed = ns.trim_end_matches('/');
    let fq = if trimmed.is_empty() {
        "/".to_string()
    } else if trimmed.starts_with('/') {
        trimmed.to_string()
    } else {
        format!("/{trimmed}")
    };
    validate_fqn(&fq)?;
    Ok(fq)
}

/// Checks a node base name (one token).
pub fn validate_node_name(name: &str) -> Result<(), NameError> {
    if name.contains('/') {
        return Err(err(name, "a node name may not contain `/`"));
    }
    check_token(name, name)
}

/// Expands `name` to a fully-qualified name for node `node` in namespace `ns` (normalised).
pub fn expand_name(name: &str, ns: &str, node: &str) -> Result<String, NameError> {
    let join = |prefix: &str, rest: &str| {
        if prefix == "/" {
            format!("/{rest}")
        } else {
            format!("{prefix}/{rest}")
        }
    };
    let private = join(ns, node);
    let fq = if name == "~" {
        private
    } else if let Some(rest) = name.strip_prefix("~/") {
        join(&private, rest)
    } else if name.starts_with('~') {
        return Err(err(name, "`~` must be followed by `/`"));
    } else if name.starts_with('/') {
        name.to_string()
    } else if name.is_empty() {
        return Err(err(name, "empty name"));
    } else {
        join(ns, name)
    };
    if fq.len() > 1 && fq.ends_with('/') {
        return Err(err(name, "ends with `/`"));
    }
    validate_fqn(&fq).map_err(|e| err(name, e.reason))?;
    Ok(fq)
}

/// Splits a fully-qualified name into (namespace, base name): `/a/b/c` → (`/a/b`, `c`).
pub fn split_fqn(fqn: &str) -> (&str, &str) {
    match fqn.rsplit_once('/') {
        Some(("", base)) => ("/", base),
        Some((ns, base)) => (ns, base),
        None => ("/", fqn),
    }
}

/// The node's identity after `__ns`/`__node`, and its remapping rules.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct NameResolver {
    namespace: String,
    node_name: String,
    /// Rules that apply to this node, `from` and `to` already expanded.
    rules: Vec<(String, String)>,
}

impl NameResolver {
    /// Builds the resolver for a node whose code calls it `default_name` in `default_ns`;
    /// `__ns`/`__node` and node-targeted rules (`node:from:=to`, matched against the default
    /// or the remapped node name) come from the command line.
    pub fn new(
        default_name: &str,
        default_ns: &str,
        namespace: Option<&str>,
        node_name: Option<&str>,
        remaps: &[Remap],
    ) -> Result<Self, NameError> {
        let namespace = normalize_namespace(namespace.unwrap_or(default_ns))?;
        let node = node_name.unwrap_or(default_name).to_string();
        validate_node_name(&node)?;
        let mut rules = Vec::new();
        for r in remaps {
            let applies = match &r.node {
                None => true,
                Some(n) => n == default_name || *n == node,
            };
            if applies {
                let from = expand_name(&r.from, &namespace, &node)?;
                let to = expand_name(&r.to, &namespace, &node)?;
                rules.push((from, to));
            }
        }
        Ok(Self {
            namespace,
            node_name: node,
            rules,
        })
    }

    /// The node's namespace (`/` or `/a/b`).
    pub fn namespace(&self) -> &str {
        &self.namespace
    }

    /// The node's base name.
    pub fn node_name(&self) -> &str {
        &self.node_name
    }

    /// `/ns/node`.
    pub fn fully_qualified_node_name(&self) -> String {
        expand_name("~", &self.namespace, &self.node_name).unwrap_or_else(|_| {
            // Unreachable: namespace and node name were validated in `new`.
            format!("/{}", self.node_name)
        })
    }

    /// Expands and remaps a topic or service name to its fully-qualified form.
    pub fn resolve(&self, name: &str) -> Result<String, NameError> {
        let fq = expand_name(name, &self.namespace, &self.node_name)?;
        Ok(self
            .rules
            .iter()
            .find(|(from, _)| *from == fq)
            .map(|(_, to)| to.clone())
            .unwrap_or(fq))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn rule(node: Option<&str>, from: &str, to: &str) -> Remap {
        Remap {
            node: node.map(str::to_string),
            from: from.into(),
            to: to.into(),
        }
    }

    #[test]
    fn expansion_of_absolute_relative_and_private_names() {
        assert_eq!(expand_name("/scan", "/robot", "perc").unwrap(), "/scan");
        assert_eq!(
            expand_name("scan", "/robot", "perc").unwrap(),
            "/robot/scan"
        );
        assert_eq!(expand_name("scan", "/", "perc").unwrap(), "/scan");
        assert_eq!(expand_name("a/b", "/", "perc").unwrap(), "/a/b");
        assert_eq!(
            expand_name("~/markers", "/robot", "perc").unwrap(),
            "/robot/perc/markers"
        );
        assert_eq!(
            expand_name("~/markers", "/", "perc").unwrap(),
            "/perc/markers"
        );
        assert_eq!(expand_name("~", "/", "perc").unwrap(), "/perc");
    }

    #[test]
    fn invalid_names_are_refused() {
        for bad in ["", "~x", "a//b", "a/", "/a/", "1abc", "a-b", "a b", "/a/9"] {
            assert!(expand_name(bad, "/", "n").is_err(), "{bad:?} accepted");
        }
        assert!(validate_node_name("a/b").is_err());
        assert!(normalize_namespace("/a//b").is_err());
    }

    #[test]
    fn namespaces_are_normalised() {
        assert_eq!(normalize_namespace("").unwrap(), "/");
        assert_eq!(normalize_namespace("/").unwrap(), "/");
        assert_eq!(normalize_namespace("robot").unwrap(), "/robot");
        assert_eq!(normalize_namespace("/a/b/").unwrap(), "/a/b");
    }

    #[test]
    fn remaps_match_expanded_names_first_rule_wins() {
        let rules = [
            rule(None, "scan", "/scan_front"),
            rule(None, "/robot/scan", "/never"),
            rule(None, "~/markers", "/viz"),
            rule(Some("other"), "cmd_vel", "/nope"),
            rule(Some("perception"), "cmd_vel", "cmd"),
        ];
        let r = NameResolver::new("perception", "/", Some("/robot"), None, &rules).unwrap();
        assert_eq!(r.fully_qualified_node_name(), "/robot/perception");
        assert_eq!(r.resolve("scan").unwrap(), "/scan_front");
        assert_eq!(r.resolve("/robot/scan").unwrap(), "/scan_front");
        assert_eq!(r.resolve("~/markers").unwrap(), "/viz");
        assert_eq!(r.resolve("cmd_vel").unwrap(), "/robot/cmd");
        assert_eq!(r.resolve("/odom").unwrap(), "/odom");
    }

    #[test]
    fn node_rename_changes_private_names_and_targets() {
        let rules = [rule(Some("perc2"), "/x", "/y")];
        let r = NameResolver::new("perception", "/", None, Some("perc2"), &rules).unwrap();
        assert_eq!(r.fully_qualified_node_name(), "/perc2");
        assert_eq!(r.resolve("~/m").unwrap(), "/perc2/m");
        assert_eq!(r.resolve("/x").unwrap(), "/y");
        assert!(NameResolver::new("p", "/", None, Some("bad-name"), &[]).is_err());
    }

    #[test]
    fn split_fqn_gives_namespace_and_base() {
        assert_eq!(split_fqn("/a/b/c"), ("/a/b", "c"));
        assert_eq!(split_fqn("/c"), ("/", "c"));
    }
}
