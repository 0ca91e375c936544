//! Where in a document a byte offset is, as a field path (`objects[3].pose[0]`): for errors
//! that serde can only place by line and column, such as a `NaN` or `Infinity` literal
//! (Python's `json.dump` writes them; JSON has no such numbers).

/// One open container on the way to the offset.
enum Frame {
    /// An object, with the key of the value being read (`None` while a key is expected).
    Object(Option<String>),
    Array(usize),
}

/// The path of the value that spans byte `offset` of `text`, read tolerantly: only strings,
/// brackets, commas and colons are looked at, so a document that is JSON up to the offset
/// is enough (whatever stands there, and whatever follows). `None` if the offset is not
/// inside a value (or is the document itself).
pub(crate) fn path_at(text: &str, offset: usize) -> Option<String> {
    let bytes = text.as_bytes();
    let mut frames: Vec<Frame> = Vec::new();
    let mut i = 0;
    while i < bytes.len() && i <= offset {
        match bytes[i] {
            b'"' => {
                let mut j = i + 1;
                while j < bytes.len() && bytes[j] != b'"' {
                    j += if bytes[j] == b'\\' { 2 } else { 1 };
                }
                let end = j.min(bytes.len() - 1);
                match frames.last_mut() {
                    Some(Frame::Object(key @ None)) => {
                        let raw = text.get(i..=end).unwrap_or("");
                        *key =
                            Some(serde_json::from_str::<String>(raw).unwrap_or_else(|_| raw.trim_matches('"').into()));
                    }
                    _ if (i..=end).contains(&offset) => return path(&frames),
                    _ => {}
                }
                i = end + 1;
            }
            b'{' => {
                frames.push(Frame::Object(None));
                i += 1;
            }
            b'[' => {
                frames.push(Frame::Array(0));
                i += 1;
            }
            b'}' | b']' => {
                frames.pop();
                i += 1;
            }
            b',' => {
                match frames.last_mut() {
                    Some(Frame::Object(key)) => *key = None,
                    Some(Frame::Array(k)) => *k += 1,
                    None => {}
                }
                i += 1;
            }
            b':' | b' ' | b'\t' | b'\n' | b'\r' => i += 1,
            _ => {
                // A number or a literal (true, NaN, -Infinity, ...): up to the next delimiter.
                let mut j = i;
                while j < bytes.len() && !b",:[]{}\" \t\n\r".contains(&bytes[j]) {
                    j += 1;
                }
                if (i..j).contains(&offset) {
                    return path(&frames);
                }
                i = j;
            }
        }
    }
    None
}

fn path(frames: &[Frame]) -> Option<String> {
    let mut out = String::new();
    for f in frames {
        match f {
            Frame::Object(Some(key)) => {
                if !out.is_empty() {
                    out.push('.');
                }
                out.push_str(key);
            }
            Frame::Object(None) => return None,
            Frame::Array(k) => out.push_str(&format!("[{k}]")),
        }
    }
    (!out.is_empty()).then_some(out)
}

/// The byte offset of serde's 1-based `line` and `column` (a byte column; 0 before the
/// first character of a line counts as its first).
pub(crate) fn offset_of(text: &str, line: usize, column: usize) -> Option<usize> {
    let start: usize = text.split_inclusive('\n').take(line.checked_sub(1)?).map(str::len).sum();
    let offset = start + column.saturating_sub(1);
    (offset < text.len()).then_some(offset)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn at(text: &str, needle: &str) -> Option<String> {
        path_at(text, text.find(needle).expect("needle"))
    }

    #[test]
    fn paths_of_values() {
        let t = r#"{"a": 1, "objects": [{"id": "x,]}", "pose": [0.5, NaN, 0]}, {"pose": [-Infinity]}], "b": {"c": [[true]]}}"#;
        assert_eq!(at(t, "1,").as_deref(), Some("a"));
        assert_eq!(at(t, "NaN").as_deref(), Some("objects[0].pose[1]"));
        assert_eq!(at(t, "Infinity").as_deref(), Some("objects[1].pose[0]"));
        assert_eq!(at(t, "-Infinity").as_deref(), Some("objects[1].pose[0]"));
        assert_eq!(at(t, "true").as_deref(), Some("b.c[0][0]"));
        assert_eq!(at(t, "\"x,]}\"").as_deref(), Some("objects[0].id"));
        assert_eq!(at(t, "{").as_deref(), None);
        // Escaped quotes and keys that need unescaping.
        let t = r#"{"k\"ey": ["a\"b", NaN], "\u0041": {"z": Infinity}}"#;
        assert_eq!(at(t, "NaN").as_deref(), Some("k\"ey[1]"));
        assert_eq!(at(t, "Infinity").as_deref(), Some("A.z"));
    }

    #[test]
    fn offsets_of_lines_and_columns() {
        let t = "{\n  \"a\": NaN\n}";
        assert_eq!(offset_of(t, 2, 8), t.find("NaN"));
        assert_eq!(offset_of(t, 1, 1), Some(0));
        assert_eq!(offset_of(t, 9, 1), None);
    }
}
