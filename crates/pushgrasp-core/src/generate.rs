//! Seeded scenes like the paper's experiments (§7): N objects clustered on a table in front
//! of T target regions of 100 x 50 cm, for unlabelled, labelled and mixed sorting.
//!
//! # Layout
//!
//! Metres, the table seen from above, x to the right and y away from the robot. The robot
//! base is at (0, -0.1) with reach annulus [0.2, 2.0] about it, the end effector starts at
//! home (0, 0.5), and the pusher bar is 0.08 m wide and 0.02 m thick. The target regions are
//! 1.0 x 0.5 m rectangles: with T = 1 one region [-0.5, 0.5] x [1.15, 1.65] on the far side
//! of the table; with T = 2 the two far regions [-1.05, -0.05] x [1.15, 1.65] (`r0`) and
//! [0.05, 1.05] x [1.15, 1.65] (`r1`); T = 3 adds `r2` = [-1.25, -0.75] x [0.05, 1.05] on
//! the left, and T = 4 adds its mirror `r3` = [0.75, 1.25] x [0.05, 1.05] on the right. The
//! objects start in the work area [-0.7, 0.7] x [0.3, 1.05] in front of the regions (their
//! whole bodies inside it, so no object starts in a region). `cluster` = 0 scatters them
//! uniformly over the whole work area; `cluster` = 1 packs them into a tight patch around
//! a seeded centre, with the work area's aspect ratio and just big enough to hold the
//! objects at 45% of its area, grown in 4% steps while random placement cannot fit them
//! (in practice they end up covering 35-45% of it); values in between interpolate the
//! patch's sides linearly. Poses are rejection-sampled (uniform positions in the patch,
//! uniform angles), keeping at least 5 mm between any two objects; a generator that runs
//! out of tries fails rather than overlap objects. When N is large the whole layout
//! (regions, work area, home and the reach radii) is scaled up uniformly about the base by
//! sqrt(needed / available), so that each region's share of the objects (the sum of its
//! capacities, at most N) covers at most 35% of the region's area and all the objects cover
//! at most 25% of the work area. The coordinates above are the unscaled layout, used
//! whenever it suffices: up to 70 five-centimetre cubes with T = 1 and 105 with T >= 2.
//!
//! # Arm layout
//!
//! [`generate_tx90`] lays the same experiments out for the built-in TX90 at the same base,
//! whose tool reaches the table from about 0.25 to 0.88 m from it: home (0, 0.35), work area
//! [-0.42, 0.42] x [0.14, 0.41], regions [-0.3, 0.3] x [0.45, 0.68] (T = 1), or
//! [-0.42, -0.04] x [0.45, 0.65] and its mirror (T = 2), plus [-0.78, -0.55] x [-0.15, 0.25]
//! and its mirror (T = 3, 4). The paper's 1.0 x 0.5 m regions do not fit an arm of this
//! class, so they shrink to these, and the loads rise to 55% of a region and 45% of the
//! work area (from 35% and 25%); the layout never scales (the arm's reach does not), so
//! larger N is an error: with 5 cm cubes the work area holds about 30 objects (32 for
//! T >= 2).
//!
//! [`generate_arm`] does the same for any other arm (a chain read from a URDF) from its
//! reachability maps, not from numbers written here (`fit_layout`): the TX90's layout for
//! the T asked, scaled about the base and shifted along y to the largest scale at which the
//! work area lies in the push height's resolved set (and the grasp height's reachable set),
//! every region in the grasp height's reachable set, and home is reachable at `transit_z`.
//! Only T's regions must fit, so fewer regions may allow a larger layout. The loads are the
//! TX90's, and again the layout never scales with N.
//!
//! Labels: `Unlabelled` has C = 1 and capacity ceil(N / T) in every region; `Labelled` has
//! C = N, object `oi` in category i with capacity 1 in one seeded region (the regions get
//! N / T objects each, give or take one) and 0 elsewhere; `Mixed` has C = 2, each object in
//! category 0 with probability 0.8, and per region capacities ceil(0.8 N / T) and
//! ceil(0.2 N / T), raised when needed so the regions always hold every category's count.
//! Shapes: `Cubes` are `size` x `size` boxes; `Mixed` draws per object a box (aspect 0.6 to
//! 1, long side `size`), a triangle, a pentagon or a hexagon (regular or slightly irregular,
//! about `size` across, the reference point at the centroid). Ids are `o0`.. and `r0`...

use crate::arm::{Arm, ArmReach, Heights, MapOptions};
use crate::math::{Isometry, Point, Real, Vector};
use crate::polygon::ConvexPolygon;
use crate::scene::{ArmDesc, ArmModel, ObjectDesc, ReachDesc, RegionDesc, SceneDesc, ShapeDesc, DEFAULT_TOOL};
use rand::seq::SliceRandom;
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use std::f64::consts::{PI, TAU};

/// How objects are labelled (paper §7).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Labels {
    /// C = 1, capacity N/T per region (rounded up).
    Unlabelled,
    /// C = N: each object its own category, capacity 1 in one region.
    Labelled,
    /// C = 2, capacities 0.8 N/T and 0.2 N/T per region (rounded up).
    Mixed,
}

/// Object shapes.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Shapes {
    /// 5 cm cubes (the paper's bricks), `size` wide.
    Cubes,
    /// A seeded mix of convex polygons (triangles to hexagons, boxes), about `size` wide.
    Mixed,
}

/// Parameters of [`generate`].
#[derive(Clone, Debug)]
pub struct GenParams {
    /// The number of objects N.
    pub n: usize,
    /// T, 1 to 4.
    pub regions: usize,
    /// How objects are labelled.
    pub labels: Labels,
    /// Object shapes.
    pub shapes: Shapes,
    /// Object size in metres (default 0.05).
    pub size: Real,
    /// How tightly objects are clustered: 0 spread over the work area, 1 packed tightly.
    pub cluster: Real,
    /// The random generator's seed: the same seed, the same scene.
    pub seed: u64,
}

impl Default for GenParams {
    fn default() -> Self {
        Self { n: 50, regions: 2, labels: Labels::Unlabelled, shapes: Shapes::Cubes, size: 0.05, cluster: 0.5, seed: 0 }
    }
}

/// Why parameters cannot make a scene.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
#[non_exhaustive]
pub enum GenError {
    /// A parameter out of its range.
    #[error("{param}: {problem}")]
    BadParam {
        /// The parameter's name (`n`, `regions`, ...).
        param: &'static str,
        /// What is wrong with its value.
        problem: String,
    },
    /// Random placement ran out of tries (the objects do not fit the work area).
    #[error("could not place object {object} of {n} without overlap after {tries} tries")]
    NoFit {
        /// The object that found no place.
        object: usize,
        /// The number of objects asked for.
        n: usize,
        /// The tries made for it.
        tries: usize,
    },
}

/// The most objects [`generate`] accepts.
pub const MAX_OBJECTS: usize = 100_000;
/// Least clearance between two generated objects.
pub const GAP: Real = 0.005;

/// The robot base; the layout scales about it.
const BASE: [Real; 2] = [0.0, -0.1];
const ANNULUS: [Real; 2] = [0.2, 2.0];
const HOME: [Real; 2] = [0.0, 0.5];
const PUSHER: [Real; 2] = [0.08, 0.02];
/// The work area `[x0, x1] x [y0, y1]` at scale 1.
const WORK: [Real; 4] = [-0.7, 0.7, 0.3, 1.05];
/// Region rectangles `[x0, x1, y0, y1]` at scale 1, by T.
const REGIONS_T1: [[Real; 4]; 1] = [[-0.5, 0.5, 1.15, 1.65]];
const REGIONS: [[Real; 4]; 4] =
    [[-1.05, -0.05, 1.15, 1.65], [0.05, 1.05, 1.15, 1.65], [-1.25, -0.75, 0.05, 1.05], [0.75, 1.25, 0.05, 1.05]];
/// Most of a region's area its share of the objects may cover.
const REGION_LOAD: Real = 0.35;
/// Most of the work area the objects may cover.
const WORK_LOAD: Real = 0.25;
/// Packing of the tight patch (`cluster` = 1).
const PATCH_LOAD: Real = 0.45;
/// Tries per object before the patch grows.
const TRIES: usize = 2000;
/// Tries per object once the patch cannot grow any more.
const FULL_TRIES: usize = 20_000;
/// Linear growth of the patch when an object does not fit.
const GROWTH: Real = 1.04;
/// Growth steps at most (1.04^100 is about 50).
const MAX_GROWTHS: usize = 100;

fn bad(param: &'static str, problem: impl Into<String>) -> GenError {
    GenError::BadParam { param, problem: problem.into() }
}

fn round6(v: Real) -> Real {
    let r = (v * 1e6).round() / 1e6;
    if r == 0.0 {
        0.0 // no "-0.0" in files
    } else {
        r
    }
}

fn check(p: &GenParams) -> Result<(), GenError> {
    if p.n < 1 || p.n > MAX_OBJECTS {
        return Err(bad("n", format!("{} must be between 1 and {MAX_OBJECTS}", p.n)));
    }
    if !(1..=4).contains(&p.regions) {
        return Err(bad("regions", format!("{} must be between 1 and 4", p.regions)));
    }
    if !(p.size.is_finite() && p.size > 0.0 && p.size <= 0.5) {
        return Err(bad("size", format!("{} must be in (0, 0.5] metres", p.size)));
    }
    if !(p.cluster.is_finite() && (0.0..=1.0).contains(&p.cluster)) {
        return Err(bad("cluster", format!("{} must be in [0, 1]", p.cluster)));
    }
    Ok(())
}

/// A seeded object shape in its own frame, as written and as a polygon.
pub(crate) fn make_shape(shapes: Shapes, size: Real, rng: &mut ChaCha8Rng) -> (ShapeDesc, ConvexPolygon) {
    let boxed = |w: Real, h: Real| {
        let (w, h) = (round6(w), round6(h));
        (ShapeDesc::Box { w, h }, ConvexPolygon::rectangle(w, h).expect("positive box"))
    };
    if shapes == Shapes::Cubes {
        return boxed(size, size);
    }
    let kind = rng.gen_range(0..4);
    if kind == 0 {
        let aspect = rng.gen_range(0.6..=1.0);
        return boxed(size, size * aspect);
    }
    let (sides, radius) = match kind {
        1 => (3, 0.6 * size),
        2 => (5, 0.55 * size),
        _ => (6, 0.55 * size),
    };
    let irregular = rng.gen_bool(0.5);
    let phase = rng.gen_range(0.0..TAU);
    let step = TAU / sides as Real;
    let mut pts: Vec<Point> = (0..sides)
        .map(|k| {
            let (da, fr) =
                if irregular { (rng.gen_range(-0.25..=0.25) * step, rng.gen_range(0.85..=1.0)) } else { (0.0, 1.0) };
            let a = phase + k as Real * step + da;
            Point::new(radius * fr * a.cos(), radius * fr * a.sin())
        })
        .collect();
    // The reference point is the centre of mass: move the centroid to the origin.
    if let Ok(poly) = ConvexPolygon::new(&pts) {
        let v = poly.vertices();
        let (mut cx, mut cy, mut a2) = (0.0, 0.0, 0.0);
        for i in 0..v.len() {
            let (p, q) = (v[i], v[(i + 1) % v.len()]);
            let c = p.x * q.y - q.x * p.y;
            a2 += c;
            cx += (p.x + q.x) * c;
            cy += (p.y + q.y) * c;
        }
        let centroid = Vector::new(cx / (3.0 * a2), cy / (3.0 * a2));
        pts = v.iter().map(|p| p - centroid).collect();
    }
    let raw: Vec<[Real; 2]> = pts.iter().map(|p| [round6(p.x), round6(p.y)]).collect();
    let rounded: Vec<Point> = raw.iter().map(|p| Point::new(p[0], p[1])).collect();
    match ConvexPolygon::new(&rounded) {
        Ok(poly) => (ShapeDesc::Polygon(raw), poly),
        // Cannot happen for these perturbations; a regular polygon is always valid.
        Err(_) => {
            let raw: Vec<[Real; 2]> = (0..sides)
                .map(|k| {
                    let a = k as Real * step;
                    [round6(radius * a.cos()), round6(radius * a.sin())]
                })
                .collect();
            let pts: Vec<Point> = raw.iter().map(|p| Point::new(p[0], p[1])).collect();
            (ShapeDesc::Polygon(raw), ConvexPolygon::new(&pts).expect("regular polygon"))
        }
    }
}

/// Categories and per-region capacities for the labelling scheme.
fn labelling(p: &GenParams, rng: &mut ChaCha8Rng) -> (i64, Vec<i64>, Vec<Vec<i64>>) {
    let (n, t) = (p.n, p.regions);
    match p.labels {
        Labels::Unlabelled => (1, vec![0; n], vec![vec![n.div_ceil(t) as i64]; t]),
        Labels::Labelled => {
            let offset = rng.gen_range(0..t);
            let mut home: Vec<usize> = (0..n).map(|i| (i + offset) % t).collect();
            home.shuffle(rng);
            let mut caps = vec![vec![0i64; n]; t];
            for (k, &j) in home.iter().enumerate() {
                caps[j][k] = 1;
            }
            (n as i64, (0..n as i64).collect(), caps)
        }
        Labels::Mixed => {
            let cats: Vec<i64> = (0..n).map(|_| i64::from(!rng.gen_bool(0.8))).collect();
            let ones = cats.iter().filter(|&&c| c == 1).count();
            let count = [n - ones, ones];
            let nominal =
                [(0.8 * n as Real / t as Real).ceil() as usize, (0.2 * n as Real / t as Real).ceil() as usize];
            let cap: Vec<i64> = (0..2).map(|k| nominal[k].max(count[k].div_ceil(t)) as i64).collect();
            (2, cats, vec![cap; t])
        }
    }
}

/// An axis-aligned rectangle `[x0, x1] x [y0, y1]` of reference points.
#[derive(Clone, Copy, Debug)]
struct Rect {
    x0: Real,
    x1: Real,
    y0: Real,
    y1: Real,
}

impl Rect {
    fn w(&self) -> Real {
        self.x1 - self.x0
    }
    fn h(&self) -> Real {
        self.y1 - self.y0
    }
    /// The `w x h` rectangle centred as near `c` as fits inside `self`.
    fn sub(&self, w: Real, h: Real, c: Point) -> Rect {
        let (w, h) = (w.min(self.w()), h.min(self.h()));
        let within = |v: Real, lo: Real, hi: Real| {
            if lo < hi {
                v.clamp(lo, hi)
            } else {
                (lo + hi) / 2.0
            }
        };
        let cx = within(c.x, self.x0 + w / 2.0, self.x1 - w / 2.0);
        let cy = within(c.y, self.y0 + h / 2.0, self.y1 - h / 2.0);
        Rect { x0: cx - w / 2.0, x1: cx + w / 2.0, y0: cy - h / 2.0, y1: cy + h / 2.0 }
    }
    fn centre(&self) -> Point {
        Point::new((self.x0 + self.x1) / 2.0, (self.y0 + self.y1) / 2.0)
    }
}

/// Placed objects bucketed by a uniform grid, for clearance checks.
struct Grid {
    origin: Point,
    cell: Real,
    nx: usize,
    ny: usize,
    cells: Vec<Vec<usize>>,
}

impl Grid {
    fn new(area: &Rect, cell: Real) -> Grid {
        let nx = ((area.w() / cell).ceil() as usize).clamp(1, 4096);
        let ny = ((area.h() / cell).ceil() as usize).clamp(1, 4096);
        let cell = cell.max(area.w() / nx as Real).max(area.h() / ny as Real);
        Grid { origin: Point::new(area.x0, area.y0), cell, nx, ny, cells: vec![Vec::new(); nx * ny] }
    }
    fn index(&self, p: &Point) -> (usize, usize) {
        let fx = ((p.x - self.origin.x) / self.cell).floor().max(0.0) as usize;
        let fy = ((p.y - self.origin.y) / self.cell).floor().max(0.0) as usize;
        (fx.min(self.nx - 1), fy.min(self.ny - 1))
    }
    fn insert(&mut self, p: &Point, i: usize) {
        let (x, y) = self.index(p);
        self.cells[y * self.nx + x].push(i);
    }
    /// Objects in the 3 x 3 cells around `p`.
    fn near(&self, p: &Point) -> impl Iterator<Item = usize> + '_ {
        let (x, y) = self.index(p);
        let xs = x.saturating_sub(1)..=(x + 1).min(self.nx - 1);
        let ys = y.saturating_sub(1)..=(y + 1).min(self.ny - 1);
        ys.flat_map(move |b| xs.clone().map(move |a| b * self.nx + a)).flat_map(move |c| self.cells[c].iter().copied())
    }
}

/// A seeded scene; the same parameters always give the same scene.
pub fn generate(p: &GenParams) -> Result<SceneDesc, GenError> {
    generate_in(p, &ANNULUS_LAYOUT)
}

/// A table layout: where the robot, the regions and the work area are, at scale 1.
/// Rectangles are `[x0, x1, y0, y1]`.
#[derive(Clone, Debug, PartialEq)]
pub(crate) struct Layout {
    pub base: [Real; 2],
    pub home: [Real; 2],
    pub work: [Real; 4],
    /// The region with T = 1.
    pub regions_t1: [[Real; 4]; 1],
    /// The regions with T = 2 to 4 (the first T).
    pub regions: [[Real; 4]; 4],
    pub region_load: Real,
    pub work_load: Real,
    /// The annulus scales with the layout; an arm's reach does not, so neither may its layout.
    pub arm: bool,
}

const ANNULUS_LAYOUT: Layout = Layout {
    base: BASE,
    home: HOME,
    work: WORK,
    regions_t1: REGIONS_T1,
    regions: REGIONS,
    region_load: REGION_LOAD,
    work_load: WORK_LOAD,
    arm: false,
};

/// The TX90's layout (module doc, "Arm layout"): everything inside its reach at table
/// height (about 0.25 to 0.88 m from the base), so the regions are 0.38 x 0.2 m in front and
/// 0.23 x 0.4 m at the sides instead of the paper's 1.0 x 0.5 m, and loaded more densely.
const TX90_LAYOUT: Layout = Layout {
    base: BASE,
    home: [0.0, 0.35],
    work: [-0.42, 0.42, 0.14, 0.41],
    regions_t1: [[-0.3, 0.3, 0.45, 0.68]],
    regions: [
        [-0.42, -0.04, 0.45, 0.65],
        [0.04, 0.42, 0.45, 0.65],
        [-0.78, -0.55, -0.15, 0.25],
        [0.55, 0.78, -0.15, 0.25],
    ],
    region_load: 0.55,
    work_load: 0.45,
    arm: true,
};

/// A seeded scene like [`generate`]'s for the built-in TX90 arm (FORMATS.md, "Arms"), laid
/// out inside its reach; an error when the objects do not fit it.
pub fn generate_tx90(p: &GenParams) -> Result<SceneDesc, GenError> {
    generate_in(p, &TX90_LAYOUT)
}

/// A seeded scene like [`generate_tx90`]'s for any arm (`model`, a chain read from a URDF),
/// laid out by `fit_layout` inside its reach as the scene will build it (base (0, -0.1),
/// the default tool and heights); an error when no layout fits or the objects do not.
pub fn generate_arm(p: &GenParams, model: ArmModel) -> Result<SceneDesc, GenError> {
    check(p)?;
    let ArmModel::Chain { chain, .. } = &model else {
        return Err(bad("arm-urdf", "needs the arm's chain read from its URDF"));
    };
    let arm = Arm::new(chain.clone(), BASE, 0.0, 0.0, DEFAULT_TOOL);
    let l = fit_layout(&arm, p.regions)?;
    let mut desc = generate_in(p, &l)?;
    desc.reach = ReachDesc::Arm(Box::new(ArmDesc::new(model)));
    Ok(desc)
}

/// Least and most scale of the TX90's layout tried for another arm, and the steps of the
/// search (scale, and shift away from the base).
const FIT_SCALE: [Real; 2] = [0.3, 1.5];
const FIT_STEP: Real = 0.01;
const FIT_SHIFT: Real = 0.3;
/// Spacing of the points a rectangle is checked at (the map's cells are 2 cm).
const FIT_PROBE: Real = 0.01;

/// The TX90's layout (T regions of it) scaled about the base and shifted along y to the
/// largest scale at which, in the arm's maps, the work area lies in the push height's
/// resolved set and the grasp height's reachable set, every region in the grasp height's
/// reachable set, and home is reachable at transit_z; of the shifts that fit at that scale,
/// the one nearest 0 (then the nearer the base). The maps are built from the fitted home, as
/// the scene's will be; a fit that does not hold in them is passed over.
pub(crate) fn fit_layout(arm: &Arm, t: usize) -> Result<Layout, GenError> {
    let l = &TX90_LAYOUT;
    let t = t.clamp(1, 4);
    let rects: Vec<[Real; 4]> = if t == 1 { l.regions_t1.to_vec() } else { l.regions[..t].to_vec() };
    let heights = Heights::default();
    let opts = MapOptions::default();
    let place = |s: Real, dy: Real, x: Real, y: Real| [BASE[0] + s * (x - BASE[0]), BASE[1] + s * (y - BASE[1]) + dy];
    let rect = |s: Real, dy: Real, r: &[Real; 4]| {
        let (a, b) = (place(s, dy, r[0], r[2]), place(s, dy, r[1], r[3]));
        [a[0], b[0], a[1], b[1]]
    };
    let inside = |r: &[Real; 4], ok: &dyn Fn(&Point) -> bool| {
        let (nx, ny) = (((r[1] - r[0]) / FIT_PROBE).ceil() as usize, ((r[3] - r[2]) / FIT_PROBE).ceil() as usize);
        (0..=ny).all(|b| {
            (0..=nx).all(|a| {
                let x = r[0] + (r[1] - r[0]) * a as Real / nx.max(1) as Real;
                let y = r[2] + (r[3] - r[2]) * b as Real / ny.max(1) as Real;
                ok(&Point::new(x, y))
            })
        })
    };
    let fits = |reach: &ArmReach, s: Real, dy: Real| {
        let work = rect(s, dy, &l.work);
        inside(&work, &|x: &Point| reach.push.resolved(x) && reach.grasp.reach(x))
            && rects.iter().all(|r| inside(&rect(s, dy, r), &|x: &Point| reach.grasp.reach(x)))
    };
    let first = ArmReach::new(arm.clone(), heights, Point::new(l.home[0], l.home[1]), &opts);
    let steps = ((FIT_SCALE[1] - FIT_SCALE[0]) / FIT_STEP).round() as usize;
    let shifts = (FIT_SHIFT / FIT_STEP).round() as i64;
    // Shifts nearest 0 first, the nearer the base first on ties.
    let mut order: Vec<i64> = (-shifts..=shifts).collect();
    order.sort_by_key(|&k| (k.abs(), k));
    for i in (0..=steps).rev() {
        let s = FIT_SCALE[0] + FIT_STEP * i as Real;
        for &k in &order {
            let dy = FIT_STEP * k as Real;
            if !fits(&first, s, dy) {
                continue;
            }
            let h = place(s, dy, l.home[0], l.home[1]);
            let home = Point::new(round6(h[0]), round6(h[1]));
            let reach = ArmReach::new(arm.clone(), heights, home, &opts);
            if fits(&reach, s, dy) && crate::arm::motion::home_joints(&reach, &home).is_ok() {
                let fit = |r: &[Real; 4]| rect(s, dy, r).map(round6);
                let mut regions = l.regions;
                for (r, m) in regions.iter_mut().zip(&l.regions) {
                    *r = fit(m);
                }
                return Ok(Layout {
                    base: BASE,
                    home: [home.x, home.y],
                    work: fit(&l.work),
                    regions_t1: [fit(&l.regions_t1[0])],
                    regions,
                    region_load: l.region_load,
                    work_load: l.work_load,
                    arm: true,
                });
            }
        }
    }
    Err(bad(
        "arm-urdf",
        format!(
            "no layout fits the arm's reach: the TX90's, scaled {}x to {}x and shifted up to {} m, always leaves the reach",
            FIT_SCALE[0], FIT_SCALE[1], FIT_SHIFT
        ),
    ))
}

fn generate_in(p: &GenParams, l: &Layout) -> Result<SceneDesc, GenError> {
    check(p)?;
    let mut rng = ChaCha8Rng::seed_from_u64(p.seed);
    let (n, t) = (p.n, p.regions);

    let shapes: Vec<(ShapeDesc, ConvexPolygon)> = (0..n).map(|_| make_shape(p.shapes, p.size, &mut rng)).collect();
    let (categories, cats, caps) = labelling(p, &mut rng);

    // Scale: regions hold their share, the work area holds the objects, the bodies fit in.
    let area: Real = shapes.iter().map(|s| s.1.area()).sum();
    let mean_area = area / n as Real;
    let radius = shapes.iter().map(|s| s.1.bounding_radius()).fold(0.0, Real::max);
    let rects: &[[Real; 4]] = if t == 1 { &l.regions_t1 } else { &l.regions[..t] };
    let mut s2: Real = 1.0;
    for (r, cap) in rects.iter().zip(&caps) {
        let held = (cap.iter().sum::<i64>() as usize).min(n);
        let have = l.region_load * (r[1] - r[0]) * (r[3] - r[2]);
        s2 = s2.max(held as Real * mean_area / have);
    }
    let (work_box, base) = (l.work, l.base);
    let (ww, wh) = (work_box[1] - work_box[0], work_box[3] - work_box[2]);
    s2 = s2.max(area / (l.work_load * ww * wh));
    let s = s2.sqrt().max((4.0 * radius + 0.05) / wh);
    if l.arm && s > 1.0 {
        return Err(bad(
            "n",
            format!("{n} objects of this size do not fit the arm's layout (it would need {s:.2}x the room)"),
        ));
    }
    let at = |x: Real, y: Real| [round6(base[0] + s * (x - base[0])), round6(base[1] + s * (y - base[1]))];

    let regions: Vec<RegionDesc> = rects
        .iter()
        .zip(caps)
        .enumerate()
        .map(|(j, (r, capacity))| RegionDesc {
            id: format!("r{j}"),
            polygon: vec![at(r[0], r[2]), at(r[1], r[2]), at(r[1], r[3]), at(r[0], r[3])],
            capacity,
        })
        .collect();

    // Reference points stay far enough inside the work area for whole bodies to stay in it.
    let (lo, hi) = (at(work_box[0], work_box[2]), at(work_box[1], work_box[3]));
    let work = Rect { x0: lo[0] + radius, x1: hi[0] - radius, y0: lo[1] + radius, y1: hi[1] - radius };
    // The tight patch: bodies at PATCH_LOAD, the work area's aspect, less one object width.
    let aspect = ww / wh;
    let body_h = (area / PATCH_LOAD / aspect).sqrt();
    let (tight_w, tight_h) = ((body_h * aspect - p.size).max(0.0), (body_h - p.size).max(0.0));
    let c = p.cluster;
    let (mut pw, mut ph) = ((1.0 - c) * work.w() + c * tight_w, (1.0 - c) * work.h() + c * tight_h);
    let patch_c = Point::new(rng.gen_range(work.x0..=work.x1), rng.gen_range(work.y0..=work.y1));
    let mut patch = work.sub(pw, ph, patch_c);

    let mut grid = Grid::new(&work, 2.0 * radius + GAP);
    let mut placed: Vec<ConvexPolygon> = Vec::with_capacity(n);
    let mut poses: Vec<[Real; 3]> = Vec::with_capacity(n);
    let mut centres: Vec<Point> = Vec::with_capacity(n);
    let mut radii: Vec<Real> = Vec::with_capacity(n);
    let mut growths = 0;
    for (i, (_, shape)) in shapes.iter().enumerate() {
        let r_i = shape.bounding_radius();
        let mut tries = 0;
        loop {
            let full = growths == MAX_GROWTHS || (patch.w() >= work.w() && patch.h() >= work.h());
            if full && tries >= FULL_TRIES {
                return Err(GenError::NoFit { object: i, n, tries });
            }
            if !full && tries == TRIES {
                growths += 1;
                tries = 0;
                pw = (pw.max(p.size) * GROWTH).min(work.w());
                ph = (ph.max(p.size) * GROWTH).min(work.h());
                patch = work.sub(pw, ph, patch.centre());
            }
            tries += 1;
            let x = round6(patch.x0 + rng.gen::<Real>() * patch.w());
            let y = round6(patch.y0 + rng.gen::<Real>() * patch.h());
            let theta = round6(rng.gen_range(-PI..PI));
            let q = Point::new(x, y);
            let mut mine: Option<ConvexPolygon> = None;
            let mut clear = true;
            for k in grid.near(&q) {
                if (q - centres[k]).norm() >= r_i + radii[k] + GAP {
                    continue;
                }
                let m = mine.get_or_insert_with(|| shape.transformed(&Isometry::new(q.coords, theta)));
                if m.closer_than(&placed[k], GAP) {
                    clear = false;
                    break;
                }
            }
            if clear {
                placed.push(mine.unwrap_or_else(|| shape.transformed(&Isometry::new(q.coords, theta))));
                poses.push([x, y, theta]);
                centres.push(q);
                radii.push(r_i);
                grid.insert(&q, i);
                break;
            }
        }
    }

    let objects = shapes
        .into_iter()
        .zip(cats)
        .zip(poses)
        .enumerate()
        .map(|(i, (((shape, _), category), pose))| ObjectDesc {
            id: format!("o{i}"),
            category,
            shape,
            pose,
            height: None,
        })
        .collect();
    Ok(SceneDesc {
        categories,
        objects,
        regions,
        base: l.base,
        reach: if l.arm {
            ReachDesc::Arm(Box::new(ArmDesc::new(ArmModel::Builtin("tx90".into()))))
        } else {
            ReachDesc::Annulus([round6(ANNULUS[0] * s), round6(ANNULUS[1] * s)])
        },
        home: Some(at(l.home[0], l.home[1])),
        pusher_width: PUSHER[0],
        pusher_thickness: PUSHER[1],
        friction: None,
    })
}
