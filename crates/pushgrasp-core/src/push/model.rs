//! The paper's simplified kinematic push model (§5, note 9), shared by the exact push
//! planner and its dense-sampling ablation.
//!
//! A rectangular bar, orthogonal to the push direction d, its centre at `alpha d + beta n`
//! (n = d rotated +90°), moves `s` along d. Objects lying wholly inside the swept strip and
//! in front of the bar are affected; they translate along d only, starting when the bar or
//! an affected object already moving reaches them (the compression distance, Alg. 2).
//! Every other object is ignored by the model. The bar may not start on an object: its
//! rectangle may not overlap any object's (d, n)-bounding box.

use crate::math::{perp, Point, Real, Vector};
use crate::polygon::ConvexPolygon;
use crate::scene::Pusher;

/// An object's supports along d and n (paper §5.1).
#[derive(Clone, Copy, Debug)]
pub struct Supports {
    pub dmin: Real,
    pub dmax: Real,
    pub nmin: Real,
    pub nmax: Real,
}

/// One push direction with the supports of every object.
pub struct Frame {
    pub d: Vector,
    pub n: Vector,
    pub sup: Vec<Supports>,
}

impl Frame {
    pub fn new(polygons: &[ConvexPolygon], d: Vector) -> Frame {
        let n = perp(&d);
        let sup = polygons
            .iter()
            .map(|p| {
                let (dmin, dmax) = p.support(&d);
                let (nmin, nmax) = p.support(&n);
                Supports { dmin, dmax, nmin, nmax }
            })
            .collect();
        Frame { d, n, sup }
    }

    /// The bar centre's table position for `(alpha, beta)`.
    pub fn point(&self, alpha: Real, beta: Real) -> Point {
        Point::from(self.d * alpha + self.n * beta)
    }

    /// Whether object `i` lies wholly inside the strip swept by a bar centred at `beta`.
    pub fn in_strip(&self, i: usize, beta: Real, bar: &Pusher) -> bool {
        let s = &self.sup[i];
        s.nmin >= beta - bar.width / 2.0 && s.nmax <= beta + bar.width / 2.0
    }

    /// Whether object `i`'s extent across d overlaps the bar's (open intervals).
    pub fn beside(&self, i: usize, beta: Real, bar: &Pusher) -> bool {
        let s = &self.sup[i];
        s.nmin < beta + bar.width / 2.0 && s.nmax > beta - bar.width / 2.0
    }

    /// Whether a bar at `(alpha, beta)` overlaps object `i`'s bounding box.
    pub fn blocks(&self, i: usize, alpha: Real, beta: Real, bar: &Pusher) -> bool {
        let s = &self.sup[i];
        self.beside(i, beta, bar) && s.dmin < alpha + bar.thickness / 2.0 && s.dmax > alpha - bar.thickness / 2.0
    }

    /// The affected objects of a bar at `(alpha, beta)`, ascending.
    pub fn affected(&self, alpha: Real, beta: Real, bar: &Pusher) -> Vec<usize> {
        (0..self.sup.len())
            .filter(|&i| self.in_strip(i, beta, bar) && self.sup[i].dmin >= alpha + bar.thickness / 2.0)
            .collect()
    }
}

/// How far `a` can translate along unit `d` before it touches `b` (+inf if never; 0 if
/// they already touch or overlap): rays from a's vertices along d onto b, and from b's
/// vertices along -d onto a (Alg. 2's raycasts, both ways so that any convex pair apart
/// is exact), and an overlap test for pairs that cross with no vertex inside the other.
pub fn directional_gap(a: &ConvexPolygon, b: &ConvexPolygon, d: &Vector) -> Real {
    let cast = |from: &ConvexPolygon, onto: &ConvexPolygon, dir: Vector| {
        from.vertices().iter().filter_map(|v| onto.ray_hit(v, &dir)).fold(Real::INFINITY, Real::min)
    };
    let gap = cast(a, b, *d).min(cast(b, a, -*d));
    // Polygons that cross with no vertex inside the other (thin ones, within the 3 mm a
    // scene allows) already touch, though no ray from a vertex says so.
    if gap > 0.0 && boxes_overlap(a, b) && a.closer_than(b, 0.0) {
        return 0.0;
    }
    gap
}

fn boxes_overlap(a: &ConvexPolygon, b: &ConvexPolygon) -> bool {
    let ((a0, a1), (b0, b1)) = (a.aabb(), b.aabb());
    a0.x <= b1.x && b0.x <= a1.x && a0.y <= b1.y && b0.y <= a1.y
}

/// Compression distances of the `affected` objects (same order) for a bar whose front
/// face is at `front` along d: shortest paths from the bar through contact gaps, since an
/// object starts to move when the bar or any moving affected object reaches it (Alg. 2).
/// `gap(j, i)` is how far j travels along d before it touches i.
pub fn compression(frame: &Frame, affected: &[usize], front: Real, gap: impl FnMut(usize, usize) -> Real) -> Vec<Real> {
    let (mut dbar, mut done) = (Vec::new(), Vec::new());
    compression_into(frame, affected, front, gap, &mut dbar, &mut done);
    dbar
}

/// [`compression`] into `dbar`, reusing its and `done`'s storage (the dense sampler calls
/// it at every sample).
pub fn compression_into(
    frame: &Frame,
    affected: &[usize],
    front: Real,
    mut gap: impl FnMut(usize, usize) -> Real,
    dbar: &mut Vec<Real>,
    done: &mut Vec<bool>,
) {
    let k = affected.len();
    dbar.clear();
    dbar.extend(affected.iter().map(|&i| (frame.sup[i].dmin - front).max(0.0)));
    done.clear();
    done.resize(k, false);
    for _ in 0..k {
        let Some(u) = (0..k).filter(|&u| !done[u]).min_by(|&a, &b| dbar[a].total_cmp(&dbar[b]).then(a.cmp(&b))) else {
            break;
        };
        done[u] = true;
        for v in 0..k {
            if !done[v] && frame.sup[affected[v]].dmax > frame.sup[affected[u]].dmin {
                let c = dbar[u] + gap(affected[u], affected[v]).max(0.0);
                if c < dbar[v] {
                    dbar[v] = c;
                }
            }
        }
    }
}

/// One affected object's term of the objective: its reference point, its assigned region,
/// its compression distance and its cost before the push.
#[derive(Clone, Copy, Debug)]
pub struct Term<'a> {
    pub point: Point,
    pub region: &'a ConvexPolygon,
    pub dbar: Real,
    pub before: Real,
    /// Whether it counts in the region-focused objective.
    pub focused: bool,
}

impl Term<'_> {
    /// Cost after a bar travel of `s`: dist(o + max(0, s - dbar) d, t).
    pub fn after(&self, d: &Vector, s: Real) -> Real {
        let u = (s - self.dbar).max(0.0);
        if u == 0.0 {
            return self.before;
        }
        self.region.distance(&(self.point + d * u))
    }

    /// The derivative of `after` in s (right derivative at kinks).
    pub fn slope(&self, d: &Vector, s: Real) -> Real {
        if s < self.dbar {
            return 0.0;
        }
        let q = self.point + d * (s - self.dbar);
        let (c, dist, _) = self.region.closest_point(&q);
        if dist <= 0.0 {
            return 0.0;
        }
        (q - c).dot(d) / dist
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::math::{Isometry, Point, Pose};
    use parry2d_f64::query::{cast_shapes, ShapeCastOptions};

    /// A convex polygon: an ellipse's n-gon, turned by `theta`, centred at `(x, y)`.
    fn ngon(n: usize, rx: Real, ry: Real, theta: Real, x: Real, y: Real) -> ConvexPolygon {
        let pts: Vec<Point> = (0..n)
            .map(|k| {
                let a = std::f64::consts::TAU * k as Real / n as Real;
                Point::new(rx * a.cos(), ry * a.sin())
            })
            .collect();
        ConvexPolygon::new(&pts).unwrap().transformed(&Pose::new(x, y, theta).isometry())
    }

    proptest::proptest! {
        /// Twin: parry's shape cast of `a` moving along d against `b` (0 when they already
        /// touch or overlap, +inf when never), on thin and round shapes, crossings included.
        #[test]
        fn gap_matches_parry_shape_cast(
            n in 3usize..9, m in 3usize..9, ra in 0.001..0.05f64, sa in 0.05..1.0f64, rb in 0.001..0.05f64,
            sb in 0.05..1.0f64, ta in 0.0..6.3f64, tb in 0.0..6.3f64, x in -0.1..0.1f64, y in -0.1..0.1f64,
            angle in 0.0..6.3f64,
        ) {
            let a = ngon(n, ra, ra * sa, ta, 0.0, 0.0);
            let b = ngon(m, rb, rb * sb, tb, x, y);
            let d = Vector::new(angle.cos(), angle.sin());
            let ours = directional_gap(&a, &b, &d);
            let id = Isometry::identity();
            let hit = cast_shapes(&id, &d, a.parry(), &id, &Vector::zeros(), b.parry(), ShapeCastOptions::default())
                .unwrap();
            match hit {
                Some(h) => {
                    // Grazing contacts: either answer is right to rounding.
                    let moved = a.transformed(&Isometry::translation(d.x * ours, d.y * ours));
                    let touching = ours.is_finite() && !moved.closer_than(&b, 0.0) && moved.closer_than(&b, 1e-7);
                    proptest::prop_assert!((ours - h.time_of_impact).abs() < 1e-7 || touching, "{ours} vs {}", h.time_of_impact);
                }
                None => proptest::prop_assert!(ours.is_infinite() || b.closer_than(&a.transformed(&Isometry::translation(d.x * ours, d.y * ours)), 1e-7), "{ours} vs never"),
            }
        }
    }
}
