//! Scalars and math types, from one place (the parry/rapier habit): planar ones for the
//! table, and 3D ones for the arm above it.

pub use nalgebra::{Isometry2, Isometry3, Point2, Point3, Rotation2, Rotation3, Unit, Vector2, Vector3};

/// The scalar used everywhere: metres and radians, double precision.
pub type Real = f64;
/// A point on the table, seen from above.
pub type Point = Point2<Real>;
/// A displacement on the table.
pub type Vector = Vector2<Real>;
/// A rigid planar transform.
pub type Isometry = Isometry2<Real>;
/// A point in the table's 3D frame (z up from the table surface).
pub type Point3r = Point3<Real>;
/// A 3D displacement.
pub type Vector3r = Vector3<Real>;
/// A rigid 3D transform.
pub type Isometry3r = Isometry3<Real>;

/// A planar pose `[x, y, theta]`: the object frame's origin (the reference point) and angle.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Pose {
    /// The reference point's x (metres).
    pub x: Real,
    /// The reference point's y (metres).
    pub y: Real,
    /// The angle of the object's x axis from the table's (radians, counter-clockwise).
    pub theta: Real,
}

impl Pose {
    /// The pose `[x, y, theta]` (metres, radians).
    pub const fn new(x: Real, y: Real, theta: Real) -> Self {
        Self { x, y, theta }
    }

    /// `[x, y, theta]` bit for bit: equal exactly when the poses are the same numbers
    /// (`-0.0` is not `0.0`), as memo and cache keys need.
    pub fn bits(&self) -> [u64; 3] {
        [self.x.to_bits(), self.y.to_bits(), self.theta.to_bits()]
    }

    /// The reference point `o_i` whose membership in a region counts.
    pub fn point(&self) -> Point {
        Point::new(self.x, self.y)
    }

    /// The pose as a rigid transform from the object frame to the table frame.
    pub fn isometry(&self) -> Isometry {
        Isometry::new(Vector::new(self.x, self.y), self.theta)
    }

    /// Maps a point given in the object's own frame to the table frame.
    pub fn apply(&self, local: &Point) -> Point {
        let (s, c) = self.theta.sin_cos();
        Point::new(self.x + c * local.x - s * local.y, self.y + s * local.x + c * local.y)
    }
}

/// 2D cross product `a x b` (z component).
pub(crate) fn cross(a: &Vector, b: &Vector) -> Real {
    a.x * b.y - a.y * b.x
}

/// The unit vector at angle `angle`.
pub fn unit(angle: Real) -> Vector {
    Vector::new(angle.cos(), angle.sin())
}

/// `a` rotated by +90 degrees.
pub(crate) fn perp(a: &Vector) -> Vector {
    Vector::new(-a.y, a.x)
}
