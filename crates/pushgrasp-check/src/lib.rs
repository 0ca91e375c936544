//! An independent checker of a pushgrasp plan against the public contract
//! (docs/FORMATS.md): every step's action, the state after it, J, transit, totals,
//! sortedness, overlaps, reach and, for an arm, each step's joint path.
//!
//! It shares no code with the planner: its own polygons and separating axes, J by the
//! Hungarian method (`pathfinding`), forward kinematics from the contract's TX90 table or a
//! URDF, and its own inverse kinematics for reach. A bug the planner's geometry and this
//! checker both had would have to be written twice.

mod arm;
mod cost;
mod geometry;
mod joints;
mod scene;
mod values;

use geometry::penetration;
pub use scene::Scene;
use serde_json::Value;

/// How far two objects may overlap in any state (FORMATS.md, "Scene": 3 mm).
const OVERLAP: f64 = 0.003;
/// How much further than the bar an object may travel in a push (sliding on after contact).
const PUSH_SLIP: f64 = 0.05;

/// What the checker found.
#[derive(Debug, Default)]
pub struct Report {
    /// Every breach of the contract, each naming the step.
    pub violations: Vec<String>,
    /// Steps checked.
    pub steps: usize,
    /// The final J, recomputed.
    pub final_cost: f64,
    /// Whether the final state is sorted, recomputed.
    pub sorted: bool,
}

fn close(a: f64, b: f64, tol: f64) -> bool {
    (a - b).abs() <= tol * (1.0 + a.abs().max(b.abs()))
}

fn angle_close(a: f64, b: f64) -> bool {
    let d = (a - b).rem_euclid(std::f64::consts::TAU);
    d.min(std::f64::consts::TAU - d) <= 1e-6
}

fn xy(p: [f64; 3]) -> [f64; 2] {
    [p[0], p[1]]
}

fn dist(a: [f64; 2], b: [f64; 2]) -> f64 {
    ((a[0] - b[0]).powi(2) + (a[1] - b[1]).powi(2)).sqrt()
}

fn poses(v: &Value, n: usize) -> Result<Vec<[f64; 3]>, String> {
    let a = v.as_array().filter(|a| a.len() == n).ok_or(format!("`state` is not {n} poses"))?;
    a.iter().map(|p| values::nums::<3>(p, "state")).collect()
}

/// Checks `plan` against `scene` (both parsed JSON); `urdf` is the arm's URDF text when the
/// scene names one. An unreadable scene or plan is an error; every breach is a violation.
pub fn check(scene: &Value, plan: &Value, urdf: Option<&str>) -> Result<Report, String> {
    let sc = Scene::read(scene, urdf)?;
    let n = sc.objects.len();
    let mut report = Report::default();
    let mut bad = |s: Option<usize>, m: String| {
        report.violations.push(match s {
            Some(s) => format!("step {s}: {m}"),
            None => m,
        })
    };
    if plan["format"] != "pushgrasp-plan/1" {
        bad(None, "format is not pushgrasp-plan/1".into());
    }
    let mut state: Vec<[f64; 3]> = sc.objects.iter().map(|o| o.pose).collect();
    let j0 = cost::cost(&sc, &state).ok_or("the scene's capacities hold no assignment")?;
    let tol = 1e-6 + 1e-9 * n as f64;
    if !plan["initial_cost"].as_f64().is_some_and(|c| close(c, j0, tol)) {
        bad(None, format!("initial_cost {} is not J = {j0}", plan["initial_cost"]));
    }
    let steps = plan["steps"].as_array().ok_or("steps: not a list")?;
    let arm = match &sc.reach {
        scene::Reach::Arm(a) => Some(a.as_ref()),
        scene::Reach::Annulus { .. } => None,
    };
    let (mut ee, mut joints_end, mut transit, mut duration) = (sc.home, None::<Vec<f64>>, 0.0, 0.0);
    let (mut grasps, mut pushes) = (0, 0);
    for (s, step) in steps.iter().enumerate() {
        let a = &step["action"];
        let after = match poses(&step["state"], n) {
            Ok(p) => p,
            Err(e) => {
                bad(Some(s), e);
                break;
            }
        };
        let (begin, end, motion, acting) = match a["type"].as_str() {
            Some("grasp") => {
                grasps += 1;
                let Some(i) = sc.objects.iter().position(|o| Some(o.id.as_str()) == a["object"].as_str()) else {
                    bad(Some(s), format!("grasp of an unknown object {}", a["object"]));
                    break;
                };
                let (Ok(from), Ok(to)) = (values::nums::<3>(&a["from"], "from"), values::nums::<3>(&a["to"], "to"))
                else {
                    bad(Some(s), "a grasp's `from` or `to` is not a pose".into());
                    break;
                };
                if dist(xy(from), xy(state[i])) > 1e-6 || !angle_close(from[2], state[i][2]) {
                    bad(Some(s), format!("`from` is not where {} was", sc.objects[i].id));
                }
                if dist(xy(to), xy(after[i])) > 1e-9 || !angle_close(to[2], after[i][2]) {
                    bad(Some(s), format!("{} is not at `to` in `state`", sc.objects[i].id));
                }
                if let Some(o) = (0..n).find(|&o| {
                    o != i && (dist(xy(state[o]), xy(after[o])) > 1e-9 || !angle_close(state[o][2], after[o][2]))
                }) {
                    bad(Some(s), format!("a grasp of {} moved {} too", sc.objects[i].id, sc.objects[o].id));
                }
                let acting = joints::Acting::Grasp { from: xy(from), to: xy(to), height: sc.height(i) };
                (xy(from), xy(to), dist(xy(from), xy(to)), acting)
            }
            Some("push") => {
                pushes += 1;
                let (Ok(start), Ok(d), Some(len)) = (
                    values::nums::<2>(&a["start"], "start"),
                    values::nums::<2>(&a["direction"], "direction"),
                    a["distance"].as_f64(),
                ) else {
                    bad(Some(s), "a push's `start`, `direction` or `distance` is not numbers".into());
                    break;
                };
                if (dist(d, [0.0, 0.0]) - 1.0).abs() > 1e-6 || len < 0.0 {
                    bad(Some(s), "a push's direction is not a unit vector, or its distance negative".into());
                }
                let end = [start[0] + len * d[0], start[1] + len * d[1]];
                for o in 0..n {
                    if dist(xy(state[o]), xy(after[o])) > len + PUSH_SLIP {
                        bad(Some(s), format!("{} moved further than the bar did", sc.objects[o].id));
                    }
                }
                if !sc.reachable(start) || !sc.reachable(end) {
                    bad(Some(s), "the push starts or ends out of reach".into());
                }
                (start, end, len, joints::Acting::Push { start, end })
            }
            _ => {
                bad(Some(s), format!("unknown action type {}", a["type"]));
                break;
            }
        };
        let t = dist(ee, begin) + motion;
        transit += t;
        if !step["transit"].as_f64().is_some_and(|x| close(x, t, 1e-9)) {
            bad(Some(s), format!("transit {} is not {t}", step["transit"]));
        }
        ee = end;
        // The state after it: J, overlaps, reach (only the objects that moved need a new look).
        match cost::cost(&sc, &after) {
            Some(j) if step["cost_after"].as_f64().is_some_and(|c| close(c, j, tol)) => {}
            j => bad(Some(s), format!("cost_after {} is not J = {j:?}", step["cost_after"])),
        }
        let moved: Vec<usize> = (0..n).filter(|&o| state[o] != after[o] || s == 0).collect();
        let feet: Vec<_> = after.iter().zip(&sc.objects).map(|(&p, o)| o.shape.at(p)).collect();
        let radius: Vec<f64> = feet.iter().zip(&after).map(|(f, p)| f.radius_about(xy(*p))).collect();
        for &i in &moved {
            if !sc.reachable(xy(after[i])) {
                bad(Some(s), format!("{} ends out of reach", sc.objects[i].id));
            }
            for o in 0..n {
                let apart = dist(xy(after[i]), xy(after[o])) > radius[i] + radius[o];
                if o != i
                    && !(moved.contains(&o) && o < i)
                    && !apart
                    && penetration(&feet[i], &feet[o]) > OVERLAP + 1e-6
                {
                    bad(Some(s), format!("{} and {} overlap by more than 3 mm", sc.objects[i].id, sc.objects[o].id));
                }
            }
        }
        if let Some(arm) = arm {
            match joints::read(&step["joints"], arm.joints.len()) {
                Ok(w) => {
                    let mut v = Vec::new();
                    joints::check(arm, &w, joints_end.as_deref(), sc.home, &acting, &mut v);
                    v.into_iter().for_each(|m| bad(Some(s), m));
                    let last = w.last().expect("read refuses an empty path");
                    if !step["duration"].as_f64().is_some_and(|d| (d - last[0]).abs() <= 1e-6) {
                        bad(Some(s), format!("duration {} is not the last waypoint's t {}", step["duration"], last[0]));
                    }
                    duration += last[0];
                    joints_end = Some(last[1..].to_vec());
                }
                Err(e) => bad(Some(s), e),
            }
        }
        state = after;
        report.steps += 1;
    }
    let totals = &plan["totals"];
    for (k, want) in [("actions", steps.len()), ("grasps", grasps), ("pushes", pushes)] {
        if totals[k].as_u64() != Some(want as u64) {
            bad(None, format!("totals.{k} {} is not {want}", totals[k]));
        }
    }
    if !totals["transit"].as_f64().is_some_and(|x| close(x, transit, 1e-9)) {
        bad(None, format!("totals.transit {} is not {transit}", totals["transit"]));
    }
    if arm.is_some() && !totals["duration"].as_f64().is_some_and(|x| close(x, duration, 1e-6)) {
        bad(None, format!("totals.duration {} is not {duration}", totals["duration"]));
    }
    report.final_cost = cost::cost(&sc, &state).unwrap_or(f64::INFINITY);
    report.sorted = cost::sorted(&sc, &state);
    if plan["solved"].as_bool() != Some(report.sorted) {
        bad(
            None,
            format!(
                "solved is {} but the last state is {}sorted",
                plan["solved"],
                if report.sorted { "" } else { "not " }
            ),
        );
    }
    Ok(report)
}
