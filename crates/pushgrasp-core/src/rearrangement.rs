//! Seeded tabletop-rearrangement instances like TRLB's (Gao et al., ICRA 2022), as labelled
//! scenes (issue 22): n equal discs at density D in a 1 x 1 m square, a start and a goal
//! arrangement drawn independently; object i is its own category, and its only region is
//! its goal disc's square of 1.15 r half-side clipped by the bisectors with the
//! neighbouring goals (1 um short of them: regions may not touch). Objects are regular
//! polygons `shrink` smaller in radius than the discs.

use crate::math::{Point, Real, Vector};
use crate::scene::{ObjectDesc, ReachDesc, RegionDesc, SceneDesc, ShapeDesc};
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use std::f64::consts::{PI, TAU};

/// What to generate.
#[derive(Clone, Debug)]
pub struct RearrangeParams {
    /// Number of discs.
    pub n: usize,
    /// Fraction of the square the discs cover, n pi r^2 (at most 0.7).
    pub density: Real,
    /// Seeds both arrangements.
    pub seed: u64,
    /// How much smaller the objects' radius is than the discs' (metres).
    pub shrink: Real,
    /// Vertices of each disc's polygon.
    pub sides: usize,
}

impl Default for RearrangeParams {
    fn default() -> Self {
        Self { n: 20, density: 0.3, seed: 1, shrink: 0.002, sides: 16 }
    }
}

/// One instance: the discs' radius and both arrangements' centres, and the scene.
#[derive(Clone, Debug)]
pub struct Rearrangement {
    /// The discs' radius (metres).
    pub radius: Real,
    /// Start centres (the objects' poses).
    pub start: Vec<Point>,
    /// Goal centres (inside their regions).
    pub goal: Vec<Point>,
    /// The labelled scene.
    pub scene: SceneDesc,
}

/// Half-side of a goal's square, in disc radii (the conversion).
const SQUARE: Real = 1.15;

/// Regions stop this far short of the bisectors (metres), so that none touch.
const REGION_GAP: Real = 1e-6;

/// `n` non-overlapping discs of radius `r` in the unit square: uniform points, then
/// pairwise separation sweeps (each overlapping pair pushed apart along its centre line,
/// clamped to the square) until none overlaps. Random sequential addition jams near 0.55,
/// which is below the densities asked for.
fn arrangement(n: usize, r: Real, rng: &mut ChaCha8Rng) -> Option<Vec<Point>> {
    let clamp = |p: Point| Point::new(p.x.clamp(r, 1.0 - r), p.y.clamp(r, 1.0 - r));
    let mut pts: Vec<Point> = (0..n).map(|_| clamp(Point::new(rng.gen::<Real>(), rng.gen::<Real>()))).collect();
    // A hair of separation beyond touching, so that rounding never reads as overlap.
    let want = 2.0 * r + 1e-7;
    for _ in 0..5_000 {
        let mut moved = false;
        for a in 0..n {
            for b in a + 1..n {
                let d = pts[b] - pts[a];
                let len = d.norm();
                if len >= want {
                    continue;
                }
                moved = true;
                let dir = if len > 1e-12 { d / len } else { Vector::new((a as Real).cos(), (a as Real).sin()) };
                let push = dir * ((want - len) * 0.5 + 1e-9);
                pts[a] = clamp(pts[a] - push);
                pts[b] = clamp(pts[b] + push);
            }
        }
        if !moved {
            return Some(pts);
        }
    }
    None
}

/// The polygon `poly` (CCW) cut to the half-plane `n . x <= c` (Sutherland-Hodgman).
fn clip(poly: &[Point], n: &Vector, c: Real) -> Vec<Point> {
    let mut out = Vec::new();
    for k in 0..poly.len() {
        let (p, q) = (poly[k], poly[(k + 1) % poly.len()]);
        let (fp, fq) = (n.dot(&p.coords) - c, n.dot(&q.coords) - c);
        if fp <= 0.0 {
            out.push(p);
        }
        if (fp < 0.0 && fq > 0.0) || (fp > 0.0 && fq < 0.0) {
            out.push(p + (q - p) * (fp / (fp - fq)));
        }
    }
    out
}

/// Goal `i`'s region: its square clipped by the bisectors with the goals near it.
fn region(goal: &[Point], i: usize, r: Real) -> Vec<Point> {
    let g = goal[i];
    let h = SQUARE * r;
    let mut poly = vec![
        Point::new(g.x - h, g.y - h),
        Point::new(g.x + h, g.y - h),
        Point::new(g.x + h, g.y + h),
        Point::new(g.x - h, g.y + h),
    ];
    for (k, o) in goal.iter().enumerate() {
        let d = o - g;
        if k == i || d.norm() >= 2.0 * h * std::f64::consts::SQRT_2 {
            continue;
        }
        let n = d / d.norm();
        poly = clip(&poly, &n, n.dot(&g.coords) + d.norm() / 2.0 - REGION_GAP);
    }
    poly
}

/// Rounds to the micrometre below the value's own rounding, so that the scene reads back
/// as written.
fn round9(x: Real) -> Real {
    (x * 1e9).round() / 1e9
}

/// A seeded instance, or `None` when the discs cannot be separated at that density.
pub fn rearrangement(p: &RearrangeParams) -> Option<Rearrangement> {
    if p.n == 0 || !(p.density > 0.0 && p.density <= 0.7) || p.sides < 3 {
        return None;
    }
    let r = (p.density / (p.n as Real * PI)).sqrt();
    let mut rng = ChaCha8Rng::seed_from_u64(p.seed);
    // A relaxation can jam (discs pressed into a wall): start it again from new points.
    let mut draw = || (0..20).find_map(|_| arrangement(p.n, r, &mut rng));
    let start = draw()?;
    let goal = draw()?;
    rearrangement_from_centres(start, goal, r, p.shrink, p.sides)
}

/// An instance from given arrangements of discs of `radius` in the 1 x 1 m square (metres),
/// converted as [`rearrangement`] converts its own: how TRLB's published instances are
/// planned on. `None` unless both hold the same number (at least one) of centres, the
/// objects keep a positive radius and `sides >= 3`; overlapping discs are the caller's to
/// avoid (the scene would refuse overlapping objects).
pub fn rearrangement_from_centres(
    start: Vec<Point>,
    goal: Vec<Point>,
    radius: Real,
    shrink: Real,
    sides: usize,
) -> Option<Rearrangement> {
    let n = start.len();
    if n == 0 || goal.len() != n || sides < 3 || radius - shrink <= 0.0 || radius.is_nan() || shrink.is_nan() {
        return None;
    }
    let r = radius;
    let size = r - shrink;
    let polygon: Vec<[Real; 2]> = (0..sides)
        .map(|k| {
            let a = TAU * k as Real / sides as Real;
            [round9(size * a.cos()), round9(size * a.sin())]
        })
        .collect();
    let objects = (0..n)
        .map(|i| ObjectDesc {
            id: format!("o{i}"),
            category: i as i64,
            shape: ShapeDesc::Polygon(polygon.clone()),
            pose: [round9(start[i].x), round9(start[i].y), 0.0],
            height: None,
        })
        .collect();
    let regions = (0..n)
        .map(|i| {
            let mut capacity = vec![0; n];
            capacity[i] = 1;
            RegionDesc {
                id: format!("g{i}"),
                polygon: region(&goal, i, r).iter().map(|q| [round9(q.x), round9(q.y)]).collect(),
                capacity,
            }
        })
        .collect();
    let scene = SceneDesc {
        categories: n as i64,
        objects,
        regions,
        base: [0.5, -0.3],
        reach: ReachDesc::Annulus([0.1, 1.5]),
        home: Some([0.5, 0.0]),
        pusher_width: 0.08,
        pusher_thickness: 0.02,
        friction: None,
    };
    Some(Rearrangement { radius: r, start, goal, scene })
}

/// TRLB's dependency graph of an instance: `succ[i]` holds every k != i whose start disc
/// overlaps i's goal disc (k must leave before i arrives), object discs `shrink` smaller.
pub fn disc_dependencies(inst: &Rearrangement, shrink: Real) -> Vec<Vec<usize>> {
    let reach = 2.0 * (inst.radius - shrink);
    (0..inst.goal.len())
        .map(|i| (0..inst.start.len()).filter(|&k| k != i && (inst.goal[i] - inst.start[k]).norm() < reach).collect())
        .collect()
}

/// Objects whose start centre is not in their region (the bound's n_misplaced).
pub fn misplaced(inst: &Rearrangement) -> usize {
    (0..inst.start.len())
        .filter(|&i| {
            let poly = region(&inst.goal, i, inst.radius);
            (0..poly.len()).any(|k| {
                let (a, b) = (poly[k], poly[(k + 1) % poly.len()]);
                crate::math::cross(&(b - a), &(inst.start[i] - a)) < 0.0
            })
        })
        .count()
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::scene::State;

    /// Every density of the benchmark gives a valid scene (regions disjoint, objects apart)
    /// whose goal discs lie in their regions.
    #[test]
    fn instances_are_valid_scenes() {
        for (n, d) in [(10, 0.2), (30, 0.4), (50, 0.6)] {
            let inst =
                rearrangement(&RearrangeParams { n, density: d, seed: 3, ..Default::default() }).expect("separable");
            let scene = State::new(&inst.scene).unwrap_or_else(|e| panic!("n = {n}, D = {d}: {e}"));
            for (i, g) in inst.goal.iter().enumerate() {
                assert!(scene.regions()[i].polygon.distance(g) == 0.0);
            }
        }
    }
}
