//! Seeded crowded scenes (issue 15): regions whose capacities fill them to a large share of
//! their area, and objects partly inside them at random angles, the rest scattered over the
//! reachable table. They are the case where grasp-only planning must make room (the free
//! space of a region is there but fragmented by objects lying askew); property tests and
//! the planner fuzzer draw from them.
//!
//! The layout (regions, robot, pusher) is [`generate`]'s at scale 1: the T regions of
//! 1.0 x 0.5 m. Capacities: with `Labels::Unlabelled` every region holds `round(fill *
//! area / object area)` (the mean object area); `Labels::Mixed` splits that 80/20 over two
//! categories (and each object is category 1 with probability 0.2). `n` may not exceed
//! what the capacities hold. A share `inside` of the objects get reference points drawn
//! uniformly in a random region, at a random angle (their bodies may stick out); the others
//! anywhere on the table in front of the base (y above the base), inside the reach annulus
//! by one bounding radius and with reference points outside every region (their bodies
//! may reach in). Objects keep [`pushgrasp_core::GAP`] from each other; a generator that
//! runs out of tries fails rather than overlap them.

use pushgrasp_core::{
    generate, make_shape, ConvexPolygon, GenError, GenParams, Isometry, Labels, ObjectDesc, Point, ReachDesc, Real,
    SceneDesc, Shapes, GAP,
};
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use std::f64::consts::PI;

/// Parameters of [`crowded`].
#[derive(Clone, Debug)]
pub struct CrowdedParams {
    /// The number of objects N.
    pub n: usize,
    /// T, 1 to 4 (the layout of [`generate`]).
    pub regions: usize,
    /// The share of a region's area its capacity covers (0 to 1; 0.5-0.7 is crowded).
    pub fill: Real,
    /// The share of the objects that start with their reference point inside a region.
    pub inside: Real,
    /// `Unlabelled` or `Mixed` (`Labelled` is refused: one slot per object is not crowding).
    pub labels: Labels,
    /// Object shapes.
    pub shapes: Shapes,
    /// Object size in metres (default 0.05).
    pub size: Real,
    /// The random generator's seed: the same seed, the same scene.
    pub seed: u64,
}

impl Default for CrowdedParams {
    fn default() -> Self {
        Self {
            n: 400,
            regions: 4,
            fill: 0.55,
            inside: 0.4,
            labels: Labels::Unlabelled,
            shapes: Shapes::Cubes,
            size: 0.05,
            seed: 0,
        }
    }
}

fn bad(param: &'static str, problem: impl Into<String>) -> GenError {
    GenError::BadParam { param, problem: problem.into() }
}

/// Tries per object before giving up.
const TRIES: usize = 20_000;

fn round6(v: Real) -> Real {
    let r = (v * 1e6).round() / 1e6;
    if r == 0.0 {
        0.0
    } else {
        r
    }
}

/// A seeded crowded scene; the same parameters always give the same scene.
pub fn crowded(p: &CrowdedParams) -> Result<SceneDesc, GenError> {
    if !(1..=4).contains(&p.regions) {
        return Err(bad("regions", format!("{} must be between 1 and 4", p.regions)));
    }
    if !(p.fill.is_finite() && p.fill > 0.0 && p.fill <= 1.0) {
        return Err(bad("fill", format!("{} must be in (0, 1]", p.fill)));
    }
    if !(p.inside.is_finite() && (0.0..=1.0).contains(&p.inside)) {
        return Err(bad("inside", format!("{} must be in [0, 1]", p.inside)));
    }
    if !(p.size.is_finite() && p.size > 0.0 && p.size <= 0.2) {
        return Err(bad("size", format!("{} must be in (0, 0.2] metres", p.size)));
    }
    if p.labels == Labels::Labelled {
        return Err(bad("labels", "crowded scenes are unlabelled or mixed"));
    }
    // The layout at scale 1: one small object never makes `generate` scale it.
    let mut desc = generate(&GenParams { n: 1, regions: p.regions, seed: p.seed, ..GenParams::default() })?;
    let mut rng = ChaCha8Rng::seed_from_u64(p.seed ^ 0x5eed_c0de);
    let shapes: Vec<_> = (0..p.n).map(|_| make_shape(p.shapes, p.size, &mut rng)).collect();
    let mean_area = shapes.iter().map(|s| s.1.area()).sum::<Real>() / p.n.max(1) as Real;
    let regions: Vec<ConvexPolygon> = desc
        .regions
        .iter()
        .map(|r| {
            let pts: Vec<Point> = r.polygon.iter().map(|q| Point::new(q[0], q[1])).collect();
            ConvexPolygon::new(&pts).expect("the generated layout is valid")
        })
        .collect();
    let cats: Vec<i64> =
        (0..p.n).map(|_| if p.labels == Labels::Mixed { i64::from(rng.gen_bool(0.2)) } else { 0 }).collect();
    let mut held = [0usize; 2];
    for (r, poly) in desc.regions.iter_mut().zip(&regions) {
        let total = (p.fill * poly.area() / mean_area).round() as i64;
        r.capacity = match p.labels {
            Labels::Mixed => {
                let one = (0.2 * total as Real).round() as i64;
                vec![total - one, one]
            }
            _ => vec![total],
        };
        for (k, &c) in r.capacity.iter().enumerate() {
            held[k] += c as usize;
        }
    }
    for (k, &h) in held.iter().enumerate() {
        let count = cats.iter().filter(|&&c| c == k as i64).count();
        if count > h {
            return Err(bad("n", format!("{count} objects of category {k} but the regions hold {h}")));
        }
    }
    desc.categories = if p.labels == Labels::Mixed { 2 } else { 1 };

    let ReachDesc::Annulus([r_min, r_max]) = desc.reach else {
        return Err(bad("reach", "crowded scenes are laid out for the annulus"));
    };
    let base = Point::new(desc.base[0], desc.base[1]);
    let mut placed: Vec<ConvexPolygon> = Vec::with_capacity(p.n);
    let (mut centres, mut radii): (Vec<Point>, Vec<Real>) = (Vec::new(), Vec::new());
    let mut objects = Vec::with_capacity(p.n);
    for (i, ((shape_desc, shape), category)) in shapes.into_iter().zip(cats).enumerate() {
        let radius = shape.bounding_radius();
        let inside = rng.gen_bool(p.inside);
        let mut tries = 0;
        let pose = loop {
            tries += 1;
            if tries > TRIES {
                return Err(GenError::NoFit { object: i, n: p.n, tries: TRIES });
            }
            let q = if inside {
                let poly = &regions[rng.gen_range(0..regions.len())];
                let (lo, hi) = poly.aabb();
                Point::new(rng.gen_range(lo.x..hi.x), rng.gen_range(lo.y..hi.y))
            } else {
                let r = rng.gen_range(r_min + radius..r_max - radius);
                let a = rng.gen_range(0.0..PI);
                base + nalgebra::Vector2::new(r * a.cos(), r * a.sin())
            };
            let (x, y, theta) = (round6(q.x), round6(q.y), round6(rng.gen_range(-PI..PI)));
            let q = Point::new(x, y);
            let dist = (q - base).norm();
            let in_region = regions.iter().any(|r| r.contains(&q, 0.0));
            if in_region != inside || dist < r_min + radius || dist > r_max - radius {
                continue;
            }
            let mine = shape.transformed(&Isometry::new(q.coords, theta));
            let near = |k: &usize| (centres[*k] - q).norm() < radii[*k] + radius + GAP;
            if (0..placed.len()).filter(near).any(|k| placed[k].closer_than(&mine, GAP)) {
                continue;
            }
            placed.push(mine);
            centres.push(q);
            radii.push(radius);
            break [x, y, theta];
        };
        objects.push(ObjectDesc { id: format!("o{i}"), category, shape: shape_desc, pose, height: None });
    }
    desc.objects = objects;
    Ok(desc)
}

#[cfg(test)]
mod tests {
    use super::*;
    use pushgrasp_core::State;

    /// Valid scenes, the same for the same parameters, with the capacities and the share
    /// of objects inside the regions that the parameters ask for.
    #[test]
    fn crowded_scenes_are_what_they_say() {
        for (seed, labels, shapes) in [
            (0, Labels::Unlabelled, Shapes::Cubes),
            (1, Labels::Mixed, Shapes::Cubes),
            (2, Labels::Mixed, Shapes::Mixed),
        ] {
            let p = CrowdedParams {
                n: 150,
                regions: 2,
                fill: 0.6,
                inside: 0.5,
                labels,
                shapes,
                seed,
                ..Default::default()
            };
            let desc = crowded(&p).unwrap();
            assert_eq!(desc, crowded(&p).unwrap());
            let scene = State::new(&desc).unwrap();
            let area = scene.objects().iter().map(|o| scene.shapes()[o.shape].area()).sum::<Real>() / 150.0;
            for r in scene.regions() {
                let held: usize = r.capacity.iter().sum();
                assert_eq!(held as Real, (0.6 * r.polygon.area() / area).round(), "seed {seed}");
            }
            let inside = scene
                .poses()
                .iter()
                .filter(|p| scene.regions().iter().any(|r| r.polygon.contains(&p.point(), 0.0)))
                .count();
            assert!((50..=100).contains(&inside), "{inside} of 150 inside");
        }
        let p = CrowdedParams { labels: Labels::Labelled, ..Default::default() };
        assert!(matches!(crowded(&p), Err(GenError::BadParam { param: "labels", .. })));
        let p = CrowdedParams { n: 500, ..Default::default() };
        assert!(matches!(crowded(&p), Err(GenError::BadParam { param: "n", .. })));
    }
}
