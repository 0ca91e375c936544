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
/// vertices along -d onto a (Alg. 2's raycasts, both ways so any convex pair is exact).
pub fn directional_gap(a: &ConvexPolygon, b: &ConvexPolygon, d: &Vector) -> Real {
    let cast = |from: &ConvexPolygon, onto: &ConvexPolygon, dir: Vector| {
        from.vertices().iter().filter_map(|v| onto.ray_hit(v, &dir)).fold(Real::INFINITY, Real::min)
    };
    cast(a, b, *d).min(cast(b, a, -*d))
}

/// Compression distances of the `affected` objects (same order) for a bar whose front
/// face is at `front` along d: shortest paths from the bar through contact gaps, since an
/// object starts to move when the bar or any moving affected object reaches it (Alg. 2).
/// `gap(j, i)` is how far j travels along d before it touches i.
pub fn compression(
    frame: &Frame,
    affected: &[usize],
    front: Real,
    mut gap: impl FnMut(usize, usize) -> Real,
) -> Vec<Real> {
    let k = affected.len();
    let mut dbar: Vec<Real> = affected.iter().map(|&i| (frame.sup[i].dmin - front).max(0.0)).collect();
    let mut done = vec![false; k];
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
    dbar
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
