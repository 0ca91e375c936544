//! `pushgrasp export mjcf`: the scene as a MuJoCo model (MJCF XML). The table; each object
//! a free body, a box or a convex mesh prism of its height, its frame's origin on its bottom
//! face at its reference point; for an arm scene the arm from its chain (a body per joint,
//! hinge within the limits, a capsule to the next joint) with a joint-position actuator per
//! joint (the paper's PID-controlled arm), the tool on the flange (shaft, the bar along the
//! flange's x axis with its lower edge at the tip, the suction site at the tip) and one
//! inactive weld per object, the suction, that a driver turns on at a pick and off at a
//! place; an annulus scene gets the same tool on a mocap body.

use pushgrasp_core::arm::links::LINK_RADII;
use pushgrasp_core::math::{Isometry3r, Real, Vector3r};
use pushgrasp_core::State;
use std::fmt::Write;

/// Colours of categories and regions (as the pictures' first ones).
const PALETTE: [[f32; 3]; 6] = [
    [0.12, 0.47, 0.71],
    [0.84, 0.15, 0.16],
    [0.17, 0.63, 0.17],
    [0.58, 0.4, 0.74],
    [1.0, 0.5, 0.05],
    [0.55, 0.34, 0.29],
];
/// The bar's height and the shaft's radius (as the 3D world's).
const BAR_HEIGHT: Real = 0.03;
const SHAFT_RADIUS: Real = 0.01;
/// Position gains (N m / rad) and joint damping: stiff enough to follow a plan's joint
/// path within a few mrad under gravity compensation.
const KP: Real = 3000.0;
const DAMPING: Real = 120.0;

fn v3(v: &Vector3r) -> String {
    format!("{} {} {}", v.x, v.y, v.z)
}

/// `pos` and `quat` attributes of a frame (MuJoCo's quaternions are w x y z).
fn frame(f: &Isometry3r) -> String {
    let q = f.rotation.quaternion();
    format!(r#"pos="{}" quat="{} {} {} {}""#, v3(&f.translation.vector), q.w, q.i, q.j, q.k)
}

/// The MJCF document for `scene` in its current state.
pub fn mjcf(scene: &State) -> String {
    let friction = scene.friction();
    let mut assets = String::new();
    let mut objects = String::new();
    // The regions as flat, colourless-to-physics marks on the table (no contacts).
    let mut regions = String::new();
    for (j, r) in scene.regions().iter().enumerate() {
        let mut pts = String::new();
        for z in [0.0, 0.0005] {
            for v in r.polygon.vertices() {
                write!(pts, "{} {} {z} ", v.x, v.y).unwrap();
            }
        }
        writeln!(assets, r#"    <mesh name="region{j}" vertex="{}"/>"#, pts.trim_end()).unwrap();
        let [cr, cg, cb] = PALETTE[j % PALETTE.len()];
        writeln!(
            regions,
            r#"    <geom name="region_{}" type="mesh" mesh="region{j}" contype="0" conaffinity="0" rgba="{cr} {cg} {cb} 0.35"/>"#,
            xml(&r.id)
        )
        .unwrap();
    }
    for (i, o) in scene.objects().iter().enumerate() {
        let p = scene.pose(i);
        let h = scene.height(i);
        let poly = &scene.shapes()[o.shape];
        let verts: Vec<[Real; 2]> = poly.vertices().iter().map(|v| [v.x, v.y]).collect();
        let [cr, cg, cb] = PALETTE[o.category % PALETTE.len()];
        let rgba = format!(r#"rgba="{cr} {cg} {cb} 1""#);
        let geom = if let Some([w, d]) = as_box(&verts) {
            format!(r#"<geom type="box" size="{} {} {}" pos="0 0 {}" {rgba}/>"#, w / 2.0, d / 2.0, h / 2.0, h / 2.0)
        } else {
            let mut pts = String::new();
            for z in [0.0, h] {
                for v in &verts {
                    write!(pts, "{} {} {z} ", v[0], v[1]).unwrap();
                }
            }
            writeln!(assets, r#"    <mesh name="shape{i}" vertex="{}"/>"#, pts.trim_end()).unwrap();
            format!(r#"<geom type="mesh" mesh="shape{i}" {rgba}/>"#)
        };
        writeln!(
            objects,
            r#"    <body name="{}" pos="{} {} 0" euler="0 0 {}"><freejoint/>{geom}</body>"#,
            xml(&o.id),
            p.x,
            p.y,
            p.theta
        )
        .unwrap();
    }
    let pusher = scene.pusher();
    let (robot, actuators, tool_body) = match scene.reach().arm() {
        Some(arm) => arm_bodies(&arm.arm, pusher.width, pusher.thickness),
        None => {
            let home = scene.home();
            let body = format!(
                "    <body name=\"tool\" mocap=\"true\" pos=\"{} {} 0.3\" quat=\"0 1 0 0\">\n{}    </body>\n",
                home.x,
                home.y,
                tool_geoms(0.3, pusher.width, pusher.thickness, "      ")
            );
            (body, String::new(), "tool")
        }
    };
    let mut welds = String::new();
    for o in scene.objects() {
        let id = xml(&o.id);
        writeln!(welds, r#"    <weld name="suction_{id}" body1="{tool_body}" body2="{id}" active="false"/>"#).unwrap();
    }
    format!(
        r#"<mujoco model="pushgrasp">
  <!-- Written by `pushgrasp export mjcf`. Objects are free bodies named by their ids, each
       frame's origin on the object's bottom face at its reference point; the suction is one
       inactive weld per object ("suction_ID"), to be made active at a pick (with the
       relative pose at that instant) and inactive at the place. -->
  <compiler angle="radian" autolimits="true"/>
  <option timestep="0.002" integrator="implicitfast" cone="elliptic"/>
  <default>
    <geom friction="{friction} 0.005 0.0001" density="1000" condim="4"/>
    <joint armature="0.05"/>
  </default>
  <asset>
{assets}  </asset>
  <worldbody>
    <light pos="0 0 3" dir="0 0 -1" directional="true"/>
    <geom name="table" type="plane" size="5 5 0.1" rgba="0.82 0.8 0.76 1"/>
{regions}{robot}{objects}  </worldbody>
  <equality>
{welds}  </equality>
  <actuator>
{actuators}  </actuator>
</mujoco>
"#
    )
}

/// `[w, h]` when the polygon is an axis-aligned rectangle centred on its origin.
fn as_box(v: &[[Real; 2]]) -> Option<[Real; 2]> {
    if v.len() != 4 {
        return None;
    }
    let (w, h) = (v.iter().map(|p| p[0].abs()).fold(0.0, Real::max), v.iter().map(|p| p[1].abs()).fold(0.0, Real::max));
    let corner = |p: &[Real; 2]| (p[0].abs() - w).abs() < 1e-12 && (p[1].abs() - h).abs() < 1e-12;
    v.iter().all(corner).then_some([2.0 * w, 2.0 * h])
}

/// The tool at the flange: the shaft, the bar and the suction site at the tip (`len` from
/// the flange along its z axis).
fn tool_geoms(len: Real, width: Real, thickness: Real, indent: &str) -> String {
    let mut s = String::new();
    if len > BAR_HEIGHT + SHAFT_RADIUS {
        writeln!(
            s,
            r#"{indent}<geom name="shaft" type="capsule" fromto="0 0 0 0 0 {}" size="{SHAFT_RADIUS}"/>"#,
            len - BAR_HEIGHT
        )
        .unwrap();
    }
    writeln!(
        s,
        r#"{indent}<geom name="bar" type="box" size="{} {} {}" pos="0 0 {}" rgba="0.3 0.3 0.35 1"/>"#,
        width / 2.0,
        thickness / 2.0,
        BAR_HEIGHT / 2.0,
        len - BAR_HEIGHT / 2.0
    )
    .unwrap();
    writeln!(s, r#"{indent}<site name="tip" pos="0 0 {len}" size="0.005"/>"#).unwrap();
    s
}

/// The arm's nested bodies, its actuators, and the name of the body the suction holds to.
fn arm_bodies(arm: &pushgrasp_core::arm::Arm, width: Real, thickness: Real) -> (String, String, &'static str) {
    let chain = &arm.chain;
    let mut s = format!("    <body name=\"arm_base\" {}>\n", frame(&arm.base));
    let mut actuators = String::new();
    let mut indent = String::from("      ");
    for (k, j) in chain.joints.iter().enumerate() {
        let name = xml(&j.name);
        writeln!(s, "{indent}<body name=\"link{}\" {} gravcomp=\"1\">", k + 1, frame(&j.origin)).unwrap();
        let inner = format!("{indent}  ");
        writeln!(
            s,
            r#"{inner}<joint name="{name}" type="hinge" axis="{}" range="{} {}" damping="{DAMPING}"/>"#,
            v3(&j.axis),
            j.lower,
            j.upper
        )
        .unwrap();
        let next = chain.joints.get(k + 1).map_or(chain.flange.translation.vector, |n| n.origin.translation.vector);
        let r = LINK_RADII[k.min(LINK_RADII.len() - 1)];
        // A sphere at the joint (every body needs mass, and some links have no length).
        writeln!(s, r#"{inner}<geom type="sphere" size="{r}" rgba="0.9 0.55 0.1 1"/>"#).unwrap();
        if next.norm() > 1e-6 {
            writeln!(
                s,
                r#"{inner}<geom type="capsule" fromto="0 0 0 {}" size="{r}" rgba="0.9 0.55 0.1 1"/>"#,
                v3(&next)
            )
            .unwrap();
        }
        writeln!(
            actuators,
            r#"    <position name="{name}" joint="{name}" kp="{KP}" ctrlrange="{} {}" forcerange="-5000 5000"/>"#,
            j.lower, j.upper
        )
        .unwrap();
        indent = inner;
    }
    writeln!(s, "{indent}<body name=\"tool\" {} gravcomp=\"1\">", frame(&chain.flange)).unwrap();
    s += &tool_geoms(arm.tool, width, thickness, &format!("{indent}  "));
    writeln!(s, "{indent}</body>").unwrap();
    for _ in 0..=chain.joints.len() {
        indent.truncate(indent.len() - 2);
        writeln!(s, "{indent}</body>").unwrap();
    }
    (s, actuators, "tool")
}

/// Text for an XML attribute.
fn xml(s: &str) -> String {
    s.replace('&', "&amp;").replace('"', "&quot;").replace('<', "&lt;").replace('>', "&gt;")
}
