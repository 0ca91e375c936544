//! Convex polygons: validation, point distance with the nearest Voronoi feature, overlap.
//!
//! Vertices are stored counter-clockwise whatever the input winding. Point distance is
//! written here because the push planner needs the feature (edge or vertex Voronoi region,
//! paper §5.2) and J calls it N·T times per evaluation; polygon-polygon queries go to parry.

use crate::math::{cross, Isometry, Point, Real, Vector};
use parry2d_f64::query;
use parry2d_f64::shape::ConvexPolygon as ParryPolygon;
use std::sync::OnceLock;

/// Vertices that turn by less than this (radians) are dropped: twice the turn below which
/// parry drops a vertex (`1 - cos` under the square root of machine epsilon).
const FLAT_TURN: Real = 3.5e-4;

/// Vertices closer than this are the same vertex; turns smaller than this are straight.
const EPS: Real = 1e-9;

/// A convex polygon, counter-clockwise, without repeated or collinear vertices.
#[derive(Clone, Debug)]
pub struct ConvexPolygon {
    vertices: Vec<Point>,
    /// Built on first use: most placed copies are answered without parry.
    parry: OnceLock<ParryPolygon>,
}

/// Why a vertex list is not a convex polygon.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
#[non_exhaustive]
pub enum PolygonError {
    /// Fewer than 3 distinct vertices.
    #[error("has {distinct} distinct vertices, needs at least 3")]
    TooFewVertices {
        /// The distinct vertices given.
        distinct: usize,
    },
    /// A coordinate is NaN or infinite.
    #[error("vertex {index} is not finite")]
    NotFinite {
        /// The vertex's index as given.
        index: usize,
    },
    /// Every vertex on one line.
    #[error("vertices are collinear (zero area)")]
    Collinear,
    /// The boundary turns left at some vertices and right at others.
    #[error("is not convex (turns both ways at vertex {index})")]
    NotConvex {
        /// The first vertex that turns the other way.
        index: usize,
    },
    /// The boundary winds around more than once.
    #[error("is self-intersecting (winds {turns:.2} times)")]
    SelfIntersecting {
        /// Its total turning, in full turns.
        turns: Real,
    },
}

/// The feature of a convex polygon nearest to a query point outside it (paper §5.2: the
/// Voronoi regions of the target region).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Feature {
    /// The point is inside (or on) the polygon.
    Inside,
    /// Nearest to the interior of edge `k` (from vertex `k` to vertex `k + 1`).
    Edge(usize),
    /// Nearest to vertex `k`.
    Vertex(usize),
}

impl ConvexPolygon {
    /// Validates and normalises a vertex list of either winding.
    pub fn new(points: &[Point]) -> Result<Self, PolygonError> {
        if let Some(index) = points.iter().position(|p| !p.x.is_finite() || !p.y.is_finite()) {
            return Err(PolygonError::NotFinite { index });
        }
        let mut v: Vec<Point> = Vec::with_capacity(points.len());
        for p in points {
            if v.last().is_none_or(|q| (p - q).norm() > EPS) {
                v.push(*p);
            }
        }
        while v.len() > 1 && (v[0] - v[v.len() - 1]).norm() <= EPS {
            v.pop();
        }
        if v.len() < 3 {
            return Err(PolygonError::TooFewVertices { distinct: v.len() });
        }
        let area2: Real = (0..v.len()).map(|i| cross(&v[i].coords, &v[(i + 1) % v.len()].coords)).sum();
        let scale = v.iter().map(|p| p.coords.norm()).fold(1.0, Real::max);
        if area2.abs() <= EPS * scale * scale {
            return Err(PolygonError::Collinear);
        }
        if area2 < 0.0 {
            v.reverse();
        }
        // Drop straight-through vertices, then every remaining turn must be a left turn.
        let n = v.len();
        let turn = |v: &[Point], i: usize| {
            let m = v.len();
            let a = v[(i + m - 1) % m];
            let b = v[i];
            let c = v[(i + 1) % m];
            let (e1, e2) = (b - a, c - b);
            cross(&e1, &e2) / (e1.norm() * e2.norm())
        };
        let mut kept: Vec<Point> = Vec::with_capacity(n);
        for i in 0..n {
            let t = turn(&v, i);
            if t < -1e-7 {
                return Err(PolygonError::NotConvex { index: i });
            }
            if t > 1e-7 {
                kept.push(v[i]);
            }
        }
        if kept.len() < 3 {
            return Err(PolygonError::Collinear);
        }
        // All left turns can still wind twice (a pentagram): the exterior angles must sum to 2π.
        let m = kept.len();
        let total: Real = (0..m)
            .map(|i| {
                let a = kept[(i + m - 1) % m];
                let b = kept[i];
                let c = kept[(i + 1) % m];
                let (e1, e2) = (b - a, c - b);
                cross(&e1, &e2).atan2(e1.dot(&e2))
            })
            .sum();
        let turns = total / std::f64::consts::TAU;
        if (turns - 1.0).abs() > 1e-6 {
            return Err(PolygonError::SelfIntersecting { turns });
        }
        // parry drops vertices that turn by less than ~1.7e-4 rad; dropping those under
        // twice that here keeps our polygon and parry's the same one, for this shape and
        // for every rigidly moved copy (rounding cannot cross a factor of two).
        while kept.len() >= 3 {
            let m = kept.len();
            let angle = |i: usize| {
                let (a, b, c) = (kept[(i + m - 1) % m], kept[i], kept[(i + 1) % m]);
                let (e1, e2) = (b - a, c - b);
                cross(&e1, &e2).atan2(e1.dot(&e2))
            };
            match (0..m).map(|i| (angle(i), i)).filter(|&(t, _)| t < FLAT_TURN).min_by(|a, b| a.0.total_cmp(&b.0)) {
                Some((_, i)) => {
                    kept.remove(i);
                }
                None => break,
            }
        }
        if kept.len() < 3 {
            return Err(PolygonError::Collinear);
        }
        let parry = ParryPolygon::from_convex_polyline(kept.clone()).ok_or(PolygonError::Collinear)?;
        if parry.points().len() != kept.len() {
            return Err(PolygonError::Collinear);
        }
        Ok(Self { vertices: kept, parry: OnceLock::from(parry) })
    }

    /// An axis-aligned `w x h` rectangle centred on the origin.
    pub fn rectangle(w: Real, h: Real) -> Result<Self, PolygonError> {
        let (a, b) = (w / 2.0, h / 2.0);
        Self::new(&[Point::new(-a, -b), Point::new(a, -b), Point::new(a, b), Point::new(-a, b)])
    }

    /// Counter-clockwise vertices.
    pub fn vertices(&self) -> &[Point] {
        &self.vertices
    }

    /// The shape as parry sees it, for polygon-polygon queries.
    pub fn parry(&self) -> &ParryPolygon {
        self.parry.get_or_init(|| {
            ParryPolygon::from_convex_polyline(self.vertices.clone())
                .expect("a rigid transform keeps a valid polygon valid")
        })
    }

    /// The enclosed area (square metres).
    pub fn area(&self) -> Real {
        shoelace(&self.vertices)
    }

    /// The area centroid: a uniform prism's centre of mass, seen from above.
    pub fn centroid(&self) -> Point {
        let v = &self.vertices;
        let (mut cx, mut cy, mut a2) = (0.0, 0.0, 0.0);
        for i in 0..v.len() {
            let (p, q) = (v[i], v[(i + 1) % v.len()]);
            let c = p.x * q.y - q.x * p.y;
            a2 += c;
            cx += (p.x + q.x) * c;
            cy += (p.y + q.y) * c;
        }
        Point::new(cx / (3.0 * a2), cy / (3.0 * a2))
    }

    /// The area of this polygon inside `other` (square metres): their intersection, by
    /// parry's convex clipping.
    pub fn area_inside(&self, other: &ConvexPolygon) -> Real {
        let mut out = Vec::new();
        parry2d_f64::transformation::convex_polygons_intersection_points(&self.vertices, &other.vertices, &mut out);
        shoelace(&out).abs()
    }

    /// A disc holding the polygon: its bounding box's centre and the farthest vertex from it.
    pub fn bounding_disc(&self) -> (Point, Real) {
        let (lo, hi) = self.aabb();
        let centre = nalgebra::center(&lo, &hi);
        (centre, self.vertices.iter().map(|v| (v - centre).norm()).fold(0.0, Real::max))
    }

    /// The radius of the smallest disc about the frame origin holding the polygon (paper §4: r_i).
    pub fn bounding_radius(&self) -> Real {
        self.vertices.iter().map(|p| p.coords.norm()).fold(0.0, Real::max)
    }

    /// The polygon mapped by `iso`.
    pub fn transformed(&self, iso: &Isometry) -> ConvexPolygon {
        ConvexPolygon { vertices: self.vertices.iter().map(|p| iso * p).collect(), parry: OnceLock::new() }
    }

    /// `(min, max)` of `<dir, v>` over the vertices (the paper's supports, §5.1).
    pub fn support(&self, dir: &Vector) -> (Real, Real) {
        self.vertices.iter().fold((Real::INFINITY, Real::NEG_INFINITY), |(lo, hi), p| {
            let s = dir.dot(&p.coords);
            (lo.min(s), hi.max(s))
        })
    }

    /// Axis-aligned bounds `(min, max)`.
    pub fn aabb(&self) -> (Point, Point) {
        let (x0, x1) = self.support(&Vector::x());
        let (y0, y1) = self.support(&Vector::y());
        (Point::new(x0, y0), Point::new(x1, y1))
    }

    /// Whether `p` lies inside or on the boundary (within `tol`).
    pub fn contains(&self, p: &Point, tol: Real) -> bool {
        self.signed_edge_distances(p).all(|s| s >= -tol)
    }

    /// Whether `p` lies strictly inside (every edge's cross product positive; no division).
    fn strictly_contains(&self, p: &Point) -> bool {
        let v = &self.vertices;
        (0..v.len()).all(|k| cross(&(v[(k + 1) % v.len()] - v[k]), &(p - v[k])) > 0.0)
    }

    /// For each edge, the signed distance of `p` to its supporting line (positive inside).
    fn signed_edge_distances<'a>(&'a self, p: &'a Point) -> impl Iterator<Item = Real> + 'a {
        let v = &self.vertices;
        (0..v.len()).map(move |k| {
            let a = v[k];
            let e = v[(k + 1) % v.len()] - a;
            cross(&e, &(p - a)) / e.norm()
        })
    }

    /// The nearest point of the closed polygon to `p` (`p` itself inside), its distance and
    /// the feature it lies on.
    pub fn closest_point(&self, p: &Point) -> (Point, Real, Feature) {
        let v = &self.vertices;
        let (d, f) = self.distance_with_feature(p);
        let q = match f {
            Feature::Inside => *p,
            Feature::Vertex(k) => v[k],
            Feature::Edge(k) => {
                let (a, b) = (v[k], v[(k + 1) % v.len()]);
                let e = b - a;
                a + e * ((p - a).dot(&e) / e.norm_squared())
            }
        };
        (q, d, f)
    }

    /// Euclidean distance from `p` to the closed polygon (0 inside) and the nearest feature.
    pub fn distance_with_feature(&self, p: &Point) -> (Real, Feature) {
        let v = &self.vertices;
        let n = v.len();
        let mut best = (Real::INFINITY, Feature::Inside);
        let mut outside = false;
        for k in 0..n {
            let a = v[k];
            let e = v[(k + 1) % n] - a;
            let w = p - a;
            if cross(&e, &w) >= 0.0 {
                continue; // p is on the inner side of this edge's line
            }
            outside = true;
            let t = w.dot(&e) / e.norm_squared();
            let (d, f) = if t <= 0.0 {
                (w.norm(), Feature::Vertex(k))
            } else if t >= 1.0 {
                ((p - v[(k + 1) % n]).norm(), Feature::Vertex((k + 1) % n))
            } else {
                ((w - e * t).norm(), Feature::Edge(k))
            };
            if d < best.0 {
                best = (d, f);
            }
        }
        if outside {
            best
        } else {
            (0.0, Feature::Inside)
        }
    }

    /// Euclidean distance from `p` to the closed polygon, 0 inside (paper §4: dist).
    pub fn distance(&self, p: &Point) -> Real {
        self.distance_with_feature(p).0
    }

    /// The largest distance by which one of `self`'s edge lines has `other` wholly on its
    /// outer side (negative when none does).
    fn edge_separation(&self, other: &ConvexPolygon) -> Real {
        let v = &self.vertices;
        let mut best = Real::NEG_INFINITY;
        for k in 0..v.len() {
            let e = v[(k + 1) % v.len()] - v[k];
            // Outward normal of a CCW edge.
            let n = Vector::new(e.y, -e.x) / e.norm();
            let s = other.vertices.iter().map(|w| n.dot(&(w - v[k]))).fold(Real::INFINITY, Real::min);
            best = best.max(s);
        }
        best
    }

    /// Distance between two placed polygons (0 when they touch or overlap).
    pub fn distance_to(&self, other: &ConvexPolygon) -> Real {
        let id = Isometry::identity();
        query::distance(&id, self.parry(), &id, other.parry()).unwrap_or(0.0)
    }

    /// Whether two placed polygons come closer than `gap` (touching counts when `gap > 0`).
    pub fn closer_than(&self, other: &ConvexPolygon, gap: Real) -> bool {
        // Cheap certain answers first (most pairs among crowded placements): a vertex well
        // inside the other polygon, or an edge's line that separates them by clearly more
        // than `gap` (a lower bound on their distance). Only the rest go to parry.
        let inside = |a: &ConvexPolygon, b: &ConvexPolygon| a.vertices.iter().any(|p| b.strictly_contains(p));
        if inside(self, other) || inside(other, self) {
            return true;
        }
        let clear = gap.max(0.0) * (1.0 + 1e-9) + 1e-9;
        if self.edge_separation(other) > clear || other.edge_separation(self) > clear {
            return false;
        }
        let id = Isometry::identity();
        if gap <= 0.0 {
            return query::intersection_test(&id, self.parry(), &id, other.parry()).unwrap_or(true);
        }
        query::distance(&id, self.parry(), &id, other.parry()).map_or(true, |d| d < gap)
    }

    /// How deep two placed polygons interpenetrate (0 when apart or touching): the shortest
    /// translation along one of both's edge normals that parts them, exact for convex
    /// polygons (the separating axis theorem: one of those normals is the best direction).
    /// Along an axis, `other` leaves by either end of `self`'s projection, whichever is
    /// nearer; the projections' overlap alone is that only when neither holds the other.
    /// Not parry's contact query: for a polygon nested in another with nearly the same edge,
    /// it answered the gap between those edges (a 4 cm triangle inside a 4.4 cm one, 0.8 mm
    /// against 3.6 cm), and two objects one inside the other passed as a valid state.
    pub fn penetration_depth(&self, other: &ConvexPolygon) -> Real {
        let mut depth = Real::INFINITY;
        for poly in [self, other] {
            let v = &poly.vertices;
            for k in 0..v.len() {
                let e = v[(k + 1) % v.len()] - v[k];
                let n = Vector::new(e.y, -e.x) / e.norm();
                let span = |q: &ConvexPolygon| {
                    q.vertices
                        .iter()
                        .map(|p| p.coords.dot(&n))
                        .fold((Real::INFINITY, Real::NEG_INFINITY), |(lo, hi), x| (lo.min(x), hi.max(x)))
                };
                let ((alo, ahi), (blo, bhi)) = (span(self), span(other));
                let overlap = (ahi - blo).min(bhi - alo);
                if overlap <= 0.0 {
                    return 0.0;
                }
                depth = depth.min(overlap);
            }
        }
        depth
    }

    /// How deep two placed polygons interpenetrate and the unit direction in which `other`
    /// moves out of `self` by that depth, by parry's contact query: the least translation
    /// that separates them, except for a polygon nested in another, where it may answer far
    /// too little ([`ConvexPolygon::penetration_depth`] is exact); `None` when apart or
    /// touching. The separation (`State::separated`) reads it only below 1 cm of
    /// penetration, which no nested pair of objects at least 1 cm wide is.
    pub fn penetration(&self, other: &ConvexPolygon) -> Option<(Real, Vector)> {
        let id = Isometry::identity();
        match query::contact(&id, self.parry(), &id, other.parry(), 0.0) {
            Ok(Some(c)) if c.dist < 0.0 => Some((-c.dist, c.normal1.into_inner())),
            _ => None,
        }
    }

    /// Where the ray `o + s d` (s >= 0) first meets the closed polygon: 0 if `o` is inside,
    /// `None` if never (Cyrus-Beck clipping against each edge's half-plane).
    pub fn ray_hit(&self, o: &Point, d: &Vector) -> Option<Real> {
        let v = &self.vertices;
        let (mut enter, mut exit) = (0.0, Real::INFINITY);
        for k in 0..v.len() {
            let a = v[k];
            let e = v[(k + 1) % v.len()] - a;
            // Inside the edge's half-plane when cross(e, p - a) >= 0.
            let num = cross(&e, &(o - a));
            let den = cross(&e, d);
            if den == 0.0 {
                if num < 0.0 {
                    return None;
                }
            } else {
                let s = -num / den;
                if den > 0.0 {
                    enter = Real::max(enter, s);
                } else {
                    exit = Real::min(exit, s);
                }
                if enter > exit {
                    return None;
                }
            }
        }
        Some(enter)
    }

    /// Whether `other` lies wholly inside `self` (within `tol`).
    pub fn contains_polygon(&self, other: &ConvexPolygon, tol: Real) -> bool {
        other.vertices.iter().all(|p| self.contains(p, tol))
    }
}

/// The signed area of the polygon with vertices `v` in order (positive counter-clockwise).
fn shoelace(v: &[Point]) -> Real {
    0.5 * (0..v.len()).map(|i| cross(&v[i].coords, &v[(i + 1) % v.len()].coords)).sum::<Real>()
}

#[cfg(test)]
mod tests {
    use super::*;
    use parry2d_f64::query::PointQuery;

    fn square() -> ConvexPolygon {
        ConvexPolygon::rectangle(2.0, 2.0).unwrap()
    }

    #[test]
    fn either_winding_gives_the_same_polygon() {
        let cw = [Point::new(0.0, 0.0), Point::new(0.0, 1.0), Point::new(1.0, 1.0), Point::new(1.0, 0.0)];
        let p = ConvexPolygon::new(&cw).unwrap();
        assert!(p.area() > 0.99 && p.area() < 1.01);
    }

    #[test]
    fn rejects_bad_vertex_lists() {
        let p = |v: &[(f64, f64)]| ConvexPolygon::new(&v.iter().map(|&(x, y)| Point::new(x, y)).collect::<Vec<_>>());
        assert!(matches!(p(&[(0.0, 0.0), (1.0, 0.0), (1.0, 0.0)]), Err(PolygonError::TooFewVertices { distinct: 2 })));
        assert!(matches!(p(&[(0.0, 0.0), (1.0, 0.0), (2.0, 0.0)]), Err(PolygonError::Collinear)));
        assert!(matches!(p(&[(0.0, 0.0), (2.0, 0.0), (1.0, 0.5), (1.0, 2.0)]), Err(PolygonError::NotConvex { .. })));
        let star: Vec<(f64, f64)> = (0..5)
            .map(|k| {
                let a = (k as f64) * 4.0 * std::f64::consts::PI / 5.0;
                (a.cos(), a.sin())
            })
            .collect();
        assert!(matches!(p(&star), Err(PolygonError::SelfIntersecting { .. })));
        assert!(matches!(p(&[(0.0, 0.0), (f64::NAN, 0.0), (1.0, 1.0)]), Err(PolygonError::NotFinite { index: 1 })));
    }

    /// The intersection's area: by hand where two squares overlap, one holds the other or
    /// they are apart, and against a count of grid points inside both (turned squares).
    #[test]
    fn area_inside_is_the_intersections() {
        let s = square();
        let at = |x: Real, y: Real, t: Real| s.transformed(&Isometry::new(Vector::new(x, y), t));
        assert!((at(1.0, 0.5, 0.0).area_inside(&s) - 1.5).abs() < 1e-12);
        assert!((at(3.0, 0.0, 0.0).area_inside(&s)).abs() < 1e-12);
        let small = ConvexPolygon::rectangle(0.5, 0.5).unwrap();
        assert!((small.area_inside(&s) - small.area()).abs() < 1e-12);
        let h = 0.01;
        for (x, y, t) in [(0.7, -0.4, 0.5), (-1.2, 0.3, 1.1), (0.2, 0.2, 2.0)] {
            let b = at(x, y, t);
            let count = (-300..300)
                .flat_map(|i| (-300..300).map(move |j| Point::new((i as Real + 0.5) * h, (j as Real + 0.5) * h)))
                .filter(|p| s.contains(p, 0.0) && b.contains(p, 0.0))
                .count();
            let sampled = count as Real * h * h;
            assert!((b.area_inside(&s) - sampled).abs() < 0.03, "{} against {sampled}", b.area_inside(&s));
            assert!((b.area_inside(&s) - s.area_inside(&b)).abs() < 1e-9);
        }
    }

    #[test]
    fn distance_and_feature() {
        let s = square();
        assert_eq!(s.distance_with_feature(&Point::new(0.2, 0.3)), (0.0, Feature::Inside));
        let (d, f) = s.distance_with_feature(&Point::new(3.0, 0.5));
        assert!((d - 2.0).abs() < 1e-12);
        assert!(matches!(f, Feature::Edge(_)));
        let (d, f) = s.distance_with_feature(&Point::new(4.0, 5.0));
        assert!((d - 5.0).abs() < 1e-12);
        assert!(matches!(f, Feature::Vertex(_)));
    }

    /// A regular `k`-gon of radius `r`, squashed to `s` across, turned by `t` about its centre
    /// at (`cx`, `cy`).
    fn ngon(k: usize, r: Real, s: Real, t: Real, cx: Real, cy: Real) -> ConvexPolygon {
        let pts: Vec<Point> = (0..k)
            .map(|i| {
                let a = std::f64::consts::TAU * i as Real / k as Real;
                Point::new(r * a.cos(), s * r * a.sin())
            })
            .collect();
        ConvexPolygon::new(&pts).unwrap().transformed(&Isometry::new(Vector::new(cx, cy), t))
    }

    /// A triangle nested in a slightly larger one with nearly the same bottom edge (two
    /// objects of a random test scene, one set down on the other): they part only when one
    /// moves 3.6 cm, where parry's contact query answered the 0.8 mm between the two edges.
    #[test]
    fn a_polygon_nested_in_another_is_as_deep_as_it_is_tall() {
        let tri = |v: [[Real; 2]; 3]| ConvexPolygon::new(&v.map(|[x, y]| Point::new(x, y))).unwrap();
        let outer = tri([[0.060500, 1.263447], [0.104918, 1.263447], [0.082941, 1.301780]]);
        let inner = tri([[0.061901, 1.264251], [0.103527, 1.264251], [0.082931, 1.300173]]);
        let depth = outer.penetration_depth(&inner);
        // Straight down the inner one parts after 1.300173 - 1.263447 m; no direction
        // parts it in less than 3 cm (the brute-force twin below checks the minimum).
        assert!(depth > 0.03 && depth <= 1.300173 - 1.263447 + 1e-9, "depth {depth}");
    }

    proptest::proptest! {
        // 3600 bisections a case.
        #![proptest_config(proptest::prelude::ProptestConfig::with_cases(64))]

        /// Twin: the penetration depth is the shortest translation that parts the two
        /// polygons, found by brute force: along each of 3600 directions, bisection on how
        /// far `b` must move until parry's intersection test says apart. Shapes that overlap
        /// partly and shapes nested in each other (small offsets, one of them shrunk). The
        /// sampled directions miss the best one by at most 0.05 degrees, so the brute force
        /// may exceed the depth by a hair, never fall below it.
        #[test]
        fn penetration_depth_is_the_shortest_parting_translation(
            n in 3usize..7, m in 3usize..7, ra in 0.01..0.05f64, shrink in 0.3..1.3f64, sa in 0.3..1.0f64,
            sb in 0.3..1.0f64, ta in 0.0..6.3f64, tb in 0.0..6.3f64, x in -0.03..0.03f64, y in -0.03..0.03f64,
        ) {
            let (a, b) = (ngon(n, ra, sa, ta, 0.0, 0.0), ngon(m, ra * shrink, sb, tb, x, y));
            let id = Isometry::identity();
            let meets = |v: &Vector| {
                let moved = b.transformed(&Isometry::translation(v.x, v.y));
                query::intersection_test(&id, a.parry(), &id, moved.parry()).unwrap()
            };
            proptest::prop_assume!(meets(&Vector::zeros()));
            let brute = (0..3600).map(|k| {
                let u = Vector::new((k as Real * 0.1).to_radians().cos(), (k as Real * 0.1).to_radians().sin());
                let (mut lo, mut hi) = (0.0, 0.2);
                for _ in 0..44 {
                    let mid = 0.5 * (lo + hi);
                    if meets(&(u * mid)) { lo = mid } else { hi = mid }
                }
                hi
            }).fold(Real::INFINITY, Real::min);
            let depth = a.penetration_depth(&b);
            proptest::prop_assert!(depth <= brute + 1e-9, "depth {} above the brute force {}", depth, brute);
            proptest::prop_assert!(brute <= depth * (1.0 + 1e-5) + 1e-5, "depth {} below the brute force {}", depth, brute);
        }
    }

    proptest::proptest! {
        /// Twin: parry's ray cast agrees with ours.
        #[test]
        fn ray_hit_matches_parry(x in -3.0..3.0f64, y in -3.0..3.0f64, a in 0.0..6.3f64, n in 3usize..9, r in 0.2..2.0f64) {
            use parry2d_f64::query::{Ray, RayCast};
            let pts: Vec<Point> = (0..n).map(|k| {
                let t = std::f64::consts::TAU * k as f64 / n as f64;
                Point::new(r * t.cos(), 0.6 * r * t.sin())
            }).collect();
            let poly = ConvexPolygon::new(&pts).unwrap();
            let (o, d) = (Point::new(x, y), Vector::new(a.cos(), a.sin()));
            let ours = poly.ray_hit(&o, &d);
            let theirs = poly.parry().cast_local_ray(&Ray::new(o, d), Real::MAX, true);
            match (ours, theirs) {
                (Some(p), Some(q)) => proptest::prop_assert!((p - q).abs() < 1e-7, "{p} vs {q}"),
                (None, None) => {}
                // Grazing a vertex: either answer is right to rounding.
                (p, q) => proptest::prop_assert!(p.or(q).is_some_and(|s| poly.distance(&(o + d * s)) < 1e-7), "{p:?} vs {q:?}"),
            }
        }

        /// Twin: the quick answers of `closer_than` (a vertex inside, an edge line that
        /// separates) agree with parry's distance and intersection test, away from rounding.
        #[test]
        fn closer_than_matches_parry(
            n in 3usize..8, m in 3usize..8, ra in 0.005..0.05f64, rb in 0.005..0.05f64, sa in 0.1..1.0f64,
            sb in 0.1..1.0f64, ta in 0.0..6.3f64, tb in 0.0..6.3f64, x in -0.12..0.12f64, y in -0.12..0.12f64,
            gap in -0.01..0.03f64,
        ) {
            let (a, b) = (ngon(n, ra, sa, ta, 0.0, 0.0), ngon(m, rb, sb, tb, x, y));
            let id = Isometry::identity();
            let d = query::distance(&id, a.parry(), &id, b.parry()).unwrap();
            let want = if gap <= 0.0 { query::intersection_test(&id, a.parry(), &id, b.parry()).unwrap() } else { d < gap };
            // Away from rounding: not within 1e-8 of the gap, nor barely touching.
            if gap > 0.0 {
                proptest::prop_assume!((d - gap).abs() > 1e-8);
            } else {
                proptest::prop_assume!(d > 1e-8 || a.penetration_depth(&b) > 1e-8);
            }
            proptest::prop_assert_eq!(a.closer_than(&b, gap), want, "distance {}, gap {}", d, gap);
            proptest::prop_assert_eq!(b.closer_than(&a, gap), want);
        }

        /// Nearly flat vertices (an arc of tiny turns, a low apex): parry's polygon is ours,
        /// for the shape and for any rigidly moved copy, so quick answers and parry agree.
        #[test]
        fn nearly_flat_vertices_are_the_same_for_parry(
            k in 3usize..120, bulge in 1e-7..2e-3f64, t in 0.0..6.3f64, x in -3.0..3.0f64, y in -3.0..3.0f64,
        ) {
            // A 2 m slab whose top is an arc of k vertices, each turning by a few 1e-4 rad.
            let mut pts = vec![Point::new(1.0, -0.1)];
            pts.extend((0..=k).map(|i| {
                let u = 1.0 - 2.0 * i as Real / k as Real;
                Point::new(u, bulge * (1.0 - u * u))
            }));
            pts.push(Point::new(-1.0, -0.1));
            let Ok(slab) = ConvexPolygon::new(&pts) else { return Ok(()) };
            proptest::prop_assert_eq!(slab.parry().points().len(), slab.vertices().len());
            let moved = slab.transformed(&Isometry::new(Vector::new(x, y), t));
            proptest::prop_assert_eq!(moved.parry().points().len(), moved.vertices().len());
            // A small box poking into the crown, or just clear of it.
            let top = moved.vertices().iter().map(|p| (p - Point::new(x, y)).dot(&Vector::new(-t.sin(), t.cos()))).fold(Real::NEG_INFINITY, Real::max);
            for dip in [-2e-3, -1e-6, 1e-6, 2e-3] {
                let c = Point::new(x, y) + Vector::new(-t.sin(), t.cos()) * (top + 0.025 + dip);
                let square = ConvexPolygon::rectangle(0.05, 0.05).unwrap().transformed(&Isometry::new(c.coords, t));
                let id = Isometry::identity();
                let d = query::distance(&id, square.parry(), &id, moved.parry()).unwrap();
                for gap in [0.0, 0.002] {
                    let want = if gap <= 0.0 { query::intersection_test(&id, square.parry(), &id, moved.parry()).unwrap() } else { d < gap };
                    if (d - gap).abs() > 1e-8 && (d > 1e-8 || square.penetration_depth(&moved) > 1e-8) {
                        proptest::prop_assert_eq!(square.closer_than(&moved, gap), want, "dip {}, gap {}, distance {}", dip, gap, d);
                    }
                }
            }
        }

        /// Twin: parry's point projection agrees with ours everywhere.
        #[test]
        fn distance_matches_parry(x in -5.0..5.0f64, y in -5.0..5.0f64, n in 3usize..9, r in 0.2..2.0f64, a0 in 0.0..6.3f64) {
            let pts: Vec<Point> = (0..n).map(|k| {
                let a = a0 + std::f64::consts::TAU * k as f64 / n as f64;
                Point::new(r * a.cos(), 0.7 * r * a.sin())
            }).collect();
            let poly = ConvexPolygon::new(&pts).unwrap();
            let p = Point::new(x, y);
            let ours = poly.distance(&p);
            let theirs = poly.parry().distance_to_local_point(&p, true);
            proptest::prop_assert!((ours - theirs).abs() < 1e-9, "{ours} vs {theirs}");
        }
    }
}
