//! Reading scenes, poses and points from JSON values already parsed: a line of `serve`
//! (FORMATS.md "Commands") or a Python object. Errors name the field as in a document,
//! without line and column (a value has none).

use crate::error::JsonError;
use pushgrasp_core::math::{Point, Pose};
use pushgrasp_core::State;
use serde_json::Value;

/// One JSON value from text (a line of `serve`): syntax errors with their position, and
/// a word on `NaN` and `Infinity`, which JSON does not have.
pub fn parse_value(text: &str) -> Result<Value, JsonError> {
    serde_json::from_str(text).map_err(|e| crate::values::hint(text, JsonError::from_serde(".".into(), e)))
}

/// A scene from a `pushgrasp-scene/1` document given as a value: the same checks and
/// fields as [`read_scene`] on its text.
pub fn scene_from_value(v: &Value) -> Result<State, JsonError> {
    scene_from_value_with_urdf(v, |path| Err(format!("the URDF {path:?} was not read (the caller loads it)")))
}

/// [`scene_from_value`] for a scene whose arm may be a URDF, read by `load` (see
/// [`read_scene_bytes_with_urdf`](crate::read_scene_bytes_with_urdf)).
pub fn scene_from_value_with_urdf<E: std::fmt::Display>(
    v: &Value,
    load: impl FnOnce(&str) -> Result<String, E>,
) -> Result<State, JsonError> {
    crate::read_scene_bytes_with_urdf(v.to_string().as_bytes(), load).map_err(|e| match e {
        // The position is in our re-serialized text, which the caller never saw.
        JsonError::Type { field, problem, .. } => JsonError::Invalid { field, problem },
        other => other,
    })
}

/// A list of `[x, y, theta]` (a state: one pose per object, scene order) at `field`.
/// Numbers are checked to be numbers here; finiteness, count and reachability are the
/// session's ([`State::with_poses`]).
pub fn poses_from_value(field: &str, v: &Value) -> Result<Vec<Pose>, JsonError> {
    let list = v.as_array().ok_or_else(|| {
        JsonError::invalid(field, format!("expected a list of poses [x, y, theta], found {}", kind(v)))
    })?;
    list.iter()
        .enumerate()
        .map(|(i, p)| {
            let [x, y, t] = numbers::<3>(&format!("{field}[{i}]"), p, "[x, y, theta]")?;
            Ok(Pose::new(x, y, t))
        })
        .collect()
}

/// A point `[x, y]` at `field`.
pub fn point_from_value(field: &str, v: &Value) -> Result<Point, JsonError> {
    let [x, y] = numbers::<2>(field, v, "[x, y]")?;
    Ok(Point::new(x, y))
}

/// A list of joint angles at `field` (radians). Numbers are checked to be numbers here;
/// count, finiteness and limits are the arm's (`Session::update_arm`).
pub fn joints_from_value(field: &str, v: &Value) -> Result<Vec<f64>, JsonError> {
    let list = v
        .as_array()
        .ok_or_else(|| JsonError::invalid(field, format!("expected a list of joint angles, found {}", kind(v))))?;
    list.iter()
        .enumerate()
        .map(|(k, x)| {
            x.as_f64().ok_or_else(|| {
                JsonError::invalid(format!("{field}[{k}]"), format!("expected a number, found {}", kind(x)))
            })
        })
        .collect()
}

/// Exactly `N` numbers.
fn numbers<const N: usize>(field: &str, v: &Value, what: &str) -> Result<[f64; N], JsonError> {
    let list = v
        .as_array()
        .filter(|l| l.len() == N)
        .ok_or_else(|| JsonError::invalid(field, format!("needs {N} numbers {what}, found {}", kind(v))))?;
    let mut out = [0.0; N];
    for (k, (o, x)) in out.iter_mut().zip(list).enumerate() {
        *o = x.as_f64().ok_or_else(|| {
            JsonError::invalid(format!("{field}[{k}]"), format!("expected a number, found {}", kind(x)))
        })?;
    }
    Ok(out)
}

/// How a value is described in messages: its type, and a list's length.
pub(crate) fn kind(v: &Value) -> String {
    match v {
        Value::Null => "null".into(),
        Value::Bool(b) => format!("{b}"),
        Value::Number(n) => format!("the number {n}"),
        Value::String(s) => format!("the string {s:?}"),
        Value::Array(a) => format!("a list of {}", a.len()),
        Value::Object(_) => "an object".into(),
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use serde_json::json;

    fn field(e: JsonError) -> String {
        e.field().unwrap_or("").to_string()
    }

    #[test]
    fn poses_and_points_name_the_bad_number() {
        assert_eq!(poses_from_value("poses", &json!([[1, 2, 3], [0.5, 0.5, 0]])).unwrap()[1], Pose::new(0.5, 0.5, 0.0));
        assert_eq!(field(poses_from_value("poses", &json!({"a": 1})).unwrap_err()), "poses");
        assert_eq!(field(poses_from_value("poses", &json!([[1, 2, 3], [1, 2]])).unwrap_err()), "poses[1]");
        assert_eq!(field(poses_from_value("poses", &json!([[1, "2", 3]])).unwrap_err()), "poses[0][1]");
        assert_eq!(point_from_value("ee", &json!([0.25, -1])).unwrap(), Point::new(0.25, -1.0));
        assert_eq!(field(point_from_value("ee", &json!([0.25, null])).unwrap_err()), "ee[1]");
        assert_eq!(field(point_from_value("ee", &json!([0.25, 1, 2])).unwrap_err()), "ee");
        assert_eq!(joints_from_value("joints", &json!([0.5, -1, 0])).unwrap(), vec![0.5, -1.0, 0.0]);
        assert_eq!(field(joints_from_value("joints", &json!(0.5)).unwrap_err()), "joints");
        assert_eq!(field(joints_from_value("joints", &json!([0.5, "1"])).unwrap_err()), "joints[1]");
    }

    #[test]
    fn a_scene_value_is_read_as_its_text() {
        let text = crate::scene_desc_to_json(
            &pushgrasp_core::generate(&pushgrasp_core::GenParams { n: 5, ..Default::default() }).unwrap(),
        );
        let v: Value = serde_json::from_str(&text).unwrap();
        let (a, b) = (scene_from_value(&v).unwrap(), crate::read_scene(&text).unwrap());
        assert_eq!(format!("{:?}", a.poses()), format!("{:?}", b.poses()));
        let mut bad = v.clone();
        bad["objects"][2]["pose"] = json!([0.1, "x", 0]);
        let e = scene_from_value(&bad).unwrap_err();
        assert_eq!(field(e.clone()), "objects[2].pose[1]");
        assert!(!e.to_string().contains("line"), "{e}");
    }
}
