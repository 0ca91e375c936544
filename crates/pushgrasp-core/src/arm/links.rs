//! The arm's links as the 3D world models them (crates/pushgrasp-world3d): a capsule from
//! each joint's origin to the next joint's (the last to the flange), of radius
//! [`LINK_RADII`]; and how low they hang over the table, which travel keeps off the
//! objects' tops (motion.rs).

use crate::arm::ik::Arm;
use crate::math::Real;

/// Capsule radii of the links (m): the pedestal (base to the first joint), then the link
/// after each joint; the last serves any further link. The TX90's pedestal and shoulder are
/// about 16 cm across, its arm and forearm narrower, its wrist about 7 cm. The 3D world's
/// default (`WorldOptions::link_radii`).
pub const LINK_RADII: [Real; 6] = [0.08, 0.07, 0.06, 0.05, 0.04, 0.035];

/// The radius of the link after joint `k` (0-based).
fn radius_after(k: usize) -> Real {
    LINK_RADII[(k + 1).min(LINK_RADII.len() - 1)]
}

/// The lowest point of the moving links' capsules (every link after the first joint; the
/// pedestal stands still) for joints `q`, in metres above the table. A segment's lowest
/// point is one of its ends, so this is exact for the capsules, not sampled.
pub fn lowest(arm: &Arm, q: &[Real]) -> Real {
    let (frames, flange) = arm.chain.frames(&arm.base, q);
    let mut ends: Vec<_> = frames.iter().map(|f| f.translation.vector).collect();
    ends.push(flange.translation.vector);
    ends.windows(2)
        .enumerate()
        .filter(|(_, w)| (w[1] - w[0]).norm() > 1e-6)
        .map(|(k, w)| w[0].z.min(w[1].z) - radius_after(k))
        .fold(Real::INFINITY, Real::min)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::arm::chain::Chain;

    /// The TX90 (FORMATS.md's table) upright on the table: its lowest moving link is the
    /// shoulder's (joint 1 to joint 2, level at 0.478 m, radius 0.07); laid out along +x
    /// with joint 2 at 90 degrees, every link lies level at 0.478 m and the shoulder's is
    /// still the lowest; with joint 3 at 90 degrees too, the forearm hangs down from the
    /// elbow: joint 5 at 0.478 - 0.425, joint 6 0.1 below it, and the wrist's capsule
    /// between them (radius 0.035) is the lowest.
    #[test]
    fn lowest_by_hand() {
        let arm = Arm::new(Chain::tx90(), [0.0, 0.0], 0.0, 0.0, 0.15);
        assert!((lowest(&arm, &[0.0; 6]) - (0.478 - 0.07)).abs() < 1e-12);
        let level = [0.0, std::f64::consts::FRAC_PI_2, 0.0, 0.0, 0.0, 0.0];
        assert!((lowest(&arm, &level) - (0.478 - 0.07)).abs() < 1e-12);
        let down = [0.0, std::f64::consts::FRAC_PI_2, std::f64::consts::FRAC_PI_2, 0.0, 0.0, 0.0];
        assert!((lowest(&arm, &down) - (0.478 - 0.425 - 0.1 - 0.035)).abs() < 1e-12);
    }
}
