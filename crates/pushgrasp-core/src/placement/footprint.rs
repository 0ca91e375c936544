//! Whether one footprint may be set down: wholly inside a region (the inset test), and
//! clear of the other objects but for at most one (the blocker it is free for).

use crate::math::{Pose, Real, Vector};
use crate::obstacles::Obstacles;
use crate::polygon::ConvexPolygon;
use crate::reach::Reachability;
use crate::scene::State;

/// Where a turned footprint may be centred in a region: wholly inside it by `margin`, its
/// centre inside too. For every edge, the centre's distance to the edge's line must cover
/// the footprint's extent behind the centre (convex in convex), O(edges) per position
/// instead of testing every vertex against every edge.
pub(crate) struct Inset {
    /// Per edge: inward unit normal, the line's offset along it, the footprint's extent.
    pub(crate) edges: Vec<(Vector, Real, Real)>,
    margin: Real,
}

impl Inset {
    /// `footprint` is the shape turned as it will be placed, centred at the origin.
    pub(crate) fn new(region: &ConvexPolygon, footprint: &ConvexPolygon, margin: Real) -> Inset {
        let rv = region.vertices();
        let edges = (0..rv.len())
            .map(|k| {
                let e = rv[(k + 1) % rv.len()] - rv[k];
                let n = Vector::new(-e.y, e.x) / e.norm();
                let behind = footprint.vertices().iter().map(|w| n.dot(&w.coords)).fold(Real::INFINITY, Real::min);
                (n, n.dot(&rv[k].coords), behind)
            })
            .collect();
        Inset { edges, margin }
    }

    /// Whether the footprint centred at `centre` lies inside.
    pub(crate) fn holds(&self, centre: &Vector) -> bool {
        self.edges.iter().all(|(n, at, behind)| {
            let d = n.dot(centre) - at;
            d >= 0.0 && d + behind >= self.margin
        })
    }
}

/// Tests one footprint of `shape` at `pose`; returns the blocker state if usable.
pub(crate) fn fits(
    scene: &State,
    obstacles: &Obstacles,
    shape: &ConvexPolygon,
    pose: &Pose,
    gap: Real,
) -> Option<Option<usize>> {
    if !scene.reach().reach(&pose.point()) {
        return None;
    }
    usable(&obstacles.touching(shape, pose, gap, BLOCKERS_SEEN))
}

/// How many touching objects a footprint test looks for: `usable` tells none, one and more.
pub(crate) const BLOCKERS_SEEN: usize = 2;

/// A footprint touching nothing is free for everyone, one touching a single object is
/// free for that object alone, and one touching more is not a candidate.
pub(crate) fn usable(hits: &[usize]) -> Option<Option<usize>> {
    match hits {
        [] => Some(None),
        [b] => Some(Some(*b)),
        _ => None,
    }
}

/// Whether `shape` may be set down at `pose` for object `i`: reachable, and touching no
/// object but `i` (the test of every move that puts one given object down).
pub(crate) fn fits_for(
    scene: &State,
    obstacles: &Obstacles,
    shape: &ConvexPolygon,
    pose: &Pose,
    gap: Real,
    i: usize,
) -> bool {
    fits(scene, obstacles, shape, pose, gap).is_some_and(|b| b.is_none_or(|b| b == i))
}

#[cfg(test)]
mod tests {
    use super::*;

    proptest::proptest! {
        /// Twin: the inset test agrees with testing every turned vertex against every edge
        /// (away from rounding: positions within 1e-9 m of the limit are skipped).
        #[test]
        fn inset_matches_every_vertex(
            n in 3usize..8, m in 3usize..7, r in 0.2..1.0f64, s in 0.01..0.2f64, a0 in 0.0..6.3f64,
            theta in 0.0..6.3f64, edge in 0usize..8, along in 0.0..1.0f64, inward in -0.15..0.4f64,
            margin in 0.0..0.05f64, ox in -2.0..2.0f64, oy in -2.0..2.0f64,
        ) {
            let ring = |k: usize, count: usize, radius: Real, squash: Real| {
                let a = a0 + std::f64::consts::TAU * k as Real / count as Real;
                crate::math::Point::new(radius * a.cos(), squash * radius * a.sin())
            };
            let region = ConvexPolygon::new(&(0..n).map(|k| ring(k, n, r, 0.6)).collect::<Vec<_>>()).unwrap();
            // Reference points may lie off the shape (an offset polygon).
            let off = Vector::new(ox * s, oy * s);
            let shape = ConvexPolygon::new(&(0..m).map(|k| ring(k, m, s, 0.8) + off).collect::<Vec<_>>()).unwrap();
            let footprint = shape.transformed(&Pose::new(0.0, 0.0, theta).isometry());
            // Centres near the border, where the answer turns: a point of an edge moved inwards.
            let (p0, p1) = (ring(edge % n, n, r, 0.6), ring((edge + 1) % n, n, r, 0.6));
            let c = (p0 + (p1 - p0) * along).coords * (1.0 - inward);
            let (x, y) = (c.x, c.y);
            let pose = Pose::new(x, y, theta);
            // The least signed distance to the edges' lines (positive inside).
            let rv = region.vertices();
            let depth = |p: &crate::math::Point| {
                (0..n)
                    .map(|k| {
                        let e = rv[(k + 1) % n] - rv[k];
                        crate::math::cross(&e, &(p - rv[k])) / e.norm()
                    })
                    .fold(Real::INFINITY, Real::min)
            };
            let close = shape.vertices().iter().any(|v| (depth(&pose.apply(v)) - margin).abs() < 1e-9);
            proptest::prop_assume!(!close && depth(&pose.point()).abs() > 1e-9);
            let vertices = shape.vertices().iter().all(|v| region.contains(&pose.apply(v), -margin))
                && region.contains(&pose.point(), 0.0);
            let inset = Inset::new(&region, &footprint, margin);
            proptest::prop_assert_eq!(inset.holds(&Vector::new(x, y)), vertices);
        }
    }
}
