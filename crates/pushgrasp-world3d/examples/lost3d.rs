//! Which push loses which object in a 3D closed loop (issue 21):
//! `cargo run --release -p pushgrasp-world3d --example lost3d -- SCENE [grasps]` runs the
//! loop as `run --world 3d` does and prints, per push, how far the tool leaves the push's
//! line while low, and each moved object that ends within 6 cm of the reach's edge or 3 cm
//! from its prediction: before, predicted and after, in the push's frame (along, across),
//! with its distance from the base and from the reach's edge (-1: out of reach).
//! `PER=k` sets `reach_margin_per_metre`; `RATE=time`, `KAPPA=m` and `RERANK=k` as in
//! `actions3d` (the loop is told the world's joints, as `run`'s is).
use pushgrasp_core::math::{Point, Real};
use pushgrasp_core::Action;
use pushgrasp_core::PlanOptions;
use pushgrasp_core::RateBy;
use pushgrasp_core::Session;
use pushgrasp_core::State;
use pushgrasp_world3d::execution::track_for;
use pushgrasp_world3d::*;

#[path = "common/reach_depth.rs"]
mod reach_depth;
use reach_depth::reach_depth;

fn motion_push_z(scene: &State) -> Real {
    scene.reach().arm().map_or(0.02, |a| a.heights.push)
}

fn main() {
    let path = std::env::args().nth(1).unwrap();
    let grasp_only = std::env::args().nth(2).is_some_and(|a| a == "grasps");
    let text = std::fs::read_to_string(&path).unwrap();
    let mut desc = pushgrasp_json::parse_scene(&text).unwrap();
    let dir = std::path::Path::new(&path).parent().unwrap().to_path_buf();
    pushgrasp_json::resolve_urdf(&mut desc, |u| std::fs::read_to_string(dir.join(u)).map_err(|e| e.to_string()))
        .unwrap();
    let scene = State::new(&desc).unwrap();
    let mut world = World::new(&scene, &WorldOptions::default()).unwrap();
    let opts = PlanOptions {
        record_time: false,
        grasp_only,
        reach_margin: CLOSED_LOOP_REACH_MARGIN,
        reach_margin_per_metre: std::env::var("PER").map_or(CLOSED_LOOP_REACH_MARGIN_PER_METRE, |v| v.parse().unwrap()),
        rate_by: std::env::var("RATE").ok().map(|v| if v == "time" { RateBy::Time } else { RateBy::Transit }),
        per_misplaced: std::env::var("KAPPA").ok().map(|v| v.parse().unwrap()),
        motion_rerank: std::env::var("RERANK").map_or(0, |v| v.parse().unwrap()),
        ..PlanOptions::default()
    };
    let motion = opts.motion;
    let mut session = Session::new(scene.clone(), opts, pushgrasp_physics::Rapier::default());
    let base = scene.reach().base();
    let (mut dur, mut acts) = (0.0, 0usize);
    for k in 0..400 {
        let poses = world.poses();
        let l = world.losses();
        if !l.is_empty() {
            println!("LOST {:?} actions {acts} duration {dur:.1}", l);
            break;
        }
        let sep = scene.separated(&poses);
        if let Err(e) = session.update_arm(&sep.poses, Some(world.ee()), world.joints()) {
            println!("invalid {e}");
            break;
        }
        let Ok((o, _)) = session.decide() else {
            println!(
                "done/stuck at {k} sorted {} actions {acts} duration {dur:.1} knocked {}",
                pushgrasp_core::is_sorted(session.scene()),
                world.knocked().len()
            );
            break;
        };
        let track = track_for(&world, &scene, &o.action, &motion).unwrap();
        let before = sep.poses.clone();
        if let Action::Push { start, direction, .. } = o.action {
            // The tool's deviation from the push line while acting: lateral, height, yaw.
            let (mut lat, mut dz, mut dyaw, mut along_max) = (0.0f64, 0.0f64, 0.0f64, 0.0f64);
            let n = 400;
            let want_yaw = direction.y.atan2(direction.x) + std::f64::consts::FRAC_PI_2;
            for j in 0..=n {
                let t = track.duration() * j as f64 / n as f64;
                let tp = track.tool_at(t);
                let v = tp.translation.vector;
                let rel = Point::new(v.x, v.y) - start;
                let along = rel.dot(&direction);
                let l = (rel - direction * along).norm();
                if v.z < motion_push_z(&scene) + 0.01 {
                    lat = lat.max(l);
                    dz = dz.max((v.z - motion_push_z(&scene)).abs());
                    let y = pushgrasp_world3d::track::yaw_of(&tp);
                    let e = (y - want_yaw).rem_euclid(std::f64::consts::PI);
                    dyaw = dyaw.max(e.min(std::f64::consts::PI - e));
                    along_max = along_max.max(along);
                }
            }
            println!(
                "   track while low: lateral {:.3} dz {:.3} yaw err {:.3} along max {:.3}",
                lat, dz, dyaw, along_max
            );
        }
        dur += world.execute(&track).duration;
        acts += 1;
        let after = world.poses();
        if let Action::Push { start, direction, distance } = o.action {
            let sr = (start - base).norm();
            let er = (start + direction * distance - base).norm();
            let moved: Vec<usize> = (0..after.len())
                .filter(|&i| {
                    (after[i].point() - before[i].point()).norm() > 1e-3
                        || (o.state[i].point() - before[i].point()).norm() > 1e-3
                })
                .collect();
            let maxerr = moved.iter().map(|&i| (after[i].point() - o.state[i].point()).norm()).fold(0.0, Real::max);
            println!(
                "{k}: push start ({:.3},{:.3}) r {:.3} -> end r {:.3} dir ({:.3},{:.3}) dist {:.3}; moved {} maxerr {:.3}; J pred {:.3}",
                start.x, start.y, sr, er, direction.x, direction.y, distance, moved.len(), maxerr, o.cost_after
            );
            for &i in &moved {
                let (b, p, a) = (before[i].point(), o.state[i].point(), after[i].point());
                let ma = reach_depth(&scene, &a);
                let mp = reach_depth(&scene, &p);
                let fr = |x: Point| {
                    let r = x - start;
                    (r.dot(&direction), direction.x * r.y - direction.y * r.x)
                };
                if ma < 0.06 || (a - p).norm() > 0.03 {
                    let (fb, fp, fa) = (fr(b), fr(p), fr(a));
                    println!(
                        "   o{i}: frame before ({:.3},{:.3}) pred ({:.3},{:.3}) after ({:.3},{:.3})",
                        fb.0, fb.1, fp.0, fp.1, fa.0, fa.1
                    );
                    println!(
                        "   o{i}: before r {:.3} m {:.3} | pred r {:.3} m {:.3} | after r {:.3} m {:.3} | err {:.3} tilt {:.2}",
                        (b - base).norm(), reach_depth(&scene, &b), (p - base).norm(), mp, (a - base).norm(), ma, (a - p).norm(), world.tilt(i)
                    );
                }
            }
        } else if let Action::Grasp { object, .. } = o.action {
            let _ = object;
        }
    }
}
