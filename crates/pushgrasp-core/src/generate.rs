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
//! [`generate_tx90`] (the built-in TX90) and [`generate_arm`] (any chain read from a URDF)
//! lay the experiments out on the arm's site (`arm_site`), found in its own maps at the
//! scene's base (0, -0.1), default tool and heights, with no number of one arm written
//! here: the largest annular sector about the first joint that is reachable at `grasp_z`
//! and in `push_z`'s resolved set, beside and behind the base too (more than 300 degrees
//! on the TX90 and the UR10; the joint-1 limit or the resolved set's seam bounds it), home
//! at its middle. The work area is its inner band and the T regions lie beyond it, spread
//! evenly in angle or, with `arm_regions` [`ArmRegions::SideBySide`], next to each other
//! about the sector's middle, each a convex polygon (a chord on the base's side, the outer arc), so
//! that pushes carry objects away from the base, as in the paper's experiments. The split
//! radius and the regions' spread are chosen for the objects asked for; they fit when
//! their area, each counted with the 5 mm clearance around it, covers at most 45% of the
//! work area and each region's share at most 55% of it, else the generator refuses `n`.
//! The TX90 holds 200 cubes of 2-2.5 cm and 100 of 5 cm for every T, the UR10 200 of 5 cm.
//! [`generate_on_site`] lays many scenes out on one site (its maps are built once; the
//! TX90's are kept per heights).
//!
//! Labels: `Unlabelled` has C = 1 and capacity ceil(N / T) in every region; `Labelled` has
//! C = N, object `oi` in category i with capacity 1 in one seeded region (the regions get
//! N / T objects each, give or take one) and 0 elsewhere; `Mixed` has C = 2, each object in
//! category 0 with probability 0.8, and per region capacities ceil(0.8 N / T) and
//! ceil(0.2 N / T), raised when needed so the regions always hold every category's count.
//! Shapes: `Cubes` are `size` x `size` boxes; `Mixed` draws per object a box (aspect 0.6 to
//! 1, long side `size`), a triangle, a pentagon or a hexagon (regular or slightly irregular,
//! about `size` across, the reference point at the centroid). Ids are `o0`.. and `r0`...
//!
//! Heights: every object is a prism `height` tall (`size` unless given: `Cubes` are cubes),
//! written into each object. An arm scene grasps at that height (`grasp_z`, written when
//! it is not the default 0.05, so that the arm's maps are built at two heights only) and
//! pushes at `push_z` = min(0.02, height / 2), at or below the objects' mid-height so that
//! the bar does not topple small ones (written when below 0.02), and travels at `transit_z`
//! = max(0.12, 2 height + 0.02), so that an object it carries clears the others (written
//! when above 0.12); a height not below the default `transit_z` (0.12) is an error.

use crate::arm::{Arm, Chain, Heights};
use crate::arm_site::{ArmRegions, ArmSite};
use crate::math::{Isometry, Point, Real};
use crate::polygon::ConvexPolygon;
use crate::scene::{ArmDesc, ArmModel, ObjectDesc, ReachDesc, RegionDesc, SceneDesc, ShapeDesc, DEFAULT_TOOL};
use rand::seq::SliceRandom;
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use std::f64::consts::{PI, TAU};
use std::sync::{Arc, Mutex, OnceLock};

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
    /// Object height in metres; `size` when `None` (cubes).
    pub height: Option<Real>,
    /// How tightly objects are clustered: 0 spread over the work area, 1 packed tightly.
    pub cluster: Real,
    /// The random generator's seed: the same seed, the same scene.
    pub seed: u64,
    /// Where an arm's layout puts the regions (unused without an arm).
    pub arm_regions: ArmRegions,
}

impl Default for GenParams {
    fn default() -> Self {
        Self {
            n: 50,
            regions: 2,
            labels: Labels::Unlabelled,
            shapes: Shapes::Cubes,
            size: 0.05,
            height: None,
            cluster: 0.5,
            seed: 0,
            arm_regions: ArmRegions::Spread,
        }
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
    if let Some(h) = p.height {
        if !(h.is_finite() && h > 0.0 && h <= 0.5) {
            return Err(bad("height", format!("{h} must be in (0, 0.5] metres")));
        }
    }
    Ok(())
}

/// The objects' height: `height`, else `size`.
fn object_height(p: &GenParams) -> Real {
    p.height.unwrap_or(p.size)
}

/// The arm's `grasp_z`, `push_z` and `transit_z` for objects of `p`'s height (module doc,
/// "Heights"), each `None` where it is the default; an error if the objects reach the
/// default `transit_z`.
fn arm_heights(p: &GenParams) -> Result<[Option<Real>; 3], GenError> {
    let (h, d) = (object_height(p), Heights::default());
    if h >= d.transit {
        return Err(bad(
            if p.height.is_some() { "height" } else { "size" },
            format!("{h} m tall objects must be below the arm's transit_z ({} m), where the tool travels", d.transit),
        ));
    }
    let push = d.push.min(h / 2.0);
    // The floor travel keeps above stops 1 mm under transit_z (arm::motion::floor), so a
    // carried object is kept clear of the others' tops only if transit_z stands two heights
    // and a margin up: 8 cm objects carried at 12 cm swept through each other in 3D.
    let transit = d.transit.max(round6(2.0 * h + TRAVEL_SPARE));
    Ok([(h != d.grasp).then_some(h), (push != d.push).then_some(push), (transit != d.transit).then_some(transit)])
}

/// How far above two objects' heights a generated arm's `transit_z` stands at least (m):
/// travel's 1 cm clearance over the tops (`arm::motion::CLEARANCE`) and 1 cm to spare.
const TRAVEL_SPARE: Real = 0.02;

/// `desc`, an arm scene of `p`, with the arm's heights for `p`'s objects.
fn with_arm_heights(mut desc: SceneDesc, p: &GenParams) -> Result<SceneDesc, GenError> {
    let [grasp_z, push_z, transit_z] = arm_heights(p)?;
    if let ReachDesc::Arm(a) = &mut desc.reach {
        (a.grasp_z, a.push_z, a.transit_z) = (grasp_z, push_z, transit_z);
    }
    Ok(desc)
}

/// A seeded object shape in its own frame, as written and as a polygon: `generate`'s own
/// draw (a `size` cube, or with [`Shapes::Mixed`] a box or an irregular 3-, 5- or 6-gon
/// about its centre of mass), for generators of other layouts that want its shapes.
pub fn make_shape(shapes: Shapes, size: Real, rng: &mut ChaCha8Rng) -> (ShapeDesc, ConvexPolygon) {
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
        let centroid = poly.centroid().coords;
        pts = poly.vertices().iter().map(|p| p - centroid).collect();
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
}

const ANNULUS_LAYOUT: Layout = Layout {
    base: BASE,
    home: HOME,
    work: WORK,
    regions_t1: REGIONS_T1,
    regions: REGIONS,
    region_load: REGION_LOAD,
    work_load: WORK_LOAD,
};

/// A seeded scene like [`generate`]'s for the built-in TX90 arm (FORMATS.md, "Arms"), laid
/// out on its site ([`crate::ArmSite`], [`crate::SiteLayout`]); an error when the objects do not fit it.
pub fn generate_tx90(p: &GenParams) -> Result<SceneDesc, GenError> {
    check(p)?;
    let site = tx90_site(site_heights(p)?)?;
    with_arm_heights(generate_on_site(p, &site, ArmModel::Builtin("tx90".into()))?, p)
}

/// The heights the arm of a scene of `p` works at, which its site's maps are built for.
fn site_heights(p: &GenParams) -> Result<Heights, GenError> {
    let [grasp, push, transit] = arm_heights(p)?;
    let d = Heights::default();
    Ok(Heights { grasp: grasp.unwrap_or(d.grasp), push: push.unwrap_or(d.push), transit: transit.unwrap_or(d.transit) })
}

/// The TX90's site at `heights`, built once per heights (its maps take a while).
fn tx90_site(heights: Heights) -> Result<Arc<ArmSite>, GenError> {
    type Sites = Vec<([u64; 3], Arc<ArmSite>)>;
    static SITES: OnceLock<Mutex<Sites>> = OnceLock::new();
    let key = [heights.grasp.to_bits(), heights.push.to_bits(), heights.transit.to_bits()];
    let sites = SITES.get_or_init(|| Mutex::new(Vec::new()));
    if let Some((_, s)) = sites.lock().unwrap_or_else(|e| e.into_inner()).iter().find(|(k, _)| *k == key) {
        return Ok(s.clone());
    }
    let arm = Arm::new(Chain::tx90(), BASE, 0.0, 0.0, DEFAULT_TOOL);
    let site = Arc::new(ArmSite::new(&arm, heights).map_err(|e| bad("arm", e.0))?);
    sites.lock().unwrap_or_else(|e| e.into_inner()).push((key, site.clone()));
    Ok(site)
}

/// A seeded scene like [`generate_tx90`]'s for any arm (`model`, a chain read from a URDF),
/// laid out on its site (`ArmSite`, from its maps as the scene will build them: base
/// (0, -0.1), the default tool and heights); an error when the arm has no site or the
/// objects do not fit it.
pub fn generate_arm(p: &GenParams, model: ArmModel) -> Result<SceneDesc, GenError> {
    check(p)?;
    let ArmModel::Chain { chain, .. } = &model else {
        return Err(bad("arm-urdf", "needs the arm's chain read from its URDF"));
    };
    let arm = Arm::new(chain.clone(), BASE, 0.0, 0.0, DEFAULT_TOOL);
    let site = ArmSite::new(&arm, site_heights(p)?).map_err(|e| bad("arm-urdf", e.0))?;
    with_arm_heights(generate_on_site(p, &site, model)?, p)
}

/// A seeded scene on an arm's `site` (built for `model` at the scene's base, tool and
/// heights), for callers that lay out many scenes on one arm (its maps are built once).
pub fn generate_on_site(p: &GenParams, site: &ArmSite, model: ArmModel) -> Result<SceneDesc, GenError> {
    let Drawn { rng, shapes, categories, cats, caps, area, mean_area } = draw(p)?;
    let (n, t) = (p.n, p.regions);
    // Each object with the clearance random placement keeps around it.
    let effective: Real = shapes.iter().map(|s| (s.1.area().sqrt() + GAP).powi(2)).sum();
    let shares: Vec<Real> = caps.iter().map(|c| (c.iter().sum::<i64>() as usize).min(n) as Real * mean_area).collect();
    // The first layout at which the objects fit and can be placed (`ArmSite::layouts`);
    // each try places from the same RNG state. Where none can, the last one's reason.
    let mut placed = None;
    let mut failed = None;
    for (layout, fit) in site.layouts(t, effective, &shares, p.arm_regions) {
        if fit < 1.0 {
            failed = Some(bad(
                "n",
                format!(
                    "{n} objects of this size do not fit the arm's layout (it would need {:.2}x the room)",
                    1.0 / fit
                ),
            ));
            continue;
        }
        let b = layout.bounds();
        let work = Rect { x0: b[0], x1: b[1], y0: b[2], y1: b[3] };
        let inside = |q: &Point, r: Real| layout.holds(q, r);
        match place_objects(p, &shapes, area, &work, work.w() / work.h(), &mut rng.clone(), &inside) {
            Ok(poses) => {
                placed = Some((layout, poses));
                break;
            }
            Err(e) => failed = Some(e),
        }
    }
    let Some((layout, poses)) = placed else {
        return Err(failed.expect("ArmSite::layouts is not empty"));
    };
    let regions: Vec<RegionDesc> = layout
        .points
        .iter()
        .zip(caps)
        .enumerate()
        .map(|(j, (v, capacity))| RegionDesc { id: format!("r{j}"), polygon: v.clone(), capacity })
        .collect();
    Ok(SceneDesc {
        categories,
        objects: describe(shapes, cats, poses, object_height(p)),
        regions,
        base: BASE,
        reach: ReachDesc::Arm(Box::new(ArmDesc::new(model))),
        home: Some([round6(site.home.x), round6(site.home.y)]),
        pusher_width: PUSHER[0],
        pusher_thickness: PUSHER[1],
        friction: None,
    })
}

/// What every seeded scene draws first, in this order, since the RNG's order decides every
/// seeded scene: the objects' shapes, then their labelling; with the shapes' total and mean
/// area, and the RNG to go on with.
struct Drawn {
    rng: ChaCha8Rng,
    shapes: Vec<(ShapeDesc, ConvexPolygon)>,
    categories: i64,
    cats: Vec<i64>,
    caps: Vec<Vec<i64>>,
    area: Real,
    mean_area: Real,
}

/// The parameters checked, then [`Drawn`]'s draws from the seed.
fn draw(p: &GenParams) -> Result<Drawn, GenError> {
    check(p)?;
    let mut rng = ChaCha8Rng::seed_from_u64(p.seed);
    let shapes: Vec<(ShapeDesc, ConvexPolygon)> = (0..p.n).map(|_| make_shape(p.shapes, p.size, &mut rng)).collect();
    let (categories, cats, caps) = labelling(p, &mut rng);
    let area: Real = shapes.iter().map(|s| s.1.area()).sum();
    Ok(Drawn { rng, shapes, categories, cats, caps, area, mean_area: area / p.n as Real })
}

fn generate_in(p: &GenParams, l: &Layout) -> Result<SceneDesc, GenError> {
    let Drawn { mut rng, shapes, categories, cats, caps, area, mean_area } = draw(p)?;
    let (n, t) = (p.n, p.regions);
    // Scale: regions hold their share, the work area holds the objects, the bodies fit in.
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
    let poses = place_objects(p, &shapes, area, &work, ww / wh, &mut rng, &|_: &Point, _: Real| true)?;
    let objects = describe(shapes, cats, poses, object_height(p));
    Ok(SceneDesc {
        categories,
        objects,
        regions,
        base: l.base,
        reach: ReachDesc::Annulus([round6(ANNULUS[0] * s), round6(ANNULUS[1] * s)]),
        home: Some(at(l.home[0], l.home[1])),
        pusher_width: PUSHER[0],
        pusher_thickness: PUSHER[1],
        friction: None,
    })
}

/// Seeded poses for `shapes` (total `area`) in `work` (reference points), where `inside`
/// also holds (a reference point and bounding radius): rejection sampling in a patch that
/// grows (module doc).
fn place_objects(
    p: &GenParams,
    shapes: &[(ShapeDesc, ConvexPolygon)],
    area: Real,
    work: &Rect,
    aspect: Real,
    rng: &mut ChaCha8Rng,
    inside: &dyn Fn(&Point, Real) -> bool,
) -> Result<Vec<[Real; 3]>, GenError> {
    let n = shapes.len();
    // The tight patch: bodies at PATCH_LOAD, the work area's aspect, less one object width.
    let body_h = (area / PATCH_LOAD / aspect).sqrt();
    let (tight_w, tight_h) = ((body_h * aspect - p.size).max(0.0), (body_h - p.size).max(0.0));
    let c = p.cluster;
    let (mut pw, mut ph) = ((1.0 - c) * work.w() + c * tight_w, (1.0 - c) * work.h() + c * tight_h);
    // A centre in the work area (the first draw when it is a rectangle).
    let mut patch_c = Point::new(rng.gen_range(work.x0..=work.x1), rng.gen_range(work.y0..=work.y1));
    for _ in 0..TRIES {
        if inside(&patch_c, 0.0) {
            break;
        }
        patch_c = Point::new(rng.gen_range(work.x0..=work.x1), rng.gen_range(work.y0..=work.y1));
    }
    let mut patch = work.sub(pw, ph, patch_c);

    let radius = shapes.iter().map(|s| s.1.bounding_radius()).fold(0.0, Real::max);
    let mut grid = Grid::new(work, 2.0 * radius + GAP);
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
            if !inside(&q, r_i) {
                continue;
            }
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

    Ok(poses)
}

/// The objects as written.
fn describe(
    shapes: Vec<(ShapeDesc, ConvexPolygon)>,
    cats: Vec<i64>,
    poses: Vec<[Real; 3]>,
    height: Real,
) -> Vec<ObjectDesc> {
    shapes
        .into_iter()
        .zip(cats)
        .zip(poses)
        .enumerate()
        .map(|(i, (((shape, _), category), pose))| ObjectDesc {
            id: format!("o{i}"),
            category,
            shape,
            pose,
            height: Some(height),
        })
        .collect()
}
