//! The lattice of cells the placement family lays over a region, and how regions and shapes
//! are turned onto it: a grid aligned with the region's longest edge, shapes turned to
//! their tightest bounding box, the cell count capped.

use crate::math::{perp, unit, Point, Real, Vector};
use crate::obstacles::{compressed_rows, Obstacles};
use crate::polygon::ConvexPolygon;
use crate::reach::Reachability;
use crate::scene::State;

/// The most grid cells per region and orientation, at least (8 per object above this).
pub(crate) const MIN_GRID_CELLS: usize = 4096;

/// A lattice of cell centres in a region's frame (u, v): cell (a, b), `a < count.0`,
/// `b < count.1`, is centred at `u (origin.0 + (a + shift) step.0) + v (origin.1 + (b +
/// shift) step.1)`. The one lattice of the placement family: the region grids (`shift` 0,
/// and 0.5 for the second grid, midway between the first one's cells) and the make-room
/// cells ([`super::cells`], `shift` 0).
#[derive(Clone, Debug)]
pub(crate) struct Lattice {
    pub u: Vector,
    pub v: Vector,
    pub origin: (Real, Real),
    pub shift: Real,
    pub step: (Real, Real),
    pub count: (usize, usize),
}

impl Lattice {
    /// The centre of cell (a, b).
    pub(crate) fn centre(&self, a: usize, b: usize) -> Vector {
        self.u * (self.origin.0 + (a as Real + self.shift) * self.step.0)
            + self.v * (self.origin.1 + (b as Real + self.shift) * self.step.1)
    }

    /// For every cell, the objects (ascending) that `Obstacles::is_near` a footprint of
    /// bounding radius `radius` centred there, as compressed rows (`starts`, `objects`):
    /// each object marks the few cells around it, instead of every cell asking the
    /// obstacle grid, and most cells of a region have none.
    pub(crate) fn near_objects(&self, obstacles: &Obstacles, radius: Real, gap: Real) -> (Vec<usize>, Vec<usize>) {
        let (na, nb) = self.count;
        let cells = na * nb;
        let mut pairs: Vec<(usize, usize)> = Vec::new();
        if cells > 0 {
            let reach = (radius + obstacles.max_radius() + gap).max(0.0);
            let corners = [(0, 0), (na - 1, 0), (0, nb - 1), (na - 1, nb - 1)].map(|(a, b)| self.centre(a, b));
            let lo = corners
                .iter()
                .fold(Point::new(Real::INFINITY, Real::INFINITY), |m, c| Point::new(m.x.min(c.x), m.y.min(c.y)));
            let hi = corners.iter().fold(Point::new(Real::NEG_INFINITY, Real::NEG_INFINITY), |m, c| {
                Point::new(m.x.max(c.x), m.y.max(c.y))
            });
            let (lo, hi) = (lo - Vector::new(reach, reach), hi + Vector::new(reach, reach));
            // The first cell's coordinates, for the spans below.
            let first = (self.origin.0 + self.shift * self.step.0, self.origin.1 + self.shift * self.step.1);
            // The cells whose centre can be within `r` of `p` along one axis, with a cell of
            // slack on each side for rounding; the exact test decides.
            let span = |p: Real, origin: Real, step: Real, r: Real, n: usize| {
                let (f0, f1) = ((p - r - origin) / step, (p + r - origin) / step);
                let first = if f0.is_finite() { (f0.floor() - 1.0).max(0.0) as usize } else { 0 };
                let last =
                    if f1.is_finite() { (f1.ceil() + 1.0).max(0.0).min((n - 1) as Real) as usize } else { n - 1 };
                (first, last)
            };
            for i in obstacles.around_box(&lo, &hi) {
                let (p, r) = obstacles.disc(i);
                let r = r + radius + gap;
                let (a0, a1) = span(p.coords.dot(&self.u), first.0, self.step.0, r, na);
                let (b0, b1) = span(p.coords.dot(&self.v), first.1, self.step.1, r, nb);
                for a in a0..=a1 {
                    for b in b0..=b1 {
                        let c = self.centre(a, b);
                        if obstacles.is_near(i, &Point::new(c.x, c.y), radius, gap) {
                            pairs.push((a * nb + b, i));
                        }
                    }
                }
            }
        }
        // Objects were visited in ascending order, and the rows keep it per cell.
        compressed_rows(cells, &pairs)
    }
}

/// The rotation (radians) turning `shape` so that its smallest-area bounding box is
/// axis-aligned; optimal boxes of convex polygons have a side on an edge.
pub(crate) fn tight_box_rotation(shape: &ConvexPolygon) -> Real {
    let v = shape.vertices();
    let mut best = (Real::INFINITY, 0.0);
    for k in 0..v.len() {
        let e = v[(k + 1) % v.len()] - v[k];
        let a = e.y.atan2(e.x);
        let (u, w) = (unit(a), perp(&unit(a)));
        let (u0, u1) = shape.support(&u);
        let (w0, w1) = shape.support(&w);
        let area = (u1 - u0) * (w1 - w0);
        if area < best.0 - 1e-12 {
            best = (area, -a);
        }
    }
    best.1
}

/// The most cells a region's grid may have, per orientation.
pub(crate) fn max_cells(scene: &State) -> Real {
    (8 * scene.objects().len()).max(MIN_GRID_CELLS) as Real
}

/// The region's extent along `u` and `v`, clipped to the reach's bounding square when the
/// grid of `cell_area` cells over it would exceed the cap (only then, so that ordinary
/// grids stay centred on their region).
pub(crate) fn bounded_extent(
    scene: &State,
    (u0, u1): (Real, Real),
    (v0, v1): (Real, Real),
    u: &Vector,
    v: &Vector,
    cell_area: Real,
) -> (Real, Real, Real, Real) {
    if (u1 - u0) * (v1 - v0) / cell_area.max(1e-18) <= max_cells(scene) {
        return (u0, u1, v0, v1);
    }
    let (b, r) = scene.reach().bounding_disc();
    let (cu, cv) = (b.coords.dot(u), b.coords.dot(v));
    (u0.max(cu - r), u1.min(cu + r), v0.max(cv - r), v1.min(cv + r))
}

/// The angle of the region's longest edge (the first of equal ones): its grids align with it.
pub(crate) fn longest_edge_angle(region: &ConvexPolygon) -> Real {
    let rv = region.vertices();
    let longest = (0..rv.len())
        .max_by(|&a, &b| {
            let la = (rv[(a + 1) % rv.len()] - rv[a]).norm();
            let lb = (rv[(b + 1) % rv.len()] - rv[b]).norm();
            la.total_cmp(&lb).then(b.cmp(&a))
        })
        .unwrap_or(0);
    let e = rv[(longest + 1) % rv.len()] - rv[longest];
    e.y.atan2(e.x)
}

#[cfg(test)]
mod tests {
    use super::*;

    proptest::proptest! {
        #![proptest_config(proptest::prelude::ProptestConfig::with_cases(64))]
        /// Twin: each cell's near objects are exactly those of a test of every object
        /// (ascending), for lattices at any angle, spacing and offset over a pile.
        #[test]
        fn lattice_cells_list_every_near_object(
            seed in 0u64..1000, n in 1usize..80, angle in 0.0..6.3f64, su in 0.005..0.2f64, sv in 0.005..0.2f64,
            du in 0.0..1.0f64, dv in 0.0..1.0f64, at in 0usize..1000, na in 1usize..40, nb in 1usize..40,
            gap in 0.0..0.03f64, radius in 0.001..0.08f64,
        ) {
            use crate::generate::{generate, GenParams, Shapes};
            let p = GenParams { n, shapes: Shapes::Mixed, seed, ..GenParams::default() };
            let scene = State::new(&generate(&p).unwrap()).unwrap();
            let obstacles = Obstacles::new(&scene);
            let (u, v) = (unit(angle), perp(&unit(angle)));
            // The lattice over one object, so that cells near objects are the common case.
            let p = scene.pose(at % n).point().coords;
            let (ou, ov) = (p.dot(&u) - du * na as Real * su, p.dot(&v) - dv * nb as Real * sv);
            let lattice = Lattice { u, v, origin: (ou, ov), shift: 0.0, step: (su, sv), count: (na, nb) };
            let centre = |a: usize, b: usize| u * (ou + a as Real * su) + v * (ov + b as Real * sv);
            let (starts, objects) = lattice.near_objects(&obstacles, radius, gap);
            for a in 0..na {
                for b in 0..nb {
                    let c = centre(a, b);
                    let want: Vec<usize> = (0..n).filter(|&i| obstacles.is_near(i, &Point::new(c.x, c.y), radius, gap)).collect();
                    let k = a * nb + b;
                    proptest::prop_assert_eq!(&objects[starts[k]..starts[k + 1]], &want[..], "cell ({}, {})", a, b);
                }
            }
        }
    }
}
