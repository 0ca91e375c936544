//! The sorting problem (paper §3): objects, target regions with capacities, robot, pusher.
//!
//! A [`State`] is only built from a [`SceneDesc`] through [`State::new`], which enforces every
//! rule of the contract (FORMATS.md); errors name the field the way the JSON spells it.

use crate::arm::{Arm, ArmReach, Chain, Heights, MapOptions};
use crate::math::{Point, Pose, Real};
use crate::polygon::{ConvexPolygon, PolygonError};
use crate::reach::{Annulus, Reach, Reachability};
use std::sync::Arc;

/// Objects may interpenetrate this much (a state observed by physics or a camera).
pub const MAX_PENETRATION: Real = 0.003;
/// A point this close to a region (metres) counts as inside it (FORMATS.md: the boundary
/// counts as inside; the tolerance absorbs rounding).
pub const MEMBERSHIP_TOL: Real = 1e-9;
/// Coordinates beyond this many metres are not a tabletop.
pub const MAX_COORD: Real = 1.0e4;
/// Default Coulomb friction between an object and the table.
pub const DEFAULT_FRICTION: Real = 0.5;
/// An object's height when it gives none in a scene without an arm (FORMATS.md; an arm's
/// default is its `grasp_z`).
pub const DEFAULT_HEIGHT: Real = 0.05;

/// An object's shape as described: a centred box or a convex polygon in the object frame.
#[derive(Clone, Debug, PartialEq)]
pub enum ShapeDesc {
    /// A box of width `w` (along the object's x) and height `h` (along its y), metres.
    Box {
        /// Width (metres).
        w: Real,
        /// Height (metres).
        h: Real,
    },
    /// A convex polygon's vertices `[x, y]` in metres, either winding.
    Polygon(Vec<[Real; 2]>),
}

/// `objects[i]` as written.
#[derive(Clone, Debug, PartialEq)]
pub struct ObjectDesc {
    /// The object's name, unique in the scene.
    pub id: String,
    /// Its category k, in `0..categories`.
    pub category: i64,
    /// Its footprint in its own frame.
    pub shape: ShapeDesc,
    /// Its pose `[x, y, theta]` on the table (metres, radians).
    pub pose: [Real; 3],
    /// Its height (metres): a prism of `shape` that tall; [`DEFAULT_HEIGHT`] or the arm's
    /// `grasp_z` when absent ([`Scene::height`] resolves it).
    pub height: Option<Real>,
}

/// `regions[j]` as written: a target region t_j.
#[derive(Clone, Debug, PartialEq)]
pub struct RegionDesc {
    /// The region's name, unique in the scene.
    pub id: String,
    /// Its convex polygon on the table, vertices `[x, y]` in metres.
    pub polygon: Vec<[Real; 2]>,
    /// `capacity[k]`: the most objects of category k it may hold.
    pub capacity: Vec<i64>,
}

/// Which arm: FORMATS.md's `robot.reach.arm.model`.
#[derive(Clone, Debug, PartialEq)]
pub enum ArmModel {
    /// A built-in model by name (`"tx90"`; any other name is rejected).
    Builtin(String),
    /// `{"urdf": path, "tip": link}` as written, before the file is read.
    /// `{"urdf": path, "tip": link}` as written, before the file is read.
    Urdf {
        /// The URDF file as the scene writes it (the caller resolves it).
        path: String,
        /// The link the chain ends at.
        tip: String,
    },
    /// A chain read from the URDF at `source` (as written) up to link `tip`.
    /// A chain read from the URDF at `source` (as written) up to link `tip`.
    Chain {
        /// The joints read from the file.
        chain: Chain,
        /// The URDF's path as written.
        source: String,
        /// The link the chain ends at.
        tip: String,
    },
}

/// `robot.reach.arm` as written.
#[derive(Clone, Debug, PartialEq)]
pub struct ArmDesc {
    /// The kinematic chain.
    pub model: ArmModel,
    /// Height of the arm's base above the table (metres).
    pub mount_z: Option<Real>,
    /// The base's rotation about z (radians).
    pub yaw: Option<Real>,
    /// Tool length from the flange to the tip (metres; [`DEFAULT_TOOL`] when absent).
    pub tool: Option<Real>,
    /// Tip height when grasping (metres above the table).
    pub grasp_z: Option<Real>,
    /// Tip height when pushing (metres above the table).
    pub push_z: Option<Real>,
    /// Tip height when travelling between actions (metres above the table).
    pub transit_z: Option<Real>,
}

impl ArmDesc {
    /// The arm of `model` with every optional field at its default.
    pub fn new(model: ArmModel) -> ArmDesc {
        ArmDesc { model, mount_z: None, yaw: None, tool: None, grasp_z: None, push_z: None, transit_z: None }
    }
}

/// The tool length when a scene gives none (FORMATS.md's example; verify_plan.py's default).
pub const DEFAULT_TOOL: Real = 0.15;

/// `robot.reach` as written.
#[derive(Clone, Debug, PartialEq)]
pub enum ReachDesc {
    /// `{"annulus": [r_min, r_max]}` about `robot.base`.
    Annulus([Real; 2]),
    /// `{"arm": ...}` at `robot.base` (boxed: a chain is large).
    Arm(Box<ArmDesc>),
}

/// A scene as written (FORMATS.md), before validation.
#[derive(Clone, Debug, PartialEq)]
pub struct SceneDesc {
    /// The number of categories C.
    pub categories: i64,
    /// The objects to sort.
    pub objects: Vec<ObjectDesc>,
    /// The target regions.
    pub regions: Vec<RegionDesc>,
    /// `robot.base`: the robot's base on the table (metres).
    pub base: [Real; 2],
    /// `robot.reach`: where the end effector can act.
    pub reach: ReachDesc,
    /// `robot.home`: where the end effector starts (metres; the base when absent).
    pub home: Option<[Real; 2]>,
    /// The pusher bar's width across the push direction (metres).
    pub pusher_width: Real,
    /// The pusher bar's thickness along the push direction (metres).
    pub pusher_thickness: Real,
    /// Object-table friction coefficient (an addition to the contract; default 0.5).
    pub friction: Option<Real>,
}

/// An object of the problem: what does not change while it is sorted (its pose is the
/// state's, [`State::pose`]).
#[derive(Clone, Debug)]
pub struct Object {
    /// The object's name, as written.
    pub id: String,
    /// Its category k.
    pub category: usize,
    /// Index into [`Scene::shapes`]; objects of one shape share it.
    pub shape: usize,
    /// Its height (metres), resolved: `objects[i].height`, else the arm's `grasp_z`, else
    /// [`DEFAULT_HEIGHT`]. An arm grasps it with the tool tip at this height.
    pub height: Real,
}

/// A target region t_j, validated.
#[derive(Clone, Debug)]
pub struct Region {
    /// The region's name, as written.
    pub id: String,
    /// Its polygon on the table (metres).
    pub polygon: ConvexPolygon,
    /// `capacity[k]` = c_k(t_j), the most objects of category k the region may hold.
    pub capacity: Vec<usize>,
}

/// The pusher bar: a rectangle orthogonal to the push direction.
#[derive(Clone, Copy, Debug)]
pub struct Pusher {
    /// Across the push direction.
    pub width: Real,
    /// Along the push direction.
    pub thickness: Real,
}

/// A scene, validated: the sorting problem, everything but the objects' poses. Its fields
/// are private and it is only built by [`Scene::new`] (or [`State::new`]), so a scene is always
/// valid (every rule of FORMATS.md that does not depend on poses).
#[derive(Clone, Debug)]
pub struct Scene {
    categories: usize,
    shapes: Vec<ConvexPolygon>,
    objects: Vec<Object>,
    regions: Vec<Region>,
    reach: Reach,
    home: Point,
    pusher: Pusher,
    friction: Real,
    /// Per object, whether the bar may tip it over (`tipping.rs`): no push may move it.
    tips: Vec<bool>,
    /// The bar's height when pushing ([`Scene::push_z`]).
    push_z: Real,
    /// What placements compute from the scene alone (`scene_cache.rs`).
    cache: crate::scene_cache::SceneCache,
}

/// A state of a scene: the scene, shared, and the objects' poses. Cloning one (as
/// every node of the horizon search does) copies the poses only.
#[derive(Clone, Debug)]
pub struct State {
    scene: Arc<Scene>,
    poses: Vec<Pose>,
}

/// Why a scene is rejected. `field` is the JSON path, e.g. `objects[3].shape.polygon`.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
#[non_exhaustive]
pub enum SceneError {
    /// Malformed input: a value that breaks a rule of FORMATS.md.
    #[error("{field}: {problem}")]
    Invalid {
        /// The JSON path of the value.
        field: String,
        /// What is wrong with it.
        problem: String,
    },
    /// Well-formed input that cannot be sorted (capacities too small, a region out of reach).
    #[error("{field}: infeasible: {problem}")]
    Infeasible {
        /// The JSON path of the part that cannot be met.
        field: String,
        /// Why not.
        problem: String,
    },
}

fn invalid(field: impl Into<String>, problem: impl Into<String>) -> SceneError {
    SceneError::Invalid { field: field.into(), problem: problem.into() }
}

fn infeasible(field: impl Into<String>, problem: impl Into<String>) -> SceneError {
    SceneError::Infeasible { field: field.into(), problem: problem.into() }
}

fn finite(field: &str, v: Real, max_abs: Real) -> Result<Real, SceneError> {
    if !v.is_finite() {
        return Err(invalid(field, format!("{v} is not a finite number")));
    }
    if v.abs() > max_abs {
        return Err(invalid(field, format!("{v} is absurd (more than {max_abs:e} in magnitude)")));
    }
    Ok(v)
}

fn point(field: &str, p: [Real; 2]) -> Result<Point, SceneError> {
    Ok(Point::new(finite(&format!("{field}[0]"), p[0], MAX_COORD)?, finite(&format!("{field}[1]"), p[1], MAX_COORD)?))
}

fn polygon(field: &str, pts: &[[Real; 2]]) -> Result<ConvexPolygon, SceneError> {
    let pts =
        pts.iter().enumerate().map(|(k, p)| point(&format!("{field}[{k}]"), *p)).collect::<Result<Vec<_>, _>>()?;
    ConvexPolygon::new(&pts).map_err(|e: PolygonError| invalid(field, format!("polygon {e}")))
}

fn positive_length(field: &str, v: Real) -> Result<Real, SceneError> {
    let v = finite(field, v, 100.0)?;
    if v <= 0.0 {
        return Err(invalid(field, format!("{v} must be positive")));
    }
    Ok(v)
}

/// An object's pose `p` (field `f`, object `id`): finite and reachable.
fn object_pose(f: &str, id: &str, p: [Real; 3], reach: &Reach) -> Result<Pose, SceneError> {
    let pose = Pose::new(
        finite(&format!("{f}[0]"), p[0], MAX_COORD)?,
        finite(&format!("{f}[1]"), p[1], MAX_COORD)?,
        finite(&format!("{f}[2]"), p[2], 1.0e6)?,
    );
    if !reach.reach(&pose.point()) {
        let why = reach.describe();
        return Err(infeasible(
            f,
            format!(
                "object {id} at ({}, {}) is out of reach ({:.3} m from robot.base, {why})",
                pose.x,
                pose.y,
                (pose.point() - reach.base()).norm(),
            ),
        ));
    }
    Ok(pose)
}

impl Scene {
    /// Validates a description against the contract (its poses included, as
    /// [`State::new`]); the first problem found is returned.
    pub fn new(d: &SceneDesc) -> Result<Scene, SceneError> {
        State::new(d).map(|s| Arc::unwrap_or_clone(s.scene))
    }

    /// The number of categories K.
    pub fn categories(&self) -> usize {
        self.categories
    }

    /// The distinct object shapes, in the object frame ([`Object::shape`] indexes them).
    pub fn shapes(&self) -> &[ConvexPolygon] {
        &self.shapes
    }

    /// The objects, in scene order.
    pub fn objects(&self) -> &[Object] {
        &self.objects
    }

    /// The target regions, in scene order.
    pub fn regions(&self) -> &[Region] {
        &self.regions
    }

    /// Object i's height (metres): [`Object::height`].
    pub fn height(&self, i: usize) -> Real {
        self.objects[i].height
    }

    /// Whether the bar, at [`Scene::push_z`], may tip object i over
    /// ([`crate::tipping::tips`]): then no push may move it, and only grasps do.
    pub fn tips(&self, i: usize) -> bool {
        self.tips[i]
    }

    /// The bar's lower edge when pushing (m): the arm's `push_z`; without an arm 0.02, or
    /// half the lowest object's height where that is lower, so that the bar touches every
    /// object (FORMATS.md asks an arm's objects to stand above `push_z`; an annulus scene's
    /// may be lower).
    pub fn push_z(&self) -> Real {
        self.push_z
    }

    /// The region whose closed set holds `p` (to [`MEMBERSHIP_TOL`]), if any: regions are
    /// more than twice that apart, so there is at most one.
    pub fn region_of(&self, p: &Point) -> Option<usize> {
        // A region whose bounding disc is a micrometre away cannot hold the point: skipped
        // without a distance (a labelled scene has a region per object).
        let discs = self.cache.region_discs(|| self.regions.iter().map(|r| r.polygon.bounding_disc()).collect());
        self.regions
            .iter()
            .zip(discs)
            .position(|(r, (c, radius))| (p - c).norm() <= radius + 1e-6 && r.polygon.distance(p) <= MEMBERSHIP_TOL)
    }

    /// Where the end effector can act: every reach question goes through it.
    pub fn reach(&self) -> &Reach {
        &self.reach
    }

    /// Where the end effector starts (`robot.home`, else `robot.base`).
    pub fn home(&self) -> Point {
        self.home
    }

    /// The pusher bar.
    pub fn pusher(&self) -> &Pusher {
        &self.pusher
    }

    /// Object-table friction coefficient.
    pub fn friction(&self) -> Real {
        self.friction
    }

    /// The paper's R: the largest bounding radius of any object (§4).
    pub fn bounding_radius(&self) -> Real {
        self.shapes.iter().map(ConvexPolygon::bounding_radius).fold(0.0, Real::max)
    }

    /// Object i's polygon placed at `pose`.
    pub fn placed_at(&self, i: usize, pose: &Pose) -> ConvexPolygon {
        self.shapes[self.objects[i].shape].transformed(&pose.isometry())
    }

    /// Area of the part of region `j` the end effector can reach, by a 64 x 64 sample grid
    /// over the region's bounding box clipped to the reach's.
    pub fn reachable_area(&self, j: usize) -> Real {
        let poly = &self.regions[j].polygon;
        let (lo, hi) = poly.aabb();
        // Sample only where the reach can be: a long region mostly out of reach would
        // otherwise put its few reachable square metres between samples.
        let (rlo, rhi) = self.reach.bounds();
        let lo = Point::new(lo.x.max(rlo.x), lo.y.max(rlo.y));
        let hi = Point::new(hi.x.min(rhi.x), hi.y.min(rhi.y));
        if hi.x <= lo.x || hi.y <= lo.y {
            return 0.0;
        }
        let n = 64;
        let (dx, dy) = ((hi.x - lo.x) / n as Real, (hi.y - lo.y) / n as Real);
        let mut hits = 0usize;
        for a in 0..n {
            for b in 0..n {
                let p = Point::new(lo.x + (a as Real + 0.5) * dx, lo.y + (b as Real + 0.5) * dy);
                if poly.contains(&p, 0.0) && self.reach.reach(&p) {
                    hits += 1;
                }
            }
        }
        hits as Real * dx * dy
    }

    fn check_capacities(&self) -> Result<(), SceneError> {
        if self.objects.is_empty() {
            return Ok(());
        }
        let areas: Vec<Real> = (0..self.regions.len()).map(|j| self.reachable_area(j)).collect();
        // A region wholly out of reach is named: its capacity is what the others lack.
        let unreachable: Vec<usize> = (0..areas.len()).filter(|&j| areas[j] <= 0.0).collect();
        let named = |js: &[usize]| {
            let ids: Vec<String> = js.iter().map(|&j| format!("{} (regions[{j}])", self.regions[j].id)).collect();
            match ids.len() {
                0 => String::new(),
                1 => format!(": region {} is wholly out of reach", ids[0]),
                _ => format!(": regions {} are wholly out of reach", ids.join(", ")),
            }
        };
        let mut count = vec![0usize; self.categories];
        for o in &self.objects {
            count[o.category] += 1;
        }
        for (k, &n) in count.iter().enumerate() {
            let held: usize = self
                .regions
                .iter()
                .zip(&areas)
                .filter(|(_, &a)| a > 0.0)
                .map(|(r, _)| r.capacity[k])
                .fold(0usize, usize::saturating_add);
            if n > held {
                let lost: Vec<usize> =
                    unreachable.iter().copied().filter(|&j| self.regions[j].capacity[k] > 0).collect();
                let field = lost.first().map_or("regions[].capacity".to_string(), |j| format!("regions[{j}]"));
                return Err(infeasible(
                    field,
                    format!(
                        "category {k} has {n} objects but the reachable regions hold at most {held} of it{}",
                        named(&lost)
                    ),
                ));
            }
        }
        let need: Real = self.objects.iter().map(|o| self.shapes[o.shape].area()).sum();
        let have: Real = areas.iter().sum();
        if need > have {
            let field = unreachable.first().map_or("regions".to_string(), |j| format!("regions[{j}]"));
            return Err(infeasible(
                field,
                format!(
                    "the objects cover {need:.4} m² but the reachable parts of the regions only {have:.4} m²{}",
                    named(&unreachable)
                ),
            ));
        }
        Ok(())
    }
}

impl State {
    /// Validates a description against the contract; the first problem found is returned.
    pub fn new(d: &SceneDesc) -> Result<State, SceneError> {
        if d.categories < 1 || d.categories > 1_000_000 {
            return Err(invalid("categories", format!("{} must be between 1 and 1000000", d.categories)));
        }
        let categories = d.categories as usize;
        let base = point("robot.base", d.base)?;
        let home = match d.home {
            Some(h) => point("robot.home", h)?,
            None => base,
        };
        let reach = match &d.reach {
            ReachDesc::Annulus(annulus) => {
                let r_min = finite("robot.reach.annulus[0]", annulus[0], MAX_COORD)?;
                let r_max = finite("robot.reach.annulus[1]", annulus[1], MAX_COORD)?;
                if r_min < 0.0 {
                    return Err(invalid("robot.reach.annulus[0]", format!("inner radius {r_min} is negative")));
                }
                if r_max <= r_min {
                    return Err(invalid(
                        "robot.reach.annulus",
                        format!("inverted or empty annulus [{r_min}, {r_max}]"),
                    ));
                }
                Reach::new(Annulus { base, r_min, r_max })
            }
            ReachDesc::Arm(a) => Reach::new(arm_reach(a, d.base, home, &d.objects)?),
        };
        let heights = match reach.arm() {
            Some(a) => a.object_heights.clone(),
            None => object_heights(&d.objects, None)?,
        };
        let pusher = Pusher {
            width: positive_length("pusher.width", d.pusher_width)?,
            thickness: positive_length("pusher.thickness", d.pusher_thickness)?,
        };
        let friction = match d.friction {
            Some(f) => {
                let f = finite("friction", f, 100.0)?;
                if f < 0.0 {
                    return Err(invalid("friction", format!("{f} is negative")));
                }
                f
            }
            None => DEFAULT_FRICTION,
        };

        let mut regions = Vec::with_capacity(d.regions.len());
        for (j, r) in d.regions.iter().enumerate() {
            let f = format!("regions[{j}]");
            if r.id.is_empty() {
                return Err(invalid(format!("{f}.id"), "is empty"));
            }
            if let Some(k) = d.regions[..j].iter().position(|q| q.id == r.id) {
                return Err(invalid(format!("{f}.id"), format!("duplicate id {:?} (also regions[{k}])", r.id)));
            }
            let polygon = polygon(&format!("{f}.polygon"), &r.polygon)?;
            if r.capacity.len() != categories {
                return Err(invalid(
                    format!("{f}.capacity"),
                    format!("has {} entries, needs one per category ({categories})", r.capacity.len()),
                ));
            }
            let mut capacity = Vec::with_capacity(categories);
            for (k, &c) in r.capacity.iter().enumerate() {
                if c < 0 {
                    return Err(invalid(format!("{f}.capacity[{k}]"), format!("{c} is negative")));
                }
                capacity.push(usize::try_from(c).unwrap_or(usize::MAX));
            }
            regions.push(Region { id: r.id.clone(), polygon, capacity });
        }
        for a in 0..regions.len() {
            for b in a + 1..regions.len() {
                let (pa, pb) = (&regions[a].polygon, &regions[b].polygon);
                let (ia, ib) = (&regions[a].id, &regions[b].id);
                if pa.closer_than(pb, 0.0) {
                    return Err(invalid(
                        format!("regions[{b}].polygon"),
                        format!("regions {ia} and {ib} overlap or touch (regions must be disjoint)"),
                    ));
                }
                // Otherwise a point could count as inside both, and J = 0 would not mean sorted.
                let gap = pa.distance_to(pb);
                if gap <= 2.0 * MEMBERSHIP_TOL {
                    return Err(invalid(
                        format!("regions[{b}].polygon"),
                        format!(
                            "regions {ia} and {ib} are {gap:e} m apart (a point within {MEMBERSHIP_TOL:e} m of a region counts as inside it, so regions must be more than {:e} m apart)",
                            2.0 * MEMBERSHIP_TOL
                        ),
                    ));
                }
            }
        }

        let mut shapes: Vec<ConvexPolygon> = Vec::new();
        let mut shape_keys: Vec<Vec<u64>> = Vec::new();
        let mut objects = Vec::with_capacity(d.objects.len());
        let mut poses = Vec::with_capacity(d.objects.len());
        let mut ids = std::collections::BTreeMap::new();
        for (i, o) in d.objects.iter().enumerate() {
            let f = format!("objects[{i}]");
            if o.id.is_empty() {
                return Err(invalid(format!("{f}.id"), "is empty"));
            }
            if let Some(k) = ids.insert(o.id.as_str(), i) {
                return Err(invalid(format!("{f}.id"), format!("duplicate id {:?} (also objects[{k}])", o.id)));
            }
            if o.category < 0 || o.category >= d.categories {
                return Err(invalid(
                    format!("{f}.category"),
                    format!("{} is out of range 0..{}", o.category, categories - 1),
                ));
            }
            let shape = match &o.shape {
                ShapeDesc::Box { w, h } => {
                    let w = positive_length(&format!("{f}.shape.box[0]"), *w)?;
                    let h = positive_length(&format!("{f}.shape.box[1]"), *h)?;
                    ConvexPolygon::rectangle(w, h).map_err(|e| invalid(format!("{f}.shape.box"), e.to_string()))?
                }
                ShapeDesc::Polygon(pts) => {
                    let p = polygon(&format!("{f}.shape.polygon"), pts)?;
                    if p.bounding_radius() > 100.0 {
                        return Err(invalid(format!("{f}.shape.polygon"), "is absurdly large (over 100 m)"));
                    }
                    p
                }
            };
            poses.push(object_pose(&format!("{f}.pose"), &o.id, o.pose, &reach)?);
            let key: Vec<u64> = shape.vertices().iter().flat_map(|p| [p.x.to_bits(), p.y.to_bits()]).collect();
            let s = match shape_keys.iter().position(|k| *k == key) {
                Some(s) => s,
                None => {
                    shape_keys.push(key);
                    shapes.push(shape);
                    shapes.len() - 1
                }
            };
            objects.push(Object { id: o.id.clone(), category: o.category as usize, shape: s, height: heights[i] });
        }
        if !objects.is_empty() && regions.is_empty() {
            return Err(infeasible("regions", "there are objects but no target region"));
        }
        let push_z = push_height(&reach, &objects);
        let tips =
            (objects.iter()).map(|o| crate::tipping::tips(&shapes[o.shape], o.height, push_z, friction)).collect();
        let cache = crate::scene_cache::SceneCache::default();
        let validated =
            Scene { categories, shapes, objects, regions, reach, home, pusher, friction, tips, push_z, cache };
        let state = State { scene: Arc::new(validated), poses };
        state.check_overlaps(|i| format!("objects[{i}].pose"))?;
        state.scene.check_capacities()?;
        Ok(state)
    }

    /// The same scene with the objects at `poses` (scene order): a new state, checked by
    /// the rules `State::new` applies to poses (finite, reachable, no overlap beyond
    /// [`MAX_PENETRATION`]). Errors name the field `poses[i]` (`poses[i][k]` for one number).
    /// The other rules do not depend on poses, so a state built by `State::new` from the
    /// same description with these poses is accepted exactly when this is, and is equal.
    pub fn with_poses(&self, poses: &[Pose]) -> Result<State, SceneError> {
        if poses.len() != self.poses.len() {
            return Err(invalid(
                "poses",
                format!("has {} poses, the scene has {} objects", poses.len(), self.poses.len()),
            ));
        }
        let objects = self.scene.objects.iter().zip(poses).enumerate();
        let poses = objects
            .map(|(i, (o, p))| object_pose(&format!("poses[{i}]"), &o.id, [p.x, p.y, p.theta], &self.scene.reach))
            .collect::<Result<Vec<Pose>, SceneError>>()?;
        let state = State { scene: self.scene.clone(), poses };
        state.check_overlaps(|i| format!("poses[{i}]"))?;
        Ok(state)
    }

    /// What placements cache of the scene (`scene_cache.rs`).
    pub(crate) fn cache(&self) -> &crate::scene_cache::SceneCache {
        &self.scene.cache
    }

    /// The index of `shape` in [`State::shapes`] when it is one of them (by address), so
    /// that what depends on the shape alone can be cached.
    pub(crate) fn shape_index(&self, shape: &ConvexPolygon) -> Option<usize> {
        self.shapes().iter().position(|s| std::ptr::eq(s, shape))
    }

    /// The scene, shared by every state of it.
    pub fn scene(&self) -> &Arc<Scene> {
        &self.scene
    }

    /// The poses, in object order: the state.
    pub fn poses(&self) -> &[Pose] {
        &self.poses
    }

    /// The poses' bits, in object order: a state's key in the planner's memos.
    pub(crate) fn pose_bits(&self) -> Vec<u64> {
        self.poses.iter().flat_map(Pose::bits).collect()
    }

    /// Object i's pose.
    pub fn pose(&self, i: usize) -> Pose {
        self.poses[i]
    }

    /// Moves object i to `pose`, unchecked: a state the planner predicts or a simulator
    /// reports ([`State::with_poses`] checks an observed one).
    pub fn set_pose(&mut self, i: usize, pose: Pose) {
        self.poses[i] = pose;
    }

    /// Moves every object (scene order), unchecked as [`State::set_pose`]; `poses` has one
    /// pose per object.
    pub fn set_poses(&mut self, poses: &[Pose]) {
        self.poses.copy_from_slice(poses);
    }

    /// [`Scene::categories`].
    pub fn categories(&self) -> usize {
        self.scene.categories
    }

    /// [`Scene::shapes`].
    pub fn shapes(&self) -> &[ConvexPolygon] {
        &self.scene.shapes
    }

    /// [`Scene::objects`] (their poses are [`State::poses`]).
    pub fn objects(&self) -> &[Object] {
        &self.scene.objects
    }

    /// [`Scene::regions`].
    pub fn regions(&self) -> &[Region] {
        &self.scene.regions
    }

    /// [`Scene::height`].
    pub fn height(&self, i: usize) -> Real {
        self.scene.height(i)
    }

    /// [`Scene::tips`].
    pub fn tips(&self, i: usize) -> bool {
        self.scene.tips(i)
    }

    /// [`Scene::push_z`].
    pub fn push_z(&self) -> Real {
        self.scene.push_z()
    }

    /// [`Scene::region_of`].
    pub fn region_of(&self, p: &Point) -> Option<usize> {
        self.scene.region_of(p)
    }

    /// [`Scene::reach`].
    pub fn reach(&self) -> &Reach {
        &self.scene.reach
    }

    /// [`Scene::home`].
    pub fn home(&self) -> Point {
        self.scene.home
    }

    /// [`Scene::pusher`].
    pub fn pusher(&self) -> &Pusher {
        &self.scene.pusher
    }

    /// [`Scene::friction`].
    pub fn friction(&self) -> Real {
        self.scene.friction
    }

    /// [`Scene::bounding_radius`].
    pub fn bounding_radius(&self) -> Real {
        self.scene.bounding_radius()
    }

    /// [`Scene::reachable_area`].
    pub fn reachable_area(&self, j: usize) -> Real {
        self.scene.reachable_area(j)
    }

    /// The object's polygon placed at its pose.
    pub fn placed(&self, i: usize) -> ConvexPolygon {
        self.scene.placed_at(i, &self.poses[i])
    }

    /// Pairs of objects whose bounding discs come within `margin`, ascending.
    pub fn near_pairs(&self, margin: Real) -> Vec<(usize, usize)> {
        let shapes = &self.scene.shapes;
        let discs: Vec<(Point, Real)> = (self.scene.objects.iter().zip(&self.poses))
            .map(|(o, p)| (p.point(), shapes[o.shape].bounding_radius()))
            .collect();
        disc_pairs(&discs, margin)
    }

    /// `field(i)` names object i's pose in errors.
    fn check_overlaps(&self, field: impl Fn(usize) -> String) -> Result<(), SceneError> {
        for (a, b) in self.near_pairs(0.0) {
            let depth = self.placed(a).penetration_depth(&self.placed(b));
            if depth > MAX_PENETRATION {
                return Err(invalid(
                    field(b),
                    format!(
                        "objects {} and {} overlap by {:.1} mm (more than {:.0} mm)",
                        self.scene.objects[a].id,
                        self.scene.objects[b].id,
                        depth * 1e3,
                        MAX_PENETRATION * 1e3
                    ),
                ));
            }
        }
        Ok(())
    }
}

/// For unit tests: a seeded mixed-shape, mixed-label scene (`generate`) with every other
/// object moved into a region, so that placements get blocked and some regions crowd.
#[cfg(test)]
pub(crate) fn crowded_scene(seed: u64, n: usize, regions: usize, cluster: Real) -> State {
    use crate::generate::{generate, GenParams, Labels, Shapes};
    let p =
        GenParams { n, regions, shapes: Shapes::Mixed, labels: Labels::Mixed, cluster, seed, ..GenParams::default() };
    let mut scene = State::new(&generate(&p).expect("a generated scene")).expect("valid");
    for i in (0..scene.objects().len()).step_by(2) {
        let (lo, hi) = scene.regions()[i % regions].polygon.aabb();
        let f = (i as Real * 0.618).fract();
        let mut pose = scene.pose(i);
        (pose.x, pose.y) = (lo.x + (hi.x - lo.x) * f, lo.y + (hi.y - lo.y) * (1.0 - f));
        scene.set_pose(i, pose);
    }
    scene
}

/// For unit tests: square boxes of side `side` at `poses` (category 0), one region
/// `polygon` that holds them all, reach `annulus` about the origin.
#[cfg(test)]
pub(crate) fn boxes_scene(side: Real, poses: &[[Real; 3]], polygon: Vec<[Real; 2]>, annulus: [Real; 2]) -> State {
    let objects = poses
        .iter()
        .enumerate()
        .map(|(k, &pose)| ObjectDesc {
            id: format!("o{k}"),
            category: 0,
            shape: ShapeDesc::Box { w: side, h: side },
            pose,
            height: None,
        })
        .collect();
    State::new(&SceneDesc {
        categories: 1,
        objects,
        regions: vec![RegionDesc { id: "r".into(), polygon, capacity: vec![poses.len() as i64] }],
        base: [0.0, 0.0],
        reach: ReachDesc::Annulus(annulus),
        home: None,
        pusher_width: 0.08,
        pusher_thickness: 0.02,
        friction: None,
    })
    .expect("a valid test scene")
}

/// [`Scene::push_z`] of a scene with `reach` and `objects`.
fn push_height(reach: &Reach, objects: &[Object]) -> Real {
    match reach.arm() {
        Some(a) => a.heights.push,
        None => objects.iter().map(|o| o.height / 2.0).fold(Heights::default().push, Real::min),
    }
}

/// Each object's height (`objects[i].height`), checked: positive and finite, and in an arm
/// scene (`arm`) above `push_z`, where the bar's lower edge is, and below `transit_z`,
/// where the tool travels; absent, the arm's `grasp_z` or [`DEFAULT_HEIGHT`].
fn object_heights(objects: &[ObjectDesc], arm: Option<&Heights>) -> Result<Vec<Real>, SceneError> {
    let default = arm.map_or(DEFAULT_HEIGHT, |h| h.grasp);
    let mut out = Vec::with_capacity(objects.len());
    for (i, o) in objects.iter().enumerate() {
        let Some(v) = o.height else {
            out.push(default);
            continue;
        };
        let f = format!("objects[{i}].height");
        let v = positive_length(&f, v)?;
        if let Some(h) = arm {
            if v <= h.push {
                return Err(invalid(
                    f,
                    format!(
                        "{v} must be above robot.reach.arm.push_z ({}): the bar's lower edge must be below the object's top to push it",
                        h.push
                    ),
                ));
            }
            if v >= h.transit {
                return Err(invalid(
                    f,
                    format!(
                        "{v} must be below robot.reach.arm.transit_z ({}): the tool travels above the objects",
                        h.transit
                    ),
                ));
            }
        }
        out.push(v);
    }
    Ok(out)
}

/// The arm of `robot.reach.arm`, checked, with its maps built at `grasp_z`, `push_z` and
/// every height of `objects`.
fn arm_reach(a: &ArmDesc, base: [Real; 2], home: Point, objects: &[ObjectDesc]) -> Result<ArmReach, SceneError> {
    let f = "robot.reach.arm";
    let chain = match &a.model {
        ArmModel::Builtin(name) if name == "tx90" => Chain::tx90(),
        ArmModel::Builtin(name) => {
            return Err(invalid(
                format!("{f}.model"),
                format!("unknown arm model {name:?} (built in: \"tx90\"; or {{\"urdf\": PATH, \"tip\": LINK}})"),
            ));
        }
        ArmModel::Urdf { path, .. } => {
            return Err(invalid(
                format!("{f}.model.urdf"),
                format!("the URDF {path:?} was not read (the caller loads it)"),
            ));
        }
        ArmModel::Chain { chain, .. } => chain.clone(),
    };
    let num = |name: &str, v: Option<Real>, default: Real, max: Real| {
        finite(&format!("{f}.{name}"), v.unwrap_or(default), max)
    };
    let mount_z = num("mount_z", a.mount_z, 0.0, 10.0)?;
    let yaw = num("yaw", a.yaw, 0.0, 1.0e3)?;
    let tool = num("tool", a.tool, DEFAULT_TOOL, 10.0)?;
    if tool <= 0.0 {
        return Err(invalid(format!("{f}.tool"), format!("{tool} must be a positive length (flange to tool tip)")));
    }
    let def = Heights::default();
    let heights = Heights {
        grasp: num("grasp_z", a.grasp_z, def.grasp, 10.0)?,
        push: num("push_z", a.push_z, def.push, 10.0)?,
        transit: num("transit_z", a.transit_z, def.transit, 10.0)?,
    };
    for (name, v) in [("grasp_z", heights.grasp), ("push_z", heights.push)] {
        if v <= 0.0 {
            return Err(invalid(format!("{f}.{name}"), format!("{v} must be above the table (positive)")));
        }
        if heights.transit <= v {
            return Err(invalid(
                format!("{f}.transit_z"),
                format!("{} must be above {name} ({v}): the tool travels above where it acts", heights.transit),
            ));
        }
    }
    // The bar's lower edge (at push_z) must be below an object's top (grasp_z) to touch it.
    if heights.push >= heights.grasp {
        return Err(invalid(
            format!("{f}.push_z"),
            format!(
                "{} must be below grasp_z ({}): the bar's lower edge must be below an object's top to push it",
                heights.push, heights.grasp
            ),
        ));
    }
    let tops = object_heights(objects, Some(&heights))?;
    let arm = Arm::new(chain, base, mount_z, yaw, tool);
    let reach = ArmReach::with_objects(arm, heights, tops, home, &MapOptions::default());
    // Every plan's arm starts there (FORMATS.md: "the arm at home, at transit_z").
    if crate::arm::motion::home_joints(&reach, &home).is_err() {
        return Err(infeasible(
            "robot.home",
            format!(
                "the arm cannot put its tool tip at home ({}, {}) at transit_z {} pointing down",
                home.x, home.y, heights.transit
            ),
        ));
    }
    Ok(reach)
}

/// Pairs of discs (centre, radius) that come within `margin` of each other, ascending,
/// found by a sweep along x.
pub fn disc_pairs(discs: &[(Point, Real)], margin: Real) -> Vec<(usize, usize)> {
    let mut order: Vec<(Real, Real, usize)> = discs
        .iter()
        .enumerate()
        .map(|(i, (c, r))| {
            let r = r + margin;
            (c.x - r, c.x + r, i)
        })
        .collect();
    order.sort_by(|a, b| a.0.total_cmp(&b.0).then(a.2.cmp(&b.2)));
    let mut pairs = Vec::new();
    for (k, &(_, hi, i)) in order.iter().enumerate() {
        for &(lo2, _, j) in &order[k + 1..] {
            if lo2 > hi {
                break;
            }
            let ((a, ra), (b, rb)) = (discs[i], discs[j]);
            if (a - b).norm() <= ra + rb + margin {
                pairs.push((i.min(j), i.max(j)));
            }
        }
    }
    pairs.sort_unstable();
    pairs
}

#[cfg(test)]
mod tests {
    use super::*;

    fn boxes(heights: &[Option<Real>]) -> Vec<ObjectDesc> {
        (heights.iter().enumerate())
            .map(|(k, &height)| ObjectDesc {
                id: format!("o{k}"),
                category: 0,
                shape: ShapeDesc::Box { w: 0.05, h: 0.05 },
                pose: [0.1 * k as Real, 0.5, 0.0],
                height,
            })
            .collect()
    }

    fn rejected(heights: &[Option<Real>], arm: Option<&Heights>) -> String {
        match object_heights(&boxes(heights), arm) {
            Err(SceneError::Invalid { field, problem }) => format!("{field}: {problem}"),
            other => panic!("accepted: {other:?}"),
        }
    }

    /// Issue 21: absent heights take the arm's `grasp_z` (0.05 without an arm); each bad
    /// height is named, the first one found.
    #[test]
    fn object_heights_default_and_reject() {
        let arm = Heights { grasp: 0.07, push: 0.02, transit: 0.12 };
        assert_eq!(object_heights(&boxes(&[None, Some(0.03)]), None).unwrap(), [DEFAULT_HEIGHT, 0.03]);
        assert_eq!(object_heights(&boxes(&[None, Some(0.03)]), Some(&arm)).unwrap(), [0.07, 0.03]);
        // Without an arm nothing bounds a height but sense: 0.5 m is fine, 0.01 m too.
        assert_eq!(object_heights(&boxes(&[Some(0.5), Some(0.01)]), None).unwrap(), [0.5, 0.01]);
        let bad = |h: Real| [None, Some(0.04), Some(h)];
        assert!(rejected(&bad(0.0), None).starts_with("objects[2].height: 0 must be positive"));
        assert!(rejected(&bad(-0.02), None).starts_with("objects[2].height: -0.02 must be positive"));
        assert!(rejected(&bad(Real::NAN), None).starts_with("objects[2].height: NaN is not a finite number"));
        assert!(rejected(&bad(Real::INFINITY), None).starts_with("objects[2].height: inf is not a finite"));
        assert!(rejected(&bad(0.02), Some(&arm)).starts_with("objects[2].height: 0.02 must be above"));
        assert!(rejected(&bad(0.019), Some(&arm)).contains("push_z (0.02)"));
        assert!(rejected(&bad(0.12), Some(&arm)).starts_with("objects[2].height: 0.12 must be below"));
        assert!(rejected(&bad(0.2), Some(&arm)).contains("transit_z (0.12)"));
        // Just inside either bound is fine.
        let ok = object_heights(&boxes(&[Some(0.0201), Some(0.1199)]), Some(&arm)).unwrap();
        assert_eq!(ok, [0.0201, 0.1199]);
    }

    /// The resolved heights reach the problem in scene order.
    #[test]
    fn a_scene_keeps_each_objects_height() {
        let d = SceneDesc {
            categories: 1,
            objects: boxes(&[None, Some(0.03), Some(0.2)]),
            regions: vec![RegionDesc {
                id: "r".into(),
                polygon: vec![[-0.5, 1.0], [0.5, 1.0], [0.5, 1.5], [-0.5, 1.5]],
                capacity: vec![3],
            }],
            base: [0.0, 0.0],
            reach: ReachDesc::Annulus([0.1, 2.0]),
            home: None,
            pusher_width: 0.08,
            pusher_thickness: 0.02,
            friction: None,
        };
        let s = State::new(&d).unwrap();
        assert_eq!((0..3).map(|i| s.height(i)).collect::<Vec<_>>(), [DEFAULT_HEIGHT, 0.03, 0.2]);
        assert_eq!(s.objects()[2].height, 0.2);
        let mut bad = d.clone();
        bad.objects[1].height = Some(Real::NAN);
        let e = State::new(&bad).unwrap_err();
        assert!(matches!(e, SceneError::Invalid { ref field, .. } if field == "objects[1].height"), "{e}");
    }
}
