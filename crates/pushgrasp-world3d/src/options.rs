//! The 3D world's physical settings.

use pushgrasp_core::math::Real;

/// Settings of the world. The defaults are what `pushgrasp run` and `bench execute` use.
#[derive(Clone, Debug)]
pub struct WorldOptions {
    /// Time step, s.
    pub dt: Real,
    /// rapier's solver iterations per step.
    pub solver_iterations: usize,
    /// Gravity, m/s^2, along -z.
    pub gravity: Real,
    /// Every object's height (m); `None`: each object's own (`objects[].height`,
    /// `State::height`).
    pub height: Option<Real>,
    /// Objects' density, kg/m^3 (a 5 cm cube of 1000 weighs 125 g).
    pub density: Real,
    /// Friction between objects, and between objects and the arm (the bar, the links):
    /// the 2D prediction's `contact_friction`. The table's is the scene's `friction`.
    pub contact_friction: Real,
    /// Capsule radii of the arm's links (m): the pedestal (base to the first joint), then
    /// the link after each joint; the last radius serves any further link.
    pub link_radii: Vec<Real>,
    /// Height of the bar (m), from the tool tip up.
    pub bar_height: Real,
    /// Radius of the tool's shaft (m), a capsule from just above the bar to the flange.
    pub shaft_radius: Real,
    /// The suction cup takes an object whose top is within this of the tip (m), vertically.
    pub suction_reach: Real,
    /// After each step the arm rests until every object is still, at most this long (s).
    pub settle_time: Real,
    /// An object whose up axis leans more than this from vertical has tipped over (rad).
    pub tip_over: Real,
    /// Seconds between the frames of the log.
    pub frame_every: Real,
}

impl Default for WorldOptions {
    fn default() -> Self {
        WorldOptions {
            dt: 1.0 / 120.0,
            solver_iterations: 4,
            gravity: 9.81,
            height: None,
            density: 1000.0,
            contact_friction: 0.3,
            // The TX90's pedestal and shoulder are about 16 cm across, its arm and forearm
            // narrower, its wrist about 7 cm.
            link_radii: vec![0.08, 0.07, 0.06, 0.05, 0.04, 0.035],
            bar_height: 0.03,
            shaft_radius: 0.01,
            suction_reach: 0.005,
            settle_time: 0.5,
            tip_over: 0.2,
            frame_every: 0.05,
        }
    }
}
