//! An arm as the contract describes it (FORMATS.md, "Arms"): the chain (the TX90's table or
//! a URDF), forward kinematics to the tool tip, and reachability by its own inverse
//! kinematics (damped least squares from seeded starts, numeric Jacobian).

use crate::values::num;
use nalgebra::{DMatrix, DVector, Isometry3, Translation3, Unit, UnitQuaternion, Vector3};
use serde_json::Value;
use std::cell::RefCell;
use std::collections::HashMap;

/// One revolute joint: origin from the previous frame, axis, limits, maximum speed.
pub struct Joint {
    pub origin: Isometry3<f64>,
    pub axis: Unit<Vector3<f64>>,
    pub lower: f64,
    pub upper: f64,
    pub max_speed: f64,
}

/// A mounted arm with its tool and acting heights.
pub struct Arm {
    pub joints: Vec<Joint>,
    flange: Isometry3<f64>,
    mount: Isometry3<f64>,
    tool: f64,
    pub grasp_z: f64,
    pub push_z: f64,
    pub transit_z: f64,
    reach_memo: RefCell<HashMap<[u64; 2], bool>>,
    last: RefCell<Option<Vec<f64>>>,
}

fn origin(xyz: [f64; 3], rpy: [f64; 3]) -> Isometry3<f64> {
    Isometry3::from_parts(
        Translation3::new(xyz[0], xyz[1], xyz[2]),
        UnitQuaternion::from_euler_angles(rpy[0], rpy[1], rpy[2]),
    )
}

/// The TX90, from the contract's table (translation, axis, limits in degrees, speed in deg/s).
fn tx90() -> (Vec<Joint>, Isometry3<f64>) {
    type Row = ([f64; 3], Vector3<f64>, f64, f64, f64);
    let rows: [Row; 6] = [
        ([0.0, 0.0, 0.478], Vector3::z(), -180.0, 180.0, 400.0),
        ([0.050, 0.0, 0.0], Vector3::y(), -130.0, 147.5, 400.0),
        ([0.0, 0.050, 0.425], Vector3::y(), -145.0, 145.0, 430.0),
        ([0.0, 0.0, 0.0], Vector3::z(), -270.0, 270.0, 540.0),
        ([0.0, 0.0, 0.425], Vector3::y(), -115.0, 140.0, 475.0),
        ([0.0, 0.0, 0.100], Vector3::z(), -270.0, 270.0, 760.0),
    ];
    let joints = rows
        .iter()
        .map(|&(xyz, axis, lo, hi, v)| Joint {
            origin: origin(xyz, [0.0; 3]),
            axis: Unit::new_normalize(axis),
            lower: lo.to_radians(),
            upper: hi.to_radians(),
            max_speed: v.to_radians(),
        })
        .collect();
    (joints, Isometry3::identity())
}

/// The chain of a URDF from its root to `tip`: fixed joints folded into what follows.
fn from_urdf(text: &str, tip: &str) -> Result<(Vec<Joint>, Isometry3<f64>), String> {
    let robot = urdf_rs::read_from_string(text).map_err(|e| format!("the URDF does not parse: {e}"))?;
    let mut path = Vec::new();
    let mut link = tip.to_string();
    while let Some(j) = robot.joints.iter().find(|j| j.child.link == link) {
        if path.len() > robot.joints.len() {
            return Err("the URDF's joints form a loop".into());
        }
        path.push(j);
        link = j.parent.link.clone();
    }
    path.reverse();
    let (mut joints, mut pending) = (Vec::new(), Isometry3::identity());
    for j in path {
        let o = origin(j.origin.xyz.0, j.origin.rpy.0);
        match j.joint_type {
            urdf_rs::JointType::Fixed => pending *= o,
            urdf_rs::JointType::Revolute | urdf_rs::JointType::Continuous => {
                let continuous = matches!(j.joint_type, urdf_rs::JointType::Continuous);
                let (lower, upper) = if continuous && j.limit.lower == 0.0 && j.limit.upper == 0.0 {
                    (-std::f64::consts::PI, std::f64::consts::PI)
                } else {
                    (j.limit.lower, j.limit.upper)
                };
                let a = j.axis.xyz.0;
                joints.push(Joint {
                    origin: pending * o,
                    axis: Unit::new_normalize(Vector3::new(a[0], a[1], a[2])),
                    lower,
                    upper,
                    max_speed: j.limit.velocity,
                });
                pending = Isometry3::identity();
            }
            _ => return Err(format!("joint {:?} is neither fixed nor revolute", j.name)),
        }
    }
    if joints.is_empty() {
        return Err(format!("no revolute joint leads to {tip:?}"));
    }
    Ok((joints, pending))
}

impl Arm {
    /// Reads `robot.reach.arm` (`base` from `robot.base`).
    pub fn read(v: &Value, base: [f64; 2], urdf: Option<&str>) -> Result<Arm, String> {
        let get = |k: &str, d: f64| v.get(k).map(|x| num(x, k)).unwrap_or(Ok(d));
        let (joints, flange) = match &v["model"] {
            Value::String(m) if m == "tx90" => tx90(),
            Value::Object(m) => {
                let tip = m.get("tip").and_then(Value::as_str).ok_or("robot.reach.arm.model.tip: not a link name")?;
                from_urdf(urdf.ok_or("the scene names a URDF that was not given")?, tip)?
            }
            _ => return Err("robot.reach.arm.model: not tx90 nor a URDF".into()),
        };
        let mount = Isometry3::from_parts(
            Translation3::new(base[0], base[1], get("mount_z", 0.0)?),
            UnitQuaternion::from_axis_angle(&Vector3::z_axis(), get("yaw", 0.0)?),
        );
        Ok(Arm {
            joints,
            flange,
            mount,
            tool: get("tool", 0.15)?,
            grasp_z: get("grasp_z", 0.05)?,
            push_z: get("push_z", 0.02)?,
            transit_z: get("transit_z", 0.12)?,
            reach_memo: RefCell::new(HashMap::new()),
            last: RefCell::new(None),
        })
    }

    /// The tool tip in the table's frame and the tool's axis (the flange's z).
    pub fn tip(&self, q: &[f64]) -> (Vector3<f64>, Vector3<f64>) {
        let mut t = self.mount;
        for (j, &a) in self.joints.iter().zip(q) {
            t = t * j.origin * UnitQuaternion::from_axis_angle(&j.axis, a);
        }
        t *= self.flange;
        let z = t.rotation * Vector3::z();
        (t.translation.vector + self.tool * z, z)
    }

    /// Whether some joint vector within the limits puts the tip at `(p, grasp_z)`, the tool
    /// pointing down (within 1e-4 m and 1e-3 rad).
    pub fn reachable(&self, p: [f64; 2]) -> bool {
        let key = [p[0].to_bits(), p[1].to_bits()];
        if let Some(&r) = self.reach_memo.borrow().get(&key) {
            return r;
        }
        let r = self.solve(Vector3::new(p[0], p[1], self.grasp_z));
        self.reach_memo.borrow_mut().insert(key, r);
        r
    }

    fn residual(&self, q: &[f64], target: &Vector3<f64>) -> DVector<f64> {
        let (p, z) = self.tip(q);
        let (e, w) = (p - target, z + Vector3::z());
        DVector::from_vec(vec![e.x, e.y, e.z, 0.3 * w.x, 0.3 * w.y, 0.3 * w.z])
    }

    fn solve(&self, target: Vector3<f64>) -> bool {
        let n = self.joints.len();
        let mut seed = 0x9e37_79b9_7f4a_7c15u64;
        let mut uniform = move || {
            // splitmix64: a fixed, seeded sequence of starts.
            seed = seed.wrapping_add(0x9e37_79b9_7f4a_7c15);
            let mut z = seed;
            z = (z ^ (z >> 30)).wrapping_mul(0xbf58_476d_1ce4_e5b9);
            z = (z ^ (z >> 27)).wrapping_mul(0x94d0_49bb_1331_11eb);
            ((z ^ (z >> 31)) >> 11) as f64 / (1u64 << 53) as f64
        };
        let mut starts: Vec<Vec<f64>> = self.last.borrow().iter().cloned().collect();
        starts.push(self.joints.iter().map(|j| (j.lower + j.upper) / 2.0).collect());
        for _ in 0..40 {
            starts.push(self.joints.iter().map(|j| j.lower + uniform() * (j.upper - j.lower)).collect());
        }
        for mut q in starts {
            for _ in 0..150 {
                let r = self.residual(&q, &target);
                let (pos, ang) = (r.rows(0, 3).norm(), r.rows(3, 3).norm() / 0.3);
                if pos < 1e-5 && ang < 1e-3 {
                    *self.last.borrow_mut() = Some(q);
                    return true;
                }
                let h = 1e-7;
                let mut jac = DMatrix::zeros(6, n);
                for k in 0..n {
                    let mut qk = q.clone();
                    qk[k] += h;
                    jac.set_column(k, &((self.residual(&qk, &target) - &r) / h));
                }
                let lambda = 1e-3;
                let jjt = &jac * jac.transpose() + DMatrix::identity(6, 6) * lambda;
                let Some(step) = jjt.lu().solve(&r) else { break };
                let dq = jac.transpose() * step;
                for k in 0..n {
                    q[k] = (q[k] - dq[k].clamp(-0.5, 0.5)).clamp(self.joints[k].lower, self.joints[k].upper);
                }
            }
        }
        false
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use serde_json::json;

    #[test]
    fn tx90_upright_by_hand() {
        let arm = Arm::read(&json!({"model": "tx90", "tool": 0.0}), [0.0, 0.0], None).unwrap();
        // Upright: the joints' translations add up (the contract's table).
        let (p, z) = arm.tip(&[0.0; 6]);
        assert!((p - Vector3::new(0.05, 0.05, 0.478 + 0.425 + 0.425 + 0.1)).norm() < 1e-12);
        assert!((z - Vector3::z()).norm() < 1e-12);
        // Joint 2 at 90 degrees lays the arm forward along +x from the shoulder.
        let (p, _) = arm.tip(&[0.0, std::f64::consts::FRAC_PI_2, 0.0, 0.0, 0.0, 0.0]);
        assert!((p - Vector3::new(0.05 + 0.425 + 0.425 + 0.1, 0.05, 0.478)).norm() < 1e-12);
    }

    #[test]
    fn tx90_reach_near_and_far() {
        let arm = Arm::read(&json!({"model": "tx90"}), [0.0, -0.1], None).unwrap();
        assert!(arm.reachable([0.0, 0.45]));
        assert!(!arm.reachable([0.0, 1.5]));
    }
}
