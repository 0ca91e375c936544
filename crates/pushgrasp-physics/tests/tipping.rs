//! No push moves an object the bar may tip over (`State::tips`, src/tipping.rs): a row of
//! cubes before a region, one push from sorted, with a box in the bar's way that is tall
//! for its depth. The plan grasps that box and pushes the rest; the same box lower, which
//! does not tip, is pushed with them. Pushes played in rapier2d, as `plan` plays them.

use pushgrasp_core::{plan, Action, ObjectDesc, PlanOptions, ReachDesc, RegionDesc, SceneDesc};
use pushgrasp_core::{ShapeDesc, State, Status};
use pushgrasp_physics::Rapier;

/// Five 5 cm cubes in a row at y = 0.6 and a box 4 cm wide, 2.4 cm deep and `height` tall
/// just before them; the region beyond, within reach of one push.
fn row(height: f64) -> State {
    let mut objects: Vec<ObjectDesc> = (0..5)
        .map(|i| ObjectDesc {
            id: format!("c{i}"),
            category: 0,
            shape: ShapeDesc::Box { w: 0.05, h: 0.05 },
            pose: [-0.12 + 0.06 * i as f64, 0.6, 0.0],
            height: None,
        })
        .collect();
    objects.push(ObjectDesc {
        id: "thin".into(),
        category: 0,
        shape: ShapeDesc::Box { w: 0.04, h: 0.024 },
        pose: [0.0, 0.55, 0.0],
        height: Some(height),
    });
    State::new(&SceneDesc {
        categories: 1,
        objects,
        regions: vec![RegionDesc {
            id: "r0".into(),
            polygon: vec![[-0.3, 0.85], [0.3, 0.85], [0.3, 1.05], [-0.3, 1.05]],
            capacity: vec![6],
        }],
        base: [0.0, 0.0],
        reach: ReachDesc::Annulus([0.2, 1.2]),
        home: Some([0.0, 0.4]),
        pusher_width: 0.08,
        pusher_thickness: 0.02,
        friction: None,
    })
    .expect("valid")
}

/// How many of the plan's pushes moved the thin box (index 5), and whether it sorted.
fn pushes_moving_the_box(scene: &State) -> (usize, usize, bool) {
    let p = plan(scene, &PlanOptions { record_time: false, ..PlanOptions::default() }, &Rapier::default());
    let mut before = scene.poses().to_vec();
    let (mut moving, mut pushes) = (0, 0);
    for step in &p.steps {
        if let Action::Push { .. } = step.action {
            pushes += 1;
            let (a, b) = (before[5], step.state[5]);
            if (a.point() - b.point()).norm() > 1e-6 || (a.theta - b.theta).abs() > 1e-6 {
                moving += 1;
            }
        }
        before = step.state.clone();
    }
    (moving, pushes, p.status == Status::Solved)
}

#[test]
fn a_box_the_bar_would_tip_is_never_pushed() {
    // 12 mm from its centre to its long sides. 5 cm tall, pushed at 2 cm, it tips (the
    // rule's depth there is 19.3 mm); 2.1 cm tall it stands (pushed at half its height,
    // this scene's push_z then, 8.7 mm).
    let (tall, low) = (row(0.05), row(0.021));
    assert!(tall.tips(5) && !low.tips(5));
    assert!((0..5).all(|i| !tall.tips(i)), "5 cm cubes stand");
    let (moving, pushes, solved) = pushes_moving_the_box(&tall);
    assert!(solved && pushes > 0, "{pushes} pushes, solved {solved}");
    assert_eq!(moving, 0, "a push moved the box that tips");
    let (moving, _, solved) = pushes_moving_the_box(&low);
    assert!(solved && moving > 0, "the box that stands is pushed too ({moving} pushes moved it)");
}
