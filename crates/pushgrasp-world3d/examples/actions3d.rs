//! Where a plan's actions and time go (issue 21): `cargo run --release -p pushgrasp-world3d
//! --example actions3d -- SCENE [2d|3d]` plans in the planner's own 2D physics (`2d`, the
//! default) or runs the 3D closed loop as `run --world 3d` does (`3d`), both with the closed
//! loop's reach margins, and prints per action: its kind, J before and after, transit and
//! estimated seconds; for a push, its length, how many objects it moved and how many it
//! took into their regions (or out); for a grasp, the object's share of J, how far it lies
//! from its assigned region and inside the reach. Then the totals per kind.
//! `RATE=time|transit` sets the rating, `H=k` the horizon, `MARGIN=plain` keeps `plan`'s margins,
//! `KAPPA=m` sets `PlanOptions::per_misplaced`, `RERANK=k` `PlanOptions::motion_rerank`,
//! `REFILL=1|0` `PlanOptions::refill_runners_up` (each unset: the scene's default), `GRASPS=1` grasps alone; `DUMP=k` prints step k's joint waypoints (in
//! 2D from where the last path ended); `CANDS=k,l,..` every candidate of steps k, l, ..
//! and the whole runner-up pool, which the margins refused; `WHY=1` per step where its
//! joint path spends its seconds against the estimate (per kind of motion, the slowest
//! joint's excess over the tip's Cartesian time, each joint's total turn).
use pushgrasp_core::math::{Pose, Real};
use pushgrasp_core::{Action, Cost, PlanOptions, RateBy, Session, State};
use pushgrasp_world3d::execution::track_for;
use pushgrasp_world3d::*;

#[path = "common/reach_depth.rs"]
mod reach_depth;
use reach_depth::reach_depth;

#[derive(Default)]
struct Tally {
    count: usize,
    transit: Real,
    seconds: Real,
    drop: Real,
}

fn main() {
    let args: Vec<String> = std::env::args().collect();
    let path = &args[1];
    let three = args.get(2).is_some_and(|a| a == "3d");
    let text = std::fs::read_to_string(path).unwrap();
    let mut desc = pushgrasp_json::parse_scene(&text).unwrap();
    let dir = std::path::Path::new(path).parent().unwrap().to_path_buf();
    pushgrasp_json::resolve_urdf(&mut desc, |u| std::fs::read_to_string(dir.join(u)).map_err(|e| e.to_string()))
        .unwrap();
    let scene = State::new(&desc).unwrap();
    let plain = std::env::var("MARGIN").is_ok_and(|v| v == "plain");
    let d = PlanOptions::default();
    let opts = PlanOptions {
        record_time: false,
        reach_margin: if plain { d.reach_margin } else { CLOSED_LOOP_REACH_MARGIN },
        reach_margin_per_metre: if plain { 0.0 } else { CLOSED_LOOP_REACH_MARGIN_PER_METRE },
        rate_by: std::env::var("RATE").ok().map(|v| if v == "time" { RateBy::Time } else { RateBy::Transit }),
        horizon: std::env::var("H").map_or(1, |v| v.parse().unwrap()),
        per_misplaced: std::env::var("KAPPA").ok().map(|v| v.parse().unwrap()),
        motion_rerank: std::env::var("RERANK").map_or(0, |v| v.parse().unwrap()),
        refill_runners_up: std::env::var("REFILL").ok().map(|v| v != "0"),
        grasp_only: std::env::var("GRASPS").is_ok(),
        ..d
    };
    let motion = opts.motion;
    let mut world = three.then(|| World::new(&scene, &WorldOptions::default()).unwrap());
    let mut session = Session::new(scene.clone(), opts, pushgrasp_physics::Rapier::default());
    let mut state = scene.clone();
    let arm = scene.reach().arm();
    let mut joints: Option<Vec<Real>> =
        arm.and_then(|a| pushgrasp_core::arm::motion::home_joints(a, &scene.home()).ok());
    let (mut grasps, mut pushes) = (Tally::default(), Tally::default());
    let mut duration = 0.0;
    // Per step, each object's share of J after it (HISTORY=1 prints the grasped ones').
    let mut shares: Vec<Vec<Real>> = Vec::new();
    let mut grasped: Vec<(usize, usize)> = Vec::new();
    for k in 0..1000 {
        let poses: Vec<Pose> = match &world {
            Some(w) => {
                if !w.losses().is_empty() {
                    println!("LOST {:?}", w.losses());
                    break;
                }
                scene.separated(&w.poses()).poses
            }
            None => state.poses().to_vec(),
        };
        // Where the arm is: the world's joints, or in 2D the end of the last step's path.
        match &world {
            Some(w) => session.update_arm(&poses, Some(w.ee()), w.joints()).unwrap(),
            None => session.update_arm(&poses, None, joints.as_deref()).unwrap(),
        }
        state.set_poses(&poses);
        let cost = Cost::of(&state).unwrap();
        if std::env::var("CANDS").is_ok_and(|v| v.split(',').any(|c| c.parse() == Ok(k))) {
            let ee = world.as_ref().map_or(session_ee(&session, &scene), |w| w.ee());
            print_candidates(&state, &cost, &ee, session.options());
        }
        let Ok((o, _)) = session.decide() else {
            println!("end after {k} actions, sorted {}", pushgrasp_core::is_sorted(&state));
            break;
        };
        let now = world.as_ref().map_or(joints.clone(), |w| w.joints().map(|q| q.to_vec()));
        if let (Some(q), Ok(d)) = (now, std::env::var("DUMP")) {
            if d.parse::<usize>().unwrap() == k {
                let arm = scene.reach().arm().unwrap();
                let m = pushgrasp_core::arm::motion::step_motion(arm, &q, &o.action, &motion).unwrap();
                for (t, q) in &m.waypoints {
                    let tip = arm.arm.tip(q).point;
                    let qs: Vec<String> = q.iter().map(|v| format!("{v:.3}")).collect();
                    println!("  t {t:.3} q [{}] tip ({:.3},{:.3},{:.3})", qs.join(","), tip.x, tip.y, tip.z);
                }
            }
        }
        if std::env::var("WHY").is_ok() {
            if let (Some(a), Some(q)) = (arm, world.as_ref().map_or(joints.clone(), |w| w.joints().map(|q| q.to_vec())))
            {
                if let Ok(m) = pushgrasp_core::arm::motion::step_motion(a, &q, &o.action, &motion) {
                    why(k, a, &m, &motion, o.seconds);
                }
            }
        }
        let mut real = 0.0;
        let after: Vec<Pose> = match &mut world {
            Some(w) => {
                let track = track_for(w, &scene, &o.action, &motion).unwrap();
                real = w.execute(&track).duration;
                duration += real;
                w.poses()
            }
            None => {
                if let (Some(a), Some(q)) = (arm, &joints) {
                    let m = pushgrasp_core::arm::motion::step_motion(a, q, &o.action, &motion).unwrap();
                    real = m.duration();
                    duration += real;
                    joints = Some(m.end().to_vec());
                }
                o.state.clone()
            }
        };
        let mut next = state.clone();
        next.set_poses(&after);
        let j_after = pushgrasp_core::cost(&next);
        let drop = cost.total - j_after;
        let misplaced = |c: &Cost, i: usize| c.share(i) > 1e-9;
        let cost_next = Cost::of(&next).unwrap();
        if shares.is_empty() {
            shares.push((0..after.len()).map(|i| cost.share(i)).collect());
        }
        shares.push((0..after.len()).map(|i| cost_next.share(i)).collect());
        match o.action {
            Action::Push { start, direction, distance } => {
                let moved = (0..after.len()).filter(|&i| (after[i].point() - poses[i].point()).norm() > 1e-3).count();
                let entered = (0..after.len()).filter(|&i| misplaced(&cost, i) && !misplaced(&cost_next, i)).count();
                let left = (0..after.len()).filter(|&i| !misplaced(&cost, i) && misplaced(&cost_next, i)).count();
                let base = scene.reach().base();
                println!(
                    "{k:3} P  J {:7.3} -> {:7.3} transit {:5.2} s {:5.2} real {real:5.2} | dist {:.3} r {:.2}->{:.2} dir {:+.2},{:+.2} moved {moved} in {entered} out {left} misplaced {}",
                    cost.total,
                    j_after,
                    o.transit,
                    o.seconds,
                    distance,
                    (start - base).norm(),
                    (start + direction * distance - base).norm(),
                    direction.x,
                    direction.y,
                    (0..after.len()).filter(|&i| misplaced(&cost_next, i)).count()
                );
                pushes.count += 1;
                pushes.transit += o.transit;
                pushes.seconds += o.seconds;
                pushes.drop += drop;
            }
            Action::Grasp { object, from, .. } => {
                let region = &scene.regions()[cost.region[object]].polygon;
                println!(
                    "{k:3} G  J {:7.3} -> {:7.3} transit {:5.2} s {:5.2} real {real:5.2} | o{object} share {:.3} to region {:.3} depth {:.3} r {:.2}",
                    cost.total,
                    j_after,
                    o.transit,
                    o.seconds,
                    cost.share(object),
                    region.distance(&from.point()),
                    reach_depth(&scene, &from.point()),
                    (from.point() - scene.reach().base()).norm(),
                );
                grasps.count += 1;
                grasped.push((k, object));
                grasps.transit += o.transit;
                grasps.seconds += o.seconds;
                grasps.drop += drop;
            }
        }
        state.set_poses(&after);
    }
    if std::env::var("HISTORY").is_ok() {
        for &(k, i) in &grasped {
            let mut line = format!("o{i} grasped at {k}:");
            for s in 1..=k {
                if (shares[s][i] - shares[s - 1][i]).abs() > 1e-4 {
                    line += &format!(" {}:{:.3}", s - 1, shares[s][i]);
                }
            }
            println!("{line} (start {:.3})", shares[0][i]);
        }
    }
    for (name, t) in [("grasps", &grasps), ("pushes", &pushes)] {
        println!(
            "{name}: {} transit {:.2} m est {:.1} s J drop {:.3} ({:.3}/m)",
            t.count,
            t.transit,
            t.seconds,
            t.drop,
            t.drop / t.transit.max(1e-9)
        );
    }
    println!(
        "SUMMARY actions {} grasps {} pushes {} transit {:.2} est {:.1} 3d {duration:.1} J {:.4}",
        grasps.count + pushes.count,
        grasps.count,
        pushes.count,
        grasps.transit + pushes.transit,
        grasps.seconds + pushes.seconds,
        pushgrasp_core::cost(&state)
    );
}

/// Where the session's arm is (2D: the end of its last answer).
fn session_ee(session: &Session<pushgrasp_physics::Rapier>, scene: &State) -> pushgrasp_core::Point {
    let _ = scene;
    session.ee()
}

/// `CANDS=k`: every candidate of the greedy step at step k, as played (runners-up picked by
/// transit and, separately, by time), with its drop of J, objects taken in, transit,
/// estimated seconds and both rates.
fn print_candidates(state: &State, cost: &Cost, ee: &pushgrasp_core::Point, opts: &PlanOptions) {
    let sim = pushgrasp_physics::Rapier::default();
    let inside = |poses: &[Pose]| {
        let mut s = state.clone();
        s.set_poses(poses);
        let c = Cost::of(&s).unwrap();
        (0..poses.len()).filter(|&i| c.share(i) <= 1e-9).count() as i64
    };
    let before = inside(state.poses());
    // The whole runner-up pool, each played: which the margins refuse.
    let all = PlanOptions {
        runners_up: 64,
        push: pushgrasp_core::PushOptions { alternatives: 64, ..opts.push.clone() },
        ..opts.clone()
    };
    let played =
        pushgrasp_core::candidate_outcomes(state, cost, ee, &all, &sim, pushgrasp_core::ActionSet::WithRunnersUp);
    let pool = pushgrasp_core::plan_pushes(state, cost, &all.push);
    println!("  pool: {}", pool.runners_up.len());
    for q in &pool.runners_up {
        let a = Action::Push { start: q.start, direction: q.direction, distance: q.distance };
        let secs = pushgrasp_core::seconds_in(state, &a, ee, &opts.motion);
        let t = a.transit_from(ee);
        let o = played.iter().find(|o| o.action == a);
        println!(
            "    P {:.3} model {:.3} moved {:2} transit {t:5.2} s {secs:5.2} | m/m {:6.3} m/s {:6.3} | {}",
            q.distance,
            q.reduction,
            q.moved.len(),
            q.reduction / t,
            q.reduction / secs,
            o.map_or("refused".to_string(), |o| format!(
                "dJ {:.3} in {:+}",
                cost.total - o.cost_after,
                inside(&o.state) - before
            ))
        );
    }
    for by in [RateBy::Transit, RateBy::Time] {
        let o2 = PlanOptions { rate_by: Some(by), ..opts.clone() };
        let mut outs =
            pushgrasp_core::candidate_outcomes(state, cost, ee, &o2, &sim, pushgrasp_core::ActionSet::WithRunnersUp);
        outs.sort_by(|a, b| a.cost_after.total_cmp(&b.cost_after));
        println!("  candidates, runners-up by {by:?}: {}", outs.len());
        for o in &outs {
            let drop = cost.total - o.cost_after;
            let gained = inside(&o.state) - before;
            let what = match o.action {
                Action::Push { distance, .. } => format!("P {distance:.3}"),
                Action::Grasp { object, .. } => format!("G o{object}"),
            };
            println!(
                "    {what:10} {:?} dJ {drop:7.3} in {gained:+3} transit {:5.2} s {:5.2} | dJ/m {:6.3} dJ/s {:6.3} (dJ+.05dm)/s {:6.3}",
                o.region,
                o.transit,
                o.seconds,
                drop / o.transit,
                drop / o.seconds,
                (drop + 0.05 * gained as Real) / o.seconds
            );
        }
    }
}

/// `WHY=1`: where a step's joint path spends its time: per kind of motion (travel at
/// height, vertical, acting low), its seconds, the Cartesian time at the kind's speed, and
/// the excess of the slowest joint over it, per joint.
fn why(
    k: usize,
    arm: &pushgrasp_core::arm::ArmReach,
    m: &pushgrasp_core::arm::motion::Motion,
    o: &pushgrasp_core::arm::MotionOptions,
    est: Real,
) {
    let dof = arm.arm.dof();
    // kinds: 0 travel, 1 vertical, 2 act
    let mut secs = [0.0; 3];
    let mut cart = [0.0; 3];
    let mut excess = vec![[0.0; 3]; dof];
    let mut turned = vec![0.0; dof];
    let low = arm.heights.push + 0.004;
    for w in m.waypoints.windows(2) {
        let (a, b) = (arm.arm.tip(&w[0].1).point, arm.arm.tip(&w[1].1).point);
        let d = b - a;
        let (dxy, dz) = (d.x.hypot(d.y), d.z.abs());
        let kind = if dz > 0.5 * dxy {
            1
        } else if a.z.max(b.z) < low {
            2
        } else {
            0
        };
        let speed = [o.travel_speed, o.approach_speed, o.push_speed][kind];
        let c = d.norm() / speed;
        let (mut jt, mut jj) = (0.0, 0);
        for (j, turn) in turned.iter_mut().enumerate() {
            let t = (w[1].1[j] - w[0].1[j]).abs() / arm.arm.chain.joints[j].max_speed;
            *turn += (w[1].1[j] - w[0].1[j]).abs();
            if t > jt {
                jt = t;
                jj = j;
            }
        }
        secs[kind] += w[1].0 - w[0].0;
        cart[kind] += c;
        if jt > c {
            excess[jj][kind] += jt - c;
        }
    }
    let real = m.duration();
    let ex: Vec<String> =
        (0..dof).map(|j| format!("j{} {:.1}/{:.1}/{:.1}", j + 1, excess[j][0], excess[j][1], excess[j][2])).collect();
    let tu: Vec<String> = turned.iter().map(|t| format!("{t:.2}")).collect();
    println!(
        "WHY {k:3} real {real:5.2} est {est:5.2} over {:+5.2} | travel {:.2} (cart {:.2}) vert {:.2} (cart {:.2}) act {:.2} (cart {:.2}) | excess {} | turned [{}]",
        real - est,
        secs[0], cart[0], secs[1], cart[1], secs[2], cart[2],
        ex.join(" "),
        tu.join(",")
    );
}
