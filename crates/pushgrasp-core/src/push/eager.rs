//! The exact push planner's twin in the tests: every candidate enumerated by brute force
//! (each lateral cell rebuilt from every object, not swept as `sweep.rs` does) and
//! compressed, then sorted by bound and chosen. The lazy stream (`sweep.rs`, `pending.rs`)
//! must give the same choice, bit for bit.

use crate::math::Real;
use crate::push::exact::{best_focused, best_overall, extend};
use crate::push::model::{compression, directional_gap};
use crate::push::setup::{travel_limit, BarPlacement, Ordered, PushChoice, Setup};
use crate::reach::Reachability;

/// The bar starts this far behind the object it would first touch.
const START_BACKOFF: Real = 1e-10;

/// Upper bound of a candidate's reduction: nothing gets closer than it moves, nor closer
/// than its ray comes to its region.
fn bound(setup: &Setup, c: &BarPlacement, region: Option<usize>) -> Real {
    let gain = &setup.gain[c.dir];
    c.affected
        .iter()
        .zip(&c.dbar)
        .filter(|(&i, _)| region.is_none_or(|j| setup.cost.region[i] == j))
        .map(|(&i, &db)| gain[i].min((c.max_travel - db).max(0.0)))
        .sum()
}

/// Every candidate of the exact enumeration, in a deterministic order (direction, cell,
/// gap front to back).
///
/// Per direction, every lateral cell: an object is beside the bar for beta in
/// (n_min - W/2, n_max + W/2) and wholly in its strip for beta in [n_max - W/2,
/// n_min + W/2], so these sets change only at those key values, and each open cell
/// between keys is evaluated at its midpoint.
pub(crate) fn enumerate(setup: &Setup, bar: &crate::scene::Pusher, parallel: bool) -> Vec<BarPlacement> {
    use rayon::prelude::*;
    let one = |dir: usize| enumerate_direction(setup, bar, dir);
    let per: Vec<Vec<BarPlacement>> = if parallel {
        (0..setup.frames.len()).into_par_iter().map(one).collect()
    } else {
        (0..setup.frames.len()).map(one).collect()
    };
    per.into_iter().flatten().collect()
}

/// The candidates of direction `dir`, in sweep order, by brute force: every cell between
/// consecutive distinct key values, with the objects beside the bar, in its strip and
/// blocking it rebuilt from every object (no event sweep, no sets kept from cell to
/// cell), and every free gap's affected objects filtered from the whole strip. Written
/// apart from `sweep.rs`, so that the lazy choice equals this one only if both enumerate
/// the same placements.
fn enumerate_direction(setup: &Setup, bar: &crate::scene::Pusher, dir: usize) -> Vec<BarPlacement> {
    let (w, h) = (bar.width, bar.thickness);
    let frame = &setup.frames[dir];
    let sup = &frame.sup;
    let gain = &setup.gain[dir];
    let n = sup.len();
    // An object's strip interval [n_max - W/2, n_min + W/2], if it fits the bar at all.
    let strip_of = |i: usize| {
        let (a, b) = (sup[i].nmax - w / 2.0, sup[i].nmin + w / 2.0);
        (a <= b).then_some((a, b))
    };
    let mut keys: Vec<Real> = Vec::new();
    for (i, s) in sup.iter().enumerate() {
        keys.push(s.nmin - w / 2.0);
        keys.push(s.nmax + w / 2.0);
        if let Some((a, b)) = strip_of(i) {
            keys.push(a);
            keys.push(b);
        }
    }
    keys.sort_by(|a, b| a.total_cmp(b));
    keys.dedup();
    let mut out: Vec<BarPlacement> = Vec::new();
    for cell in keys.windows(2) {
        let (key, next) = (cell[0], cell[1]);
        // Beside the bar: its lateral extent overlaps the bar's; in the strip: wholly
        // within it. Both as of the cell's lower key.
        let beside_at = |i: usize| sup[i].nmin - w / 2.0 <= key && key < sup[i].nmax + w / 2.0;
        let strip_at = |i: usize| strip_of(i).is_some_and(|(a, b)| a <= key && key < b);
        if next - key < 1e-9 || !(0..n).any(|i| strip_at(i) && gain[i] > 0.0) {
            continue;
        }
        let beta = 0.5 * (key + next);
        let mut beside: Vec<usize> = (0..n).filter(|&i| beside_at(i)).collect();
        beside.sort_by(|&a, &b| sup[a].dmin.total_cmp(&sup[b].dmin).then(a.cmp(&b)));
        // Where the bar's centre may not start: the union of the open stretches
        // (d_min - H/2, d_max + H/2) of the objects beside it, ascending.
        let mut blocked: Vec<(Real, Real)> = Vec::new();
        for &i in &beside {
            let (a, b) = (sup[i].dmin - h / 2.0, sup[i].dmax + h / 2.0);
            if let Some(last) = blocked.last_mut().filter(|last| a < last.1) {
                last.1 = last.1.max(b);
            } else {
                blocked.push((a, b));
            }
        }
        let line = setup.scene.reach().intervals(&frame.point(0.0, beta), &frame.d);
        // Each free gap, front to back: it ends just behind blocked stretch k.
        for k in (0..blocked.len()).rev() {
            let hi = blocked[k].0 - START_BACKOFF;
            let lo = if k == 0 { Real::NEG_INFINITY } else { blocked[k - 1].1 };
            let affected: Vec<usize> =
                beside.iter().copied().filter(|&i| strip_at(i) && sup[i].dmin >= hi + h / 2.0).collect();
            if !affected.iter().any(|&i| gain[i] > 0.0) {
                continue;
            }
            // The forward-most start in the gap on a reachable stretch of the line.
            let mut found = None;
            for &(a, b) in line.iter().rev() {
                if a <= hi && b >= lo && b >= a {
                    found = Some((b.min(hi), b));
                    break;
                }
            }
            let Some((alpha, line_end)) = found else { continue };
            if alpha < lo
                || !setup.scene.reach().reach(&frame.point(alpha, beta))
                || beside.iter().any(|&i| frame.blocks(i, alpha, beta, bar))
            {
                continue;
            }
            // One candidate per (start, affected set): the longest travel.
            let known = out.iter().position(|c| c.alpha.to_bits() == alpha.to_bits() && c.affected == affected);
            let dbar = match known {
                Some(c) => out[c].dbar.clone(),
                None => compression(frame, &affected, alpha + h / 2.0, |a, b| {
                    directional_gap(&setup.polygons[a], &setup.polygons[b], &frame.d)
                }),
            };
            let reach_along = |i: usize| setup.scene.reach().range(&setup.scene.pose(i).point(), &frame.d).map(|r| r.1);
            let Some(max_travel) = travel_limit(setup.scene, line_end - alpha, &affected, &dbar, reach_along) else {
                continue;
            };
            if max_travel <= 0.0 {
                continue;
            }
            let placement = BarPlacement { dir, alpha, beta, max_travel, affected, dbar };
            match known {
                Some(c) if out[c].max_travel >= max_travel => {}
                Some(c) => out[c] = placement,
                None => out.push(placement),
            }
        }
    }
    out
}

/// Every candidate in the choice's order: bound descending, ties by index (the eager
/// choice's sort), for the new choice.
pub(crate) struct Eager {
    pub cands: Vec<BarPlacement>,
    order: Vec<(Real, usize)>,
    at: usize,
}

impl Eager {
    pub fn new(setup: &Setup, cands: Vec<BarPlacement>) -> Eager {
        let mut order: Vec<(Real, usize)> = cands.iter().enumerate().map(|(k, c)| (bound(setup, c, None), k)).collect();
        order.sort_by(|a, b| b.0.total_cmp(&a.0));
        Eager { cands, order, at: 0 }
    }
}

impl Ordered for Eager {
    fn next_above(&mut self, floor: Real) -> Option<(Real, usize)> {
        let o = *self.order.get(self.at).filter(|o| o.0 > floor)?;
        self.at += 1;
        Some(o)
    }

    fn get(&self, k: usize) -> &BarPlacement {
        &self.cands[k]
    }
}

/// Picks the best of `cands` for P and every P_j, evaluating in order of their bounds.
pub(crate) fn choose_eager(
    setup: &Setup,
    cands: &[BarPlacement],
    prune: bool,
    overshoot: Real,
    alternatives: usize,
) -> PushChoice {
    let t = setup.scene.regions().len();
    let eps = crate::cost::progress_eps(setup.cost.total);
    let mut order: Vec<(Real, usize)> = cands.iter().enumerate().map(|(k, c)| (bound(setup, c, None), k)).collect();
    order.sort_by(|a, b| b.0.total_cmp(&a.0));
    // The best overall pushes so far, best first: P and its runners-up.
    let mut top: Vec<(Real, usize, Real)> = Vec::with_capacity(alternatives + 1);
    let kth = |top: &Vec<(Real, usize, Real)>| if top.len() > alternatives { top[alternatives].0 } else { eps };
    let mut per: Vec<Option<(Real, usize, Real, Real)>> = vec![None; t];
    for &(bnd, k) in &order {
        let c = &cands[k];
        let worst_kept = kth(&top);
        if !prune || bnd > worst_kept {
            let (s, red) = best_overall(&setup.evaluation(c, None));
            if red > worst_kept {
                // After the equal ones: ties keep the earlier candidate first.
                let at = top.iter().position(|b| red > b.0).unwrap_or(top.len());
                top.insert(at, (red, k, s));
                top.truncate(alternatives + 1);
            }
        }
        let mut regions: Vec<usize> = c.affected.iter().map(|&i| setup.cost.region[i]).collect();
        regions.sort_unstable();
        regions.dedup();
        for j in regions {
            let best_j = per[j].map_or(eps, |b| b.0);
            if prune && bound(setup, c, Some(j)) <= best_j {
                continue;
            }
            let (s, red, total) = best_focused(&setup.evaluation(c, Some(j)));
            if red > best_j {
                per[j] = Some((red, k, s, total));
            }
        }
        if prune && bnd <= kth(&top) && per.iter().all(|p| p.is_some_and(|p| bnd <= p.0)) {
            break;
        }
    }
    // Push deeper while it stays optimal; report the reductions where the push ends.
    let finish = |k: usize, s: Real, focus: Option<usize>| {
        let ev = setup.evaluation(&cands[k], focus);
        let s = extend(&ev, s, focus.is_some(), overshoot);
        let total = ev.total(0.0, None) - ev.total(s, None);
        let focused = if focus.is_some() { ev.total(0.0, Some(true)) - ev.total(s, Some(true)) } else { total };
        setup.push(&cands[k], s, total, focused)
    };
    PushChoice {
        overall: top.first().map(|&(_, k, s)| finish(k, s, None)),
        per_region: per.into_iter().enumerate().map(|(j, p)| p.map(|(_, k, s, _)| finish(k, s, Some(j)))).collect(),
        runners_up: top.iter().skip(1).map(|&(_, k, s)| finish(k, s, None)).collect(),
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::cost::Cost;
    use crate::generate::{generate, GenParams, Labels, Shapes};
    use crate::push::exact::choose;
    use crate::push::Push;
    use crate::scene::State;

    /// Pruning by bounds keeps exactly the pushes an exhaustive evaluation of every
    /// candidate ranks first: P, every P_j, and the runners-up (by model reduction).
    #[test]
    fn pruning_keeps_the_exhaustive_top_pushes() {
        for seed in 0..12 {
            let desc = generate(&GenParams { n: 30, regions: 2 + (seed as usize % 3), seed, ..GenParams::default() })
                .expect("scene");
            let scene = State::new(&desc).expect("valid");
            let cost = Cost::of(&scene).expect("feasible");
            let setup = Setup::new(&scene, &cost, 8);
            let cands = enumerate(&setup, scene.pusher(), false);
            let pruned =
                choose(&setup, &mut crate::push::exact::enumerate(&setup, scene.pusher(), false), true, 0.05, 6);
            let mut every = Eager::new(&setup, cands);
            let all = choose(&setup, &mut every, false, 0.05, 6);
            let cands = every.cands;
            let a: Vec<Real> = pruned.overall.iter().chain(&pruned.runners_up).map(|p| p.reduction).collect();
            // The twin: every candidate's best reduction, sorted, the first seven.
            let eps = crate::cost::progress_eps(cost.total);
            let mut b: Vec<Real> =
                cands.iter().map(|c| best_overall(&setup.evaluation(c, None)).1).filter(|&r| r > eps).collect();
            b.sort_by(|x, y| y.total_cmp(x));
            b.truncate(7);
            assert_eq!(a.len(), b.len(), "seed {seed}");
            for (x, y) in a.iter().zip(&b) {
                assert!((x - y).abs() <= 1e-9 * (1.0 + y.abs()), "seed {seed}: pruned {a:?} exhaustive {b:?}");
            }
            for (p, q) in pruned.per_region.iter().zip(&all.per_region) {
                let f = |p: &Option<Push>| p.as_ref().map_or(0.0, |p| p.focused_reduction);
                assert!((f(p) - f(q)).abs() <= 1e-9 * (1.0 + f(q).abs()), "seed {seed}: P_j {p:?} against {q:?}");
            }
        }
    }

    /// The twin: the lazy stream and the new choice give the eager planner's choice bit
    /// for bit (P, every P_j, the runners-up in order), over scattered and dense,
    /// unlabelled, labelled and mixed scenes, 1-4 regions, cubes and mixed shapes, with
    /// and without runners-up, and the eager candidates in the new choice give it too.
    #[test]
    fn the_lazy_choice_is_the_eager_one() {
        let mut cases = 0;
        // TX90 scenes too (mixed shapes, many of which tip): the arm's push map bounds each
        // line and each object's forward reach, where the annulus's are circles. (`gen`
        // puts every object inside that map, so no object here lacks a forward reach.)
        for seed in 0..4u64 {
            let shapes = if seed % 2 == 0 { Shapes::Mixed } else { Shapes::Cubes };
            let params = GenParams { n: 30, size: 0.03, shapes, regions: 2, seed, ..GenParams::default() };
            let scene = State::new(&crate::generate::generate_tx90(&params).expect("a scene")).expect("valid");
            let cost = Cost::of(&scene).expect("feasible");
            let setup = Setup::new(&scene, &cost, 16);
            let cands = enumerate(&setup, scene.pusher(), false);
            let eager = choose_eager(&setup, &cands, true, 0.05, 8);
            let lazy = choose(&setup, &mut crate::push::exact::enumerate(&setup, scene.pusher(), false), true, 0.05, 8);
            assert_eq!(format!("{eager:?}"), format!("{lazy:?}"), "TX90 seed {seed}");
            cases += usize::from(eager.overall.is_some());
        }
        for seed in 0..40u64 {
            let n = [12, 30, 60, 150][seed as usize % 4];
            let params = GenParams {
                n,
                regions: 1 + (seed as usize % 4),
                labels: [Labels::Unlabelled, Labels::Labelled, Labels::Mixed][seed as usize % 3],
                shapes: if seed % 5 < 2 { Shapes::Mixed } else { Shapes::Cubes },
                cluster: [0.0, 0.5, 1.0][(seed as usize / 3) % 3],
                seed,
                ..GenParams::default()
            };
            let Ok(desc) = generate(&params) else { continue };
            let scene = State::new(&desc).expect("valid");
            let cost = Cost::of(&scene).expect("feasible");
            if cost.total <= 0.0 {
                continue;
            }
            for (directions, alternatives) in [(16, 16), (8, 0), (5, 3)] {
                let setup = Setup::new(&scene, &cost, directions);
                let bar = scene.pusher();
                let cands = enumerate(&setup, bar, false);
                let eager = choose_eager(&setup, &cands, true, 0.05, alternatives);
                let lazy = choose(
                    &setup,
                    &mut crate::push::exact::enumerate(&setup, bar, seed % 2 == 0),
                    true,
                    0.05,
                    alternatives,
                );
                let mixed = choose(&setup, &mut Eager::new(&setup, cands), true, 0.05, alternatives);
                assert_eq!(format!("{eager:?}"), format!("{lazy:?}"), "seed {seed}, D = {directions}");
                assert_eq!(format!("{eager:?}"), format!("{mixed:?}"), "seed {seed}, D = {directions}");
                cases += usize::from(eager.overall.is_some());
            }
        }
        assert!(cases > 60, "only {cases} cases with a push");
    }
}
