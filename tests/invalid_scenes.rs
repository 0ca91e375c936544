//! Every invalid scene makes `plan` exit 2 with nothing on stdout and a message on stderr
//! that names the file, the field and the problem, and never panics (FORMATS.md "Exit codes").
//!
//! `tests/data/invalid/` holds copies of the shared invalid scenes and one file per rule of
//! `State::new` and of the JSON reader (the table below); `tests/data/invalid/urdf/` the
//! broken URDFs the arm scenes name.

use std::path::{Path, PathBuf};
use std::process::{Command, Output};

fn data(dir: &str) -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/data").join(dir)
}

fn plan(scene: &Path) -> Output {
    Command::new(env!("CARGO_BIN_EXE_pushgrasp")).arg("plan").arg(scene).output().expect("run pushgrasp")
}

fn invalid_files() -> Vec<PathBuf> {
    // Scenes only: tests/data/invalid/urdf/ holds the broken URDFs some of them name.
    let mut files: Vec<PathBuf> = std::fs::read_dir(data("invalid"))
        .expect("tests/data/invalid")
        .map(|e| e.expect("entry").path())
        .filter(|p| p.extension().is_some_and(|x| x == "json"))
        .collect();
    files.sort();
    files
}

/// Checks the common rules and returns stderr.
fn rejected(file: &Path) -> String {
    let out = plan(file);
    let stderr = String::from_utf8_lossy(&out.stderr).into_owned();
    let name = file.file_name().unwrap().to_string_lossy();
    assert_eq!(out.status.code(), Some(2), "{name}: exit code; stderr: {stderr}");
    assert!(out.stdout.is_empty(), "{name}: stdout not empty: {}", String::from_utf8_lossy(&out.stdout));
    assert!(!stderr.trim().is_empty(), "{name}: no message");
    assert!(!stderr.contains("panicked"), "{name}: panicked: {stderr}");
    assert!(stderr.starts_with(&format!("pushgrasp: {}: ", file.display())), "{name}: file not named: {stderr}");
    assert_eq!(stderr.lines().count(), 1, "{name}: one line: {stderr}");
    stderr
}

#[test]
fn every_invalid_scene_exits_2_and_names_the_file() {
    let files = invalid_files();
    assert!(files.len() >= 50, "only {} invalid files", files.len());
    for file in &files {
        rejected(file);
    }
}

/// (file, field path, a word of the problem). The field is `""` for errors about the file as a whole.
const EXPECTED: &[(&str, &str, &str)] = &[
    // State::new's rules
    ("missing_pusher.json", "pusher", "missing"),
    ("missing_object_pose.json", "objects[1].pose", "missing"),
    ("mistyped_pose_string.json", "objects[2].pose[0]", "expected a number"),
    ("collinear_polygon.json", "objects[2].shape.polygon", "collinear"),
    ("nonconvex_object.json", "objects[3].shape.polygon", "not convex"),
    ("pentagram_region.json", "regions[1].polygon", "self-intersecting"),
    ("absurd_coordinate.json", "objects[0].pose[0]", "absurd"),
    ("absurd_home.json", "robot.home[0]", "absurd"),
    ("zero_width_box.json", "objects[1].shape.box[0]", "positive"),
    ("negative_capacity.json", "regions[0].capacity[1]", "negative"),
    ("fractional_capacity.json", "regions[1].capacity[0]", "expected an integer"),
    ("inverted_annulus.json", "robot.reach.annulus", "inverted"),
    ("zero_pusher_width.json", "pusher.width", "positive"),
    ("overlap_1cm.json", "objects[4].pose", "overlap by 10.0 mm"),
    ("out_of_reach.json", "objects[3].pose", "out of reach"),
    ("capacity_too_short.json", "regions[1].capacity", "needs one per category"),
    ("duplicate_region_id.json", "regions[1].id", "duplicate"),
    ("category_minus_one.json", "objects[2].category", "out of range"),
    ("empty_regions.json", "regions", "no target region"),
    ("infeasible_capacity.json", "regions[].capacity", "category 0 has 3 objects"),
    // Issue 14: was "category 1 has 2 objects but the reachable regions hold at most 0 of it".
    ("region_out_of_reach.json", "regions[1]", "region far (regions[1]) is wholly out of reach"),
    ("zero_categories.json", "categories", "between 1"),
    ("empty_object_id.json", "objects[0].id", "empty"),
    ("negative_friction.json", "friction", "negative"),
    // The reader's rules
    ("whitespace_only.json", "", "the file is empty"),
    ("string_category.json", "objects[1].category", "expected an integer"),
    ("box_and_polygon.json", "objects[0].shape", "both"),
    ("unknown_shape.json", "objects[0].shape", "exactly one of"),
    ("pose_two_numbers.json", "objects[4].pose", "needs 3 numbers"),
    ("vertex_three_coordinates.json", "regions[0].polygon[2]", "needs 2 numbers"),
    ("missing_annulus.json", "robot.reach.annulus", "missing"),
    ("missing_format.json", "format", "missing"),
    ("plan_not_scene.json", "format", "found \"pushgrasp-plan/1\""),
    ("pusher_as_array.json", "pusher", "expected an object"),
    ("top_level_array.json", "(top level)", "expected a JSON object"),
    ("trailing_garbage.json", "", "not valid JSON at line 18 column 1: trailing characters"),
    ("truncated.json", "", "not valid JSON at line"),
    ("number_out_of_range.json", "objects[0].pose[0]", "out of range"),
    ("infinity_pose.json", "objects[0].pose[0]", "Infinity is not a number in JSON"),
    ("not_utf8.json", "", "not UTF-8"),
    ("deep_nesting.json", "objects[0].pose[0]", "expected a number"),
    // The shared ones
    ("nan_pose.json", "objects[3].pose[0]", "NaN is not a number in JSON"),
    ("empty_file.json", "", "the file is empty"),
    ("wrong_format.json", "format", "expected \"pushgrasp-scene/1\""),
    ("two_vertex_polygon.json", "objects[5].shape.polygon", "needs at least 3"),
    ("overlapping_regions.json", "regions[1].polygon", "overlap"),
    ("touching_regions.json", "regions[1].polygon", "regions r0 and r1 overlap or touch"),
    ("regions_1nm_apart.json", "regions[1].polygon", "must be more than 2e-9 m apart"),
    ("regions_2nm_apart.json", "regions[1].polygon", "must be more than 2e-9 m apart"),
    // Arms (issue 11's bad input): arm_tx90_n20.json with one thing broken.
    ("arm_unknown_model.json", "robot.reach.arm.model", "unknown arm model \"tx91\""),
    ("arm_negative_tool.json", "robot.reach.arm.tool", "must be a positive length"),
    ("arm_zero_tool.json", "robot.reach.arm.tool", "0 must be a positive length"),
    ("arm_grasp_on_table.json", "robot.reach.arm.grasp_z", "above the table"),
    ("arm_push_above_grasp.json", "robot.reach.arm.push_z", "0.06 must be below grasp_z (0.05)"),
    ("arm_push_at_grasp.json", "robot.reach.arm.push_z", "0.05 must be below grasp_z (0.05)"),
    ("arm_transit_below_grasp.json", "robot.reach.arm.transit_z", "0.04 must be above grasp_z"),
    ("arm_urdf_missing.json", "robot.reach.arm.model.urdf", "urdf/no_such_arm.urdf: cannot read"),
    ("arm_urdf_missing_tip_field.json", "robot.reach.arm.model.tip", "missing"),
    ("arm_urdf_malformed.json", "robot.reach.arm.model.urdf", "urdf/malformed.urdf: is not valid URDF"),
    ("arm_urdf_no_tip.json", "robot.reach.arm.model.urdf", "../ur5.urdf: has no link \"gripper\""),
    ("arm_urdf_tip_is_root.json", "robot.reach.arm.model.urdf", "link \"base_link\" (the tip) is a root"),
    ("arm_urdf_prismatic.json", "robot.reach.arm.model.urdf", "joint \"elbow_joint\" is prismatic, not revolute"),
    ("arm_urdf_loop.json", "robot.reach.arm.model.urdf", "loop through link \"tool0\""),
    ("arm_urdf_no_limit.json", "robot.reach.arm.model.urdf", "joint \"wrist_2_joint\" (revolute) has no <limit>"),
    ("arm_object_out_of_reach.json", "objects[7].pose", "object o7 at (1.2, 0.3) is out of reach"),
    ("arm_object_under_the_shoulder.json", "objects[7].pose", "no IK solution of the arm"),
    ("arm_region_out_of_reach.json", "regions[1]", "region far (regions[1]) is wholly out of reach"),
    ("arm_home_out_of_reach.json", "robot.home", "the arm cannot put its tool tip at home (1.5, 0.3)"),
    // Heights (issue 21): the shared one, and arm_tx90_n20.json or small_valid.json with one
    // object's height broken.
    ("height_below_push.json", "objects[3].height", "0.01 must be above robot.reach.arm.push_z (0.02)"),
    ("arm_height_at_push.json", "objects[5].height", "0.02 must be above robot.reach.arm.push_z (0.02)"),
    ("arm_height_at_transit.json", "objects[2].height", "0.12 must be below robot.reach.arm.transit_z (0.12)"),
    ("arm_height_above_transit.json", "objects[7].height", "0.3 must be below robot.reach.arm.transit_z"),
    ("height_zero.json", "objects[1].height", "0 must be positive"),
    ("height_negative.json", "objects[2].height", "-0.05 must be positive"),
    ("height_nan.json", "objects[3].height", "NaN is not a number in JSON"),
    ("height_string.json", "objects[0].height", "expected a number"),
];

#[test]
fn each_rule_names_its_field_and_problem() {
    for &(name, field, word) in EXPECTED {
        let file = data("invalid").join(name);
        let stderr = rejected(&file);
        let message = stderr.trim_end().strip_prefix(&format!("pushgrasp: {}: ", file.display())).unwrap();
        if !field.is_empty() {
            assert!(message.starts_with(&format!("{field}: ")), "{name}: field {field:?} not first in {message:?}");
        }
        assert!(message.contains(word), "{name}: {word:?} not in {message:?}");
    }
}

#[test]
fn the_table_covers_every_file_written_for_it() {
    let listed: Vec<&str> = EXPECTED.iter().map(|e| e.0).collect();
    let shared = [
        "bad_category.json",
        "capacity_length.json",
        "duplicate_id.json",
        "missing_regions.json",
        "negative_pusher.json",
        "nonconvex_region.json",
        "not_json.json",
        "too_little_capacity.json",
    ];
    for file in invalid_files() {
        let name = file.file_name().unwrap().to_string_lossy().into_owned();
        assert!(listed.contains(&name.as_str()) || shared.contains(&name.as_str()), "{name} has no row in EXPECTED");
    }
}

#[test]
fn the_base_of_the_invalid_files_is_valid() {
    // Every file above is `small_valid.json` with one thing broken.
    let out = plan(&data("scenes").join("small_valid.json"));
    assert_ne!(out.status.code(), Some(2), "{}", String::from_utf8_lossy(&out.stderr));
}

#[test]
fn the_base_of_the_arm_files_is_valid() {
    // Every arm_*.json above is arm_tx90_n20.json with one thing broken; the URDF ones name
    // tests/data/ur5.urdf, which is valid with its tip tool0.
    let out = plan(&data("").join("arm_tx90_n20.json"));
    assert_eq!(out.status.code(), Some(0), "{}", String::from_utf8_lossy(&out.stderr));
}
