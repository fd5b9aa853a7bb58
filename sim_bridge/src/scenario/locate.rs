//! Finding the line of a key path (`pedestrians.list[2].radius`) in YAML text.
//!
//! serde_yaml_ng attaches the position of the node being deserialized to any error raised there.
//! [`locate`] walks the document with a seed that skips every value off the path and fails at
//! the target node, then reads the position from the error. Block and flow styles alike work,
//! because the YAML parser, not a text search, finds the node.

use serde::de::{self, DeserializeSeed, IgnoredAny, MapAccess, SeqAccess, Visitor};
use std::fmt;

const FOUND: &str = "__folla_scenario_locate_found__";

#[derive(Debug, Clone, PartialEq)]
enum Seg {
    Key(String),
    Index(usize),
}

fn parse_path(path: &str) -> Option<Vec<Seg>> {
    let mut segs = Vec::new();
    for part in path.split('.') {
        let (key, mut rest) = match part.find('[') {
            Some(i) => (&part[..i], &part[i..]),
            None => (part, ""),
        };
        if !key.is_empty() {
            segs.push(Seg::Key(key.to_string()));
        }
        while let Some(stripped) = rest.strip_prefix('[') {
            let end = stripped.find(']')?;
            segs.push(Seg::Index(stripped[..end].parse().ok()?));
            rest = &stripped[end + 1..];
        }
    }
    Some(segs)
}

/// 1-based (line, column) of the value at key path `path` (`a.b[3].c`), or None when the path
/// is not in the document.
pub fn locate(text: &str, path: &str) -> Option<(usize, usize)> {
    let segs = parse_path(path)?;
    let de = serde_yaml_ng::Deserializer::from_str(text);
    match (Finder { path: &segs }).deserialize(de) {
        Err(e) if e.to_string().contains(FOUND) => e.location().map(|l| (l.line(), l.column())),
        _ => None,
    }
}

struct Finder<'a> {
    path: &'a [Seg],
}

impl<'de> DeserializeSeed<'de> for Finder<'_> {
    type Value = ();
    fn deserialize<D: de::Deserializer<'de>>(self, d: D) -> Result<(), D::Error> {
        d.deserialize_any(self)
    }
}

impl<'de> Visitor<'de> for Finder<'_> {
    type Value = ();

    fn expecting(&self, f: &mut fmt::Formatter) -> fmt::Result {
        f.write_str("any YAML node")
    }

    fn visit_map<A: MapAccess<'de>>(self, mut map: A) -> Result<(), A::Error> {
        let Some((head, rest)) = self.path.split_first() else {
            return Err(de::Error::custom(FOUND));
        };
        while let Some(key) = map.next_key::<String>()? {
            if matches!(head, Seg::Key(k) if *k == key) {
                return map.next_value_seed(Finder { path: rest });
            }
            map.next_value::<IgnoredAny>()?;
        }
        Ok(())
    }

    fn visit_seq<A: SeqAccess<'de>>(self, mut seq: A) -> Result<(), A::Error> {
        let Some((head, rest)) = self.path.split_first() else {
            return Err(de::Error::custom(FOUND));
        };
        let mut i = 0;
        loop {
            if matches!(head, Seg::Index(n) if *n == i) {
                return seq.next_element_seed(Finder { path: rest }).map(|_| ());
            }
            if seq.next_element::<IgnoredAny>()?.is_none() {
                return Ok(());
            }
            i += 1;
        }
    }

    fn visit_bool<E: de::Error>(self, _: bool) -> Result<(), E> {
        self.scalar()
    }
    fn visit_i64<E: de::Error>(self, _: i64) -> Result<(), E> {
        self.scalar()
    }
    fn visit_u64<E: de::Error>(self, _: u64) -> Result<(), E> {
        self.scalar()
    }
    fn visit_f64<E: de::Error>(self, _: f64) -> Result<(), E> {
        self.scalar()
    }
    fn visit_str<E: de::Error>(self, _: &str) -> Result<(), E> {
        self.scalar()
    }
    fn visit_unit<E: de::Error>(self) -> Result<(), E> {
        self.scalar()
    }
    fn visit_none<E: de::Error>(self) -> Result<(), E> {
        self.scalar()
    }
}

impl Finder<'_> {
    fn scalar<E: de::Error>(&self) -> Result<(), E> {
        if self.path.is_empty() {
            Err(E::custom(FOUND))
        } else {
            Ok(())
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    const DOC: &str = "\
name: x
world:
  bounds: [0, 0, 10, 5]
  obstacles:
    - [[4.0, 0.0], [5.0, 0.0], [5.0, 1.0]]
    -
      - [1, 1]
      - [2, 1]
pedestrians:
  list:
    - {position: [3.0, 1.5], radius: 0.3}
    - position: [3.0, 2.5]
      radius: -0.3
";

    #[test]
    fn parses_paths() {
        assert_eq!(
            parse_path("a.b[3].c"),
            Some(vec![
                Seg::Key("a".into()),
                Seg::Key("b".into()),
                Seg::Index(3),
                Seg::Key("c".into())
            ])
        );
        assert_eq!(parse_path("a[x]"), None);
    }

    #[test]
    fn finds_block_and_flow_nodes() {
        assert_eq!(locate(DOC, "name"), Some((1, 7)));
        assert_eq!(locate(DOC, "world.bounds"), Some((3, 11)));
        assert_eq!(locate(DOC, "world.obstacles[0]").map(|p| p.0), Some(5));
        assert_eq!(locate(DOC, "world.obstacles[1][1]").map(|p| p.0), Some(8));
        assert_eq!(
            locate(DOC, "pedestrians.list[0].radius").map(|p| p.0),
            Some(11)
        );
        assert_eq!(locate(DOC, "pedestrians.list[1].radius"), Some((13, 15)));
        assert_eq!(locate(DOC, "pedestrians.list[5].radius"), None);
        assert_eq!(locate(DOC, "nothing"), None);
    }
}
