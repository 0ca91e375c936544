//! Planar convex polygons: footprints placed at poses, point membership and distance, and
//! the penetration depth of two footprints (separating axes). Written from the contract,
//! not from the planner's `polygon.rs`.

/// A point or vector in the table's plane.
pub type P2 = [f64; 2];

fn sub(a: P2, b: P2) -> P2 {
    [a[0] - b[0], a[1] - b[1]]
}
fn dot(a: P2, b: P2) -> f64 {
    a[0] * b[0] + a[1] * b[1]
}
fn cross(a: P2, b: P2) -> f64 {
    a[0] * b[1] - a[1] * b[0]
}

/// A convex polygon's vertices, counter-clockwise.
#[derive(Clone, Debug)]
pub struct Convex(pub Vec<P2>);

impl Convex {
    /// The polygon with the given vertices in either winding.
    pub fn new(mut v: Vec<P2>) -> Convex {
        let area2: f64 = (0..v.len()).map(|i| cross(v[i], v[(i + 1) % v.len()])).sum();
        if area2 < 0.0 {
            v.reverse();
        }
        Convex(v)
    }

    /// The polygon moved to pose `[x, y, theta]` (its own frame's origin to `(x, y)`).
    pub fn at(&self, pose: [f64; 3]) -> Convex {
        let (s, c) = pose[2].sin_cos();
        Convex(self.0.iter().map(|p| [pose[0] + c * p[0] - s * p[1], pose[1] + s * p[0] + c * p[1]]).collect())
    }

    /// The Euclidean distance from `p` to the closed polygon (0 inside).
    pub fn distance(&self, p: P2) -> f64 {
        let n = self.0.len();
        let inside = (0..n).all(|i| cross(sub(self.0[(i + 1) % n], self.0[i]), sub(p, self.0[i])) >= 0.0);
        if inside {
            return 0.0;
        }
        (0..n)
            .map(|i| {
                let (a, b) = (self.0[i], self.0[(i + 1) % n]);
                let ab = sub(b, a);
                let t = (dot(sub(p, a), ab) / dot(ab, ab)).clamp(0.0, 1.0);
                let q = [a[0] + t * ab[0], a[1] + t * ab[1]];
                dot(sub(p, q), sub(p, q)).sqrt()
            })
            .fold(f64::INFINITY, f64::min)
    }

    /// The radius of the smallest disc about `c` holding the polygon.
    pub fn radius_about(&self, c: P2) -> f64 {
        self.0.iter().map(|&p| dot(sub(p, c), sub(p, c)).sqrt()).fold(0.0, f64::max)
    }

    /// The area's centroid-free mean of the vertices (a point inside a convex polygon).
    pub fn mean(&self) -> P2 {
        let n = self.0.len() as f64;
        let s = self.0.iter().fold([0.0, 0.0], |a, p| [a[0] + p[0], a[1] + p[1]]);
        [s[0] / n, s[1] / n]
    }
}

/// How deep two convex polygons overlap: the least distance one must move to separate them
/// (0 when they are apart or touch). By separating axes: the minimum, over both polygons'
/// edge normals, of how far `b` must move along the normal, either way, to leave `a`'s
/// projection (the projections' overlap only when neither holds the other).
pub fn penetration(a: &Convex, b: &Convex) -> f64 {
    let mut depth = f64::INFINITY;
    for poly in [a, b] {
        let n = poly.0.len();
        for i in 0..n {
            let e = sub(poly.0[(i + 1) % n], poly.0[i]);
            let len = dot(e, e).sqrt();
            if len == 0.0 {
                continue;
            }
            let axis = [e[1] / len, -e[0] / len];
            let span = |q: &Convex| {
                q.0.iter()
                    .map(|&p| dot(p, axis))
                    .fold((f64::INFINITY, f64::NEG_INFINITY), |(lo, hi), x| (lo.min(x), hi.max(x)))
            };
            let ((alo, ahi), (blo, bhi)) = (span(a), span(b));
            let overlap = (ahi - blo).min(bhi - alo);
            if overlap <= 0.0 {
                return 0.0;
            }
            depth = depth.min(overlap);
        }
    }
    depth
}

#[cfg(test)]
mod tests {
    use super::*;

    fn square(h: f64) -> Convex {
        Convex::new(vec![[-h, -h], [h, -h], [h, h], [-h, h]])
    }

    #[test]
    fn distances_by_hand() {
        let s = square(1.0);
        assert_eq!(s.distance([0.5, 0.5]), 0.0);
        assert!((s.distance([3.0, 0.0]) - 2.0).abs() < 1e-12);
        assert!((s.distance([4.0, 5.0]) - 5.0).abs() < 1e-12);
        // Clockwise input is turned around, not read inside out.
        let cw = Convex::new(vec![[-1.0, -1.0], [-1.0, 1.0], [1.0, 1.0], [1.0, -1.0]]);
        assert_eq!(cw.distance([0.0, 0.0]), 0.0);
    }

    #[test]
    fn penetration_by_hand() {
        let a = square(0.025);
        assert!((penetration(&a, &a.at([0.047, 0.0, 0.0])) - 0.003).abs() < 1e-12);
        assert_eq!(penetration(&a, &a.at([0.05, 0.0, 0.0])), 0.0);
        assert_eq!(penetration(&a, &a.at([0.2, 0.1, 0.3])), 0.0);
        // A square turned 45 degrees, corner 1 mm into the other's side.
        let d = 0.025 + 0.025 * 2f64.sqrt() - 0.001;
        assert!((penetration(&a, &a.at([d, 0.0, std::f64::consts::FRAC_PI_4])) - 0.001).abs() < 1e-9);
        // A 1 cm square inside the 5 cm one, 5 mm from its right side: it leaves after
        // 1.5 cm to the right (its projections' overlap, 1 cm, would say less).
        let inner = square(0.005).at([0.015, 0.0, 0.0]);
        assert!((penetration(&a, &inner) - 0.015).abs() < 1e-12);
        assert!((penetration(&inner, &a) - 0.015).abs() < 1e-12);
    }
}
