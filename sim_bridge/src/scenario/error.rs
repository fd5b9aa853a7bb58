//! Why a scenario file is refused: file, line, column, field and reason.

use super::locate::locate;
use std::fmt;
use thiserror::Error;

/// What kind of problem a scenario file has.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
#[non_exhaustive]
pub enum ScenarioErrorKind {
    /// The file cannot be read.
    Io,
    /// Not YAML.
    Syntax,
    /// A required key is absent.
    MissingField,
    /// A key the format does not know (typo?).
    UnknownField,
    /// A value of the wrong type (a string for a number, two numbers for three, …), or an
    /// unknown pedestrian model.
    WrongType,
    /// Well-typed but unacceptable: start inside a wall, goal outside the bounds, negative
    /// radius, clockwise polygon, non-positive duration, …
    Invalid,
}

/// A scenario file refused. `line` and `column` are 1-based; they are `None` only for I/O
/// errors or when the YAML parser gives no position.
#[derive(Debug, Clone, PartialEq, Error)]
pub struct ScenarioError {
    pub kind: ScenarioErrorKind,
    /// The file as the caller named it.
    pub file: String,
    pub line: Option<usize>,
    pub column: Option<usize>,
    /// Key path of the offending value, e.g. `pedestrians.list[2].radius`; empty when the
    /// problem is not tied to one key (syntax, I/O).
    pub field: String,
    /// Human-readable reason.
    pub reason: String,
}

impl fmt::Display for ScenarioError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "{}", self.file)?;
        if let Some(l) = self.line {
            write!(f, ":{l}")?;
            if let Some(c) = self.column {
                write!(f, ":{c}")?;
            }
        }
        if self.field.is_empty() {
            write!(f, ": {}", self.reason)
        } else {
            write!(f, ": field `{}`: {}", self.field, self.reason)
        }
    }
}

fn join(path: &str, key: &str) -> String {
    if path.is_empty() {
        key.to_string()
    } else {
        format!("{path}.{key}")
    }
}

/// The text between the first pair of backticks.
fn backticked(s: &str) -> Option<&str> {
    let a = s.find('`')? + 1;
    let b = s[a..].find('`')? + a;
    Some(&s[a..b])
}

impl ScenarioError {
    pub(crate) fn io(file: &str, e: &std::io::Error) -> Self {
        Self {
            kind: ScenarioErrorKind::Io,
            file: file.to_string(),
            line: None,
            column: None,
            field: String::new(),
            reason: e.to_string(),
        }
    }

    /// Converts a serde_yaml_ng error: its location, its key path (the `path: ` prefix of its
    /// message) and its message.
    pub(crate) fn from_yaml(file: &str, e: &serde_yaml_ng::Error) -> Self {
        let loc = e.location();
        let mut msg = e.to_string();
        if let Some(l) = &loc {
            let suffix = format!(" at line {} column {}", l.line(), l.column());
            if let Some(i) = msg.find(&suffix) {
                msg = format!("{}{}", &msg[..i], &msg[i + suffix.len()..]);
            }
        }
        // serde_yaml_ng writes "<path>: <message>" when the error is tied to a node.
        let (path, reason) = match msg.split_once(": ") {
            Some((p, r)) if !p.is_empty() && !p.contains(char::is_whitespace) => {
                (p.to_string(), r.to_string())
            }
            _ => (String::new(), msg.clone()),
        };
        let (kind, field) = if reason.starts_with("missing field") {
            let key = backticked(&reason).unwrap_or("");
            (ScenarioErrorKind::MissingField, join(&path, key))
        } else if reason.starts_with("unknown field") {
            let key = backticked(&reason).unwrap_or("");
            // The path already names the key when serde_yaml_ng reports it at the key.
            let field = if path.ends_with(key) {
                path.clone()
            } else {
                join(&path, key)
            };
            (ScenarioErrorKind::UnknownField, field)
        } else if reason.starts_with("invalid")
            || reason.starts_with("unknown variant")
            || !path.is_empty()
        {
            (ScenarioErrorKind::WrongType, path)
        } else {
            (ScenarioErrorKind::Syntax, path)
        };
        Self {
            kind,
            file: file.to_string(),
            line: loc.as_ref().map(|l| l.line()),
            column: loc.as_ref().map(|l| l.column()),
            field,
            reason,
        }
    }

    /// A typed check failed at key path `field`; its line is found in `text`.
    pub(crate) fn semantic(file: &str, text: &str, field: &str, reason: String) -> Self {
        let pos = locate(text, field);
        Self {
            kind: ScenarioErrorKind::Invalid,
            file: file.to_string(),
            line: pos.map(|p| p.0),
            column: pos.map(|p| p.1),
            field: field.to_string(),
            reason,
        }
    }
}
