//! The arm's links against the objects in a 3D closed loop (issue 21):
//! `cargo run --release -p pushgrasp-world3d --example links3d -- SCENE [grasps] [MAX]` runs
//! the loop as `bench execute` does and prints, for each action that knocks an object or
//! brings a link below an object's top (every action with `V=1`), the lowest vertical gap
//! between the world's link capsules and the tops of the objects under them (sampled every
//! 10 ms of the track and 1 cm along each link; the carried object left out), and the
//! tool's closest approach to the base axis at transit height; at the end the loop's
//! summary. `DUMP=k` prints action k's joint waypoints with the tip and the lowest link.
use pushgrasp_core::math::{Point, Real};
use pushgrasp_core::{Action, PlanOptions, Session, State};
use pushgrasp_world3d::execution::track_for;
use pushgrasp_world3d::*;

fn main() {
    let path = std::env::args().nth(1).unwrap();
    let grasp_only = std::env::args().nth(2).is_some_and(|a| a == "grasps");
    let max: usize = std::env::args().nth(3).map_or(1000, |a| a.parse().unwrap());
    let verbose = std::env::var("V").is_ok();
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
        reach_margin_per_metre: CLOSED_LOOP_REACH_MARGIN_PER_METRE,
        ..PlanOptions::default()
    };
    let motion = opts.motion;
    let mut session = Session::new(scene.clone(), opts, pushgrasp_physics::Rapier::default());
    let base = scene.reach().base();
    let transit = scene.reach().arm().unwrap().heights.transit;
    let rad = scene.bounding_radius();
    let (mut dur, mut acts) = (0.0, 0usize);
    let mut worst: Real = Real::INFINITY;
    let mut near_base: Real = Real::INFINITY;
    for k in 0..max {
        let poses = world.poses();
        let l = world.losses();
        if !l.is_empty() {
            println!("LOST {} actions {acts} duration {dur:.1} knocked {}", l.len(), world.knocked().len());
            break;
        }
        let sep = scene.separated(&poses);
        if let Err(e) = session.update(&sep.poses, Some(world.ee())) {
            println!("invalid {e}");
            break;
        }
        let Ok((o, _)) = session.decide() else {
            println!(
                "END sorted {} actions {acts} duration {dur:.1} knocked {} worst_gap {worst:.3} min_tool_base {near_base:.3}",
                pushgrasp_core::is_sorted(session.scene()),
                world.knocked().len()
            );
            break;
        };
        let track = track_for(&world, &scene, &o.action, &motion).unwrap();
        if std::env::var("DUMP").is_ok_and(|d| d.parse::<usize>().unwrap() == k) {
            let arm = scene.reach().arm().unwrap();
            let m = pushgrasp_core::arm::motion::step_motion(arm, world.joints().unwrap(), &o.action, &motion).unwrap();
            for (t, q) in &m.waypoints {
                let tip = arm.arm.tip(q).point;
                let low = world
                    .link_capsules(q)
                    .iter()
                    .filter(|c| !c.3)
                    .map(|c| c.0.z.min(c.1.z) - c.2)
                    .fold(Real::INFINITY, Real::min);
                let qs: Vec<String> = q.iter().map(|v| format!("{v:.3}")).collect();
                println!(
                    "  t {t:.3} q [{}] tip ({:.3},{:.3},{:.3}) r {:.3} lowest link {low:.3}",
                    qs.join(","),
                    tip.x,
                    tip.y,
                    tip.z,
                    (Point::new(tip.x, tip.y) - base).norm()
                );
            }
        }
        let carried = match o.action {
            Action::Grasp { object, .. } => Some(object),
            _ => None,
        };
        // Link gaps along the track, sampled every 10 ms.
        let n = (track.duration() / 0.01).ceil() as usize;
        let (mut gap, mut tb): (Real, Real) = (Real::INFINITY, Real::INFINITY);
        let mut at = (0.0, 0.0, 0.0);
        for j in 0..=n {
            let t = track.duration() * j as Real / n.max(1) as Real;
            let tp = track.tool_at(t);
            let v = tp.translation.vector;
            if v.z > transit - 0.01 {
                tb = tb.min((Point::new(v.x, v.y) - base).norm());
            }
            let Some(q) = track.joints_at(t) else { continue };
            for (a, b, r, pedestal) in world.link_capsules(&q) {
                if pedestal {
                    continue;
                }
                let m = ((b - a).norm() / 0.01).ceil().max(1.0) as usize;
                for s in 0..=m {
                    let p = a + (b - a) * (s as Real / m as Real);
                    let xy = Point::new(p.x, p.y);
                    for (i, pose) in sep.poses.iter().enumerate() {
                        if Some(i) == carried || (pose.point() - xy).norm() > r + rad {
                            continue;
                        }
                        let g = p.z - r - scene.height(i);
                        if g < gap {
                            gap = g;
                            at = (t, (xy - base).norm(), p.z);
                        }
                    }
                }
            }
        }
        worst = worst.min(gap);
        near_base = near_base.min(tb);
        let before = world.knocked().len();
        dur += world.execute(&track).duration;
        acts += 1;
        let kn = world.knocked().len() - before;
        if verbose || kn > 0 || gap < 0.0 {
            let kind = match o.action {
                Action::Grasp { object, from, to } => {
                    format!("grasp o{object} ({:.2},{:.2})->({:.2},{:.2})", from.x, from.y, to.x, to.y)
                }
                Action::Push { start, distance, .. } => format!("push ({:.2},{:.2}) {distance:.2}", start.x, start.y),
            };
            println!(
                "{k}: {kind}: link gap {gap:.3} (t {:.2}, r {:.3}, z {:.3}), tool-base {tb:.3}, knocked +{kn}",
                at.0, at.1, at.2
            );
        }
    }
}
