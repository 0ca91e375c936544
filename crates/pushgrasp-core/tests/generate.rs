//! The scene generator: every scene it makes is valid, seeded and laid out as documented.

use pushgrasp_core::{generate, GenError, GenParams, Labels, SceneDesc, ShapeDesc, Shapes, State, GAP};

const LABELS: [Labels; 3] = [Labels::Unlabelled, Labels::Labelled, Labels::Mixed];
const SHAPES: [Shapes; 2] = [Shapes::Cubes, Shapes::Mixed];
const CLUSTERS: [f64; 3] = [0.0, 0.5, 1.0];

/// Every property the generator promises, for one parameter set.
fn check(p: &GenParams) -> SceneDesc {
    let d = generate(p).unwrap_or_else(|e| panic!("{p:?}: {e}"));
    let scene = State::new(&d).unwrap_or_else(|e| panic!("{p:?}: invalid scene: {e}"));
    let (n, t) = (p.n, p.regions);

    // Determinism: the same parameters give the same scene, another seed another one.
    assert_eq!(generate(p).unwrap(), d, "{p:?}: not deterministic");
    let other = generate(&GenParams { seed: p.seed ^ 0x9e37_79b9, ..p.clone() }).unwrap();
    assert_ne!(other.objects, d.objects, "{p:?}: the seed changes nothing");

    // Ids, counts, robot.
    assert_eq!(d.objects.len(), n);
    assert_eq!(d.regions.len(), t);
    for (i, o) in d.objects.iter().enumerate() {
        assert_eq!(o.id, format!("o{i}"));
    }
    for (j, r) in d.regions.iter().enumerate() {
        assert_eq!(r.id, format!("r{j}"));
        assert_eq!(r.polygon.len(), 4);
    }
    assert_eq!(d.base, [0.0, -0.1]);
    assert_eq!((d.pusher_width, d.pusher_thickness), (0.08, 0.02));
    let s = annulus(&d)[1] / 2.0;
    assert!(s >= 1.0 && (annulus(&d)[0] - 0.2 * s).abs() < 1e-5, "{p:?}: annulus {:?}", annulus(&d));
    let home = d.home.expect("home is set");
    assert!((home[0]).abs() < 1e-9 && (home[1] - (-0.1 + 0.6 * s)).abs() < 1e-5);

    // Labels and capacities.
    let mut count = vec![0usize; d.categories as usize];
    for o in &d.objects {
        count[o.category as usize] += 1;
    }
    match p.labels {
        Labels::Unlabelled => {
            assert_eq!(d.categories, 1);
            for r in &d.regions {
                assert_eq!(r.capacity, vec![n.div_ceil(t) as i64]);
            }
        }
        Labels::Labelled => {
            assert_eq!(d.categories, n as i64);
            for (i, o) in d.objects.iter().enumerate() {
                assert_eq!(o.category, i as i64);
            }
            for k in 0..n {
                let caps: Vec<i64> = d.regions.iter().map(|r| r.capacity[k]).collect();
                assert_eq!(caps.iter().sum::<i64>(), 1, "{p:?}: category {k} capacities {caps:?}");
                assert!(caps.iter().all(|&c| c == 0 || c == 1));
            }
            let loads: Vec<i64> = d.regions.iter().map(|r| r.capacity.iter().sum()).collect();
            let (lo, hi) = (loads.iter().min().unwrap(), loads.iter().max().unwrap());
            assert!(hi - lo <= 1, "{p:?}: unbalanced regions {loads:?}");
        }
        Labels::Mixed => {
            assert_eq!(d.categories, 2);
            let nominal = [(0.8 * n as f64 / t as f64).ceil() as i64, (0.2 * n as f64 / t as f64).ceil() as i64];
            for r in &d.regions {
                assert_eq!(r.capacity, d.regions[0].capacity);
                assert!(r.capacity[0] >= nominal[0] && r.capacity[1] >= nominal[1], "{p:?}: {:?}", r.capacity);
            }
        }
    }
    for (k, &c) in count.iter().enumerate() {
        let held: i64 = d.regions.iter().map(|r| r.capacity[k]).sum();
        assert!(c as i64 <= held, "{p:?}: category {k} has {c} objects, regions hold {held}");
    }

    // Shapes.
    for o in &d.objects {
        match (&o.shape, p.shapes) {
            (ShapeDesc::Box { w, h }, Shapes::Cubes) => assert_eq!((*w, *h), (p.size, p.size)),
            (ShapeDesc::Box { w, h }, Shapes::Mixed) => {
                assert!(*w == p.size && *h >= 0.6 * p.size - 1e-6 && *h <= p.size)
            }
            (ShapeDesc::Polygon(v), Shapes::Mixed) => {
                assert!([3, 5, 6].contains(&v.len()), "{v:?}")
            }
            (shape, _) => panic!("{p:?}: unexpected {shape:?}"),
        }
    }
    for shape in scene.shapes() {
        let r = shape.bounding_radius();
        assert!(r > 0.3 * p.size && r < 0.75 * p.size, "{p:?}: bounding radius {r}");
    }

    // Clearance: 5 mm between any two objects (less the 1e-6 rounding of the poses).
    for (a, b) in scene.near_pairs(GAP) {
        assert!(!scene.placed(a).closer_than(&scene.placed(b), GAP - 1e-5), "{p:?}: o{a} and o{b} too close");
    }
    // The objects start in the work area, clear of every region.
    let (x0, x1, y0, y1) = (-0.7 * s, 0.7 * s, -0.1 + 0.4 * s, -0.1 + 1.15 * s);
    for i in 0..n {
        let (lo, hi) = scene.placed(i).aabb();
        assert!(lo.x >= x0 - 1e-5 && hi.x <= x1 + 1e-5 && lo.y >= y0 - 1e-5 && hi.y <= y1 + 1e-5, "{p:?}: o{i}");
        for r in scene.regions() {
            assert!(!r.polygon.closer_than(&scene.placed(i), 0.0), "{p:?}: o{i} starts in {}", r.id);
        }
    }
    d
}

fn rect(x0: f64, x1: f64, y0: f64, y1: f64) -> Vec<[f64; 2]> {
    vec![[x0, y0], [x1, y0], [x1, y1], [x0, y1]]
}

#[test]
fn grid_of_small_and_medium_scenes_is_valid_and_as_specified() {
    let mut seed = 1;
    for n in [1, 10, 50, 200] {
        for regions in 1..=4 {
            for labels in LABELS {
                for shapes in SHAPES {
                    for cluster in CLUSTERS {
                        seed += 1;
                        check(&GenParams {
                            n,
                            regions,
                            labels,
                            shapes,
                            size: 0.05,
                            cluster,
                            seed,
                            ..GenParams::default()
                        });
                    }
                }
            }
        }
    }
}

#[test]
fn a_thousand_objects_fit_for_every_region_count() {
    let mut k = 0;
    for regions in 1..=4 {
        for labels in LABELS {
            for shapes in SHAPES {
                k += 1;
                let cluster = CLUSTERS[k % 3];
                check(&GenParams {
                    n: 1000,
                    regions,
                    labels,
                    shapes,
                    size: 0.05,
                    cluster,
                    seed: k as u64,
                    ..GenParams::default()
                });
            }
        }
    }
}

#[test]
fn other_sizes_and_seeds() {
    for (k, size) in [0.02, 0.08, 0.2, 0.5].into_iter().enumerate() {
        for n in [1, 7, 40] {
            let seed = 77 + k as u64 * 10 + n as u64;
            let regions = 1 + (n + k) % 4;
            check(&GenParams {
                n,
                regions,
                labels: Labels::Mixed,
                shapes: Shapes::Mixed,
                size,
                cluster: 0.7,
                seed,
                ..GenParams::default()
            });
        }
    }
    let p = GenParams { n: 2500, regions: 3, labels: Labels::Unlabelled, cluster: 1.0, ..GenParams::default() };
    check(&p);
}

#[test]
fn the_unscaled_layout_is_the_example_scenes() {
    let p = |regions| GenParams { n: 30, regions, ..GenParams::default() };
    let d1 = generate(&p(1)).unwrap();
    assert_eq!(d1.regions[0].polygon, rect(-0.5, 0.5, 1.15, 1.65));
    let d = generate(&p(4)).unwrap();
    assert_eq!(annulus(&d), [0.2, 2.0]);
    assert_eq!(d.home, Some([0.0, 0.5]));
    assert_eq!(d.regions[0].polygon, rect(-1.05, -0.05, 1.15, 1.65));
    assert_eq!(d.regions[1].polygon, rect(0.05, 1.05, 1.15, 1.65));
    assert_eq!(d.regions[2].polygon, rect(-1.25, -0.75, 0.05, 1.05));
    assert_eq!(d.regions[3].polygon, rect(0.75, 1.25, 0.05, 1.05));
    // The shared example scene unlabeled_n30.json (T = 2, 30 cubes) has this layout.
    let d2 = generate(&p(2)).unwrap();
    for j in 0..2 {
        assert_eq!(d2.regions[j].polygon, d.regions[j].polygon);
        assert_eq!(d2.regions[j].capacity, vec![15]);
    }
    assert_eq!((d2.base, annulus(&d2), d2.home), ([0.0, -0.1], [0.2, 2.0], Some([0.0, 0.5])));
}

#[test]
fn large_scenes_scale_the_layout_uniformly() {
    let d = generate(&GenParams { n: 1000, regions: 1, ..GenParams::default() }).unwrap();
    let s = annulus(&d)[1] / 2.0;
    // One region must hold 1000 cubes (2.5 m²) at 35%: s² = 2.5 / (0.35 * 0.5).
    assert!((s - (2.5f64 / 0.175).sqrt()).abs() < 1e-4, "scale {s}");
    let r = &d.regions[0].polygon;
    assert!(((r[1][0] - r[0][0]) - 1.0 * s).abs() < 1e-5 && ((r[2][1] - r[1][1]) - 0.5 * s).abs() < 1e-5);
    assert!((r[0][1] - (-0.1 + 1.25 * s)).abs() < 1e-5);
}

#[test]
fn clustering_shrinks_the_spread() {
    let spread = |cluster| {
        let d = generate(&GenParams { n: 40, cluster, seed: 5, ..GenParams::default() }).unwrap();
        let xs = d.objects.iter().map(|o| o.pose[0]);
        let ys = d.objects.iter().map(|o| o.pose[1]);
        let w = xs.clone().fold(f64::MIN, f64::max) - xs.fold(f64::MAX, f64::min);
        let h = ys.clone().fold(f64::MIN, f64::max) - ys.fold(f64::MAX, f64::min);
        w * h
    };
    let (a0, a5, a1) = (spread(0.0), spread(0.5), spread(1.0));
    assert!(a0 > a5 && a5 > a1, "{a0} {a5} {a1}");
    // 40 cubes (0.1 m²) at 35-45% packing.
    assert!(a1 < 0.3, "{a1}");
}

#[test]
fn mixed_labels_are_about_four_fifths_category_zero() {
    let d = generate(&GenParams { n: 1000, regions: 2, labels: Labels::Mixed, ..GenParams::default() }).unwrap();
    let zeros = d.objects.iter().filter(|o| o.category == 0).count();
    assert!((740..=860).contains(&zeros), "{zeros}");
}

#[test]
fn mixed_shapes_use_every_kind() {
    let d = generate(&GenParams { n: 200, shapes: Shapes::Mixed, ..GenParams::default() }).unwrap();
    let kinds = |k: usize| {
        d.objects
            .iter()
            .filter(|o| match &o.shape {
                ShapeDesc::Box { .. } => k == 4,
                ShapeDesc::Polygon(v) => v.len() == k,
            })
            .count()
    };
    for k in [3, 4, 5, 6] {
        assert!(kinds(k) > 20, "{} objects with {k} sides", kinds(k));
    }
}

#[test]
fn bad_parameters_are_refused() {
    let base = GenParams::default();
    let cases: Vec<(GenParams, &str)> = vec![
        (GenParams { n: 0, ..base.clone() }, "n"),
        (GenParams { n: 100_001, ..base.clone() }, "n"),
        (GenParams { regions: 0, ..base.clone() }, "regions"),
        (GenParams { regions: 5, ..base.clone() }, "regions"),
        (GenParams { size: 0.0, ..base.clone() }, "size"),
        (GenParams { size: -0.05, ..base.clone() }, "size"),
        (GenParams { size: 0.51, ..base.clone() }, "size"),
        (GenParams { size: f64::NAN, ..base.clone() }, "size"),
        (GenParams { size: f64::INFINITY, ..base.clone() }, "size"),
        (GenParams { cluster: -0.1, ..base.clone() }, "cluster"),
        (GenParams { cluster: 1.5, ..base.clone() }, "cluster"),
        (GenParams { cluster: f64::NAN, ..base.clone() }, "cluster"),
        (GenParams { height: Some(0.0), ..base.clone() }, "height"),
        (GenParams { height: Some(-0.01), ..base.clone() }, "height"),
        (GenParams { height: Some(0.6), ..base.clone() }, "height"),
        (GenParams { height: Some(f64::NAN), ..base.clone() }, "height"),
    ];
    for (p, param) in cases {
        match generate(&p) {
            Err(GenError::BadParam { param: got, .. }) => assert_eq!(got, param, "{p:?}"),
            other => panic!("{p:?}: expected BadParam({param}), got {other:?}"),
        }
    }
}

/// The annulus of a generated (annulus) scene.
fn annulus(d: &pushgrasp_core::SceneDesc) -> [f64; 2] {
    match d.reach {
        pushgrasp_core::ReachDesc::Annulus(a) => a,
        _ => panic!("an annulus scene"),
    }
}

/// Issue 21: objects are `size` tall unless `height` is given, and a height changes no pose
/// (the seed gives the same layout); an arm scene grasps at the objects' height and pushes
/// at or below their mid-height, writing only what is not the default, and refuses objects
/// that reach `transit_z`.
#[test]
fn heights_are_written_and_change_no_pose() {
    use pushgrasp_core::{generate_tx90, ReachDesc};
    let base = GenParams { n: 12, regions: 2, seed: 4, ..GenParams::default() };
    let cubes = generate(&base).unwrap();
    assert!(cubes.objects.iter().all(|o| o.height == Some(0.05)));
    let small = generate(&GenParams { size: 0.03, ..base.clone() }).unwrap();
    assert!(small.objects.iter().all(|o| o.height == Some(0.03)));
    let tall = generate(&GenParams { height: Some(0.2), ..base.clone() }).unwrap();
    assert!(tall.objects.iter().all(|o| o.height == Some(0.2)));
    let poses = |d: &SceneDesc| d.objects.iter().map(|o| o.pose).collect::<Vec<_>>();
    assert_eq!(poses(&tall), poses(&cubes));
    assert!(State::new(&tall).is_ok());

    let arm = |p: &GenParams| {
        let d = generate_tx90(p).unwrap_or_else(|e| panic!("{p:?}: {e}"));
        let ReachDesc::Arm(a) = &d.reach else { panic!("an arm scene") };
        (a.grasp_z, a.push_z, d)
    };
    let (g, q, d) = arm(&base);
    assert_eq!((g, q), (None, None), "5 cm cubes: the arm's defaults");
    assert!(d.objects.iter().all(|o| o.height == Some(0.05)));
    let (g, q, d) = arm(&GenParams { size: 0.02, ..base.clone() });
    assert_eq!((g, q), (Some(0.02), Some(0.01)), "2 cm cubes: grasped at 2 cm, pushed at 1 cm");
    let s = State::new(&d).unwrap();
    assert!(s.reach().arm().unwrap().tops.is_empty(), "one height: no map beyond grasp_z's");
    assert_eq!(s.height(3), 0.02);
    let (g, q, d) = arm(&GenParams { height: Some(0.08), ..base.clone() });
    assert_eq!((g, q), (Some(0.08), None));
    // Travel stands two heights and 2 cm up, so that a carried object clears the others.
    let ReachDesc::Arm(a) = &d.reach else { panic!("an arm scene") };
    assert_eq!(a.transit_z, Some(0.18));
    for (h, transit) in [(0.02, None), (0.05, None), (0.06, Some(0.14))] {
        let (_, _, d) = arm(&GenParams { height: Some(h), ..base.clone() });
        let ReachDesc::Arm(a) = &d.reach else { panic!("an arm scene") };
        assert_eq!(a.transit_z, transit, "height {h}");
    }
    // The arm's site is found in maps at the heights its arm works at, so an arm layout may
    // move with the height (the annulus's above does not); it holds the same objects.
    assert_eq!(d.objects.len(), arm(&base).2.objects.len());
    State::new(&d).unwrap();
    for (p, param) in [
        (GenParams { height: Some(0.12), ..base.clone() }, "height"),
        (GenParams { size: 0.3, ..base.clone() }, "size"),
    ] {
        match generate_tx90(&p) {
            Err(GenError::BadParam { param: got, problem }) => {
                assert_eq!(got, param, "{p:?}");
                assert!(problem.contains("below the arm's transit_z (0.12 m)"), "{problem}");
            }
            other => panic!("{p:?}: expected BadParam({param}), got {other:?}"),
        }
    }
}
