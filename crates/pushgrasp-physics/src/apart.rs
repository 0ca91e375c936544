//! The final separation's separating axes (`separate` in lib.rs). By default they measure
//! a pair outright ([`Axes::penetration`], `Separation::Axes`): the least overlap over
//! both polygons' edge normals, where parry's contact query (GJK, then EPA) converges to
//! the same axis and was 14% of a dense labelled decision. With `Separation::Parry` they
//! are its quick test: most pairs on the list (bounding discs within 5 mm) do not overlap,
//! and a pair that one polygon's edge normal separates by more than [`APART`] cannot, so
//! parry would answer "no contact" or a non-negative distance, which `overlap` maps to
//! `None` alike: skipping the query changes nothing.

use nalgebra::{Isometry2, Translation2, UnitComplex, Vector2};
use pushgrasp_core::math::{Pose, Real};
use pushgrasp_core::ConvexPolygon;

/// The least gap along an edge normal that counts as apart (m): 1e-7 m, eight orders of
/// magnitude above the rounding of these sums at table coordinates (metres), so that a
/// pair parry might see as touching is always left to parry.
pub(crate) const APART: Real = 1e-7;

/// One object's polygon turned to its pose's angle, which the separation never changes
/// (it only translates): the turned vertices, each edge's outward normal with its offset,
/// and the pose's rotation (the same `UnitComplex::new(theta)` that `Pose::isometry`
/// computes, so isometries built from it are bit for bit those).
pub(crate) struct Turned {
    rotation: UnitComplex<Real>,
    vertices: Vec<Vector2<Real>>,
    /// Each edge's unit outward normal and the largest `n . v` over the turned vertices.
    edges: Vec<(Vector2<Real>, Real)>,
}

impl Turned {
    /// `shape` turned by `theta`.
    pub(crate) fn new(shape: &ConvexPolygon, theta: Real) -> Turned {
        let rotation = UnitComplex::new(theta);
        let vertices: Vec<Vector2<Real>> = shape.vertices().iter().map(|v| rotation * v.coords).collect();
        let edges = (0..vertices.len())
            .map(|k| {
                let e = vertices[(k + 1) % vertices.len()] - vertices[k];
                let n = Vector2::new(e.y, -e.x) / e.norm().max(1e-300);
                (n, vertices.iter().map(|v| n.dot(v)).fold(Real::NEG_INFINITY, Real::max))
            })
            .collect();
        Turned { rotation, vertices, edges }
    }

    /// The pose's isometry, as `Pose::isometry` computes it (`pose.theta` is this one's).
    pub(crate) fn isometry(&self, pose: &Pose) -> Isometry2<Real> {
        Isometry2::from_parts(Translation2::new(pose.x, pose.y), self.rotation)
    }
}

/// One pair's separating axes at their turns: each edge normal n of either polygon,
/// pointing from the first to the second, with the gap along n between them less
/// `n . ab` (`ab` from the first's position to the second's). The separation only
/// translates, so a pair's axes, found once, serve each of its looks: one dot product per
/// axis instead of one per axis and vertex.
pub(crate) struct Axes(Vec<(Vector2<Real>, Real)>);

impl Axes {
    /// The axes of `a` (first) and `b`.
    pub(crate) fn new(a: &Turned, b: &Turned) -> Axes {
        // Along a's normal n: b's nearest point lies at n . ab + min_b n . v, a's farthest
        // at its offset; along b's, the same from b to a, its normal turned round.
        let near =
            |to: &Turned, n: &Vector2<Real>| to.vertices.iter().map(|v| n.dot(v)).fold(Real::INFINITY, Real::min);
        let from_a = a.edges.iter().map(|(n, h)| (*n, near(b, n) - h));
        let from_b = b.edges.iter().map(|(n, h)| (-n, near(a, n) - h));
        Axes(from_a.chain(from_b).collect())
    }

    /// Whether one of the axes separates the pair (the first at `pa`'s position, the second
    /// at `pb`'s) by more than [`APART`]; `false` says nothing.
    pub(crate) fn apart(&self, pa: &Pose, pb: &Pose) -> bool {
        let ab = Vector2::new(pb.x - pa.x, pb.y - pa.y);
        self.0.iter().any(|(n, c)| n.dot(&ab) + c > APART)
    }

    /// Where the pair (the first at `pa`'s position, the second at `pb`'s) overlaps, the
    /// least translation of the second that parts them: its axis (unit, from the first to
    /// the second) and its length; `None` where an axis puts them apart or touching. Exact
    /// for convex polygons: their Minkowski difference's edges are both polygons' edges, so
    /// the penetration is least along one of these normals (the answer parry's EPA
    /// converges to, up to its tolerance). The first of equal axes wins.
    pub(crate) fn penetration(&self, pa: &Pose, pb: &Pose) -> Option<(Vector2<Real>, Real)> {
        let ab = Vector2::new(pb.x - pa.x, pb.y - pa.y);
        let mut least: Option<(Vector2<Real>, Real)> = None;
        for (n, c) in &self.0 {
            let gap = n.dot(&ab) + c;
            if gap >= 0.0 {
                return None;
            }
            if least.is_none_or(|(_, g)| gap > g) {
                least = Some((*n, gap));
            }
        }
        least.map(|(n, gap)| (n, -gap))
    }
}

#[cfg(test)]
pub(crate) mod tests {
    use super::*;
    use rand::{Rng, SeedableRng};

    /// A random convex polygon: `k` points on a circle of radius `r` at sorted angles (a
    /// rectangle where they fall nearly in line); penetration.rs's tests draw theirs here too.
    pub(crate) fn polygon(rng: &mut impl Rng, k: usize, r: Real) -> ConvexPolygon {
        let mut t: Vec<Real> = (0..k).map(|_| rng.gen_range(0.0..std::f64::consts::TAU)).collect();
        t.sort_by(|a, b| a.total_cmp(b));
        let v: Vec<_> = t.iter().map(|t| pushgrasp_core::math::Point::new(r * t.cos(), r * t.sin())).collect();
        ConvexPolygon::new(&v).unwrap_or_else(|_| ConvexPolygon::rectangle(r, r / 2.0).expect("a rectangle"))
    }

    /// A random pair of convex polygons (3-6 vertices, 3 cm radius), the second's centre
    /// within `max_offset` of the first's, both turned at random.
    fn random_pair(rng: &mut impl Rng, max_offset: Real) -> (ConvexPolygon, ConvexPolygon, Pose, Pose) {
        let (ka, kb) = (rng.gen_range(3..7), rng.gen_range(3..7));
        let (a, b) = (polygon(rng, ka, 0.03), polygon(rng, kb, 0.03));
        let pa = Pose::new(rng.gen_range(-2.0..2.0), rng.gen_range(-2.0..2.0), rng.gen_range(-3.2..3.2));
        let (offset, turn) = (rng.gen_range(0.0..max_offset), rng.gen_range(0.0..std::f64::consts::TAU));
        let pb = Pose::new(pa.x + offset * turn.cos(), pa.y + offset * turn.sin(), rng.gen_range(-3.2..3.2));
        (a, b, pa, pb)
    }

    /// Sound: whenever `apart` says so, parry's contact query finds no penetration (what
    /// `overlap` asks). Complete enough to matter: every pair parry puts more than 0.1 mm
    /// apart is found apart (catches a test that looks along one polygon's normals only,
    /// or compares with the wrong sign), and so are most of the pairs near one another.
    /// The isometry from the turned rotation is `Pose::isometry`'s, bit for bit.
    #[test]
    fn apart_pairs_do_not_overlap_and_separated_ones_are_found() {
        use rapier2d_f64::parry::query;
        let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(7);
        let (mut found, mut far) = (0, 0);
        for _ in 0..4000 {
            let (a, b, pa, pb) = random_pair(&mut rng, 0.07);
            let (ta, tb) = (Turned::new(&a, pa.theta), Turned::new(&b, pb.theta));
            assert_eq!(ta.isometry(&pa), pa.isometry());
            let contact = query::contact(&pa.isometry(), a.parry(), &pb.isometry(), b.parry(), 0.0).unwrap();
            let distance = query::distance(&pa.isometry(), a.parry(), &pb.isometry(), b.parry()).unwrap();
            let is_apart = Axes::new(&ta, &tb).apart(&pa, &pb);
            if is_apart {
                assert!(contact.is_none_or(|c| c.dist >= 0.0), "{contact:?}");
                found += 1;
            }
            if distance > 1e-4 {
                assert!(is_apart, "parry puts them {distance} apart");
                far += 1;
            }
        }
        assert!(far > 500 && found >= far, "{found} found apart, {far} far");
    }

    /// The least translation is parry's answer: on random convex pairs, overlapping where
    /// parry says so (and only there, beyond its tolerance), with parry's depth (within
    /// 1e-9 m) and, where no second axis comes within 1e-6 m of the least, parry's normal.
    /// Catches the deepest axis taken for the least, one polygon's normals left out, a
    /// normal pointing from the second to the first, or touching pairs called overlapping.
    #[test]
    fn penetration_is_parrys_contact() {
        use rapier2d_f64::parry::query;
        let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(9);
        let (mut overlapping, mut compared) = (0, 0);
        for _ in 0..4000 {
            let (a, b, pa, pb) = random_pair(&mut rng, 0.06);
            let axes = Axes::new(&Turned::new(&a, pa.theta), &Turned::new(&b, pb.theta));
            let contact = query::contact(&pa.isometry(), a.parry(), &pb.isometry(), b.parry(), 0.0).unwrap();
            let parry = contact.filter(|c| c.dist < 0.0);
            match (axes.penetration(&pa, &pb), parry) {
                (Some((n, depth)), Some(c)) => {
                    overlapping += 1;
                    assert!((depth + c.dist).abs() < 1e-9, "depth {depth} against parry's {}", -c.dist);
                    let ab = Vector2::new(pb.x - pa.x, pb.y - pa.y);
                    let mut gaps: Vec<Real> = axes.0.iter().map(|(m, k)| m.dot(&ab) + k).collect();
                    gaps.sort_by(|x, y| y.total_cmp(x));
                    if gaps[0] - gaps[1] > 1e-6 {
                        compared += 1;
                        assert!((n - c.normal1.into_inner()).norm() < 1e-6, "{n:?} against {:?}", c.normal1);
                    }
                }
                (None, None) => {}
                (ours, Some(c)) => assert!(c.dist > -1e-9, "parry overlaps by {}, ours {ours:?}", -c.dist),
                (Some((_, depth)), None) => assert!(depth < 1e-9, "parry finds no overlap, ours {depth}"),
            }
        }
        assert!(overlapping > 1000 && compared > 1000, "{overlapping} overlapping, {compared} compared");
    }

    /// Axes found once answer at other positions as the normals measured afresh there
    /// (catches b's normals not turned round, or the gap's constant taken with the wrong
    /// sign, which the soundness test above may miss where they fail towards "not apart").
    #[test]
    fn axes_found_once_answer_as_normals_measured_afresh() {
        let afresh = |a: &Turned, pa: &Pose, b: &Turned, pb: &Pose| {
            let ab = Vector2::new(pb.x - pa.x, pb.y - pa.y);
            let gap = |from: &Turned, to: &Turned, d: Vector2<Real>| {
                from.edges.iter().any(|(n, h)| {
                    let near = to.vertices.iter().map(|v| n.dot(v)).fold(Real::INFINITY, Real::min);
                    n.dot(&d) + near - h > APART
                })
            };
            gap(a, b, ab) || gap(b, a, -ab)
        };
        let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(8);
        let (mut apart, mut not) = (0, 0);
        for _ in 0..2000 {
            let (ka, kb) = (rng.gen_range(3..7), rng.gen_range(3..7));
            let (a, b) = (polygon(&mut rng, ka, 0.03), polygon(&mut rng, kb, 0.03));
            let (ta, tb) = (Turned::new(&a, rng.gen_range(-3.2..3.2)), Turned::new(&b, rng.gen_range(-3.2..3.2)));
            let axes = Axes::new(&ta, &tb);
            // The same turns at several positions, as the separation's rounds translate them.
            for _ in 0..5 {
                let pa = Pose::new(rng.gen_range(-2.0..2.0), rng.gen_range(-2.0..2.0), 0.0);
                let (offset, turn) = (rng.gen_range(0.0..0.07), rng.gen_range(0.0..std::f64::consts::TAU));
                let pb = Pose::new(pa.x + offset * turn.cos(), pa.y + offset * turn.sin(), 0.0);
                let fresh = afresh(&ta, &pa, &tb, &pb);
                assert_eq!(axes.apart(&pa, &pb), fresh);
                if fresh {
                    apart += 1;
                } else {
                    not += 1;
                }
            }
        }
        assert!(apart > 1000 && not > 1000, "{apart} apart, {not} not");
    }
}
