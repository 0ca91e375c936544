//! What the diagnosis examples (`lost3d`, `actions3d`) share: how deep inside the reach a
//! point lies.

use pushgrasp_core::math::{Point, Real};
use pushgrasp_core::{Reachability, State};

/// The largest margin (m, to 0.3) `reach_within` grants at `x`; -1 out of reach.
pub fn reach_depth(scene: &State, x: &Point) -> Real {
    let r = scene.reach();
    if !r.reach(x) {
        return -1.0;
    }
    let (mut lo, mut hi) = (0.0, 0.3);
    for _ in 0..20 {
        let m = (lo + hi) / 2.0;
        if r.reach_within(x, m) {
            lo = m
        } else {
            hi = m
        }
    }
    lo
}
