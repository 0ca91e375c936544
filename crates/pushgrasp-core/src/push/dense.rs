//! Dense sampling of pushes under the same kinematic model: the `--push-search dense`
//! ablation, and the brute-force twin of the exact push planner in the tests.
//!
//! Bar position (alpha, beta) and push distance are sampled on a grid of the given step
//! over every direction; contact gaps come from parry's shape casting rather than the
//! exact planner's raycasts, so the two share only the model's definition.

use crate::math::{Isometry, Real, Vector};
use crate::push::model::{compression, compression_into, Term};
use crate::push::setup::{travel_limit, BarPlacement, PushChoice, Setup};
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

/// One sampled bar placement: its direction, position, longest travel, affected objects
/// (ascending) with their compression distances, and its objective's terms with each
/// term's region.
struct Sample<'s, 'a> {
    dir: usize,
    alpha: Real,
    beta: Real,
    max_travel: Real,
    affected: &'s [usize],
    dbar: &'s [Real],
    terms: &'s [(usize, Term<'a>)],
}

/// Visits every valid sampled bar placement, in order. Per bar position across d (a row)
/// the objects beside the bar and those in its strip are found once; each sample along d
/// then tests only those, and every buffer is reused, so a sample costs what its affected
/// objects cost, not N and no allocation. The samples are those of testing every object
/// at every sample (the twin `samples_by_every_object` in the tests).
fn sweep<'a>(setup: &Setup<'a>, step: Real, mut visit: impl FnMut(&Sample<'_, 'a>)) {
    let scene = setup.scene;
    let n = scene.objects().len();
    let bar = scene.pusher();
    let h = bar.thickness;
    let (mut beside, mut strip, mut affected) = (Vec::new(), Vec::new(), Vec::new());
    let (mut dbar, mut done) = (Vec::new(), Vec::new());
    let mut terms: Vec<(usize, Term)> = Vec::new();
    for (dir, frame) in setup.frames.iter().enumerate() {
        let sup = &frame.sup;
        let nlo = sup.iter().map(|s| s.nmin).fold(Real::INFINITY, Real::min) - bar.width;
        let nhi = sup.iter().map(|s| s.nmax).fold(Real::NEG_INFINITY, Real::max) + bar.width;
        let dlo = sup.iter().map(|s| s.dmin).fold(Real::INFINITY, Real::min) - h - step;
        let dhi = sup.iter().map(|s| s.dmax).fold(Real::NEG_INFINITY, Real::max);
        let mut gaps = std::collections::HashMap::new();
        // Each object's forward reach along d, computed once per direction.
        let mut ext: Vec<Option<Option<Real>>> = vec![None; n];
        for beta in samples(nlo, nhi, step) {
            beside.clear();
            beside.extend((0..n).filter(|&i| frame.beside(i, beta, bar)));
            strip.clear();
            strip.extend((0..n).filter(|&i| frame.in_strip(i, beta, bar)));
            if strip.is_empty() {
                continue;
            }
            for alpha in samples(dlo, dhi, step) {
                let start = frame.point(alpha, beta);
                // Only objects beside the bar can be under it.
                if !scene.reach().reach(&start) || beside.iter().any(|&i| frame.blocks(i, alpha, beta, bar)) {
                    continue;
                }
                affected.clear();
                affected.extend(strip.iter().copied().filter(|&i| sup[i].dmin >= alpha + h / 2.0));
                if affected.is_empty() {
                    continue;
                }
                let gap = |a: usize, b: usize| *gaps.entry((a, b)).or_insert_with(|| cast_gap(setup, a, b, &frame.d));
                compression_into(frame, &affected, alpha + h / 2.0, gap, &mut dbar, &mut done);
                let Some((_, line)) = scene.reach().range(&start, &frame.d) else { continue };
                let range = |i: usize| {
                    *ext[i].get_or_insert_with(|| scene.reach().range(&scene.pose(i).point(), &frame.d).map(|r| r.1))
                };
                let Some(max_travel) = travel_limit(scene, line, &affected, &dbar, range) else { continue };
                terms.clear();
                terms.extend(affected.iter().zip(&dbar).map(|(&i, &db)| {
                    let j = setup.cost.region[i];
                    let term = Term {
                        point: scene.pose(i).point(),
                        region: &scene.regions()[j].polygon,
                        dbar: db,
                        before: setup.cost.share(i),
                        focused: false,
                    };
                    (j, term)
                }));
                visit(&Sample { dir, alpha, beta, max_travel, affected: &affected, dbar: &dbar, terms: &terms });
            }
        }
    }
}

/// The best sampled push for P and every P_j: every distance sample of every placement
/// that [`sweep`] visits.
pub(crate) fn plan(setup: &Setup, step: Real) -> PushChoice {
    let t = setup.scene.regions().len();
    let eps = crate::cost::progress_eps(setup.cost.total);
    let mut overall: Option<(Real, BarPlacement, Real)> = None;
    let mut per: Vec<Option<(Real, BarPlacement, Real, Real)>> = (0..t).map(|_| None).collect();
    let mut after = Vec::new();
    sweep(setup, step, |c| {
        let d = setup.frames[c.dir].d;
        let f0: Real = c.terms.iter().map(|(_, x)| x.before).sum();
        let cand = || BarPlacement {
            dir: c.dir,
            alpha: c.alpha,
            beta: c.beta,
            max_travel: c.max_travel,
            affected: c.affected.to_vec(),
            dbar: c.dbar.to_vec(),
        };
        for s in samples(0.0, c.max_travel, step) {
            after.clear();
            after.extend(c.terms.iter().map(|(_, x)| x.after(&d, s)));
            let f = f0 - after.iter().sum::<Real>();
            if f > overall.as_ref().map_or(eps, |b| b.0) {
                overall = Some((f, cand(), s));
            }
            if f < -1e-12 * (1.0 + f0) {
                continue;
            }
            for (j, slot) in per.iter_mut().enumerate() {
                let g: Real =
                    c.terms.iter().zip(&after).filter(|((r, _), _)| *r == j).map(|((_, x), a)| x.before - a).sum();
                if g > slot.as_ref().map_or(eps, |b| b.0) {
                    *slot = Some((g, cand(), s, f));
                }
            }
        }
    });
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
    scene: &crate::scene::State,
    cost: &crate::cost::Cost,
    direction: Vector,
    start: crate::math::Point,
    distance: Real,
) -> (Vec<(usize, Real)>, Real) {
    let polygons: Vec<_> = (0..scene.objects().len()).map(|i| scene.placed(i)).collect();
    let frame = crate::push::model::Frame::new(&polygons, direction);
    let (alpha, beta) = (start.coords.dot(&frame.d), start.coords.dot(&frame.n));
    let affected = frame.affected(alpha, beta, scene.pusher());
    let setup = Setup { scene, cost, polygons, frames: Vec::new(), gain: Vec::new() };
    let dbar =
        compression(&frame, &affected, alpha + scene.pusher().thickness / 2.0, |a, b| cast_gap(&setup, a, b, &frame.d));
    let mut moved = Vec::new();
    let mut reduction = 0.0;
    for (&i, &db) in affected.iter().zip(&dbar) {
        let u = (distance - db).max(0.0);
        if u > 0.0 {
            moved.push((i, u));
        }
        let p = scene.pose(i).point() + direction * u;
        reduction += cost.share(i) - scene.regions()[cost.region[i]].polygon.distance(&p);
    }
    (moved, reduction)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::cost::Cost;
    use crate::generate::{generate, GenParams, Labels, Shapes};
    use crate::scene::State;

    /// A visited placement, bit for bit.
    type Key = (usize, u64, u64, u64, Vec<usize>, Vec<u64>);

    /// The placements of the sampler as first written: every object tested at every sample.
    fn samples_by_every_object(setup: &Setup, step: Real) -> Vec<Key> {
        let scene = setup.scene;
        let bar = scene.pusher();
        let mut out = Vec::new();
        for (dir, frame) in setup.frames.iter().enumerate() {
            let sup = &frame.sup;
            let nlo = sup.iter().map(|s| s.nmin).fold(Real::INFINITY, Real::min) - bar.width;
            let nhi = sup.iter().map(|s| s.nmax).fold(Real::NEG_INFINITY, Real::max) + bar.width;
            let dlo = sup.iter().map(|s| s.dmin).fold(Real::INFINITY, Real::min) - bar.thickness - step;
            let dhi = sup.iter().map(|s| s.dmax).fold(Real::NEG_INFINITY, Real::max);
            for beta in samples(nlo, nhi, step) {
                for alpha in samples(dlo, dhi, step) {
                    let start = frame.point(alpha, beta);
                    if !scene.reach().reach(&start) || (0..sup.len()).any(|i| frame.blocks(i, alpha, beta, bar)) {
                        continue;
                    }
                    let affected = frame.affected(alpha, beta, bar);
                    if affected.is_empty() {
                        continue;
                    }
                    let dbar = compression(frame, &affected, alpha + bar.thickness / 2.0, |a, b| {
                        cast_gap(setup, a, b, &frame.d)
                    });
                    let Some(max_travel) = setup.max_travel(dir, &start, &affected, &dbar) else { continue };
                    let bits = dbar.iter().map(|x| x.to_bits()).collect();
                    out.push((dir, alpha.to_bits(), beta.to_bits(), max_travel.to_bits(), affected, bits));
                }
            }
        }
        out
    }

    /// Twin: the row-cached sweep visits exactly the placements (positions, affected sets,
    /// compression distances, travels, bit for bit) of testing every object at every
    /// sample, on piles and scattered scenes, mixed shapes and labels.
    #[test]
    fn cached_rows_visit_every_placement() {
        for seed in 0..6u64 {
            let shapes = if seed % 2 == 0 { Shapes::Cubes } else { Shapes::Mixed };
            let labels = if seed % 3 == 0 { Labels::Labelled } else { Labels::Unlabelled };
            let cluster = [0.0, 0.5, 1.0][seed as usize % 3];
            let p = GenParams {
                n: 25,
                regions: 2 + seed as usize % 3,
                shapes,
                labels,
                cluster,
                seed,
                ..GenParams::default()
            };
            let scene = State::new(&generate(&p).unwrap()).unwrap();
            let cost = Cost::of(&scene).unwrap();
            let setup = Setup::new(&scene, &cost, 8);
            let mut visited = Vec::new();
            sweep(&setup, 0.02, |c| {
                let bits = c.dbar.iter().map(|x| x.to_bits()).collect();
                visited.push((
                    c.dir,
                    c.alpha.to_bits(),
                    c.beta.to_bits(),
                    c.max_travel.to_bits(),
                    c.affected.to_vec(),
                    bits,
                ));
            });
            let want = samples_by_every_object(&setup, 0.02);
            assert!(want.len() > 100, "seed {seed}: {} placements", want.len());
            assert_eq!(visited, want, "seed {seed}");
        }
    }
}
