//! The arm on the table and its inverse kinematics with the tool pointing down.
//!
//! Numerical: damped least squares (Wampler; Buss, "Introduction to inverse kinematics with
//! Jacobian transpose, pseudoinverse and damped least squares methods", 2004) on the tool
//! tip's position and the tool axis's direction, and, where a yaw is asked for, the
//! flange's x axis (the bar's length). Any serial revolute chain works; from a seed it
//! finds the nearby solution, which is what the map's continuation (map.rs) needs.

use crate::arm::chain::{yaw_rotation, Chain};
use crate::math::{Isometry3r, Point3r, Real, Vector3r};
use nalgebra::{Matrix6, Translation3, UnitQuaternion, Vector6};

/// A chain mounted on the table with a tool on its flange (FORMATS.md, "Arms").
#[derive(Clone, Debug, PartialEq)]
pub struct Arm {
    /// The joints from base to flange.
    pub chain: Chain,
    /// The chain's base frame in the table frame: (`base`, `mount_z`), turned by `yaw`.
    pub base: Isometry3r,
    /// From the flange along its z axis to the tool tip.
    pub tool: Real,
}

/// The tool's state: the tip, the tool axis (flange z) and the flange's x axis.
#[derive(Clone, Copy, Debug)]
pub struct Tip {
    /// The tool tip in the table frame (metres).
    pub point: Point3r,
    /// The tool axis (the flange's z), a unit vector.
    pub axis: Vector3r,
    /// The flange's x axis, a unit vector.
    pub x: Vector3r,
    /// The flange's orientation.
    pub rotation: UnitQuaternion<Real>,
}

impl Tip {
    /// The tool's yaw: the angle of the flange's x axis in the table plane.
    pub fn yaw(&self) -> Real {
        self.x.y.atan2(self.x.x)
    }

    /// The angle between the tool axis and straight down.
    pub fn tilt(&self) -> Real {
        (-self.axis.z).clamp(-1.0, 1.0).acos()
    }
}

/// What an IK solve must reach.
#[derive(Clone, Copy, Debug)]
pub struct Target {
    /// Where the tool tip must be, in the table frame (metres).
    pub point: Point3r,
    /// The flange x axis's angle in the table plane, or `None` for a free yaw.
    pub yaw: Option<Real>,
}

/// Convergence: the tip within this of the target (m) and the axis within this of down (rad).
pub const IK_TOL: Real = 1e-6;
/// Rotation errors are weighed as displacements of this lever (m per rad).
const LEVER: Real = 0.2;
/// Damping of the least squares (m).
const DAMPING: Real = 1e-3;
/// The largest joint step of one iteration (rad): keeps a solve near its seed's branch.
const MAX_STEP: Real = 0.2;

impl Arm {
    /// The chain at (`base`, `mount_z`) turned by `yaw`.
    pub fn new(chain: Chain, base: [Real; 2], mount_z: Real, yaw: Real, tool: Real) -> Arm {
        let base = Isometry3r::from_parts(
            Translation3::new(base[0], base[1], mount_z),
            UnitQuaternion::from_rotation_matrix(&yaw_rotation(yaw)),
        );
        Arm { chain, base, tool }
    }

    /// The number of joints.
    pub fn dof(&self) -> usize {
        self.chain.dof()
    }

    /// Forward kinematics of the tool.
    pub fn tip(&self, q: &[Real]) -> Tip {
        self.tip_at(&self.chain.flange(&self.base, q))
    }

    /// The tool tip of the flange at `f`.
    fn tip_at(&self, f: &Isometry3r) -> Tip {
        let axis = f.rotation * Vector3r::z();
        Tip {
            point: Point3r::from(f.translation.vector + axis * self.tool),
            axis,
            x: f.rotation * Vector3r::x(),
            rotation: f.rotation,
        }
    }

    /// The first joint's axis origin in the table frame.
    pub fn shoulder(&self) -> Point3r {
        self.base * self.chain.shoulder()
    }

    /// The residual: the position error, and the rotation (axis times angle, scaled by the
    /// lever) that takes the tool to the target orientation, so that its derivative is the
    /// angular velocity and Newton steps converge fast.
    fn residual(&self, tip: &Tip, target: &Target) -> Vector6<Real> {
        let dp = target.point - tip.point;
        let w = match target.yaw {
            // The shortest rotation taking the tool axis to straight down.
            None => {
                let down = -Vector3r::z();
                let c = tip.axis.cross(&down);
                let s = c.norm();
                if s < 1e-15 {
                    // Straight up is a pole: any horizontal axis will do.
                    if tip.axis.z > 0.0 {
                        Vector3r::x() * std::f64::consts::PI
                    } else {
                        Vector3r::zeros()
                    }
                } else {
                    c * (s.atan2(tip.axis.dot(&down)) / s)
                }
            }
            Some(yaw) => {
                let x = Vector3r::new(yaw.cos(), yaw.sin(), 0.0);
                let z = -Vector3r::z();
                let want = nalgebra::Rotation3::from_basis_unchecked(&[x, z.cross(&x), z]);
                (UnitQuaternion::from_rotation_matrix(&want) * tip.rotation.inverse()).scaled_axis()
            }
        };
        Vector6::new(dp.x, dp.y, dp.z, w.x * LEVER, w.y * LEVER, w.z * LEVER)
    }

    /// The Jacobian of the residual's quantities (tip velocity; angular velocity times the
    /// lever, its vertical part dropped for a free yaw).
    fn jacobian(
        &self,
        frames: &[Isometry3r],
        tip: &Tip,
        free_yaw: bool,
    ) -> nalgebra::OMatrix<Real, nalgebra::U6, nalgebra::Dyn> {
        let n = frames.len();
        let mut j = nalgebra::OMatrix::<Real, nalgebra::U6, nalgebra::Dyn>::zeros(n);
        for (k, (f, joint)) in frames.iter().zip(&self.chain.joints).enumerate() {
            let a = f.rotation * joint.axis.into_inner();
            let p = Point3r::from(f.translation.vector);
            let v = a.cross(&(tip.point - p));
            let mut w = a;
            if free_yaw {
                w.z = 0.0;
            }
            j.fixed_view_mut::<6, 1>(0, k).copy_from(&Vector6::new(
                v.x,
                v.y,
                v.z,
                w.x * LEVER,
                w.y * LEVER,
                w.z * LEVER,
            ));
        }
        j
    }

    /// Whether the tool at `q` meets `target` within `tol`.
    pub fn meets(&self, q: &[Real], target: &Target, tol: Real) -> bool {
        let tip = self.tip(q);
        self.residual(&tip, target).norm() <= tol
    }

    /// Damped least squares from `seed`, within the joint limits: `Some(q)` if it converges
    /// to `IK_TOL` in `iterations`.
    pub fn solve(&self, target: &Target, seed: &[Real], iterations: usize) -> Option<Vec<Real>> {
        let mut q = seed.to_vec();
        self.clamp(&mut q);
        let free_yaw = target.yaw.is_none();
        for _ in 0..iterations {
            // One forward kinematics for the tip and the Jacobian's joint frames.
            let (frames, flange) = self.chain.frames(&self.base, &q);
            let tip = self.tip_at(&flange);
            let e = self.residual(&tip, target);
            if e.norm() <= IK_TOL {
                return Some(q);
            }
            let j = self.jacobian(&frames, &tip, free_yaw);
            let jjt: Matrix6<Real> = &j * j.transpose() + Matrix6::identity() * (DAMPING * DAMPING);
            let y = jjt.cholesky()?.solve(&e);
            let mut dq = j.transpose() * y;
            let big = dq.amax();
            if big > MAX_STEP {
                dq *= MAX_STEP / big;
            }
            for (v, d) in q.iter_mut().zip(dq.iter()) {
                *v += d;
            }
            self.clamp(&mut q);
        }
        let tip = self.tip(&q);
        (self.residual(&tip, target).norm() <= IK_TOL).then_some(q)
    }

    fn clamp(&self, q: &mut [Real]) {
        for (v, j) in q.iter_mut().zip(&self.chain.joints) {
            *v = v.clamp(j.lower, j.upper);
        }
    }

    /// Seeds spread over the joint ranges (a fixed quasi-random set), for finding branches
    /// without a nearby solution.
    pub fn seeds(&self, count: usize) -> Vec<Vec<Real>> {
        // Halton-like: per joint a different prime base, so the set is deterministic.
        const PRIMES: [u32; 12] = [2, 3, 5, 7, 11, 13, 17, 19, 23, 29, 31, 37];
        (1..=count as u32)
            .map(|k| {
                self.chain
                    .joints
                    .iter()
                    .enumerate()
                    .map(|(i, j)| {
                        let (mut f, mut r, mut n) = (1.0, 0.0, k);
                        let b = PRIMES[i % PRIMES.len()];
                        while n > 0 {
                            f /= b as Real;
                            r += f * (n % b) as Real;
                            n /= b;
                        }
                        // Stay off the limits themselves.
                        j.lower + (j.upper - j.lower) * (0.05 + 0.9 * r)
                    })
                    .collect()
            })
            .collect()
    }

    /// Any solution for `target` from several spread seeds (FORMATS.md's reachability).
    pub fn solve_any(&self, target: &Target, seeds: &[Vec<Real>]) -> Option<Vec<Real>> {
        seeds.iter().find_map(|s| self.solve(target, s, 200))
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use rand::{Rng, SeedableRng};

    fn tx90() -> Arm {
        Arm::new(Chain::tx90(), [0.0, -0.1], 0.0, 0.0, 0.15)
    }

    /// IK round trips at random reachable points: the tip within 1e-6 m, pointing down,
    /// joints within their limits, and with a yaw asked for, that yaw.
    #[test]
    fn ik_round_trips_at_random_points() {
        let arm = tx90();
        let seeds = arm.seeds(32);
        let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(7);
        let mut solved = 0;
        for _ in 0..60 {
            let r = rng.gen_range(0.35..0.85);
            let a = rng.gen_range(-3.0..3.0);
            let p = Point3r::new(r * f64::cos(a), -0.1 + r * f64::sin(a), rng.gen_range(0.02..0.12));
            let yaw = rng.gen_bool(0.5).then(|| rng.gen_range(-3.0..3.0));
            let t = Target { point: p, yaw };
            let Some(q) = arm.solve_any(&t, &seeds) else { continue };
            solved += 1;
            let tip = arm.tip(&q);
            assert!((tip.point - p).norm() < 1e-5, "tip {:?} for {p:?}", tip.point);
            assert!(tip.tilt() < 1e-4, "tilt {}", tip.tilt());
            assert!(arm.chain.within_limits(&q, 1e-12));
            if let Some(y) = yaw {
                let d = (tip.yaw() - y + std::f64::consts::PI).rem_euclid(std::f64::consts::TAU) - std::f64::consts::PI;
                assert!(d.abs() < 1e-4, "yaw {} for {y}", tip.yaw());
            }
        }
        // These points are well inside the TX90's reach: all of them solve.
        assert_eq!(solved, 60);
    }

    #[test]
    fn far_points_do_not_solve() {
        let arm = tx90();
        let t = Target { point: Point3r::new(1.5, 0.0, 0.05), yaw: None };
        assert!(arm.solve_any(&t, &arm.seeds(16)).is_none());
    }
}
