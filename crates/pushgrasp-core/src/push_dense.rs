//! Dense sampling of pushes under the same kinematic model: the `--push-search dense`
//! ablation, and the brute-force twin of the exact push planner in the tests.
//!
//! Bar position (alpha, beta) and push distance are sampled on a grid of the given step
//! over every direction; contact gaps come from parry's shape casting rather than the
//! exact planner's raycasts, so the two share only the model's definition.

use crate::math::{Isometry, Real, Vector};
use crate::push::{Candidate, PushChoice, Setup};
use crate::push_model::compression;
use crate::reach::Reachability;
use parry2d_f64::query::{cast_shapes, ShapeCastOptions};

/// How far polygon `a` translates along `d` before touching `b`, by shape casting.
fn cast_gap(setup: &Setup, a: usize, b: usize, d: &Vector) -> Real {
    let id = Isometry::identity();
    let opts = ShapeCastOptions { max_time_of_impact: 100.0, stop_at_penetration: true, ..ShapeCastOptions::default() };
    match cast_shapes(&id, d, setup.polygons[a].parry(), &id, &Vector::zeros(), setup.polygons[b].parry(), opts) {
        Ok(Some(hit)) => hit.time_of_impact,
        _ => Real::INFINITY,
    }
}

/// Samples `0, step, 2 step, ..` up to and including `end`.
fn samples(lo: Real, hi: Real, step: Real) -> impl Iterator<Item = Real> {
    let n = ((hi - lo) / step).floor().max(0.0) as usize;
    (0..=n).map(move |k| lo + k as Real * step).chain((hi > lo).then_some(hi))
}

pub(crate) fn plan(setup: &Setup, step: Real) -> PushChoice {
    let scene = setup.scene;
    let t = scene.regions.len();
    let bar = &scene.pusher;
    let eps = 1e-9 * setup.cost.total.max(1.0);
    let mut overall: Option<(Real, Candidate, Real)> = None;
    let mut per: Vec<Option<(Real, Candidate, Real, Real)>> = (0..t).map(|_| None).collect();
    for (dir, frame) in setup.frames.iter().enumerate() {
        let sup = &frame.sup;
        let nlo = sup.iter().map(|s| s.nmin).fold(Real::INFINITY, Real::min) - bar.width;
        let nhi = sup.iter().map(|s| s.nmax).fold(Real::NEG_INFINITY, Real::max) + bar.width;
        let dlo = sup.iter().map(|s| s.dmin).fold(Real::INFINITY, Real::min) - bar.thickness - step;
        let dhi = sup.iter().map(|s| s.dmax).fold(Real::NEG_INFINITY, Real::max);
        let mut gaps = std::collections::HashMap::new();
        for beta in samples(nlo, nhi, step) {
            for alpha in samples(dlo, dhi, step) {
                let start = frame.point(alpha, beta);
                if !scene.reach.reach(&start) || (0..sup.len()).any(|i| frame.blocks(i, alpha, beta, bar)) {
                    continue;
                }
                let affected = frame.affected(alpha, beta, bar);
                if affected.is_empty() {
                    continue;
                }
                let dbar = compression(frame, &affected, alpha + bar.thickness / 2.0, |a, b| {
                    *gaps.entry((a, b)).or_insert_with(|| cast_gap(setup, a, b, &frame.d))
                });
                let Some(max_travel) = setup.max_travel(dir, &start, &affected, &dbar) else {
                    continue;
                };
                let cand = Candidate { dir, alpha, beta, max_travel, affected, dbar };
                let ev = setup.evaluation(&cand, None);
                let terms: Vec<(usize, &crate::push_model::Term)> =
                    cand.affected.iter().map(|&i| setup.cost.region[i]).zip(&ev.terms).collect();
                let f0: Real = ev.terms.iter().map(|x| x.before).sum();
                for s in samples(0.0, max_travel, step) {
                    let after: Vec<Real> = terms.iter().map(|(_, x)| x.after(&frame.d, s)).collect();
                    let f = f0 - after.iter().sum::<Real>();
                    if f > overall.as_ref().map_or(eps, |b| b.0) {
                        overall = Some((
                            f,
                            Candidate { affected: cand.affected.clone(), dbar: cand.dbar.clone(), ..cand },
                            s,
                        ));
                    }
                    if f < -1e-12 * (1.0 + f0) {
                        continue;
                    }
                    for (j, slot) in per.iter_mut().enumerate() {
                        let g: Real = terms
                            .iter()
                            .zip(&after)
                            .filter(|((r, _), _)| *r == j)
                            .map(|((_, x), a)| x.before - a)
                            .sum();
                        if g > slot.as_ref().map_or(eps, |b| b.0) {
                            *slot = Some((
                                g,
                                Candidate { affected: cand.affected.clone(), dbar: cand.dbar.clone(), ..cand },
                                s,
                                f,
                            ));
                        }
                    }
                }
            }
        }
    }
    PushChoice {
        overall: overall.map(|(red, c, s)| setup.push(&c, s, red, red)),
        per_region: per.into_iter().map(|p| p.map(|(red, c, s, total)| setup.push(&c, s, total, red))).collect(),
        runners_up: Vec::new(),
    }
}

/// The model's prediction of one push, computed independently of the exact planner
/// (shape-cast gaps): the objects it moves with their displacement along `direction`,
/// and the reduction of J with the assignment fixed.
pub fn predict(
    scene: &crate::scene::Scene,
    cost: &crate::cost::Cost,
    direction: Vector,
    start: crate::math::Point,
    distance: Real,
) -> (Vec<(usize, Real)>, Real) {
    let polygons: Vec<_> = (0..scene.objects.len()).map(|i| scene.placed(i)).collect();
    let frame = crate::push_model::Frame::new(&polygons, direction);
    let (alpha, beta) = (start.coords.dot(&frame.d), start.coords.dot(&frame.n));
    let affected = frame.affected(alpha, beta, &scene.pusher);
    let setup = Setup { scene, cost, polygons, frames: Vec::new(), gain: Vec::new() };
    let dbar =
        compression(&frame, &affected, alpha + scene.pusher.thickness / 2.0, |a, b| cast_gap(&setup, a, b, &frame.d));
    let mut moved = Vec::new();
    let mut reduction = 0.0;
    for (&i, &db) in affected.iter().zip(&dbar) {
        let u = (distance - db).max(0.0);
        if u > 0.0 {
            moved.push((i, u));
        }
        let p = scene.objects[i].pose.point() + direction * u;
        reduction += cost.share(i) - scene.regions[cost.region[i]].polygon.distance(&p);
    }
    (moved, reduction)
}
