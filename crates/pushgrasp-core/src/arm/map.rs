//! The reachability map (paper §3.1; notes 16-17): inverse kinematics precomputed on a
//! uniform planar grid at one tool height, globally resolved, and interpolated.
//!
//! Global redundancy resolution (Hauser, "Continuous pseudoinversion of a multivariate
//! function: application to global redundancy resolution", WAFR 2016/2018), read as note 17
//! says: one joint vector per sample such that every pair of neighbouring samples in the
//! resolved set is joint-continuous. The set is grown from a start sample by continuation:
//! a neighbour's IK is seeded with the solution next to it and kept only if it is within
//! [`CONTINUITY`] of every resolved neighbour, so the set is connected by construction; a
//! few IK branches at the start are grown and the largest set is kept. Samples outside
//! it that some other branch reaches count as reachable (grasps may change branch in the
//! air) but not as resolved (pushes may not).
//!
//! A point is reachable (resolved) when the four samples of its grid cell are, and its
//! joints are the bilinear interpolation of theirs, refined by IK.

use crate::arm::ik::{Arm, Target};
use crate::math::{Point, Point3r, Real, Vector};
use rayon::prelude::*;
use std::collections::VecDeque;

/// Neighbouring samples of the resolved set differ by at most this in every joint (rad).
/// A branch flip moves some joint by about pi; a 2 cm step of the tip moves the TX90's and
/// the UR5's joints by at most ~0.2 rad away from singularities (measured by the map's test).
pub const CONTINUITY: Real = 0.6;

const UNREACHABLE: u8 = 0;
const REACHABLE: u8 = 1;
const RESOLVED: u8 = 2;

/// The map at one tool height.
#[derive(Clone)]
pub struct Layer {
    /// The tool tip's height above the table.
    pub z: Real,
    /// Sample (0, 0) on the table.
    origin: Point,
    /// The grid spacing.
    h: Real,
    nx: usize,
    ny: usize,
    dof: usize,
    /// Joint vectors, `dof` per sample (meaningful where `state` is not `UNREACHABLE`).
    q: Vec<Real>,
    state: Vec<u8>,
    /// Per cell (`(nx - 1) x (ny - 1)`): the least state of its four samples.
    cell: Vec<u8>,
    /// How many IK branches were grown from the start sample.
    branches: usize,
}

impl std::fmt::Debug for Layer {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        let count = |s: u8| self.state.iter().filter(|&&x| x >= s).count();
        f.debug_struct("Layer")
            .field("z", &self.z)
            .field("spacing", &self.h)
            .field("samples", &(self.nx * self.ny))
            .field("reachable", &count(REACHABLE))
            .field("resolved", &count(RESOLVED))
            .field("branches grown", &self.branches)
            .finish()
    }
}

/// How a layer is built.
#[derive(Clone, Copy, Debug)]
pub struct MapOptions {
    /// Grid spacing (m).
    pub spacing: Real,
    /// How many IK branches at the start sample are grown (the largest set is kept).
    pub branches: usize,
}

impl Default for MapOptions {
    fn default() -> Self {
        MapOptions { spacing: 0.02, branches: 4 }
    }
}

/// Iterations of a continuation solve (seeded from a neighbour 2 cm away).
const NEAR_ITERATIONS: usize = 40;

impl Layer {
    /// IK at every sample of a grid over the arm's horizontal extent at height `z`,
    /// resolved from the reachable sample nearest to `start`.
    pub fn build(arm: &Arm, z: Real, start: Point, opts: &MapOptions) -> Layer {
        let h = opts.spacing;
        let s = arm.shoulder();
        let r = arm.chain.extent() + arm.tool.abs() + h;
        let n = (2.0 * r / h).ceil() as usize + 1;
        let origin = Point::new(s.x - r, s.y - r);
        let dof = arm.dof();
        let mut layer = Layer {
            z,
            origin,
            h,
            nx: n,
            ny: n,
            dof,
            q: vec![0.0; n * n * dof],
            state: vec![UNREACHABLE; n * n],
            cell: Vec::new(),
            branches: 0,
        };
        // Candidate samples: those within the extent of the first joint's axis.
        let candidate: Vec<bool> = (0..n * n).map(|k| (layer.sample(k) - Point::new(s.x, s.y)).norm() <= r).collect();
        let seeds = arm.seeds(24);
        // The start: the candidate nearest `start` that some seed reaches, searched outwards.
        let mut order: Vec<usize> = (0..n * n).filter(|&k| candidate[k]).collect();
        order.sort_by(|&a, &b| {
            (layer.sample(a) - start)
                .norm_squared()
                .total_cmp(&(layer.sample(b) - start).norm_squared())
                .then(a.cmp(&b))
        });
        let mut best: Option<(Vec<Real>, Vec<u8>)> = None;
        'starts: for &k in order.iter().take(64) {
            let t = layer.target(k);
            let mut branches: Vec<Vec<Real>> = Vec::new();
            for seed in &seeds {
                if branches.len() >= opts.branches {
                    break;
                }
                if let Some(q) = arm.solve(&t, seed, 200) {
                    if branches.iter().all(|b| !continuous(b, &q)) {
                        branches.push(q);
                    }
                }
            }
            // The branches grow side by side; the first largest is kept, as one by one.
            let grown: Vec<(Vec<Real>, Vec<u8>)> =
                branches.par_iter().map(|q0| layer.grow(arm, k, q0, &candidate)).collect();
            layer.branches = grown.len();
            for (q, state) in grown {
                let size = state.iter().filter(|&&x| x == RESOLVED).count();
                if best.as_ref().is_none_or(|(_, b)| b.iter().filter(|&&x| x == RESOLVED).count() < size) {
                    best = Some((q, state));
                }
            }
            if best.is_some() {
                break 'starts;
            }
        }
        if let Some((q, state)) = best {
            layer.q = q;
            layer.state = state;
        }
        layer.reach_the_rest(arm, &candidate, &seeds);
        layer.cells();
        layer
    }

    /// The resolved set grown by continuation from sample `k0` at `q0`.
    fn grow(&self, arm: &Arm, k0: usize, q0: &[Real], candidate: &[bool]) -> (Vec<Real>, Vec<u8>) {
        let dof = self.dof;
        let mut q = vec![0.0; self.q.len()];
        let mut state = vec![UNREACHABLE; self.state.len()];
        q[k0 * dof..(k0 + 1) * dof].copy_from_slice(q0);
        state[k0] = RESOLVED;
        let mut queue = VecDeque::from([k0]);
        while let Some(k) = queue.pop_front() {
            for m in self.neighbours(k) {
                if state[m] == RESOLVED || !candidate[m] {
                    continue;
                }
                let seed = q[k * dof..(k + 1) * dof].to_vec();
                let Some(sol) = arm.solve(&self.target(m), &seed, NEAR_ITERATIONS) else { continue };
                let fits = self
                    .neighbours(m)
                    .into_iter()
                    .filter(|&o| state[o] == RESOLVED)
                    .all(|o| continuous(&q[o * dof..(o + 1) * dof], &sol));
                if fits {
                    q[m * dof..(m + 1) * dof].copy_from_slice(&sol);
                    state[m] = RESOLVED;
                    queue.push_back(m);
                }
            }
        }
        (q, state)
    }

    /// Samples outside the resolved set that another branch reaches: seeded from their
    /// neighbours' solutions and then from spread seeds.
    fn reach_the_rest(&mut self, arm: &Arm, candidate: &[bool], seeds: &[Vec<Real>]) {
        let dof = self.dof;
        // Only samples next to a reachable one: the reachable set of a table height is
        // connected in practice, and far-out samples are where IK would fail slowly.
        let mut queue: VecDeque<usize> = (0..self.state.len()).filter(|&k| self.state[k] != UNREACHABLE).collect();
        let mut tried = vec![false; self.state.len()];
        while let Some(k) = queue.pop_front() {
            for m in self.neighbours(k) {
                if self.state[m] != UNREACHABLE || tried[m] || !candidate[m] {
                    continue;
                }
                tried[m] = true;
                let t = self.target(m);
                let near = self.q[k * dof..(k + 1) * dof].to_vec();
                let sol = arm
                    .solve(&t, &near, NEAR_ITERATIONS)
                    .or_else(|| seeds.iter().take(8).find_map(|s| arm.solve(&t, s, 60)));
                if let Some(sol) = sol {
                    self.q[m * dof..(m + 1) * dof].copy_from_slice(&sol);
                    self.state[m] = REACHABLE;
                    queue.push_back(m);
                }
            }
        }
    }

    fn cells(&mut self) {
        let (nx, ny) = (self.nx, self.ny);
        self.cell = vec![UNREACHABLE; (nx - 1) * (ny - 1)];
        for b in 0..ny - 1 {
            for a in 0..nx - 1 {
                let k = b * nx + a;
                self.cell[b * (nx - 1) + a] =
                    self.state[k].min(self.state[k + 1]).min(self.state[k + nx]).min(self.state[k + nx + 1]);
            }
        }
    }

    fn sample(&self, k: usize) -> Point {
        let (a, b) = (k % self.nx, k / self.nx);
        Point::new(self.origin.x + a as Real * self.h, self.origin.y + b as Real * self.h)
    }

    fn target(&self, k: usize) -> Target {
        let p = self.sample(k);
        Target { point: Point3r::new(p.x, p.y, self.z), yaw: None }
    }

    fn neighbours(&self, k: usize) -> Vec<usize> {
        let (a, b) = (k % self.nx, k / self.nx);
        let mut v = Vec::with_capacity(4);
        if a > 0 {
            v.push(k - 1);
        }
        if a + 1 < self.nx {
            v.push(k + 1);
        }
        if b > 0 {
            v.push(k - self.nx);
        }
        if b + 1 < self.ny {
            v.push(k + self.nx);
        }
        v
    }

    /// The cell containing `x` and the fractions within it, if inside the grid.
    fn locate(&self, x: &Point) -> Option<(usize, Real, Real)> {
        let (u, v) = ((x.x - self.origin.x) / self.h, (x.y - self.origin.y) / self.h);
        if !(u >= 0.0 && v >= 0.0 && u < (self.nx - 1) as Real && v < (self.ny - 1) as Real) {
            return None;
        }
        let (a, b) = (u as usize, v as usize);
        Some((b * (self.nx - 1) + a, u - a as Real, v - b as Real))
    }

    /// Whether some IK branch reaches `x` (its cell's four samples are reachable).
    pub fn reach(&self, x: &Point) -> bool {
        self.locate(x).is_some_and(|(c, _, _)| self.cell[c] >= REACHABLE)
    }

    /// Whether `x` is in the resolved set (its cell's four samples are resolved).
    pub fn resolved(&self, x: &Point) -> bool {
        self.locate(x).is_some_and(|(c, _, _)| self.cell[c] == RESOLVED)
    }

    /// The bilinear interpolation of the resolved joints at `x`, if resolved.
    pub fn interpolate(&self, x: &Point) -> Option<Vec<Real>> {
        let (c, fu, fv) = self.locate(x)?;
        if self.cell[c] != RESOLVED {
            return None;
        }
        let (a, b) = (c % (self.nx - 1), c / (self.nx - 1));
        let k = b * self.nx + a;
        let dof = self.dof;
        let at = |k: usize| &self.q[k * dof..(k + 1) * dof];
        let w = [
            (k, (1.0 - fu) * (1.0 - fv)),
            (k + 1, fu * (1.0 - fv)),
            (k + self.nx, (1.0 - fu) * fv),
            (k + self.nx + 1, fu * fv),
        ];
        Some((0..dof).map(|j| w.iter().map(|&(k, wt)| at(k)[j] * wt).sum()).collect())
    }

    /// A solution at `x` seeded from its cell's samples (any branch), for grasps.
    pub(crate) fn nearby(&self, x: &Point) -> Vec<Vec<Real>> {
        let Some((c, _, _)) = self.locate(x) else { return Vec::new() };
        let (a, b) = (c % (self.nx - 1), c / (self.nx - 1));
        let k = b * self.nx + a;
        [k, k + 1, k + self.nx, k + self.nx + 1]
            .into_iter()
            .filter(|&k| self.state[k] != UNREACHABLE)
            .map(|k| self.q[k * self.dof..(k + 1) * self.dof].to_vec())
            .collect()
    }

    /// The parameter intervals of `x + s d` inside resolved cells, ascending and disjoint
    /// (a walk through the grid's cells, Amanatides and Woo 1987).
    pub(crate) fn resolved_intervals(&self, x: &Point, d: &Vector) -> Vec<(Real, Real)> {
        let lo = self.origin;
        let hi = Point::new(lo.x + (self.nx - 1) as Real * self.h, lo.y + (self.ny - 1) as Real * self.h);
        // Clip the line to the grid's box.
        let (mut s0, mut s1) = (Real::NEG_INFINITY, Real::INFINITY);
        for (p, dd, a, b) in [(x.x, d.x, lo.x, hi.x), (x.y, d.y, lo.y, hi.y)] {
            if dd.abs() < 1e-15 {
                if p < a || p >= b {
                    return Vec::new();
                }
            } else {
                let (t0, t1) = ((a - p) / dd, (b - p) / dd);
                s0 = s0.max(t0.min(t1));
                s1 = s1.min(t0.max(t1));
            }
        }
        if s1 <= s0 {
            return Vec::new();
        }
        let mut out: Vec<(Real, Real)> = Vec::new();
        let mut s = s0;
        let (ncx, ncy) = (self.nx - 1, self.ny - 1);
        // Cell of the entry point, nudged inside.
        let entry = x + d * (s0 + 1e-12 * (1.0 + s0.abs()));
        let mut a = (((entry.x - lo.x) / self.h).floor().max(0.0) as usize).min(ncx - 1);
        let mut b = (((entry.y - lo.y) / self.h).floor().max(0.0) as usize).min(ncy - 1);
        let next = |i: usize, p: Real, dd: Real, o: Real| -> Real {
            if dd > 1e-15 {
                (o + (i + 1) as Real * self.h - p) / dd
            } else if dd < -1e-15 {
                (o + i as Real * self.h - p) / dd
            } else {
                Real::INFINITY
            }
        };
        while s < s1 {
            let tx = next(a, x.x, d.x, lo.x);
            let ty = next(b, x.y, d.y, lo.y);
            let e = tx.min(ty).min(s1);
            if self.cell[b * ncx + a] == RESOLVED && e > s {
                match out.last_mut() {
                    Some(last) if (last.1 - s).abs() <= 1e-12 => last.1 = e,
                    _ => out.push((s, e)),
                }
            }
            s = e;
            if s >= s1 {
                break;
            }
            let moved = if tx <= ty { step(&mut a, d.x > 0.0, ncx) } else { step(&mut b, d.y > 0.0, ncy) };
            if !moved {
                break;
            }
        }
        out
    }

    /// The grid's box on the table.
    pub fn bounds(&self) -> (Point, Point) {
        let hi =
            Point::new(self.origin.x + (self.nx - 1) as Real * self.h, self.origin.y + (self.ny - 1) as Real * self.h);
        (self.origin, hi)
    }

    /// The reachable (or resolved) cells, for drawing: (lower corner, spacing, resolved).
    pub fn cells_reached(&self) -> impl Iterator<Item = (Point, Real, bool)> + '_ {
        let ncx = self.nx - 1;
        self.cell.iter().enumerate().filter(|(_, &c)| c >= REACHABLE).map(move |(k, &c)| {
            let (a, b) = (k % ncx, k / ncx);
            (Point::new(self.origin.x + a as Real * self.h, self.origin.y + b as Real * self.h), self.h, c == RESOLVED)
        })
    }

    /// Every pair of neighbouring resolved samples, for tests: (joints, joints).
    pub fn resolved_pairs(&self) -> Vec<(&[Real], &[Real])> {
        let dof = self.dof;
        let mut out = Vec::new();
        for k in 0..self.state.len() {
            if self.state[k] != RESOLVED {
                continue;
            }
            for m in self.neighbours(k) {
                if m > k && self.state[m] == RESOLVED {
                    out.push((&self.q[k * dof..(k + 1) * dof], &self.q[m * dof..(m + 1) * dof]));
                }
            }
        }
        out
    }
}

/// Moves cell index `i` one cell up (or down) within `0..n`; false at the grid's edge.
fn step(i: &mut usize, up: bool, n: usize) -> bool {
    match up {
        true if *i + 1 < n => *i += 1,
        false if *i > 0 => *i -= 1,
        _ => return false,
    }
    true
}

/// Whether two joint vectors are neighbours of one branch.
fn continuous(a: &[Real], b: &[Real]) -> bool {
    a.iter().zip(b).all(|(x, y)| (x - y).abs() <= CONTINUITY)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::arm::chain::Chain;
    use rand::{Rng, SeedableRng};

    fn tx90() -> Arm {
        Arm::new(Chain::tx90(), [0.0, -0.1], 0.0, 0.0, 0.15)
    }

    /// Every pair of neighbouring resolved samples is joint-continuous, and the resolved
    /// set covers the TX90's working annulus in front of it.
    #[test]
    fn resolved_neighbours_are_continuous() {
        let arm = tx90();
        let layer = Layer::build(&arm, 0.02, Point::new(0.0, 0.4), &MapOptions::default());
        let pairs = layer.resolved_pairs();
        assert!(pairs.len() > 1000, "{layer:?}");
        let worst = pairs
            .iter()
            .map(|(a, b)| a.iter().zip(*b).map(|(x, y)| (x - y).abs()).fold(0.0, Real::max))
            .fold(0.0, Real::max);
        assert!(worst <= CONTINUITY, "worst step {worst}");
        for p in [[0.0, 0.4], [0.3, 0.3], [-0.3, 0.3], [0.5, -0.1], [-0.5, -0.1]] {
            assert!(layer.resolved(&Point::new(p[0], p[1])), "{p:?} not resolved: {layer:?}");
        }
        assert!(!layer.reach(&Point::new(1.2, -0.1)));
        println!("{layer:?}, worst neighbour step {worst:.3} rad");
    }

    /// Branches grown side by side give the map grown one after the other, bit for bit.
    #[test]
    fn a_map_built_on_threads_is_the_one_built_in_order() {
        let arm = tx90();
        let build = |threads: usize| {
            let pool = rayon::ThreadPoolBuilder::new().num_threads(threads).build().expect("pool");
            pool.install(|| Layer::build(&arm, 0.03, Point::new(0.1, 0.45), &MapOptions::default()))
        };
        let (serial, parallel) = (build(1), build(4));
        assert!(serial.branches >= 2, "one branch grown: nothing to order ({serial:?})");
        assert_eq!(serial.state, parallel.state);
        assert!(serial.state.iter().filter(|&&x| x == RESOLVED).count() > 1000);
        let bits = |l: &Layer| l.q.iter().map(|v| v.to_bits()).collect::<Vec<u64>>();
        assert_eq!(bits(&serial), bits(&parallel));
    }

    /// Interpolated joints put the tip within a few mm of the target, before refinement.
    #[test]
    fn interpolation_error_is_small() {
        let arm = tx90();
        let layer = Layer::build(&arm, 0.05, Point::new(0.0, 0.4), &MapOptions::default());
        let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(3);
        let mut errs = Vec::new();
        for _ in 0..500 {
            let p = Point::new(rng.gen_range(-0.9..0.9), rng.gen_range(-1.0..0.8));
            if let Some(q) = layer.interpolate(&p) {
                let tip = arm.tip(&q);
                errs.push(((tip.point.coords - Point3r::new(p.x, p.y, 0.05).coords).norm(), tip.tilt()));
            }
        }
        assert!(errs.len() > 200);
        errs.sort_by(|a, b| a.0.total_cmp(&b.0));
        let (med, max) = (errs[errs.len() / 2].0, errs.last().unwrap().0);
        let tilt = errs.iter().map(|e| e.1).fold(0.0, Real::max);
        println!("interpolation error: median {:.2} mm, max {:.2} mm, tilt max {tilt:.4} rad", med * 1e3, max * 1e3);
        assert!(max < 0.01, "max {max}");
    }

    /// `resolved_intervals` against dense stepping along the line (a twin).
    #[test]
    fn intervals_match_dense_stepping() {
        let arm = tx90();
        let layer = Layer::build(&arm, 0.02, Point::new(0.0, 0.4), &MapOptions::default());
        let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(5);
        for _ in 0..200 {
            let x = Point::new(rng.gen_range(-1.0..1.0), rng.gen_range(-1.1..0.9));
            let a: Real = rng.gen_range(-3.2..3.2);
            let d = Vector::new(a.cos(), a.sin());
            let iv = layer.resolved_intervals(&x, &d);
            for w in iv.windows(2) {
                assert!(w[0].1 < w[1].0, "{iv:?}");
            }
            for k in 0..4000 {
                let s = -2.2 + 4.4 * (k as Real + 0.5) / 4000.0;
                let p = x + d * s;
                let inside = iv.iter().any(|&(a, b)| s >= a && s <= b);
                let near_edge = iv.iter().any(|&(a, b)| (s - a).abs() < 1e-9 || (s - b).abs() < 1e-9);
                assert!(inside == layer.resolved(&p) || near_edge, "s {s} at {p:?}: {iv:?}");
            }
        }
    }
}
