//! Where a rearrangement plan's actions go (issue 22): plans one `bench rearrange`
//! instance by grasps alone and classifies every action by what it did for its object,
//! against TRLB's bound n_misplaced + |minimum FVS|.
//!
//! `cargo run --release --example rearrange_actions -- N DENSITY SEED [-v]`
//!
//! Classes (object i's region is region i in these labelled scenes; an object "not yet
//! home" is one with a step still to come):
//! - `final`: i set down in its region, never moved again;
//! - `goal-again`: i set down in its region, moved again later;
//! - `buffer-blocking`: outside its region, its footprint across the region of an object
//!   not yet home (it must move again, and that object waits for it);
//! - `closer-in-region`: outside its region, its reference point inside another's region;
//! - `buffer`: outside its region, clear of every region of an object not yet home.
//!
//! Suffixes: `(was home)` the object was in its region before the step; `(goal free!)` it
//! went elsewhere though nobody lay in its region. Also printed: the feedback vertex set of
//! the start's graph over the regions (misplaced objects' edges to whoever overlaps their
//! region), which has more edges than the bound's disc graph.

use pushgrasp_core::{
    disc_dependencies, feedback_vertex_set, misplaced, plan, rearrangement, Action, PlanOptions, RearrangeParams, State,
};
use std::collections::BTreeMap;

fn main() {
    let args: Vec<String> = std::env::args().skip(1).collect();
    let n: usize = args.first().map_or(30, |a| a.parse().expect("N"));
    let density: f64 = args.get(1).map_or(0.5, |a| a.parse().expect("DENSITY"));
    let seed: u64 = args.get(2).map_or(1, |a| a.parse().expect("SEED"));
    let verbose = args.iter().any(|a| a == "-v");
    let params = RearrangeParams { n, density, seed, ..RearrangeParams::default() };
    let inst = rearrangement(&params).expect("an instance");
    let scene = State::new(&inst.scene).expect("a scene");
    let fvs = feedback_vertex_set(&disc_dependencies(&inst, params.shrink));
    let bound = misplaced(&inst) + fvs.vertices.len();
    let opts = PlanOptions { grasp_only: true, record_time: false, ..PlanOptions::default() };
    let p = plan(&scene, &opts, &pushgrasp_physics::Rapier::default());
    let in_region = |i: usize, pt: &pushgrasp_core::Point| scene.regions()[i].polygon.distance(pt) <= 1e-9;
    // Each object's last step.
    let mut last = vec![usize::MAX; n];
    for (s, st) in p.steps.iter().enumerate() {
        if let Action::Grasp { object, .. } = st.action {
            last[object] = s;
        }
    }
    let mut classes: BTreeMap<String, usize> = BTreeMap::new();
    let mut state = scene.clone();
    for (s, st) in p.steps.iter().enumerate() {
        let Action::Grasp { object: i, from, to } = st.action else {
            *classes.entry("push".into()).or_default() += 1;
            state.set_poses(&st.state);
            continue;
        };
        let was_home = in_region(i, &from.point());
        // Objects not yet home for good after this step: their regions are the remaining goals.
        let remaining: Vec<usize> = (0..n).filter(|&k| k != i && last[k] != usize::MAX && last[k] > s).collect();
        let foot = scene.shapes()[scene.objects()[i].shape].transformed(&to.isometry());
        let goal_blocked = (0..n).any(|k| k != i && state.placed(k).closer_than(&scene.regions()[i].polygon, 0.0));
        let class = if in_region(i, &to.point()) {
            if last[i] == s {
                "final"
            } else {
                "goal-again"
            }
        } else if remaining.iter().any(|&k| foot.closer_than(&scene.regions()[k].polygon, 0.0)) {
            "buffer-blocking"
        } else if (0..n).any(|k| in_region(k, &to.point())) {
            "closer-in-region"
        } else {
            "buffer"
        };
        let key = format!(
            "{class}{}{}",
            if was_home { " (was home)" } else { "" },
            if !in_region(i, &to.point()) && !goal_blocked { " (goal free!)" } else { "" }
        );
        if verbose {
            println!("step {s}: o{i} {key} blocked={goal_blocked} to=({:.3},{:.3})", to.x, to.y);
        }
        *classes.entry(key).or_default() += 1;
        state.set_poses(&st.state);
    }
    // The start's graph over the regions themselves (as the planner's, misplaced objects only).
    let region_succ: Vec<Vec<usize>> = (0..n)
        .map(|i| {
            if in_region(i, &scene.pose(i).point()) {
                return Vec::new();
            }
            (0..n).filter(|&k| k != i && scene.placed(k).closer_than(&scene.regions()[i].polygon, 0.0)).collect()
        })
        .collect();
    let region_fvs = feedback_vertex_set(&region_succ);
    println!("  region graph FVS at start: {}{}", region_fvs.vertices.len(), if region_fvs.exact { "" } else { "~" });
    let moved = last.iter().filter(|&&l| l != usize::MAX).count();
    println!(
        "n={n} D={density} seed={seed} actions={} bound={bound} (misplaced {} + fvs {}{}) objects moved={moved} solved={}",
        p.steps.len(),
        misplaced(&inst),
        fvs.vertices.len(),
        if fvs.exact { "" } else { "~" },
        p.solved()
    );
    for (k, v) in &classes {
        println!("  {k}: {v}");
    }
}
