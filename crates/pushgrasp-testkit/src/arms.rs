//! Universal Robots arms written from their published DH parameters, as tests/data's
//! URDFs write them (link i's d, a, alpha in joint i+1's origin; the URDF's base_link turn
//! folded into joint 1's origin; the flange at the last joint, without the URDF's tool0
//! frames): for tests that need a second arm besides the built-in TX90 without reading a
//! URDF (the core's tests cannot depend on pushgrasp-urdf, which depends on the core).

use pushgrasp_core::arm::chain::origin;
use pushgrasp_core::arm::{Chain, Joint};
use pushgrasp_core::math::{Real, Vector3r};
use std::f64::consts::{FRAC_PI_2, PI, TAU};

/// A UR arm's chain from its DH lengths (m) and joint speeds (rad/s); joints `{name}_1` to
/// `{name}_6`, ranges +-2 pi but the elbow's +-pi, as the URDFs give them.
pub fn ur_chain(name: &str, [d1, a2, a3, d4, d5, d6]: [Real; 6], speeds: [Real; 6]) -> Chain {
    let rows: [([Real; 3], [Real; 3], Real); 6] = [
        ([0.0, 0.0, d1], [0.0, 0.0, PI], TAU),
        ([0.0; 3], [FRAC_PI_2, 0.0, 0.0], TAU),
        ([a2, 0.0, 0.0], [0.0; 3], PI),
        ([a3, 0.0, d4], [0.0; 3], TAU),
        ([0.0, -d5, 0.0], [FRAC_PI_2, 0.0, 0.0], TAU),
        ([0.0, d6, 0.0], [-FRAC_PI_2, 0.0, 0.0], TAU),
    ];
    let joints = rows
        .iter()
        .zip(speeds)
        .enumerate()
        .map(|(k, (&(xyz, rpy, range), v))| Joint {
            name: format!("{name}_{}", k + 1),
            origin: origin(xyz, rpy),
            axis: Vector3r::z_axis(),
            lower: -range,
            upper: range,
            max_speed: v,
        })
        .collect();
    Chain::new(joints, origin([0.0; 3], [0.0; 3])).expect("a UR chain is valid")
}

/// The UR10 of tests/data/ur10.urdf: shoulder and upper arm at 2 pi / 3 rad/s, the rest at
/// pi.
pub fn ur10_chain() -> Chain {
    let (s, f) = (2.0 * PI / 3.0, PI);
    ur_chain("ur10", [0.1273, -0.612, -0.5723, 0.163941, 0.1157, 0.0922], [s, s, f, f, f, f])
}

/// The UR5 of tests/data/ur5.urdf, every joint at pi rad/s.
pub fn ur5_chain() -> Chain {
    ur_chain("ur5", [0.089159, -0.425, -0.39225, 0.10915, 0.09465, 0.0823], [PI; 6])
}
