//! Python bindings of pushgrasp (FORMATS.md "Commands": the Python package): `plan` and a
//! warm `Planner` session. Scenes are read and plans and answers written by
//! pushgrasp-json, through `serde_json::Value`, so that the dicts are the JSON documents.
//! Planning runs with the GIL released; a panic is caught here and raised as
//! `RuntimeError`, never unwound into Python.

use pushgrasp_core::{math::Point, PlanOptions, Session, State};
use pushgrasp_json::{JsonError, OptionsFor};
use pushgrasp_physics::Rapier;
use pyo3::exceptions::{PyRuntimeError, PyValueError};
use pyo3::prelude::*;
use pyo3::types::{PyBool, PyDict, PyFloat, PyInt, PyList, PyString, PyTuple};
use serde_json::{Map, Number, Value};
use std::panic::{catch_unwind, AssertUnwindSafe};
use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::{Arc, Mutex, MutexGuard};
use std::time::Instant;

pyo3::create_exception!(
    _native,
    InvalidInput,
    PyValueError,
    "Invalid input (a scene, poses, an end-effector position or an option). A ValueError; \
     `field` names what is wrong the way the JSON spells it (`objects[3].pose`, `poses[2][1]`, \
     `horizon`), or is None."
);

/// A `ValueError` (our `InvalidInput`) with the message and the field.
fn invalid(py: Python<'_>, message: String, field: Option<String>) -> PyErr {
    let err = InvalidInput::new_err(message);
    // Setting an attribute on a fresh exception object cannot fail in practice; if it
    // did, the message still names the field.
    let _ = err.value(py).setattr("field", field);
    err
}

fn json_error(py: Python<'_>, e: &JsonError, context: Option<&str>) -> PyErr {
    let message = match context {
        Some(c) => format!("{c}: {e}"),
        None => e.to_string(),
    };
    invalid(py, message, e.field().map(str::to_string))
}

/// A `field` path joined with a key or an index, as the JSON reader spells paths.
fn join(path: &str, key: &str) -> String {
    if path.is_empty() {
        key.to_string()
    } else {
        format!("{path}.{key}")
    }
}

/// A Python object as JSON: None, bools, ints, finite floats, str, dicts with str keys,
/// lists and tuples, and anything with `tolist()` (numpy arrays and scalars). `path` names
/// the object in errors.
fn to_value(obj: &Bound<'_, PyAny>, path: &str) -> PyResult<Value> {
    let py = obj.py();
    let at = || if path.is_empty() { "(top level)".to_string() } else { path.to_string() };
    if obj.is_none() {
        return Ok(Value::Null);
    }
    if let Ok(b) = obj.cast::<PyBool>() {
        return Ok(Value::Bool(b.is_true()));
    }
    if obj.is_instance_of::<PyInt>() {
        if let Ok(i) = obj.extract::<i64>() {
            return Ok(Value::from(i));
        }
        if let Ok(u) = obj.extract::<u64>() {
            return Ok(Value::from(u));
        }
        return Err(invalid(py, format!("{}: the integer {obj} is too large", at()), Some(at())));
    }
    if let Ok(f) = obj.cast::<PyFloat>() {
        let v = f.value();
        return Number::from_f64(v)
            .map(Value::Number)
            .ok_or_else(|| invalid(py, format!("{}: {v} is not a finite number", at()), Some(at())));
    }
    if let Ok(s) = obj.cast::<PyString>() {
        return Ok(Value::String(s.extract::<String>()?));
    }
    if let Ok(d) = obj.cast::<PyDict>() {
        let mut m = Map::new();
        for (k, v) in d.iter() {
            let Ok(k) = k.cast::<PyString>() else {
                return Err(invalid(py, format!("{}: a key is not a string ({k:?})", at()), Some(at())));
            };
            let k: String = k.extract()?;
            let v = to_value(&v, &join(path, &k))?;
            m.insert(k, v);
        }
        return Ok(Value::Object(m));
    }
    if obj.is_instance_of::<PyList>() || obj.is_instance_of::<PyTuple>() {
        let mut out = Vec::new();
        for (i, x) in obj.try_iter()?.enumerate() {
            out.push(to_value(&x?, &format!("{path}[{i}]"))?);
        }
        return Ok(Value::Array(out));
    }
    if obj.hasattr("tolist")? {
        let plain = obj.call_method0("tolist")?;
        if !plain.is(obj) {
            return to_value(&plain, path);
        }
    }
    let kind = obj.get_type().name().map(|n| n.to_string()).unwrap_or_else(|_| "?".into());
    Err(invalid(py, format!("{}: a {kind} is not a JSON value", at()), Some(at())))
}

/// JSON as Python objects: dicts, lists, str, int, float, bool, None.
fn to_py<'py>(py: Python<'py>, v: &Value) -> PyResult<Bound<'py, PyAny>> {
    Ok(match v {
        Value::Null => py.None().into_bound(py),
        Value::Bool(b) => PyBool::new(py, *b).to_owned().into_any(),
        Value::Number(n) => match (n.as_i64(), n.as_u64()) {
            (Some(i), _) => i.into_pyobject(py)?.into_any(),
            (None, Some(u)) => u.into_pyobject(py)?.into_any(),
            _ => PyFloat::new(py, n.as_f64().unwrap_or(f64::NAN)).into_any(),
        },
        Value::String(s) => PyString::new(py, s).into_any(),
        Value::Array(a) => {
            let items = a.iter().map(|x| to_py(py, x)).collect::<PyResult<Vec<_>>>()?;
            PyList::new(py, items)?.into_any()
        }
        Value::Object(m) => {
            let d = PyDict::new(py);
            for (k, x) in m {
                d.set_item(k, to_py(py, x)?)?;
            }
            d.into_any()
        }
    })
}

/// One of our own JSON documents as Python objects.
fn document<'py>(py: Python<'py>, text: &str) -> PyResult<Bound<'py, PyAny>> {
    let v: Value = serde_json::from_str(text).map_err(|e| PyRuntimeError::new_err(format!("internal error: {e}")))?;
    to_py(py, &v)
}

/// A scene from a dict (the scene JSON) or a path to a scene file. An arm's URDF is read
/// relative to the scene file, or to the working directory for a dict. Each unknown field
/// is a `UserWarning` (`warnings.warn`), raised before the scene is validated, as the
/// command line warns first: a typo is most often why a scene is invalid.
fn read_scene(scene: &Bound<'_, PyAny>) -> PyResult<State> {
    let py = scene.py();
    let (text, dir, context) = if scene.is_instance_of::<PyDict>() {
        (to_value(scene, "")?.to_string(), PathBuf::from("."), None)
    } else {
        let Ok(path) = scene.extract::<PathBuf>() else {
            let kind = scene.get_type().name().map(|n| n.to_string()).unwrap_or_else(|_| "?".into());
            return Err(invalid(py, format!("scene: expected a dict or a path, found a {kind}"), Some("scene".into())));
        };
        let bytes = std::fs::read(&path)?;
        let text = String::from_utf8(bytes).map_err(|e| {
            let offset = e.utf8_error().valid_up_to();
            invalid(py, format!("{}: not UTF-8 text (invalid byte at offset {offset})", path.display()), None)
        })?;
        (text, path.parent().unwrap_or(Path::new(".")).to_path_buf(), Some(path.display().to_string()))
    };
    let bad = |e: JsonError| {
        let e = match (e, &context) {
            // A dict's positions are in our re-serialized text, which the caller never saw.
            (JsonError::Type { field, problem, .. }, None) => JsonError::Invalid { field, problem },
            (other, _) => other,
        };
        json_error(py, &e, context.as_deref())
    };
    let (mut desc, warnings) = pushgrasp_json::parse_scene_with_warnings(&text).map_err(bad)?;
    let category = py.get_type::<pyo3::exceptions::PyUserWarning>();
    for w in &warnings {
        let message = match &context {
            Some(c) => format!("{c}: {w}"),
            None => w.to_string(),
        };
        // A message with a NUL byte (from a field name) is shortened there.
        let message = std::ffi::CString::new(message.split('\0').next().unwrap_or_default()).unwrap_or_default();
        PyErr::warn(py, &category, &message, 1)?;
    }
    pushgrasp_json::resolve_urdf(&mut desc, |urdf| load_urdf(&dir, urdf)).map_err(bad)?;
    State::new(&desc).map_err(|e| bad(JsonError::from(e)))
}

fn load_urdf(dir: &Path, urdf: &str) -> std::io::Result<String> {
    let path = dir.join(urdf);
    // The error's message names the file, as the CLI's does.
    std::fs::read_to_string(&path)
        .map_err(|e| std::io::Error::new(e.kind(), format!("cannot read {}: {e}", path.display())))
}

fn read_options(py: Python<'_>, options: Option<&Bound<'_, PyDict>>, command: OptionsFor) -> PyResult<PlanOptions> {
    let mut m = Map::new();
    if let Some(d) = options {
        for (k, v) in d.iter() {
            let k: String = k.extract()?;
            let v = to_value(&v, &k)?;
            m.insert(k, v);
        }
    }
    pushgrasp_json::options_from_value(&m, command).map_err(|e| json_error(py, &e, None))
}

/// Runs `f` without the GIL; a panic becomes `RuntimeError`.
fn run_detached<T: Send>(py: Python<'_>, f: impl FnOnce() -> T + Send) -> PyResult<T> {
    py.detach(|| catch_unwind(AssertUnwindSafe(f))).map_err(|panic| {
        let why = panic
            .downcast_ref::<&str>()
            .map(|s| s.to_string())
            .or_else(|| panic.downcast_ref::<String>().cloned())
            .unwrap_or_else(|| "unknown".into());
        PyRuntimeError::new_err(format!("pushgrasp internal error (a bug, please report it): {why}"))
    })
}

/// plan(scene, **options) -> dict
///
/// Plans and simulates from the scene's state until it is sorted, stuck or out of actions
/// (`pushgrasp plan`), and returns the plan: the pushgrasp-plan/1 JSON as a dict.
///
/// `scene` is a dict (the pushgrasp-scene/1 JSON) or a path to a scene file. Options are
/// `plan`'s flags with `_` for `-`: horizon=3, grasp_only=True, low_level_only=True,
/// branching="best-per-region", rate_by="time", push_search="dense", time_budget=2.0, serial=True,
/// runners_up=16, refill_runners_up=True, reach_margin=0.02, per_misplaced=0.05,
/// motion_rerank=8, directions=16, seed=0, max_actions=1000, no_timings=True. Invalid input raises InvalidInput (a ValueError) naming the field.
/// The GIL is released while planning.
#[pyfunction]
#[pyo3(signature = (scene, **options))]
fn plan<'py>(
    py: Python<'py>,
    scene: &Bound<'py, PyAny>,
    options: Option<&Bound<'py, PyDict>>,
) -> PyResult<Bound<'py, PyAny>> {
    let opts = read_options(py, options, OptionsFor::Plan)?;
    let scene = read_scene(scene)?;
    let text = run_detached(py, || {
        let plan = pushgrasp_core::plan(&scene, &opts, &Rapier::default());
        pushgrasp_json::plan_to_json(&scene, &plan)
    })?;
    document(py, &text)
}

/// Planner(scene, **options)
///
/// A warm planning session for a closed loop (`pushgrasp serve`): it keeps the search's
/// memo of expanded states and the physics cache between decisions, and answers exactly
/// as a fresh `pushgrasp next --ee X,Y` on the same state would. `scene` is a dict or a
/// path; options are `next`'s (see `plan`, without max_actions and no_timings). The end
/// effector starts at the scene's robot.home. `snap` (metres, default 0: off) is
/// `serve --snap`'s observation deadband: an object observed within it of where the last
/// answer predicted it (its reference point and every vertex) is taken at the predicted
/// pose, and answers then say
/// how many were (`"snapped"`). `next` may be called while `prepare` runs on another
/// thread: it stops the planning ahead at its next node, as `serve` does when a line comes.
#[pyclass(module = "pushgrasp._native")]
struct Planner {
    /// Locked by `next` and `prepare`, with the GIL released.
    session: Mutex<Session<Rapier>>,
    /// Stops a `prepare` under way (the session's stopper).
    stop: Arc<AtomicBool>,
    /// What the getters read, so that they never wait for a planning ahead.
    view: Mutex<View>,
    snap: f64,
}

/// The planner's state after the last `next`.
struct View {
    ee: Point,
    poses: Vec<[f64; 3]>,
    snapped: usize,
    last_seconds: f64,
}

impl View {
    fn of(session: &Session<Rapier>, snapped: usize, last_seconds: f64) -> View {
        let poses = session.scene().poses().iter().map(|p| [p.x, p.y, p.theta]).collect();
        View { ee: session.ee(), poses, snapped, last_seconds }
    }
}

/// A lock that a caught panic poisoned is still the session (a panic loses only that call).
fn lock<T>(m: &Mutex<T>) -> MutexGuard<'_, T> {
    m.lock().unwrap_or_else(|poisoned| poisoned.into_inner())
}

#[pymethods]
impl Planner {
    #[new]
    #[pyo3(signature = (scene, *, snap=None, **options))]
    fn new(
        scene: &Bound<'_, PyAny>,
        snap: Option<&Bound<'_, PyAny>>,
        options: Option<&Bound<'_, PyDict>>,
    ) -> PyResult<Planner> {
        let py = scene.py();
        let snap = match snap.filter(|v| !v.is_none()) {
            None => 0.0,
            Some(v) => match to_value(v, "snap")? {
                serde_json::Value::Number(n) if n.as_f64().is_some_and(|m| m >= 0.0) => n.as_f64().unwrap_or(0.0),
                other => {
                    return Err(invalid(
                        py,
                        format!("snap: must be a finite number of metres >= 0, found {other}"),
                        Some("snap".into()),
                    ))
                }
            },
        };
        let opts = read_options(py, options, OptionsFor::Next)?;
        let scene = read_scene(scene)?;
        let session = Session::new(scene, opts, Rapier::default()).snapping(snap);
        let view = Mutex::new(View::of(&session, 0, 0.0));
        Ok(Planner { stop: session.stopper(), session: Mutex::new(session), view, snap })
    }

    /// next(poses=None, ee=None, joints=None) -> dict
    ///
    /// The next action for the observed state, as `pushgrasp next` answers:
    /// {"action": {...}, "predicted_cost": J} or {"action": None} when there is none
    /// (sorted, or stuck); in an arm scene also the action's "duration", "joint_names" and
    /// "joints" (its path, [[t, q1, ..., q6], ...], as a plan step's). `poses` are every
    /// object's [x, y, theta] in the scene's order, a list or a numpy array of shape (N, 3)
    /// (None: the state as it was). `ee` is where the end effector is, [x, y]; `joints`
    /// (arm scenes) where the arm is, one angle per joint, which the path starts from
    /// (None for both: where the last answered action ends, at first the arm at
    /// robot.home at transit_z; an `ee` given with `joints` must agree with their tool tip
    /// within 1 cm). Invalid input raises InvalidInput (a ValueError) naming the field
    /// (`poses[3][1]`, `ee[0]`, `joints[2]`) and leaves the planner as it was. The GIL is
    /// released while planning.
    #[pyo3(signature = (poses=None, ee=None, joints=None))]
    fn next<'py>(
        &self,
        py: Python<'py>,
        poses: Option<&Bound<'py, PyAny>>,
        ee: Option<&Bound<'py, PyAny>>,
        joints: Option<&Bound<'py, PyAny>>,
    ) -> PyResult<Bound<'py, PyAny>> {
        let poses = match poses {
            Some(p) if !p.is_none() => {
                check_shape(p)?;
                let v = to_value(p, "poses")?;
                Some(pushgrasp_json::poses_from_value("poses", &v).map_err(|e| json_error(py, &e, None))?)
            }
            _ => None,
        };
        let ee: Option<Point> = match ee {
            Some(e) if !e.is_none() => {
                let v = to_value(e, "ee")?;
                Some(pushgrasp_json::point_from_value("ee", &v).map_err(|e| json_error(py, &e, None))?)
            }
            _ => None,
        };
        let joints: Option<Vec<f64>> = match joints {
            Some(q) if !q.is_none() => {
                let v = to_value(q, "joints")?;
                Some(pushgrasp_json::joints_from_value("joints", &v).map_err(|e| json_error(py, &e, None))?)
            }
            _ => None,
        };
        let snapping = self.snap > 0.0;
        // A planning ahead under way ends at its next node and lets go of the session.
        self.stop.store(true, Ordering::Relaxed);
        let answer = run_detached(py, || {
            let mut session = lock(&self.session);
            let t0 = Instant::now();
            session.observe(poses.as_deref(), ee, joints.as_deref())?;
            let next = session.answer().ok();
            let snapped = session.snapped();
            let text = pushgrasp_json::answer_to_json(session.scene(), next.as_ref(), snapping.then_some(snapped));
            *lock(&self.view) = View::of(&session, snapped, t0.elapsed().as_secs_f64());
            Ok::<_, pushgrasp_core::SceneError>(text)
        });
        // Set again in case the session was busy with nothing to stop.
        self.stop.store(false, Ordering::Relaxed);
        let answer = answer?.map_err(|e| json_error(py, &JsonError::from(e), None))?;
        document(py, &answer)
    }

    /// prepare() -> bool
    ///
    /// Plans ahead while the last answered action is executed: expands the state it is
    /// predicted to leave, as the next decision will if the world does what was predicted,
    /// so that `next` on that state is then mostly found, not computed (on any other state
    /// it is as without). Takes about one decision's time with the GIL released, so call it
    /// from a thread beside the execution; changes no answer. False when there was nothing
    /// to prepare (no answered action since the last prepare). A `next` called meanwhile
    /// stops it at its next node (what it found is kept) and answers.
    fn prepare(&self, py: Python<'_>) -> PyResult<bool> {
        run_detached(py, || lock(&self.session).prepare())
    }

    /// Where the end effector is taken to be for the next decision, (x, y).
    #[getter]
    fn ee(&self) -> (f64, f64) {
        let p = lock(&self.view).ee;
        (p.x, p.y)
    }

    /// Seconds the last `next` took inside Rust (update and decision, GIL released,
    /// after any planning ahead it stopped), to tell the Python call's own overhead.
    #[getter]
    fn last_seconds(&self) -> f64 {
        lock(&self.view).last_seconds
    }

    /// How many objects the last `next` took at their predicted pose (see `snap`).
    #[getter]
    fn snapped(&self) -> usize {
        lock(&self.view).snapped
    }

    /// The state the last `next` planned on: every object's [x, y, theta] as observed, or
    /// as predicted where `snap` took it so, bit for bit (angles as the planner holds them,
    /// not turned into (-pi, pi] as the JSON answers are).
    #[getter]
    fn poses(&self) -> Vec<[f64; 3]> {
        lock(&self.view).poses.clone()
    }

    /// The number of objects (the length `poses` must have).
    fn __len__(&self) -> usize {
        lock(&self.view).poses.len()
    }
}

/// A numpy array (anything with `ndim` and `shape`) must be N x 3.
fn check_shape(p: &Bound<'_, PyAny>) -> PyResult<()> {
    if !(p.hasattr("ndim")? && p.hasattr("shape")?) {
        return Ok(());
    }
    let shape: Vec<usize> = p.getattr("shape")?.extract().unwrap_or_default();
    if shape.len() != 2 || shape[1] != 3 {
        let found = shape.iter().map(|s| s.to_string()).collect::<Vec<_>>().join(", ");
        return Err(invalid(
            p.py(),
            format!("poses: expected an array of shape (N, 3), found shape ({found})"),
            Some("poses".into()),
        ));
    }
    Ok(())
}

#[pymodule]
fn _native(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add_function(wrap_pyfunction!(plan, m)?)?;
    m.add_class::<Planner>()?;
    m.add("InvalidInput", m.py().get_type::<InvalidInput>())?;
    m.add("__version__", env!("CARGO_PKG_VERSION"))?;
    Ok(())
}
