//! The arm's answers to the paper's reachability queries (`Reachability`), from its maps
//! at the grasp and push heights (note 17): `reach` is "some IK branch reaches it at
//! `grasp_z`" (FORMATS.md) and at every other height an object of the scene has (its top,
//! where the tip grasps it), `range` the interval of a line in the push height's resolved set.

use crate::arm::ik::{Arm, Target};
use crate::arm::map::{Layer, MapOptions};
use crate::math::{Point, Point3r, Real, Vector};
use crate::reach::{Reach, Reachability};
use rayon::prelude::*;

/// The tool tip's heights above the table (FORMATS.md: `grasp_z`, `push_z`, `transit_z`).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Heights {
    /// Tip height when grasping (metres).
    pub grasp: Real,
    /// Tip height when pushing (metres).
    pub push: Real,
    /// Tip height when travelling between actions (metres).
    pub transit: Real,
}

impl Default for Heights {
    fn default() -> Self {
        Heights { grasp: 0.05, push: 0.02, transit: 0.12 }
    }
}

/// An arm on the table with its maps.
#[derive(Clone, Debug)]
pub struct ArmReach {
    /// The mounted arm.
    pub arm: Arm,
    /// The tip's working heights.
    pub heights: Heights,
    /// The map at `grasp_z`: where objects may be picked and placed.
    pub grasp: Layer,
    /// The map at `push_z`: its resolved set is where the bar may go.
    pub push: Layer,
    /// The maps at the objects' heights other than `grasp_z`, ascending: `reach` holds at
    /// each of them too, so that any object may be picked or set down at any reachable
    /// point. Empty when every object is `grasp_z` tall (the default).
    pub tops: Vec<Layer>,
    /// Each object's height in scene order (where the tip grasps it); empty for an arm
    /// built without a scene ([`ArmReach::new`]), whose objects are `grasp_z` tall.
    pub object_heights: Vec<Real>,
}

impl ArmReach {
    /// Builds both maps, resolved from the samples nearest `home` (side by side: each is
    /// a pure function of its height, so the maps are those built one after the other).
    pub fn new(arm: Arm, heights: Heights, home: Point, opts: &MapOptions) -> ArmReach {
        ArmReach::with_objects(arm, heights, Vec::new(), home, opts)
    }

    /// [`ArmReach::new`] for objects of heights `object_heights` (scene order): a map is
    /// built at each distinct height other than `grasp_z` too ([`ArmReach::tops`]), all
    /// side by side.
    pub fn with_objects(
        arm: Arm,
        heights: Heights,
        object_heights: Vec<Real>,
        home: Point,
        opts: &MapOptions,
    ) -> ArmReach {
        let mut zs: Vec<Real> =
            object_heights.iter().copied().filter(|z| z.to_bits() != heights.grasp.to_bits()).collect();
        zs.sort_by(Real::total_cmp);
        zs.dedup_by(|a, b| a.to_bits() == b.to_bits());
        let ((grasp, push), tops) = rayon::join(
            || {
                rayon::join(
                    || Layer::build(&arm, heights.grasp, home, opts),
                    || Layer::build(&arm, heights.push, home, opts),
                )
            },
            || zs.par_iter().map(|&z| Layer::build(&arm, z, home, opts)).collect(),
        );
        ArmReach { arm, heights, grasp, push, tops, object_heights }
    }

    /// Object `i`'s height, where the tip grasps it (`grasp_z` for an object this arm was
    /// not built with).
    pub fn object_height(&self, i: usize) -> Real {
        self.object_heights.get(i).copied().unwrap_or(self.heights.grasp)
    }

    /// The map at object `i`'s height: where the tip picks and places it.
    pub fn grasp_layer(&self, i: usize) -> &Layer {
        let z = self.object_height(i);
        self.tops.iter().find(|l| l.z.to_bits() == z.to_bits()).unwrap_or(&self.grasp)
    }

    /// The tallest object's height (`grasp_z` when the arm has no objects): what travel
    /// must clear.
    pub fn tallest(&self) -> Real {
        self.object_heights.iter().copied().reduce(Real::max).unwrap_or(self.heights.grasp)
    }

    /// Joints with the tool tip at `x` on `layer`'s height (yaw free unless given): the
    /// map's interpolation refined by IK, else IK from the cell's samples.
    pub fn joints_at(&self, layer: &Layer, x: &Point, yaw: Option<Real>, near: Option<&[Real]>) -> Option<Vec<Real>> {
        let t = Target { point: Point3r::new(x.x, x.y, layer.z), yaw };
        let mut seeds: Vec<Vec<Real>> = Vec::new();
        if let Some(q) = near {
            seeds.push(q.to_vec());
        }
        seeds.extend(layer.interpolate(x));
        seeds.extend(layer.nearby(x));
        if let Some(yaw) = yaw {
            // A wrist's last joint turns the tool about its own axis: seeds with it turned
            // by the missing yaw (either sense, a turn either way) start at the right yaw.
            let last = self.arm.dof() - 1;
            let j = &self.arm.chain.joints[last];
            let turned: Vec<Vec<Real>> = seeds
                .iter()
                .flat_map(|s| {
                    let miss = wrap_angle(yaw - self.arm.tip(s).yaw());
                    [-1.0, 1.0].into_iter().flat_map(move |sense| {
                        [-1.0, 0.0, 1.0].into_iter().map(move |k| (sense, k)).map(move |(sense, k): (Real, Real)| {
                            let mut q = s.clone();
                            q[last] += sense * miss + k * std::f64::consts::TAU;
                            q
                        })
                    })
                })
                .filter(|q| q[last] >= j.lower && q[last] <= j.upper)
                .collect();
            // Of the solutions, the one whose last joint is nearest the middle of its range:
            // the most room to hold the yaw while the rest of the arm turns along a push.
            let mid = (j.lower + j.upper) / 2.0;
            let best = turned
                .iter()
                .filter_map(|s| self.arm.solve(&t, s, 60))
                .min_by(|a, b| (a[last] - mid).abs().total_cmp(&(b[last] - mid).abs()));
            if best.is_some() {
                return best;
            }
        }
        seeds.iter().find_map(|s| self.arm.solve(&t, s, 60))
    }
}

/// The angle in (-pi, pi].
pub fn wrap_angle(a: Real) -> Real {
    let w = (a + std::f64::consts::PI).rem_euclid(std::f64::consts::TAU) - std::f64::consts::PI;
    if w <= -std::f64::consts::PI {
        w + std::f64::consts::TAU
    } else {
        w
    }
}

impl Reachability for ArmReach {
    fn reach(&self, x: &Point) -> bool {
        self.grasp.reach(x) && self.tops.iter().all(|l| l.reach(x))
    }

    fn intervals(&self, x: &Point, d: &Vector) -> Vec<(Real, Real)> {
        self.push.resolved_intervals(x, d)
    }

    fn range(&self, x: &Point, d: &Vector) -> Option<(Real, Real)> {
        // Only the resolved set is pushable (note 17), so the start must be in it.
        if !self.push.resolved(x) {
            return None;
        }
        let (a, b) = self.intervals(x, d).into_iter().find(|&(a, b)| a <= 1e-9 && b >= -1e-9)?;
        Some((a.min(0.0), b.max(0.0)))
    }

    fn bounds(&self) -> (Point, Point) {
        self.grasp.bounds()
    }

    fn base(&self) -> Point {
        let t = self.arm.base.translation.vector;
        Point::new(t.x, t.y)
    }

    fn describe(&self) -> String {
        if self.tops.is_empty() {
            "no IK solution of the arm puts the tool tip there at grasp_z, pointing down".into()
        } else {
            "no IK solution of the arm puts the tool tip there at grasp_z and at every object's height, pointing down"
                .into()
        }
    }
}

impl Reach {
    /// The arm, for an arm scene. (The arm's accessor lives here, above the reach, so that
    /// the reach knows no model.)
    pub fn arm(&self) -> Option<&ArmReach> {
        self.model()
    }
}
