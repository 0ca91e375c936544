//! The exact one-step greedy grasp planner (paper §4, Eq. MILP; notes 5-8).
//!
//! The MILP picks one object and one placement minimising J after the move. Its structure
//! gives an exact combinatorial solution: for object i set down at p,
//! `J_post = J + min_j' (dist(p, t_j') + delta_i(j'))`, where `delta_i(j')` is the exact
//! change of the transportation optimum when i takes a slot of region j' at no cost
//! ([`Cost::move_deltas`]). Because the two minima commute, each region's candidates only
//! enter through `min_p dist(p, t_j')`, so the whole decision is O(N T^2) after the
//! placements are known, instead of a solve per (object, placement).
//!
//! G_j, the region-focused grasp (the MILP with `p_mnj`: the object set down is assigned to
//! t_j): the grasp that sets an object down inside t_j, to stay there, leaving the lowest
//! J, provided J strictly drops; its value is exactly `delta_i(j)`. (The MILP's literal
//! objective, "region j's share of J", is not well defined when optimal assignments tie;
//! ARCHITECTURE.md argues the choice.)

use crate::cost::Cost;
use crate::math::{Point, Pose, Real};
use crate::obstacles::Obstacles;
use crate::placement::{placements, PlacementOptions, Placements};
use crate::polygon::ConvexPolygon;
use crate::scene::State;

/// One grasp action with the J it leaves (exact, not an estimate).
#[derive(Clone, Debug, PartialEq)]
pub struct Grasp {
    /// The object's index in the scene.
    pub object: usize,
    /// Where it is picked (its pose now).
    pub from: Pose,
    /// Where it is set down.
    pub to: Pose,
    /// The region it is set down in, `None` for a buffer location.
    pub region: Option<usize>,
    /// The true J after the move.
    pub cost_after: Real,
    /// The value the planner minimised: J after the move for G; for G_j, J with the
    /// object kept assigned to region j (at least `cost_after`).
    pub objective: Real,
}

/// G and every G_j.
#[derive(Clone, Debug, Default)]
pub struct GraspChoice {
    /// G: the grasp leaving the lowest J, if any lowers it.
    pub overall: Option<Grasp>,
    /// G_j for each region j.
    pub per_region: Vec<Option<Grasp>>,
}

/// Grasp planner settings.
#[derive(Clone, Debug, Default)]
pub struct GraspOptions {
    /// Where an object may be set down.
    pub placement: PlacementOptions,
}

/// Per shape: its candidates and, per region (and buffers, index T), the minimum over the
/// candidates free for everyone of `dist(p, t_j')` for each j'.
struct ShapeTable {
    cands: Placements,
    /// (T + 1) x T: row j = region j's candidates, row T = buffers.
    min_dist: Vec<Real>,
}

/// Rounding allowance of the bounding-disc test, metres.
const DISC_SLACK: Real = 1e-9;

/// A disc holding the polygon: its bounding box's centre and farthest vertex.
fn bounding_disc(poly: &ConvexPolygon) -> (Point, Real) {
    let (lo, hi) = poly.aabb();
    let centre = nalgebra::center(&lo, &hi);
    (centre, poly.vertices().iter().map(|v| (v - centre).norm()).fold(0.0, Real::max))
}

/// `min_j (dist(c, j) + delta[j])` for candidate `c`, each distance computed only where
/// `delta` is finite (an infinite term is never the minimum): a labelled scene's object
/// has one such region of T.
fn cand_value(scene: &State, cands: &Placements, c: usize, delta: &[Real]) -> Real {
    delta
        .iter()
        .enumerate()
        .filter(|(_, d)| d.is_finite())
        .map(|(j, d)| cands.dist(scene, c, j) + d)
        .fold(Real::INFINITY, Real::min)
}

/// `ShapeTable::min_dist` of these candidates; `discs` hold the regions.
fn min_dists(scene: &State, cands: &Placements, discs: &[(Point, Real)]) -> Vec<Real> {
    let t = scene.regions().len();
    let mut min_dist = vec![Real::INFINITY; (t + 1) * t];
    for c in (0..cands.len()).filter(|&c| cands.blocker[c].is_none()) {
        let row = cands.region[c].unwrap_or(t);
        let p = cands.poses[c].point();
        for (jj, (centre, radius)) in discs.iter().enumerate() {
            let m = &mut min_dist[row * t + jj];
            // The region lies in its disc, so a candidate that far cannot lower the minimum.
            if (p - centre).norm() - radius - DISC_SLACK >= *m {
                continue;
            }
            *m = m.min(cands.dist(scene, c, jj));
        }
    }
    min_dist
}

/// Computes G and every G_j for the scene's state, whose cost is `cost`.
pub fn plan_grasps(scene: &State, cost: &Cost, opts: &GraspOptions) -> GraspChoice {
    let t = scene.regions().len();
    let n = scene.objects().len();
    let mut choice = GraspChoice { overall: None, per_region: vec![None; t] };
    if n == 0 || t == 0 || cost.total <= 0.0 {
        return choice;
    }
    let delta = cost.move_deltas();
    let obstacles = Obstacles::new(scene);
    let discs: Vec<(Point, Real)> = scene.regions().iter().map(|r| bounding_disc(&r.polygon)).collect();
    let mut tables: Vec<Option<ShapeTable>> = (0..scene.shapes().len()).map(|_| None).collect();
    for o in scene.objects() {
        if tables[o.shape].is_some() {
            continue;
        }
        let shape = &scene.shapes()[o.shape];
        let cands = placements(scene, &obstacles, shape, &opts.placement);
        let min_dist = min_dists(scene, &cands, &discs);
        tables[o.shape] = Some(ShapeTable { cands, min_dist });
    }
    // Placements free for one object only, grouped by that object.
    let mut own: Vec<Vec<(usize, usize)>> = vec![Vec::new(); n];
    for (s, tab) in tables.iter().enumerate() {
        if let Some(tab) = tab {
            for c in 0..tab.cands.len() {
                if let Some(b) = tab.cands.blocker[c] {
                    if scene.objects()[b].shape == s {
                        own[b].push((s, c));
                    }
                }
            }
        }
    }
    let eps = crate::cost::progress_eps(cost.total);
    // best[row] = (value, object) over placements in region `row` (row T: buffers), any
    // assignment; focused[j] = the same with the object assigned to j.
    let mut best: Vec<Option<(Real, usize)>> = vec![None; t + 1];
    let mut focused: Vec<Option<(Real, usize)>> = vec![None; t];
    for i in 0..n {
        let tab = tables[scene.objects()[i].shape].as_ref().expect("every shape has a table");
        let di = &delta[i * t..(i + 1) * t];
        // Only regions i may be assigned to (finite deltas) can give a minimum.
        let open: Vec<usize> = (0..t).filter(|&j| di[j].is_finite()).collect();
        let mut v = vec![Real::INFINITY; t + 1];
        for (row, vr) in v.iter_mut().enumerate() {
            let dist = &tab.min_dist[row * t..(row + 1) * t];
            *vr = open.iter().map(|&j| dist[j] + di[j]).fold(Real::INFINITY, Real::min);
        }
        for &(_, c) in &own[i] {
            let row = tab.cands.region[c].unwrap_or(t);
            v[row] = v[row].min(cand_value(scene, &tab.cands, c, di));
        }
        for (row, &vr) in v.iter().enumerate() {
            if vr < -eps && best[row].is_none_or(|(b, _)| vr < b) {
                best[row] = Some((vr, i));
            }
        }
        for (j, slot) in focused.iter_mut().enumerate() {
            let room = tab.min_dist[j * t + j] == 0.0 || own[i].iter().any(|&(_, c)| tab.cands.region[c] == Some(j));
            if room && di[j] < -eps && slot.is_none_or(|(b, _)| di[j] < b) {
                *slot = Some((di[j], i));
            }
        }
    }
    // The placement realising `value` in `row`; `stay` restricts the value to the object
    // staying assigned to that region.
    let realise = |row: usize, value: Real, i: usize, stay: bool| -> Grasp {
        let tab = tables[scene.objects()[i].shape].as_ref().expect("table");
        let di = &delta[i * t..(i + 1) * t];
        let worth = |c: usize| {
            if stay {
                di[row]
            } else {
                cand_value(scene, &tab.cands, c, di)
            }
        };
        let from = scene.pose(i);
        let tol = 1e-12 * (1.0 + value.abs());
        // Among the placements achieving the value, the nearest to the object: least transit.
        let c = (0..tab.cands.len())
            .filter(|&c| tab.cands.region[c].unwrap_or(t) == row && tab.cands.free_for(c, i))
            .filter(|&c| worth(c) <= value + tol)
            .min_by(|&a, &b| {
                let da = (tab.cands.poses[a].point() - from.point()).norm();
                let db = (tab.cands.poses[b].point() - from.point()).norm();
                da.total_cmp(&db).then(a.cmp(&b))
            })
            .expect("the value came from a candidate");
        // The true J may assign the object elsewhere than the region it was kept in.
        let true_value = cand_value(scene, &tab.cands, c, di);
        Grasp {
            object: i,
            from,
            to: tab.cands.poses[c],
            region: tab.cands.region[c],
            cost_after: cost.total + true_value,
            objective: cost.total + value,
        }
    };
    for (j, slot) in choice.per_region.iter_mut().enumerate() {
        *slot = focused[j].map(|(v, i)| realise(j, v, i, true));
    }
    let overall = (0..=t)
        .filter_map(|row| best[row].map(|(v, i)| (v, i, row)))
        .min_by(|a, b| a.0.total_cmp(&b.0).then(a.2.cmp(&b.2)));
    choice.overall = overall.map(|(v, i, row)| realise(row, v, i, false));
    choice
}

#[cfg(test)]
mod tests {
    use super::*;
    use proptest::prelude::*;

    proptest! {
        #![proptest_config(ProptestConfig::with_cases(24))]
        /// Twin: the minima with the bounding-disc skip are those of every candidate's
        /// distance, bit for bit, on mixed shapes with buffers (crowded regions) and without.
        #[test]
        fn skipping_far_candidates_keeps_the_minima(seed in 0u64..1000, n in 4usize..60, t in 2usize..5, cluster in 0.0..1.0f64) {
            let scene = crate::scene::crowded_scene(seed, n, t, cluster);
            let obstacles = Obstacles::new(&scene);
            let discs: Vec<(Point, Real)> = scene.regions().iter().map(|r| bounding_disc(&r.polygon)).collect();
            for shape in scene.shapes().iter().take(4) {
                let cands = placements(&scene, &obstacles, shape, &PlacementOptions::default());
                let mut full = vec![Real::INFINITY; (t + 1) * t];
                for c in (0..cands.len()).filter(|&c| cands.blocker[c].is_none()) {
                    let row = cands.region[c].unwrap_or(t);
                    for jj in 0..t {
                        full[row * t + jj] = full[row * t + jj].min(cands.dist(&scene, c, jj));
                    }
                }
                let fast = min_dists(&scene, &cands, &discs);
                prop_assert_eq!(fast.iter().map(|x| x.to_bits()).collect::<Vec<_>>(), full.iter().map(|x| x.to_bits()).collect::<Vec<_>>());
            }
        }
    }
}
