//! Which objects the bar would tip over, so that no push moves them (beyond the paper, whose
//! 5 cm cubes never tip).
//!
//! A prism pushed at its side slides if the push's torque about its leading bottom edge is
//! less than gravity's: quasi-statically, table friction mu times the contact's height
//! against the distance from its centre of mass to that edge. The bar touches an object
//! from `push_z` (its lower edge) up to the object's top; pushed at 0.5 m/s, the 3D world
//! (rapier3d) tips boxes up to 2.4 times deeper than that quasi-static bound at the bar's
//! lower edge (`world3d/examples/tip3d.rs`, docs/results/robustness.md: boxes alone and in
//! columns of three, heights 2-8 cm, push_z 1-2.5 cm, mu 0.3-0.8; the deepest box tipped
//! reached 0.22-0.62 times the contact's middle height from its centre). The rule below
//! asks 1.12 to 2.09 times the depth of each of those, so every box it lets through stays
//! upright there (checked at four of the settings by `world3d/tests/world.rs`). The contact's height is taken at its middle
//! up to the object's top, `(push_z + height) / 2`: a real bar may stand taller than the
//! world's 3 cm.

use crate::math::Real;
use crate::polygon::ConvexPolygon;

/// The smallest distance (m) from the footprint's centre of mass (its area centroid) to the
/// line of one of its edges: the shortest lever gravity has against tipping, over every push
/// direction (the support function about the centroid is least at an edge's normal).
pub fn support_depth(shape: &ConvexPolygon) -> Real {
    let c = shape.centroid();
    let v = shape.vertices();
    (0..v.len())
        .map(|k| {
            let (p, q) = (v[k], v[(k + 1) % v.len()]);
            let edge = q - p;
            // Counter-clockwise: the centroid is on the edge's left.
            (edge.x * (c.y - p.y) - edge.y * (c.x - p.x)) / edge.norm()
        })
        .fold(Real::INFINITY, Real::min)
}

/// Whether the bar, pushing at `push_z`, may tip over a prism of `shape` that is `height`
/// tall on a table of friction `friction`: its [`support_depth`] is less than
/// `(push_z + height) / 2 * (0.3 + friction / 2)`. At the default friction 0.5, a 2 cm cube
/// pushed at 1 cm (depth 10 mm against 8.3 mm) and a 5 cm cube pushed at 2 cm (25 against
/// 19.3 mm) do not tip; a triangle of 3.3 cm across and 3 cm tall, pushed at 1.5 cm (5.8
/// against 12.4 mm), does. On a table of friction above 0.73 (the 2 cm cube) or 0.83 (the
/// 5 cm one) the rule keeps cubes from pushes too.
pub fn tips(shape: &ConvexPolygon, height: Real, push_z: Real, friction: Real) -> bool {
    support_depth(shape) < (push_z + height) / 2.0 * (0.3 + friction / 2.0)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::math::Point;

    fn poly(pts: &[[Real; 2]]) -> ConvexPolygon {
        ConvexPolygon::new(&pts.iter().map(|p| Point::new(p[0], p[1])).collect::<Vec<_>>()).expect("convex")
    }

    #[test]
    fn a_box_is_as_deep_as_half_its_shorter_side_wherever_its_frame_is() {
        let b = ConvexPolygon::rectangle(0.04, 0.01).expect("box");
        assert!((support_depth(&b) - 0.005).abs() < 1e-12);
        // The same box with its frame off its centre: the centroid, not the origin, counts.
        let off = poly(&[[0.1, 0.2], [0.14, 0.2], [0.14, 0.21], [0.1, 0.21]]);
        assert!((support_depth(&off) - 0.005).abs() < 1e-12);
    }

    #[test]
    fn a_triangle_is_as_deep_as_its_inradius() {
        // Equilateral, circumradius 1 about the origin: inradius 1/2.
        let t: Vec<[Real; 2]> = (0..3)
            .map(|k| {
                let a = std::f64::consts::TAU * k as Real / 3.0;
                [a.cos(), a.sin()]
            })
            .collect();
        assert!((support_depth(&poly(&t)) - 0.5).abs() < 1e-12);
    }

    #[test]
    fn the_sweeps_cubes_stand_and_a_tall_thin_triangle_tips() {
        let cube = |s| ConvexPolygon::rectangle(s, s).expect("cube");
        assert!(!tips(&cube(0.02), 0.02, 0.01, 0.5));
        assert!(!tips(&cube(0.025), 0.025, 0.0125, 0.5));
        assert!(!tips(&cube(0.05), 0.05, 0.02, 0.5));
        // `gen --arm tx90 --n 30 --size 0.03 --shapes mixed --seed 5`'s o0, which the 3D
        // world tipped over under the bar before this rule.
        let o0 = poly(&[[-0.003295, 0.012234], [-0.014804, -0.003563], [0.018099, -0.008671]]);
        assert!((support_depth(&o0) - 0.0058).abs() < 2e-4, "{}", support_depth(&o0));
        assert!(tips(&o0, 0.03, 0.015, 0.5));
        // Lower, on a slippery table, it stands.
        assert!(!tips(&o0, 0.016, 0.015, 0.1));
    }
}
