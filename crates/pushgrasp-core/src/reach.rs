//! Where the end effector can act on the table (paper §3.1: reach, traj, range).
//!
//! The contract's two models: an annulus about the robot base ([`Annulus`], here), and an
//! arm's inverse-kinematics map (`arm::ArmReach`, which implements the trait from above);
//! [`Reach`] is the one a scene has, of any model.

use crate::math::{Point, Real, Vector};
use std::any::Any;
use std::fmt::Debug;
use std::sync::Arc;

/// The paper's three reachability queries.
pub trait Reachability {
    /// `reach(x)`: whether the end effector can act at `x`.
    fn reach(&self, x: &Point) -> bool;

    /// Whether the end effector can act everywhere within `margin` of `x`. The default
    /// tests `x` and eight points around it at that distance (an approximation of the
    /// exact test, which implementations can give).
    fn reach_within(&self, x: &Point, margin: Real) -> bool {
        self.reach(x)
            && (0..8).all(|k| {
                let a = std::f64::consts::FRAC_PI_4 * k as Real;
                self.reach(&(x + Vector::new(a.cos(), a.sin()) * margin))
            })
    }

    /// `traj(x, y)`: a planar path from `x` to `y` (waypoints, both ends included), if any.
    fn traj(&self, x: &Point, y: &Point) -> Option<Vec<Point>> {
        (self.reach(x) && self.reach(y)).then(|| vec![*x, *y])
    }

    /// The parameter intervals `[a, b]`, ascending and disjoint, where `x + s d` is
    /// reachable (unit `d`).
    fn intervals(&self, x: &Point, d: &Vector) -> Vec<(Real, Real)>;

    /// `range(x, d)`: the interval `(a, b)`, `a <= 0 <= b`, of the longest straight motion
    /// through `x` along unit `d` that stays reachable all along; `None` if `x` is unreachable.
    fn range(&self, x: &Point, d: &Vector) -> Option<(Real, Real)> {
        if !self.reach(x) {
            return None;
        }
        let (a, b) = self.intervals(x, d).into_iter().find(|&(a, b)| a <= TOL && b >= -TOL)?;
        Some((a.min(0.0), b.max(0.0)))
    }

    /// A box `(lo, hi)` that holds every reachable point.
    fn bounds(&self) -> (Point, Point);

    /// A disc `(centre, radius)` that holds every reachable point: by default the one
    /// around [`Reachability::bounds`].
    fn bounding_disc(&self) -> (Point, Real) {
        let (lo, hi) = self.bounds();
        (nalgebra::center(&lo, &hi), (hi - lo).norm() / 2.0)
    }

    /// The robot's base on the table: by default the centre of [`Reachability::bounds`].
    fn base(&self) -> Point {
        let (lo, hi) = self.bounds();
        nalgebra::center(&lo, &hi)
    }

    /// What the reachable set is, for a message saying a point is out of it.
    fn describe(&self) -> String {
        "outside the reachable set".into()
    }
}

/// A scene's reach: any [`Reachability`] model (the contract's annulus or arm, or another
/// one built with [`Reach::new`]), shared, so that an arm's maps are built once per scene
/// and cloning a scene copies a pointer. The models live below it and it knows none of
/// them: [`Reach::model`] gives the concrete one back (`arm()` is the arm's own accessor).
#[derive(Clone, Debug)]
pub struct Reach(Arc<dyn Model>);

/// What [`Reach`] needs of a model beyond the queries: to be shared across threads, shown,
/// and given back as its concrete type.
trait Model: Reachability + Debug + Send + Sync {
    fn as_any(&self) -> &dyn Any;
}

impl<T: Reachability + Debug + Send + Sync + 'static> Model for T {
    fn as_any(&self) -> &dyn Any {
        self
    }
}

impl Reach {
    /// A scene's reach answered by `model`.
    pub fn new<R: Reachability + Debug + Send + Sync + 'static>(model: R) -> Reach {
        Reach(Arc::new(model))
    }

    /// The model as its concrete type `R`, if it is one.
    pub fn model<R: 'static>(&self) -> Option<&R> {
        self.0.as_any().downcast_ref()
    }

    /// The annulus, for an annulus scene.
    pub fn annulus(&self) -> Option<&Annulus> {
        self.model()
    }

    /// The robot's base on the table (`robot.base`).
    pub fn base(&self) -> Point {
        self.0.base()
    }

    /// What the reachable set is, for a message saying a point is out of it.
    pub(crate) fn describe(&self) -> String {
        self.0.describe()
    }
}

impl Reachability for Reach {
    fn reach(&self, x: &Point) -> bool {
        self.0.reach(x)
    }

    fn reach_within(&self, x: &Point, margin: Real) -> bool {
        self.0.reach_within(x, margin)
    }

    fn traj(&self, x: &Point, y: &Point) -> Option<Vec<Point>> {
        self.0.traj(x, y)
    }

    fn intervals(&self, x: &Point, d: &Vector) -> Vec<(Real, Real)> {
        self.0.intervals(x, d)
    }

    fn range(&self, x: &Point, d: &Vector) -> Option<(Real, Real)> {
        self.0.range(x, d)
    }

    fn bounds(&self) -> (Point, Point) {
        self.0.bounds()
    }

    fn bounding_disc(&self) -> (Point, Real) {
        self.0.bounding_disc()
    }

    fn base(&self) -> Point {
        self.0.base()
    }

    fn describe(&self) -> String {
        self.0.describe()
    }
}

/// Reachable set `r_min <= |x - base| <= r_max`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Annulus {
    /// The centre: the robot base (metres).
    pub base: Point,
    /// The inner radius (metres).
    pub r_min: Real,
    /// The outer radius (metres).
    pub r_max: Real,
}

/// Slack for points computed on the annulus boundary itself.
const TOL: Real = 1e-9;

impl Annulus {
    /// Where the line `x + s d` is at distance `r` from the base: `s` roots, if it gets there.
    fn crossings(&self, x: &Point, d: &Vector, r: Real) -> Option<(Real, Real)> {
        let w = x - self.base;
        let b = w.dot(d);
        let c = w.norm_squared() - r * r;
        let disc = b * b - c;
        (disc >= 0.0).then(|| (-b - disc.sqrt(), -b + disc.sqrt()))
    }
}

impl Reachability for Annulus {
    fn reach(&self, x: &Point) -> bool {
        let r = (x - self.base).norm();
        r >= self.r_min - TOL && r <= self.r_max + TOL
    }

    fn reach_within(&self, x: &Point, margin: Real) -> bool {
        let r = (x - self.base).norm();
        r >= self.r_min + margin - TOL && r <= self.r_max - margin + TOL
    }

    fn traj(&self, x: &Point, y: &Point) -> Option<Vec<Point>> {
        // Transfers happen lifted above the table, so the straight segment is the path.
        (self.reach(x) && self.reach(y)).then(|| vec![*x, *y])
    }

    fn intervals(&self, x: &Point, d: &Vector) -> Vec<(Real, Real)> {
        let Some((a, b)) = self.crossings(x, d, self.r_max) else {
            return Vec::new();
        };
        match self.crossings(x, d, self.r_min) {
            // The inner disc is forbidden on (s0, s1).
            Some((s0, s1)) if self.r_min > 0.0 => vec![(a, s0), (s1, b)],
            _ => vec![(a, b)],
        }
    }

    fn bounds(&self) -> (Point, Point) {
        let (b, r) = (self.base, self.r_max);
        (Point::new(b.x - r, b.y - r), Point::new(b.x + r, b.y + r))
    }
    fn bounding_disc(&self) -> (Point, Real) {
        (self.base, self.r_max)
    }

    fn base(&self) -> Point {
        self.base
    }

    fn describe(&self) -> String {
        format!("reach annulus [{}, {}]", self.r_min, self.r_max)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The annulus's exact test against the trait's default (eight points around).
    #[test]
    fn reach_within_keeps_the_margin() {
        struct Sampled(Annulus);
        impl Reachability for Sampled {
            fn reach(&self, x: &Point) -> bool {
                self.0.reach(x)
            }
            fn intervals(&self, x: &Point, d: &Vector) -> Vec<(Real, Real)> {
                self.0.intervals(x, d)
            }
            fn bounds(&self) -> (Point, Point) {
                self.0.bounds()
            }
        }
        let a = Annulus { base: Point::origin(), r_min: 0.5, r_max: 2.0 };
        for k in 0..=400 {
            let x = Point::new(0.3 + 1.9 * k as Real / 400.0, 0.01 * k as Real);
            let r = x.coords.norm();
            let want = (0.52..=1.98).contains(&r);
            assert_eq!(a.reach_within(&x, 0.02), want, "exact at r = {r}");
            // On a ray from the base the eight points include the nearest ones to the rims.
            // The default: never a point out of reach, or one nearer a rim than the margin
            // by more than the eight points' spacing allows; always one well inside.
            let sampled = Sampled(a).reach_within(&x, 0.02);
            assert!(!sampled || (0.5 + 0.02 * 0.92..=2.0 - 0.02 * 0.92).contains(&r), "sampled at r = {r}");
            assert!(sampled || !(0.53..=1.97).contains(&r), "the default misses r = {r}");
        }
    }

    #[test]
    fn range_stays_in_the_annulus() {
        let a = Annulus { base: Point::origin(), r_min: 0.5, r_max: 2.0 };
        let (lo, hi) = a.range(&Point::new(1.0, 0.0), &Vector::x()).unwrap();
        assert!((hi - 1.0).abs() < 1e-12 && (lo + 0.5).abs() < 1e-12, "{lo} {hi}");
        let (lo, hi) = a.range(&Point::new(0.0, 1.0), &Vector::x()).unwrap();
        let h = (4.0f64 - 1.0).sqrt();
        assert!((hi - h).abs() < 1e-12 && (lo + h).abs() < 1e-12);
        assert!(a.range(&Point::new(0.1, 0.0), &Vector::x()).is_none());
        // Dense twin: every sampled point of the range is reachable.
        for k in 0..=100 {
            let s = lo + (hi - lo) * k as f64 / 100.0;
            assert!(a.reach(&(Point::new(0.0, 1.0) + Vector::x() * s)));
        }
    }
}
