//! The fields the scene reader knows, as one table: anything else in a scene is an unknown
//! field, reported as a [`Warning`] beside the scene (a typo such as `robot.hom` used to be
//! ignored in silence, and changed the plan). A new field of the contract is one more entry
//! in the table below.

use serde_json::Value;
use std::fmt;

/// Something in a document that is not an error but that its author should hear of.
#[derive(Clone, Debug, PartialEq, Eq)]
#[non_exhaustive]
pub enum Warning {
    /// A field this reader does not know (ignored). `field` is its full path
    /// (`objects[3].colour`); `suggestion` a known field of the same object with a close
    /// spelling, if there is one.
    UnknownField { field: String, suggestion: Option<&'static str> },
}

impl Warning {
    /// The path of the field the warning is about.
    pub fn field(&self) -> &str {
        match self {
            Warning::UnknownField { field, .. } => field,
        }
    }
}

impl fmt::Display for Warning {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            Warning::UnknownField { field, suggestion: Some(s) } => {
                write!(f, "{field}: unknown field, ignored (did you mean {s:?}?)")
            }
            Warning::UnknownField { field, suggestion: None } => write!(f, "{field}: unknown field, ignored"),
        }
    }
}

/// What a value may hold, as far as field names go.
enum Known {
    /// Not looked into (numbers, strings, lists of numbers).
    Leaf,
    /// An object with these fields (when the value is an object; another type is the typed
    /// reader's to refuse, or, like an arm's `model` string, simply has no fields).
    Object(&'static [(&'static str, Known)]),
    /// A list whose every element is this.
    List(&'static Known),
}

use Known::{Leaf, List, Object};

// The contract's scene (FORMATS.md "Scene"), the arm extension ("Arms") and `friction`.
const SCENE: Known = Object(&[
    ("format", Leaf),
    ("categories", Leaf),
    ("objects", List(&OBJECT)),
    ("regions", List(&REGION)),
    ("robot", ROBOT),
    ("pusher", Object(&[("width", Leaf), ("thickness", Leaf)])),
    ("friction", Leaf),
]);
const OBJECT: Known = Object(&[
    ("id", Leaf),
    ("category", Leaf),
    ("shape", Object(&[("box", Leaf), ("polygon", Leaf)])),
    ("pose", Leaf),
    ("height", Leaf),
]);
const REGION: Known = Object(&[("id", Leaf), ("polygon", Leaf), ("capacity", Leaf)]);
const ROBOT: Known = Object(&[("base", Leaf), ("home", Leaf), ("reach", Object(&[("annulus", Leaf), ("arm", ARM)]))]);
const ARM: Known = Object(&[
    // A built-in name ("tx90") or {"urdf": PATH, "tip": LINK}.
    ("model", Object(&[("urdf", Leaf), ("tip", Leaf)])),
    ("mount_z", Leaf),
    ("yaw", Leaf),
    ("tool", Leaf),
    ("grasp_z", Leaf),
    ("push_z", Leaf),
    ("transit_z", Leaf),
]);

/// The unknown fields of a scene document `v`, in document order of objects and lists
/// (fields of one object in the order of their names).
pub(crate) fn scene_warnings(v: &Value) -> Vec<Warning> {
    let mut out = Vec::new();
    walk(v, &SCENE, "", &mut out);
    out
}

fn walk(v: &Value, known: &Known, path: &str, out: &mut Vec<Warning>) {
    match (known, v) {
        (Object(fields), Value::Object(map)) => {
            for (key, value) in map {
                let field = if path.is_empty() { key.clone() } else { format!("{path}.{key}") };
                match fields.iter().find(|(name, _)| name == key) {
                    Some((_, inner)) => walk(value, inner, &field, out),
                    None => out.push(Warning::UnknownField { field, suggestion: closest(key, fields) }),
                }
            }
        }
        (List(inner), Value::Array(items)) => {
            for (k, item) in items.iter().enumerate() {
                walk(item, inner, &format!("{path}[{k}]"), out);
            }
        }
        _ => {}
    }
}

/// The known field nearest to `key` by edit distance, if it is a plausible typo (at most
/// 2 edits, and fewer than the key's length).
fn closest(key: &str, fields: &[(&'static str, Known)]) -> Option<&'static str> {
    let best = fields.iter().map(|(name, _)| (edits(key, name), *name)).min_by_key(|&(d, _)| d)?;
    (best.0 <= 2 && best.0 < key.chars().count()).then_some(best.1)
}

/// Levenshtein distance (the strings are field names: a few characters).
fn edits(a: &str, b: &str) -> usize {
    let b: Vec<char> = b.chars().collect();
    let mut row: Vec<usize> = (0..=b.len()).collect();
    for (i, ca) in a.chars().enumerate() {
        let mut diag = row[0];
        row[0] = i + 1;
        for (j, &cb) in b.iter().enumerate() {
            let next = (row[j + 1] + 1).min(row[j] + 1).min(diag + usize::from(ca != cb));
            diag = row[j + 1];
            row[j + 1] = next;
        }
    }
    row[b.len()]
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn edit_distance() {
        assert_eq!(edits("hom", "home"), 1);
        assert_eq!(edits("colour", "color"), 1);
        assert_eq!(edits("", "abc"), 3);
        assert_eq!(edits("kitten", "sitting"), 3);
        assert_eq!(edits("pose", "pose"), 0);
    }
}
