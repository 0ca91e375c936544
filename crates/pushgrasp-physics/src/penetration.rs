//! The final separation's contact query (`separate` in lib.rs): parry's `query::contact`
//! between two convex polygons, as its dispatcher answers it (GJK, then EPA where they
//! overlap), through parry's own public pieces, with one EPA's buffers kept across the
//! queries. `query::contact` builds a fresh EPA each time, whose three vectors' allocations
//! were a tenth of a dense pile's separation; the same steps on the same inputs give the
//! same contact, bit for bit (the twin test below).

use nalgebra::{Isometry2, Unit, Vector2};
use pushgrasp_core::math::Real;
use rapier2d_f64::parry::math::DEFAULT_EPSILON;
use rapier2d_f64::parry::query::epa::EPA;
use rapier2d_f64::parry::query::gjk::{self, CSOPoint, GJKResult, VoronoiSimplex};
use rapier2d_f64::parry::shape::ConvexPolygon;

/// A contact query's scratch: reuse one for every query of a separation.
#[derive(Default)]
pub(crate) struct Penetration {
    epa: EPA,
}

impl Penetration {
    /// `query::contact(pa, a, pb, b, 0.0)`'s contact normal (world frame, from `a` to `b`)
    /// and signed distance (negative where they overlap); `None` where parry finds none.
    pub(crate) fn contact(
        &mut self,
        pa: &Isometry2<Real>,
        a: &ConvexPolygon,
        pb: &Isometry2<Real>,
        b: &ConvexPolygon,
    ) -> Option<(Unit<Vector2<Real>>, Real)> {
        // query::contact: the second's pose in the first's frame, then the dispatcher's
        // support-map pair (contact_support_map_support_map_with_params, prediction 0).
        let pos12 = pa.inv_mul(pb);
        let dir = Unit::try_new(pos12.translation.vector, DEFAULT_EPSILON).unwrap_or_else(Vector2::x_axis);
        let mut simplex = VoronoiSimplex::new();
        simplex.reset(CSOPoint::from_shapes(&pos12, a, b, &dir));
        let found = match gjk::closest_points(&pos12, a, b, 0.0, true, &mut simplex) {
            GJKResult::Intersection => match self.epa.closest_points(&pos12, a, b, &simplex) {
                Some((p1, p2, n)) => GJKResult::ClosestPoints(p1, p2, n),
                None => GJKResult::NoIntersection(Vector2::x_axis()),
            },
            other => other,
        };
        match found {
            // contact_support_map_support_map's distance, and transform_by_mut's normal1.
            GJKResult::ClosestPoints(p1, p2_1, n1) => Some((pa * n1, (p2_1 - p1).dot(&n1))),
            _ => None,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use pushgrasp_core::math::Pose;
    use rand::{Rng, SeedableRng};
    use rapier2d_f64::parry::query;

    /// Bit for bit parry's `query::contact` (normal and distance), on random convex pairs
    /// overlapping, touching and apart, with one scratch reused throughout: catches a
    /// different start direction, a stale EPA, the normal left in the first's frame or a
    /// distance taken with the wrong sign.
    #[test]
    fn contact_is_parrys_bit_for_bit() {
        let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(11);
        let mut scratch = Penetration::default();
        let (mut overlapping, mut apart) = (0, 0);
        for _ in 0..4000 {
            let polygon = |rng: &mut rand_chacha::ChaCha8Rng| {
                let (k, r) = (rng.gen_range(3..8), rng.gen_range(0.01..0.05));
                crate::apart::tests::polygon(rng, k, r)
            };
            let (a, b) = (polygon(&mut rng), polygon(&mut rng));
            let pa = Pose::new(rng.gen_range(-2.0..2.0), rng.gen_range(-2.0..2.0), rng.gen_range(-3.2..3.2));
            let (offset, turn) = (rng.gen_range(0.0..0.1), rng.gen_range(0.0..std::f64::consts::TAU));
            let pb = Pose::new(pa.x + offset * turn.cos(), pa.y + offset * turn.sin(), rng.gen_range(-3.2..3.2));
            let (ia, ib) = (pa.isometry(), pb.isometry());
            let parry = query::contact(&ia, a.parry(), &ib, b.parry(), 0.0).expect("supported");
            let ours = scratch.contact(&ia, a.parry(), &ib, b.parry());
            let bits = |c: Option<(Vector2<Real>, Real)>| c.map(|(n, d)| [n.x.to_bits(), n.y.to_bits(), d.to_bits()]);
            assert_eq!(
                bits(ours.map(|(n, d)| (n.into_inner(), d))),
                bits(parry.map(|c| (c.normal1.into_inner(), c.dist)))
            );
            match parry {
                Some(c) if c.dist < 0.0 => overlapping += 1,
                _ => apart += 1,
            }
        }
        assert!(overlapping > 1000 && apart > 1000, "{overlapping} overlapping, {apart} apart");
    }
}
