//! Shared pieces of reading and writing: numbers with plain-language type errors, points
//! with their arity checked, the two-pass document read, and the one-line layout.

use crate::error::JsonError;
use crate::locate::{offset_of, path_at};
use serde::de::{self, DeserializeOwned, Unexpected, Visitor};
use serde::{Deserialize, Deserializer, Serialize};
use std::fmt;
use std::marker::PhantomData;

/// A JSON number as `f64` ("expected a number" when it is not one).
#[derive(Clone, Copy, Debug)]
pub(crate) struct Num(pub f64);

impl<'de> Deserialize<'de> for Num {
    fn deserialize<D: Deserializer<'de>>(d: D) -> Result<Self, D::Error> {
        struct V;
        impl Visitor<'_> for V {
            type Value = Num;
            fn expecting(&self, f: &mut fmt::Formatter) -> fmt::Result {
                f.write_str("a number")
            }
            fn visit_f64<E: de::Error>(self, v: f64) -> Result<Num, E> {
                Ok(Num(v))
            }
            fn visit_i64<E: de::Error>(self, v: i64) -> Result<Num, E> {
                Ok(Num(v as f64))
            }
            fn visit_u64<E: de::Error>(self, v: u64) -> Result<Num, E> {
                Ok(Num(v as f64))
            }
        }
        d.deserialize_f64(V)
    }
}

/// A JSON integer as `i64`, negatives included (their meaning is checked later). A number
/// with a fractional part or a string is a type error; `3.0` is accepted as 3.
#[derive(Clone, Copy, Debug)]
pub(crate) struct Int(pub i64);

/// Integral floats up to this magnitude are exact.
const MAX_EXACT: f64 = 9_007_199_254_740_992.0;

impl<'de> Deserialize<'de> for Int {
    fn deserialize<D: Deserializer<'de>>(d: D) -> Result<Self, D::Error> {
        struct V;
        impl Visitor<'_> for V {
            type Value = Int;
            fn expecting(&self, f: &mut fmt::Formatter) -> fmt::Result {
                f.write_str("an integer")
            }
            fn visit_i64<E: de::Error>(self, v: i64) -> Result<Int, E> {
                Ok(Int(v))
            }
            fn visit_u64<E: de::Error>(self, v: u64) -> Result<Int, E> {
                i64::try_from(v)
                    .map(Int)
                    .map_err(|_| E::invalid_value(Unexpected::Unsigned(v), &"an integer below 2^63"))
            }
            fn visit_f64<E: de::Error>(self, v: f64) -> Result<Int, E> {
                if v.fract() == 0.0 && v.abs() <= MAX_EXACT {
                    Ok(Int(v as i64))
                } else {
                    Err(E::invalid_type(Unexpected::Float(v), &self))
                }
            }
        }
        d.deserialize_i64(V)
    }
}

/// `[x, y]` from a list of numbers, its length checked.
pub(crate) fn point2(field: &str, v: &[Num]) -> Result<[f64; 2], JsonError> {
    match v {
        [x, y] => Ok([x.0, y.0]),
        _ => Err(JsonError::invalid(field, format!("needs 2 numbers [x, y], found {}", v.len()))),
    }
}

/// `[x, y, theta]` from a list of numbers, its length checked.
pub(crate) fn pose3(field: &str, v: &[Num]) -> Result<[f64; 3], JsonError> {
    match v {
        [x, y, t] => Ok([x.0, y.0, t.0]),
        _ => Err(JsonError::invalid(field, format!("needs 3 numbers [x, y, theta], found {}", v.len()))),
    }
}

/// A list of `[x, y]` vertices.
pub(crate) fn points(field: &str, v: &[Vec<Num>]) -> Result<Vec<[f64; 2]>, JsonError> {
    v.iter().enumerate().map(|(k, p)| point2(&format!("{field}[{k}]"), p)).collect()
}

/// The value or a [`JsonError::Missing`] naming `field`.
pub(crate) fn required<T>(v: Option<T>, field: impl FnOnce() -> String) -> Result<T, JsonError> {
    v.ok_or_else(|| JsonError::missing(field()))
}

/// Text from bytes: UTF-8, an optional byte-order mark dropped.
pub(crate) fn text(bytes: &[u8]) -> Result<&str, JsonError> {
    std::str::from_utf8(bytes).map_err(|e| JsonError::NotUtf8 { offset: e.valid_up_to() })
}

/// What a JSON object deserialized through [`Obj`] is called in "expected ..." messages.
pub(crate) trait Described {
    const WHAT: &'static str;
}

/// A struct read only from a JSON object. (Derived structs also accept an array of their
/// fields in order, which the contract does not allow: `"pusher": [0.08, 0.02]`.)
pub(crate) struct Obj<T>(pub T);

impl<'de, T: Deserialize<'de> + Described> Deserialize<'de> for Obj<T> {
    fn deserialize<D: Deserializer<'de>>(d: D) -> Result<Self, D::Error> {
        struct V<T>(PhantomData<T>);
        impl<'de, T: Deserialize<'de> + Described> Visitor<'de> for V<T> {
            type Value = Obj<T>;
            fn expecting(&self, f: &mut fmt::Formatter) -> fmt::Result {
                f.write_str(T::WHAT)
            }
            fn visit_map<A: de::MapAccess<'de>>(self, map: A) -> Result<Obj<T>, A::Error> {
                T::deserialize(de::value::MapAccessDeserializer::new(map)).map(Obj)
            }
        }
        d.deserialize_map(V(PhantomData))
    }
}

#[derive(Deserialize)]
struct Head {
    format: Option<serde_json::Value>,
}

impl Described for Head {
    const WHAT: &'static str = "a JSON object with a \"format\" field";
}

/// Reads a document of format `expected` into `T`. The first pass checks the syntax and
/// the `format` field (so a wrong format is reported before any field of it); the second
/// deserializes, tracking the path of any error.
pub(crate) fn document<T: DeserializeOwned + Described>(text: &str, expected: &'static str) -> Result<T, JsonError> {
    let text = text.strip_prefix('\u{feff}').unwrap_or(text);
    if text.trim().is_empty() {
        return Err(JsonError::Empty);
    }
    let Obj(head): Obj<Head> = deserialize(text).map_err(|e| hint(text, e))?;
    match head.format {
        None | Some(serde_json::Value::Null) => return Err(JsonError::missing("format")),
        Some(serde_json::Value::String(s)) if s == expected => {}
        Some(serde_json::Value::String(found)) => return Err(JsonError::Format { found, expected }),
        Some(other) => {
            return Err(JsonError::invalid("format", format!("must be the string {expected:?}, found {other}")));
        }
    }
    deserialize::<Obj<T>>(text).map(|o| o.0)
}

/// A syntax error at a `NaN` or `Infinity` literal becomes [`JsonError::NotANumber`], named
/// by its field; where the field cannot be told, the syntax error says why it is one.
pub(crate) fn hint(text: &str, e: JsonError) -> JsonError {
    let JsonError::Syntax { line, column, problem } = e else { return e };
    let literal = offset_of(text, line, column).and_then(|at| {
        // serde stops at the literal or inside it (after a sign): take the whole word.
        let b = text.as_bytes();
        let start = (0..=at).rev().take_while(|&k| b[k].is_ascii_alphabetic() || b"+-".contains(&b[k])).last()?;
        let end = (at..b.len()).find(|&k| !b[k].is_ascii_alphabetic() && !b"+-".contains(&b[k])).unwrap_or(b.len());
        let word = &text[start..end];
        ["NaN", "nan", "Infinity", "-Infinity", "inf", "-inf", "+Infinity", "+inf"]
            .contains(&word)
            .then(|| (start, word.to_string()))
    });
    match literal {
        Some((at, literal)) => match path_at(text, at) {
            Some(field) => JsonError::NotANumber { field, literal, line, column },
            None => JsonError::Syntax {
                line,
                column,
                problem: format!("{problem} (NaN and Infinity are not numbers in JSON)"),
            },
        },
        None => JsonError::Syntax { line, column, problem },
    }
}

fn deserialize<T: DeserializeOwned>(text: &str) -> Result<T, JsonError> {
    let mut de = serde_json::Deserializer::from_str(text);
    let value: T = serde_path_to_error::deserialize(&mut de)
        .map_err(|e| JsonError::from_serde(e.path().to_string(), e.into_inner()))?;
    // Trailing garbage after the document.
    de.end().map_err(|e| JsonError::from_serde(".".to_string(), e))?;
    Ok(value)
}

/// One-line JSON with a space after `,` and `:` (the contract's own examples' style).
struct Spaced;

impl serde_json::ser::Formatter for Spaced {
    fn begin_array_value<W: ?Sized + std::io::Write>(&mut self, w: &mut W, first: bool) -> std::io::Result<()> {
        if first {
            Ok(())
        } else {
            w.write_all(b", ")
        }
    }

    fn begin_object_key<W: ?Sized + std::io::Write>(&mut self, w: &mut W, first: bool) -> std::io::Result<()> {
        if first {
            Ok(())
        } else {
            w.write_all(b", ")
        }
    }

    fn begin_object_value<W: ?Sized + std::io::Write>(&mut self, w: &mut W) -> std::io::Result<()> {
        w.write_all(b": ")
    }
}

/// `v` as one line of JSON. Non-finite numbers become `null` (JSON has no NaN).
pub(crate) fn line<T: Serialize + ?Sized>(v: &T) -> String {
    let mut out = Vec::new();
    let mut ser = serde_json::Serializer::with_formatter(&mut out, Spaced);
    // Serializing plain structs of numbers and strings into memory cannot fail.
    if v.serialize(&mut ser).is_err() {
        return "null".to_string();
    }
    String::from_utf8(out).unwrap_or_else(|_| "null".to_string())
}

/// Builds a top-level object one `"key": value` per line, in the order given.
#[derive(Default)]
pub(crate) struct Layout {
    out: String,
}

impl Layout {
    /// A field whose value is written on the same line.
    pub(crate) fn field<T: Serialize + ?Sized>(&mut self, key: &str, v: &T) {
        self.key(key);
        self.out.push_str(&line(v));
    }

    /// A field whose value is a list written one element per line.
    pub(crate) fn list<T: Serialize>(&mut self, key: &str, items: &[T]) {
        self.key(key);
        if items.is_empty() {
            self.out.push_str("[]");
            return;
        }
        self.out.push('[');
        for (k, item) in items.iter().enumerate() {
            self.out.push_str(if k == 0 { "\n    " } else { ",\n    " });
            self.out.push_str(&line(item));
        }
        self.out.push_str("\n  ]");
    }

    fn key(&mut self, key: &str) {
        self.out.push_str(if self.out.is_empty() { "{\n  " } else { ",\n  " });
        self.out.push_str(&line(key));
        self.out.push_str(": ");
    }

    /// The object, with a final newline.
    pub(crate) fn finish(mut self) -> String {
        if self.out.is_empty() {
            return "{}\n".to_string();
        }
        self.out.push_str("\n}\n");
        self.out
    }
}
