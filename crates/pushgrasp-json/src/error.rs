//! The one error type of this crate: every kind names the JSON field it is about.

use pushgrasp_core::SceneError;
use serde_json::error::Category;

/// Why a scene or plan document is rejected.
///
/// `field` is a path the way the document spells it, e.g. `objects[3].shape.polygon`
/// (`(top level)` for the document itself). Display gives `field: problem`, or the
/// location for syntax errors.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
#[non_exhaustive]
pub enum JsonError {
    /// Nothing but whitespace.
    #[error("the file is empty")]
    Empty,
    /// The bytes are not UTF-8 text.
    #[error("not UTF-8 text (invalid byte at offset {offset})")]
    NotUtf8 { offset: usize },
    /// Not JSON at all.
    #[error("not valid JSON at line {line} column {column}: {problem}")]
    Syntax { line: usize, column: usize, problem: String },
    /// A `NaN`, `Infinity` or `-Infinity` literal (Python's `json.dump` writes them): not
    /// JSON, which has only finite numbers, but named by the field where it stands.
    #[error("{field}: {literal} is not a number in JSON, which has only finite numbers (line {line} column {column})")]
    NotANumber { field: String, literal: String, line: usize, column: usize },
    /// JSON, but a value of the wrong type (a string where a number belongs, ...).
    #[error("{field}: {problem} (line {line} column {column})")]
    Type { field: String, problem: String, line: usize, column: usize },
    /// A required field is absent (or `null`).
    #[error("{field}: is missing (required)")]
    Missing { field: String },
    /// The `format` field names another format.
    #[error("format: found {found:?}, expected {expected:?}")]
    Format { found: String, expected: &'static str },
    /// Well-typed but structurally wrong (a shape with both `box` and `polygon`, a point
    /// with three coordinates, a plan naming an object the scene does not have, ...).
    #[error("{field}: {problem}")]
    Invalid { field: String, problem: String },
    /// The document is well formed but the scene breaks a rule of the contract
    /// (from [`pushgrasp_core::State::new`]).
    #[error(transparent)]
    State {
        #[from]
        source: SceneError,
    },
}

impl JsonError {
    /// The field path the error is about, if it is about one field.
    pub fn field(&self) -> Option<&str> {
        match self {
            JsonError::Type { field, .. }
            | JsonError::Missing { field }
            | JsonError::Invalid { field, .. }
            | JsonError::NotANumber { field, .. } => Some(field),
            JsonError::Format { .. } => Some("format"),
            JsonError::Scene { source } => match source {
                SceneError::Invalid { field, .. } | SceneError::Infeasible { field, .. } => Some(field),
                _ => None,
            },
            JsonError::Empty | JsonError::NotUtf8 { .. } | JsonError::Syntax { .. } => None,
        }
    }

    /// Whether the document is valid but describes an infeasible problem.
    pub fn is_infeasible(&self) -> bool {
        matches!(self, JsonError::Scene { source: SceneError::Infeasible { .. } })
    }

    /// The same error about a document found at `prefix` of a larger one (`scene` of a
    /// `serve` line): its field becomes `prefix.field`, or `prefix` for the document itself.
    pub fn within(self, prefix: &str) -> JsonError {
        let at = |field: String| match field.as_str() {
            "(top level)" | "" => prefix.to_string(),
            f if f.starts_with('[') => format!("{prefix}{f}"),
            f => format!("{prefix}.{f}"),
        };
        match self {
            JsonError::Type { field, problem, line, column } => {
                JsonError::Type { field: at(field), problem, line, column }
            }
            JsonError::Missing { field } => JsonError::Missing { field: at(field) },
            JsonError::Invalid { field, problem } => JsonError::Invalid { field: at(field), problem },
            JsonError::Format { found, expected } => JsonError::Invalid {
                field: at("format".into()),
                problem: format!("found {found:?}, expected {expected:?}"),
            },
            JsonError::Scene { source: SceneError::Invalid { field, problem } } => {
                JsonError::Scene { source: SceneError::Invalid { field: at(field), problem } }
            }
            JsonError::Scene { source: SceneError::Infeasible { field, problem } } => {
                JsonError::Scene { source: SceneError::Infeasible { field: at(field), problem } }
            }
            other => other,
        }
    }

    pub(crate) fn invalid(field: impl Into<String>, problem: impl Into<String>) -> Self {
        JsonError::Invalid { field: field.into(), problem: problem.into() }
    }

    pub(crate) fn missing(field: impl Into<String>) -> Self {
        JsonError::Missing { field: field.into() }
    }

    /// From a serde error and the path where it happened (`.` for the document).
    pub(crate) fn from_serde(path: String, inner: serde_json::Error) -> Self {
        // serde_json's column is 0 before the first character of a line.
        let (line, column) = (inner.line(), inner.column());
        let text = inner.to_string();
        let problem = text.strip_suffix(&format!(" at line {line} column {column}")).unwrap_or(&text).to_string();
        match inner.classify() {
            // A number beyond f64 (1e400) is reported while deserializing a field: name it.
            Category::Syntax if path != "." && problem.contains("out of range") => {
                JsonError::Type { field: path, problem, line, column: column.max(1) }
            }
            Category::Data => {
                let field = if path == "." { "(top level)".to_string() } else { path };
                JsonError::Type { field, problem, line, column: column.max(1) }
            }
            Category::Syntax | Category::Eof | Category::Io => JsonError::Syntax { line, column, problem },
        }
    }
}
