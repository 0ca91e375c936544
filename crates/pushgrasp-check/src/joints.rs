//! A step's joint path against FORMATS.md, "Arms": waypoints in time order, within the
//! limits, at most 0.1 rad apart and within each joint's speed, joined to the last step,
//! and the tool where the action says, pointing down.

use crate::arm::Arm;
use nalgebra::Vector3;
use serde_json::Value;

/// What a step's path must do: a push's segment, or a grasp's pick and place (at the
/// object's height).
pub enum Acting {
    Push { start: [f64; 2], end: [f64; 2] },
    Grasp { from: [f64; 2], to: [f64; 2], height: f64 },
}

/// The step's waypoints `[t, q...]`, or the violations that stop the other checks.
pub fn read(v: &Value, dof: usize) -> Result<Vec<Vec<f64>>, String> {
    let w = v.as_array().filter(|w| !w.is_empty()).ok_or("no joint path (`joints`)")?;
    w.iter()
        .map(|p| {
            let p = p.as_array().filter(|p| p.len() == dof + 1).ok_or(format!("a waypoint is not [t, q1..q{dof}]"))?;
            p.iter()
                .map(|x| x.as_f64().filter(|x| x.is_finite()).ok_or("a waypoint holds a non-number".to_string()))
                .collect()
        })
        .collect()
}

fn down(z: &Vector3<f64>) -> bool {
    (-z.z).clamp(-1.0, 1.0).acos() <= 0.01
}

/// Checks one step's waypoints; `start` is the joint vector the last step ended at (None:
/// the first step, which starts at `home`, at `transit_z`). Pushes violations onto `out`.
pub fn check(arm: &Arm, w: &[Vec<f64>], start: Option<&[f64]>, home: [f64; 2], acting: &Acting, out: &mut Vec<String>) {
    let q = |k: usize| &w[k][1..];
    for k in 1..w.len() {
        let dt = w[k][0] - w[k - 1][0];
        if dt <= 0.0 {
            out.push(format!("waypoint {k}: time does not increase"));
        }
        for (j, joint) in arm.joints.iter().enumerate() {
            let dq = (q(k)[j] - q(k - 1)[j]).abs();
            if dq > 0.1 + 1e-9 {
                out.push(format!("waypoint {k}: joint {} moves {dq:.4} rad (at most 0.1)", j + 1));
            }
            if dq > joint.max_speed * dt.max(0.0) * 1.001 + 1e-9 {
                out.push(format!("waypoint {k}: joint {} faster than its {} rad/s", j + 1, joint.max_speed));
            }
        }
    }
    for (k, p) in w.iter().enumerate() {
        for (j, joint) in arm.joints.iter().enumerate() {
            if p[1 + j] < joint.lower - 1e-6 || p[1 + j] > joint.upper + 1e-6 {
                out.push(format!(
                    "waypoint {k}: joint {} at {} is outside [{}, {}]",
                    j + 1,
                    p[1 + j],
                    joint.lower,
                    joint.upper
                ));
            }
        }
    }
    match start {
        None => {
            let (p, _) = arm.tip(q(0));
            if (p.xy() - nalgebra::Vector2::new(home[0], home[1])).norm() > 1e-3 || (p.z - arm.transit_z).abs() > 1e-3 {
                out.push("the arm does not start at home, at transit_z".into());
            }
        }
        Some(s) => {
            if s.iter().zip(q(0)).any(|(a, b)| (a - b).abs() > 1e-6) {
                out.push("the path does not start where the last step ended".into());
            }
        }
    }
    let tips: Vec<_> = (0..w.len()).map(|k| arm.tip(q(k))).collect();
    let at = |k: usize, xy: [f64; 2], z: f64| {
        let (p, axis) = &tips[k];
        (p.xy() - nalgebra::Vector2::new(xy[0], xy[1])).norm() <= 1e-3 && (p.z - z).abs() <= 1e-3 && down(axis)
    };
    match *acting {
        Acting::Push { start, end } => {
            let first = (0..w.len()).find(|&k| at(k, start, arm.push_z));
            let last = (0..w.len()).rev().find(|&k| at(k, end, arm.push_z));
            let (Some(a), Some(b)) = (first, last) else {
                return out.push("the tool is never at the push's start and then its end, at push_z".into());
            };
            if b < a {
                return out.push("the tool reaches the push's end before its start".into());
            }
            let (s, e) = (nalgebra::Vector2::new(start[0], start[1]), nalgebra::Vector2::new(end[0], end[1]));
            for (k, (p, axis)) in tips.iter().enumerate().take(b + 1).skip(a) {
                let d = e - s;
                let u = if d.norm() > 0.0 { ((p.xy() - s).dot(&d) / d.norm_squared()).clamp(0.0, 1.0) } else { 0.0 };
                if (p.xy() - (s + u * d)).norm() > 2e-3 || (p.z - arm.push_z).abs() > 2e-3 || !down(axis) {
                    out.push(format!("waypoint {k}: the tool leaves the push's segment or tilts"));
                    break;
                }
            }
        }
        Acting::Grasp { from, to, height } => {
            let pick = (0..w.len()).find(|&k| at(k, from, height));
            let place = (0..w.len()).rev().find(|&k| at(k, to, height));
            match (pick, place) {
                (Some(a), Some(b)) if a < b => {}
                _ => out.push(format!(
                    "the tool never picks at `from` and then places at `to`, at the object's height {height}"
                )),
            }
        }
    }
}
