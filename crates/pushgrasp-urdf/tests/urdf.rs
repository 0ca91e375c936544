//! URDF input (FORMATS.md, "Arms"; pushgrasp-urdf): the UR5 of tests/data against poses
//! computed by hand from its DH parameters, fixed joints folded in, and every malformed
//! URDF refused with the joint or link named, never a panic (a stable fuzz of the reader).

use proptest::prelude::*;
use pushgrasp_core::arm::Chain;
use pushgrasp_core::math::{Isometry3r, Real, Vector3r};
use pushgrasp_urdf::chain_from_urdf;
use std::f64::consts::{FRAC_PI_2, PI, TAU};

fn ur5_text() -> String {
    let path = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("../../tests/data/ur5.urdf");
    std::fs::read_to_string(path).expect("tests/data/ur5.urdf")
}

fn ur5() -> Chain {
    chain_from_urdf(&ur5_text(), "tool0", "ur5.urdf").expect("the UR5 reads")
}

fn close(v: &Vector3r, want: [Real; 3], tol: Real) -> bool {
    (v - Vector3r::from(want)).norm() < tol
}

const D1: Real = 0.089159;
const A2: Real = -0.425;
const A3: Real = -0.39225;
const D4: Real = 0.10915;
const D5: Real = 0.09465;
const D6: Real = 0.0823;

#[test]
fn the_ur5_reads_as_ros_publishes_it() {
    let c = ur5();
    let names: Vec<&str> = c.joints.iter().map(|j| j.name.as_str()).collect();
    assert_eq!(
        names,
        ["shoulder_pan_joint", "shoulder_lift_joint", "elbow_joint", "wrist_1_joint", "wrist_2_joint", "wrist_3_joint"]
    );
    for j in &c.joints {
        let range = if j.name == "elbow_joint" { PI } else { TAU };
        assert!((j.lower + range).abs() < 1e-12 && (j.upper - range).abs() < 1e-12, "{j:?}");
        assert!((j.max_speed - PI).abs() < 1e-12, "{j:?}");
    }
}

/// Forward kinematics of the UR5 by hand, in base_link (which is the DH base turned by pi
/// about z, so DH's x and y change sign):
/// - all joints 0: the arm lies flat along DH -x, so the flange is at
///   (-(a2 + a3), d4 + d6, d1 - d5) with its z axis (the tool) along base_link +y;
/// - shoulder lift -pi/2: joint 2's axis is DH -y, so everything beyond the shoulder
///   (at height d1) turns by +pi/2 about DH y, taking DH (x, y, z) to (z, y, -x): the
///   flange at DH (-d5, -(d4 + d6), d1 - (a2 + a3)), the tool still along base_link +y;
/// - shoulder pan pi/2 on top of all zeros: the flat arm turned a quarter about z.
#[test]
fn ur5_forward_kinematics_by_hand() {
    let c = ur5();
    let base = Isometry3r::identity();
    let f = c.flange(&base, &[0.0; 6]);
    assert!(close(&f.translation.vector, [-(A2 + A3), D4 + D6, D1 - D5], 1e-9), "{f}");
    assert!(close(&(f.rotation * Vector3r::z()), [0.0, 1.0, 0.0], 1e-9));
    let f = c.flange(&base, &[0.0, -FRAC_PI_2, 0.0, 0.0, 0.0, 0.0]);
    assert!(close(&f.translation.vector, [D5, D4 + D6, D1 - (A2 + A3)], 1e-9), "{f}");
    assert!(close(&(f.rotation * Vector3r::z()), [0.0, 1.0, 0.0], 1e-9));
    let f = c.flange(&base, &[FRAC_PI_2, 0.0, 0.0, 0.0, 0.0, 0.0]);
    assert!(close(&f.translation.vector, [-(D4 + D6), -(A2 + A3), D1 - D5], 1e-9), "{f}");
    // Wrist 3 turns the flange about its own z axis: the position stays.
    let f0 = c.flange(&base, &[0.3, -1.0, 1.2, -0.4, 0.8, 0.0]);
    let f1 = c.flange(&base, &[0.3, -1.0, 1.2, -0.4, 0.8, 2.0]);
    assert!((f0.translation.vector - f1.translation.vector).norm() < 1e-12);
    assert!(((f0.rotation * Vector3r::z()) - (f1.rotation * Vector3r::z())).norm() < 1e-12);
}

/// The UR10 of tests/data (ur10.urdf, the UR5's file with the UR10's numbers): its joints,
/// and its forward kinematics against the textbook DH product of Universal Robots' published
/// UR10 parameters, T = prod_i Rz(theta_i) Tz(d_i) Tx(a_i) Rx(alpha_i), seen from base_link
/// (the DH base turned by pi about z), at all zeros, at hand-computed poses and at random
/// ones. A wrong length, sign or axis in the file moves the flange by centimetres.
#[test]
fn the_ur10_matches_its_published_dh_parameters() {
    let path = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("../../tests/data/ur10.urdf");
    let text = std::fs::read_to_string(path).expect("tests/data/ur10.urdf");
    let c = chain_from_urdf(&text, "tool0", "ur10.urdf").expect("the UR10 reads");
    assert_eq!(c.dof(), 6);
    for (k, j) in c.joints.iter().enumerate() {
        let range = if j.name == "elbow_joint" { PI } else { TAU };
        assert!((j.lower + range).abs() < 1e-12 && (j.upper - range).abs() < 1e-12, "{j:?}");
        let speed = if k < 2 { 2.0 * PI / 3.0 } else { PI };
        assert!((j.max_speed - speed).abs() < 1e-12, "{j:?}");
    }
    // (d, a, alpha) per DH link.
    const DH: [[Real; 3]; 6] = [
        [0.1273, 0.0, FRAC_PI_2],
        [0.0, -0.612, 0.0],
        [0.0, -0.5723, 0.0],
        [0.163941, 0.0, FRAC_PI_2],
        [0.1157, 0.0, -FRAC_PI_2],
        [0.0922, 0.0, 0.0],
    ];
    let dh = |q: &[Real]| {
        let mut t = Isometry3r::rotation(Vector3r::z() * PI);
        for (row, &theta) in DH.iter().zip(q) {
            let [d, a, alpha] = *row;
            t = t
                * Isometry3r::rotation(Vector3r::z() * theta)
                * Isometry3r::translation(0.0, 0.0, d)
                * Isometry3r::translation(a, 0.0, 0.0)
                * Isometry3r::rotation(Vector3r::x() * alpha);
        }
        t
    };
    let base = Isometry3r::identity();
    // By hand, all zeros: the arm flat along DH -x, so the flange at DH
    // (a2 + a3, -(d4 + d6), d1 - d5) = (-1.1843, -0.256141, 0.0116), base_link
    // (1.1843, 0.256141, 0.0116), the tool along base_link +y.
    let f = c.flange(&base, &[0.0; 6]);
    assert!(close(&f.translation.vector, [1.1843, 0.256141, 0.0116], 1e-9), "{f}");
    assert!(close(&(f.rotation * Vector3r::z()), [0.0, 1.0, 0.0], 1e-9));
    // By hand, shoulder lift -pi/2: the arm straight up from the shoulder (height d1), so
    // the flange at base_link (d5, d4 + d6, d1 - (a2 + a3)) = (0.1157, 0.256141, 1.3116).
    let f = c.flange(&base, &[0.0, -FRAC_PI_2, 0.0, 0.0, 0.0, 0.0]);
    assert!(close(&f.translation.vector, [0.1157, 0.256141, 1.3116], 1e-9), "{f}");
    // By hand, the elbow at -pi/2 after it: the forearm points back along base_link -x
    // from the elbow at height d1 - a2 = 0.7393: x = d5 - ... , checked through the product.
    let poses: [[Real; 6]; 4] = [
        [0.0; 6],
        [0.0, -FRAC_PI_2, 0.0, 0.0, 0.0, 0.0],
        [FRAC_PI_2, -FRAC_PI_2, FRAC_PI_2, -FRAC_PI_2, -FRAC_PI_2, 0.0],
        [0.3, -1.0, 1.2, -0.4, 0.8, 2.0],
    ];
    for q in poses {
        let (a, b) = (c.flange(&base, &q), dh(&q));
        assert!((a.translation.vector - b.translation.vector).norm() < 1e-12, "{q:?}: {a} against DH {b}");
        assert!(a.rotation.angle_to(&b.rotation) < 1e-9, "{q:?}");
    }
    proptest!(ProptestConfig::with_cases(64), |(q in prop::collection::vec(-3.0..3.0f64, 6))| {
        let (a, b) = (c.flange(&base, &q), dh(&q));
        prop_assert!((a.translation.vector - b.translation.vector).norm() < 1e-12);
        prop_assert!(a.rotation.angle_to(&b.rotation) < 1e-9);
    });
}

/// The TX90 of FORMATS.md's table as a URDF, with two fixed joints before every revolute
/// one (each holding half of its translation, the first turned a quarter about z and the
/// second turned back), reads to a chain whose forward kinematics is the built-in one's.
#[test]
fn fixed_joints_fold_into_the_next_origin() {
    let rows = [
        ([0.0, 0.0, 0.478], "0 0 1", -180.0, 180.0, 400.0),
        ([0.050, 0.0, 0.0], "0 1 0", -130.0, 147.5, 400.0),
        ([0.0, 0.050, 0.425], "0 1 0", -145.0, 145.0, 430.0),
        ([0.0, 0.0, 0.0], "0 0 1", -270.0, 270.0, 540.0),
        ([0.0, 0.0, 0.425], "0 1 0", -115.0, 140.0, 475.0),
        ([0.0, 0.0, 0.100], "0 0 1", -270.0, 270.0, 760.0),
    ];
    let mut s = String::from("<robot name=\"tx90\">\n<link name=\"l0\"/>\n");
    for (k, (t, axis, lo, hi, v)) in rows.iter().enumerate() {
        let (a, b) = (format!("l{k}"), format!("m{k}"));
        let c = format!("l{}", k + 1);
        s += &format!("<link name=\"{b}\"/><link name=\"{b}x\"/><link name=\"{c}\"/>\n");
        s += &format!(
            "<joint name=\"fix{k}\" type=\"fixed\"><parent link=\"{a}\"/><child link=\"{b}\"/>\
             <origin xyz=\"{} {} {}\" rpy=\"0 0 1.5707963267948966\"/></joint>\n",
            t[0] / 2.0,
            t[1] / 2.0,
            t[2] / 2.0
        );
        // The other half, in the frame turned by +90 degrees: (x, y) there is (y, -x).
        s += &format!(
            "<joint name=\"fixback{k}\" type=\"fixed\"><parent link=\"{b}\"/><child link=\"{b}x\"/>\
             <origin xyz=\"{} {} {}\" rpy=\"0 0 -1.5707963267948966\"/></joint>\n",
            t[1] / 2.0,
            -t[0] / 2.0,
            t[2] / 2.0
        );
        s += &format!(
            "<joint name=\"joint_{}\" type=\"revolute\"><parent link=\"{b}x\"/><child link=\"{c}\"/>\
             <axis xyz=\"{axis}\"/><limit lower=\"{}\" upper=\"{}\" velocity=\"{}\" effort=\"1\"/></joint>\n",
            k + 1,
            lo * PI / 180.0,
            hi * PI / 180.0,
            v * PI / 180.0
        );
    }
    s += "<link name=\"tool\"/><joint name=\"to_tool\" type=\"fixed\"><parent link=\"l6\"/><child link=\"tool\"/></joint></robot>";
    let c = chain_from_urdf(&s, "tool", "tx90.urdf").unwrap_or_else(|e| panic!("{e}\n{s}"));
    let tx90 = Chain::tx90();
    assert_eq!(c.dof(), 6);
    let base = Isometry3r::identity();
    proptest!(ProptestConfig::with_cases(64), |(q in prop::collection::vec(-3.0..3.0f64, 6))| {
        let (a, b) = (c.flange(&base, &q), tx90.flange(&base, &q));
        prop_assert!((a.translation.vector - b.translation.vector).norm() < 1e-12);
        prop_assert!(a.rotation.angle_to(&b.rotation) < 1e-9);
    });
    for (j, t) in c.joints.iter().zip(&tx90.joints) {
        assert_eq!(j.name, t.name);
        assert!((j.lower - t.lower).abs() < 1e-12 && (j.upper - t.upper).abs() < 1e-12);
        assert!((j.max_speed - t.max_speed).abs() < 1e-12);
    }
}

/// A two-joint arm with the joint `second` written by the caller.
fn two_joints(second: &str) -> String {
    format!(
        "<robot name=\"r\"><link name=\"a\"/><link name=\"b\"/><link name=\"c\"/>\
         <joint name=\"j1\" type=\"revolute\"><parent link=\"a\"/><child link=\"b\"/>\
         <origin xyz=\"0 0 0.3\"/><axis xyz=\"0 0 1\"/><limit lower=\"-3\" upper=\"3\" velocity=\"2\" effort=\"1\"/></joint>\
         {second}</robot>"
    )
}

fn second(ty: &str, extra: &str) -> String {
    two_joints(&format!(
        "<joint name=\"j2\" type=\"{ty}\"><parent link=\"b\"/><child link=\"c\"/>\
         <origin xyz=\"0.4 0 0\"/><axis xyz=\"0 1 0\"/>{extra}</joint>"
    ))
}

#[test]
fn a_continuous_joint_turns_one_turn_unless_limited() {
    let c = chain_from_urdf(&second("continuous", "<limit velocity=\"1.5\" effort=\"1\"/>"), "c", "r.urdf").unwrap();
    assert_eq!((c.joints[1].lower, c.joints[1].upper, c.joints[1].max_speed), (-PI, PI, 1.5));
    let c = chain_from_urdf(&second("continuous", "<limit lower=\"-1\" upper=\"2\" velocity=\"1.5\"/>"), "c", "r.urdf")
        .unwrap();
    assert_eq!((c.joints[1].lower, c.joints[1].upper), (-1.0, 2.0));
    // No speed: the plan's timing would have nothing to go by.
    let e = chain_from_urdf(&second("continuous", ""), "c", "r.urdf").unwrap_err().to_string();
    assert!(e.contains("\"j2\"") && e.contains("velocity"), "{e}");
}

/// (URDF text, tip, words every message must contain). Each names the file and the
/// offending joint or link under the URDF field.
fn bad_cases() -> Vec<(String, &'static str, Vec<&'static str>)> {
    let limit = "<limit lower=\"-1\" upper=\"1\" velocity=\"1\" effort=\"1\"/>";
    let revolute = second("revolute", limit);
    let with = |joint: &str| revolute.replace("</robot>", &format!("{joint}</robot>"));
    let j2 = |body: &str| {
        two_joints(&format!(
            "<joint name=\"j2\" type=\"revolute\"><parent link=\"b\"/><child link=\"c\"/>{body}</joint>"
        ))
    };
    vec![
        (second("prismatic", limit), "c", vec!["\"j2\"", "prismatic", "not revolute"]),
        (second("floating", ""), "c", vec!["\"j2\"", "floating"]),
        (second("planar", ""), "c", vec!["\"j2\"", "planar"]),
        (second("revolute", ""), "c", vec!["\"j2\"", "no <limit>"]),
        (second("revolute", "<limit lower=\"1\" upper=\"-1\" velocity=\"1\"/>"), "c", vec!["j2", "not an interval"]),
        (second("revolute", "<limit lower=\"-1\" upper=\"1\" velocity=\"0\"/>"), "c", vec!["\"j2\"", "velocity"]),
        (second("revolute", "<limit lower=\"-1\" upper=\"1\" velocity=\"-2\"/>"), "c", vec!["\"j2\"", "velocity"]),
        (second("revolute", "<limit lower=\"-1\" upper=\"1\" velocity=\"nan\"/>"), "c", vec!["\"j2\"", "velocity"]),
        (second("revolute", "<limit lower=\"-inf\" upper=\"1\" velocity=\"1\"/>"), "c", vec!["j2", "not an interval"]),
        (j2(&format!("<axis xyz=\"0 0 0\"/>{limit}")), "c", vec!["\"j2\"", "axis"]),
        (j2(&format!("<origin xyz=\"nan 0 0\"/><axis xyz=\"0 0 1\"/>{limit}")), "c", vec!["j2", "not finite"]),
        (j2(&format!("<origin xyz=\"1e9 0 0\"/><axis xyz=\"0 0 1\"/>{limit}")), "c", vec!["j2", "absurdly far"]),
        (j2(&format!("<axis xyz=\"0 0 1\"/><mimic joint=\"j1\"/>{limit}")), "c", vec!["\"j2\"", "mimics"]),
        // What follows the last revolute joint (the flange) must be finite and near too.
        (
            two_joints(
                "<link name=\"d\"/><joint name=\"f\" type=\"fixed\"><parent link=\"b\"/><child link=\"d\"/>\
                 <origin rpy=\"nan 0 0\"/></joint>",
            ),
            "d",
            vec!["flange", "not finite"],
        ),
        (
            two_joints(
                "<link name=\"d\"/><joint name=\"f\" type=\"fixed\"><parent link=\"b\"/><child link=\"d\"/>\
                 <origin xyz=\"1e200 0 0\"/></joint>",
            ),
            "d",
            vec!["flange", "absurdly far"],
        ),
        (revolute.clone(), "nowhere", vec!["no link \"nowhere\"", "tip"]),
        (revolute.clone(), "a", vec!["\"a\"", "root", "no chain"]),
        // Only fixed joints up to the tip.
        (
            two_joints("<joint name=\"j2\" type=\"fixed\"><parent link=\"b\"/><child link=\"c\"/></joint>")
                .replace("type=\"revolute\"", "type=\"fixed\""),
            "c",
            vec!["no revolute joint"],
        ),
        (revolute.replace("<link name=\"c\"/>", "<link name=\"c\"/><link name=\"b\"/>"), "c", vec![
            "link \"b\"",
            "defined twice",
        ]),
        (with("<joint name=\"j2\" type=\"fixed\"><parent link=\"a\"/><child link=\"a\"/></joint>"), "c", vec![
            "joint \"j2\"",
            "defined twice",
        ]),
        (with("<joint name=\"j3\" type=\"fixed\"><parent link=\"a\"/><child link=\"c\"/></joint>"), "c", vec![
            "link \"c\"",
            "child of two joints",
            "\"j2\"",
            "\"j3\"",
        ]),
        (revolute.replace("<parent link=\"b\"/>", "<parent link=\"ghost\"/>"), "c", vec![
            "\"j2\"",
            "parent link \"ghost\"",
            "not defined",
        ]),
        // A cycle: a -> b -> c -> a.
        (with("<joint name=\"back\" type=\"fixed\"><parent link=\"c\"/><child link=\"a\"/></joint>"), "c", vec![
            "loop",
        ]),
        ("<robot name=\"r\"><link name=\"a\">".into(), "a", vec!["not valid URDF"]),
        ("this is not XML at all".into(), "a", vec!["not valid URDF"]),
        ("".into(), "a", vec!["not valid URDF"]),
        ("<robot name=\"r\"><link name=\"a\"/><link name=\"b\"/><joint name=\"j\" type=\"sideways\"><parent link=\"a\"/><child link=\"b\"/></joint></robot>".into(), "b", vec!["not valid URDF"]),
    ]
}

#[test]
fn every_bad_urdf_is_named() {
    for (text, tip, words) in bad_cases() {
        let e = match chain_from_urdf(&text, tip, "arm.urdf") {
            Ok(c) => panic!("accepted ({} joints): {text}", c.dof()),
            Err(e) => e.to_string(),
        };
        assert!(e.starts_with("arm.urdf: "), "{e}");
        for w in words {
            assert!(e.to_lowercase().contains(&w.to_lowercase()), "{w:?} not in {e:?} for {text}");
        }
    }
}

// ---- stable fuzz: whatever the text, chain_from_urdf returns (a panic fails the test) ----

const PIECES: &[&str] = &[
    "<", ">", "/>", "\"", " ", "=", "joint", "link", "revolute", "fixed", "nan", "-", "1e308", "0", "tool0", "&",
    "\u{fffd}",
];

fn mutate(text: &str, edits: &[(usize, u8, u8)]) -> String {
    let mut s: Vec<char> = text.chars().collect();
    for &(pos, op, piece) in edits {
        if s.is_empty() {
            break;
        }
        let pos = pos % s.len();
        let piece: Vec<char> = PIECES[piece as usize % PIECES.len()].chars().collect();
        match op % 4 {
            0 => {
                let end = (pos + piece.len()).min(s.len());
                drop(s.splice(pos..end, piece));
            }
            1 => drop(s.splice(pos..pos, piece)),
            2 => drop(s.remove(pos)),
            _ => s.truncate(pos),
        }
    }
    s.into_iter().collect()
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(300))]

    /// Mutations of the UR5 (a few edits: most still parse and reach the chain checks).
    #[test]
    fn mutated_urdfs_never_panic(edits in prop::collection::vec((any::<usize>(), any::<u8>(), any::<u8>()), 1..6),
                                 tip in prop::sample::select(vec!["tool0", "wrist_3_link", "base_link", "flange", "x"])) {
        let text = mutate(&ur5_text(), &edits);
        match chain_from_urdf(&text, tip, "ur5.urdf") {
            // What is accepted is a chain Chain::new accepts.
            Ok(c) => prop_assert!(Chain::new(c.joints.clone(), c.flange).is_ok()),
            Err(e) => prop_assert!(e.to_string().starts_with("ur5.urdf: "), "{}", e),
        }
    }

    /// One number (or number list) swapped for an odd one: huge, tiny, non-finite, malformed.
    #[test]
    fn odd_numbers_never_panic(k in 0usize..60, v in prop::sample::select(vec![
        "nan", "inf", "-inf", "1e308", "-1e308", "0", "-0", "1e-320", "3.2e", "", "1 2", "1 2 3 4",
    ])) {
        let mut n = 0;
        let mut out = String::new();
        for (i, part) in ur5_text().split('"').enumerate() {
            if i > 0 {
                out.push('"');
            }
            if i % 2 == 1 && part.split(' ').all(|w| w.parse::<f64>().is_ok()) {
                n += 1;
                if n == k {
                    out.push_str(v);
                    continue;
                }
            }
            out.push_str(part);
        }
        match chain_from_urdf(&out, "tool0", "ur5.urdf") {
            // What is accepted is a chain Chain::new accepts.
            Ok(c) => prop_assert!(Chain::new(c.joints.clone(), c.flange).is_ok()),
            // What is refused names the file (pushgrasp-json puts the scene's field before it).
            Err(e) => prop_assert!(e.to_string().starts_with("ur5.urdf: "), "{}", e),
        }
    }
}
