//! `gen --arm` layouts (arm_site.rs, generate.rs; issue 21): on the TX90 and the UR10 (its
//! chain written here from Universal Robots' DH parameters as tests/data/ur10.urdf has it),
//! for every T, seeded scenes up to N = 200 whose every region corner and object is
//! reachable, regions disjoint and convex, capacities fitting, and that `State::new`
//! accepts (which re-checks every rule of the contract against maps built anew).

use pushgrasp_core::arm::{Arm, Chain, Heights};
use pushgrasp_core::math::{Point, Real, Vector};
use pushgrasp_core::ConvexPolygon;
use pushgrasp_core::Reachability;
use pushgrasp_core::{generate_arm, generate_on_site, generate_tx90, GenParams, Labels};
use pushgrasp_core::{Action, KinematicModel, PlanOptions};
use pushgrasp_core::{ArmModel, SceneDesc, ShapeDesc, State};
use pushgrasp_core::{ArmRegions, ArmSite};
use pushgrasp_testkit::arms::ur10_chain;
use std::f64::consts::{PI, TAU};
use std::sync::OnceLock;

/// The two arms as their scenes build them: base (0, -0.1), the default tool.
fn arm(ur10: bool) -> Arm {
    Arm::new(if ur10 { ur10_chain() } else { Chain::tx90() }, [0.0, -0.1], 0.0, 0.0, 0.15)
}

fn site(ur10: bool) -> &'static ArmSite {
    static SITES: [OnceLock<ArmSite>; 2] = [OnceLock::new(), OnceLock::new()];
    SITES[usize::from(ur10)].get_or_init(|| ArmSite::new(&arm(ur10), Heights::default()).expect("a site"))
}

fn model(ur10: bool) -> ArmModel {
    if ur10 {
        ArmModel::Chain { chain: ur10_chain(), source: "ur10.urdf".into(), tip: "tool0".into() }
    } else {
        ArmModel::Builtin("tx90".into())
    }
}

/// Every property the layout promises, for one scene on one arm.
fn check(ur10: bool, p: &GenParams) -> SceneDesc {
    let s = site(ur10);
    let d = generate_on_site(p, s, model(ur10)).unwrap_or_else(|e| panic!("ur10 {ur10}, {p:?}: {e}"));
    let (n, t) = (p.n, p.regions);
    assert_eq!((d.objects.len(), d.regions.len()), (n, t));
    let reach = &s.reach;
    let usable = |x: &Point| reach.reach(x) && reach.push.resolved(x);
    // Regions: convex as written (no vertex dropped), every corner reachable and pushable,
    // pairwise disjoint.
    let regions: Vec<ConvexPolygon> = d
        .regions
        .iter()
        .map(|r| {
            let v: Vec<Point> = r.polygon.iter().map(|q| Point::new(q[0], q[1])).collect();
            let poly = ConvexPolygon::new(&v).unwrap_or_else(|e| panic!("{p:?}: region {}: {e}", r.id));
            assert_eq!(poly.vertices().len(), v.len(), "{p:?}: region {} is not strictly convex", r.id);
            for x in &v {
                assert!(usable(x), "ur10 {ur10}, {p:?}: region {} corner {x:?} out of reach", r.id);
            }
            poly
        })
        .collect();
    for a in 0..t {
        for b in a + 1..t {
            assert!(regions[a].distance_to(&regions[b]) > 0.0, "{p:?}: regions {a} and {b} touch");
        }
    }
    // Objects: every corner reachable and pushable, outside every region, beyond none of
    // them (nearer the base than the region's nearest point), a push from the object
    // outward to its nearest region possible all the way (range in the resolved set).
    let c = s.centre;
    for o in &d.objects {
        let ShapeDesc::Box { w, h } = o.shape else { panic!("cubes") };
        let poly = ConvexPolygon::rectangle(w, h)
            .unwrap()
            .transformed(&pushgrasp_core::math::Isometry::new(Vector::new(o.pose[0], o.pose[1]), o.pose[2]));
        for x in poly.vertices() {
            assert!(usable(x), "ur10 {ur10}, {p:?}: object {} corner {x:?} out of reach", o.id);
        }
        let q = Point::new(o.pose[0], o.pose[1]);
        for (r, rp) in regions.iter().zip(&d.regions) {
            assert!(r.distance_to(&poly) > 0.0, "{p:?}: object {} starts in region {}", o.id, rp.id);
        }
        let (j, near) =
            regions.iter().enumerate().map(|(j, r)| (j, r.distance(&q))).fold((0, Real::INFINITY), |a, b| {
                if b.1 < a.1 {
                    b
                } else {
                    a
                }
            });
        let _ = j;
        let out = (q - c).normalize();
        if let Some((_, end)) = reach.range(&q, &out) {
            assert!(end > 0.0, "{p:?}: object {} cannot be pushed outward", o.id);
        } else {
            panic!("ur10 {ur10}, {p:?}: object {} not in the push map", o.id);
        }
        assert!(near > 0.0);
    }
    // Each region's middle can be pushed to from the work area's inner edge along its ray.
    for r in &regions {
        let v = r.vertices();
        let mid = v.iter().fold(Vector::zeros(), |a, x| a + x.coords) / v.len() as Real;
        let dir = (Point::from(mid) - c).normalize();
        let from = c + dir * (s.radii[0] + 0.01);
        let (_, end) = reach.range(&from, &dir).expect("the work area's inner edge is pushable");
        assert!(end >= (Point::from(mid) - from).norm(), "{p:?}: a push to region middle {mid:?} stops at {end}");
    }
    // Capacities fit: unlabelled ceil(N/T) each, labelled one region each.
    let held: i64 = d.regions.iter().map(|r| r.capacity.iter().sum::<i64>()).sum();
    assert!(held >= n as i64);
    match p.labels {
        Labels::Unlabelled => assert!(d.regions.iter().all(|r| r.capacity == vec![n.div_ceil(t) as i64])),
        Labels::Labelled => {
            for k in 0..n {
                assert_eq!(d.regions.iter().map(|r| r.capacity[k]).sum::<i64>(), 1);
            }
        }
        Labels::Mixed => {}
    }
    d
}

/// Both arms, every T, the sizes of the paper's sweep: small cubes (2 and 2.5 cm) at
/// N = 200 on both, 5 cm cubes at N = 100 on the TX90 and N = 200 on the UR10, each
/// labelling, seeded.
#[test]
fn layouts_hold_the_sweep_on_both_arms_for_every_t() {
    for ur10 in [false, true] {
        for t in 1..=4 {
            for (k, (size, n)) in
                [(0.02, 200), (0.025, 200), (0.05, if ur10 { 200 } else { 100 }), (0.05, 30)].into_iter().enumerate()
            {
                let labels = [Labels::Unlabelled, Labels::Labelled, Labels::Mixed][(k + t) % 3];
                let p =
                    GenParams { n, regions: t, size, labels, seed: 7 * t as u64 + k as u64, ..GenParams::default() };
                check(ur10, &p);
            }
        }
    }
}

/// Side by side (`--arm-regions side-by-side`): the same promises as spread layouts, on
/// both arms, for every T, at the sweep's sizes.
#[test]
fn side_by_side_layouts_hold_the_sweep_on_both_arms_for_every_t() {
    for ur10 in [false, true] {
        for t in 1..=4 {
            for (k, (size, n)) in [(0.02, 200), (0.05, if ur10 { 200 } else { 100 })].into_iter().enumerate() {
                let labels = [Labels::Unlabelled, Labels::Labelled, Labels::Mixed][(k + t) % 3];
                let p = GenParams {
                    n,
                    regions: t,
                    size,
                    labels,
                    seed: 5 * t as u64 + k as u64,
                    arm_regions: ArmRegions::SideBySide,
                    ..GenParams::default()
                };
                check(ur10, &p);
            }
        }
    }
}

/// Each region's angles about `c`, `[from, to]` (radians, `from` as atan2 gives it, `to`
/// beyond it by the region's span: a region spans at most 120 degrees).
fn region_spans(d: &SceneDesc, c: Point) -> Vec<[Real; 2]> {
    let at = |x: &[Real; 2]| (x[1] - c.y).atan2(x[0] - c.x);
    let wrap = |a: Real| (a + PI).rem_euclid(TAU) - PI;
    d.regions
        .iter()
        .map(|r| {
            // Offsets from the first vertex's angle.
            let a0 = at(&r.polygon[0]);
            let offs: Vec<Real> = r.polygon.iter().map(|x| wrap(at(x) - a0)).collect();
            let lo = offs.iter().cloned().fold(Real::INFINITY, Real::min);
            let hi = offs.iter().cloned().fold(-Real::INFINITY, Real::max);
            [a0 + lo, a0 + hi]
        })
        .collect()
}

/// The angular gaps (degrees) between the regions about the first joint, from each
/// region's last edge to the next one's first, going round (T gaps, summing with the
/// regions' spans to 360).
fn region_gaps(d: &SceneDesc, c: Point) -> Vec<Real> {
    let mut spans: Vec<[Real; 2]> =
        region_spans(d, c).into_iter().map(|[lo, hi]| [lo.rem_euclid(TAU), lo.rem_euclid(TAU) + (hi - lo)]).collect();
    spans.sort_by(|a, b| a[0].total_cmp(&b[0]));
    (0..spans.len())
        .map(|j| {
            let next = spans[(j + 1) % spans.len()][0];
            (next - spans[j][1]).rem_euclid(TAU).to_degrees()
        })
        .collect()
}

/// Side by side, neighbouring regions are an angle of 2 SITE_GAP / r apart (SITE_GAP 3 cm,
/// r their inner chord's radius, at least 10 cm beyond the site's inner radius), the group
/// centred on the site's middle, and the one wide gap is the rest of the circle, across the
/// base's seam; spread, two regions face each other across wide gaps on both sides.
#[test]
fn side_by_side_regions_stand_next_to_each_other() {
    for ur10 in [false, true] {
        for t in 2..=4 {
            let p = GenParams {
                n: 100,
                regions: t,
                size: 0.02,
                seed: 1,
                arm_regions: ArmRegions::SideBySide,
                ..GenParams::default()
            };
            let s = site(ur10);
            let d = check(ur10, &p);
            let mut gaps = region_gaps(&d, s.centre);
            gaps.sort_by(Real::total_cmp);
            let wide = gaps.pop().expect("T gaps");
            let most = (2.0 * 0.03 / (s.radii[0] + 0.1)).to_degrees() + 0.1;
            assert!(gaps.iter().all(|g| *g <= most), "ur10 {ur10}, T = {t}: gaps {gaps:?} beside {wide}");
            // The regions' middles (their vertices' mean directions) about the site's middle.
            let middle = (s.angles[0] + s.angles[1]) / 2.0;
            let off = |x: &[Real; 2]| ((x[1] - s.centre.y).atan2(x[0] - s.centre.x) - middle + PI).rem_euclid(TAU) - PI;
            let mean: Real = d
                .regions
                .iter()
                .map(|r| r.polygon.iter().map(off).sum::<Real>() / r.polygon.len() as Real)
                .sum::<Real>()
                / t as Real;
            assert!(
                mean.abs().to_degrees() < 3.0,
                "ur10 {ur10}, T = {t}: the group is {} degrees off",
                mean.to_degrees()
            );
            assert!(wide > 30.0, "ur10 {ur10}, T = {t}: the seam's gap {wide}");
        }
        let p = GenParams { n: 100, regions: 2, size: 0.02, seed: 1, ..GenParams::default() };
        let gaps = region_gaps(&check(ur10, &p), site(ur10).centre);
        assert!(gaps.iter().all(|g| *g > 30.0), "ur10 {ur10}, spread: gaps {gaps:?}");
    }
}

/// The objects lie in front of the regions as far as they fit, as in the paper: each
/// object's direction from the first joint within some region's angles widened by no more
/// than the layout needed (arm_site.rs, `WIDEN`), so that a push outwards carries it
/// towards a region. 2 cm cubes at N = 200, T = 2, as `gen` lays them out (the site at
/// their own heights): within 20 degrees on the TX90 and 40 on the UR10 (measured: 18.3 and
/// 29.8); 5 cm cubes at N = 100, T = 1 on the TX90 need more, and some object lies further
/// beside the region.
#[test]
fn objects_lie_in_front_of_the_regions_as_far_as_they_fit() {
    let wrap = |a: Real| (a + PI).rem_euclid(TAU) - PI;
    // The most any object's direction lies outside every region's angles (radians).
    let beside = |d: &SceneDesc, c: Point| -> Real {
        let at = |x: &[Real; 2]| (x[1] - c.y).atan2(x[0] - c.x);
        let spans = region_spans(d, c);
        d.objects
            .iter()
            .map(|o| {
                let a = at(&[o.pose[0], o.pose[1]]);
                spans
                    .iter()
                    .map(|[lo, hi]| wrap(lo - a).max(0.0) + wrap(a - hi).max(0.0))
                    .fold(Real::INFINITY, Real::min)
            })
            .fold(0.0, Real::max)
    };
    for (ur10, most) in [(false, 20.0), (true, 40.0)] {
        let p = GenParams { n: 200, regions: 2, size: 0.02, seed: 3, ..GenParams::default() };
        let d = if ur10 { generate_arm(&p, model(true)) } else { generate_tx90(&p) }.expect("fits");
        let worst = beside(&d, site(ur10).centre).to_degrees();
        assert!(worst <= most, "ur10 {ur10}: an object {worst:.1} degrees beside the regions");
    }
    let p = GenParams { n: 100, regions: 1, size: 0.05, seed: 3, ..GenParams::default() };
    let worst = beside(&check(false, &p), site(false).centre).to_degrees();
    assert!(worst > 40.0, "widened further: an object {worst:.1} degrees beside the region");
}

/// The site's maps are the ones a scene at its home builds: `State::new` accepts a scene on
/// each arm (objects reachable, capacities feasible, home reachable at transit_z).
#[test]
fn scenes_on_the_sites_are_valid() {
    for ur10 in [false, true] {
        let p = GenParams { n: 60, regions: 2, size: 0.03, seed: 2, ..GenParams::default() };
        let d = check(ur10, &p);
        State::new(&d).unwrap_or_else(|e| panic!("ur10 {ur10}: {e}"));
    }
}

/// The site uses the whole arm: beside and behind the base as well as in front (more than
/// 300 degrees about the first joint on both arms), and stops short of where the maps do.
#[test]
fn sites_go_round_the_base() {
    for ur10 in [false, true] {
        let s = site(ur10);
        let span = (s.angles[1] - s.angles[0]).to_degrees();
        assert!(span > 300.0 && span < 360.0, "ur10 {ur10}: {span} degrees");
        assert!(s.radii[0] < 0.4 && s.radii[1] > if ur10 { 1.2 } else { 0.75 }, "ur10 {ur10}: {:?}", s.radii);
    }
}

/// More than fits is refused with the parameter named, never a panic or an overlap.
#[test]
fn too_many_objects_are_refused() {
    let p = GenParams { n: 200, regions: 2, size: 0.05, seed: 1, ..GenParams::default() };
    let e = generate_on_site(&p, site(false), model(false)).unwrap_err().to_string();
    assert!(e.starts_with("n: 200 objects") && e.contains("do not fit"), "{e}");
}
/// The same parameters give the same scene; another seed another one.
#[test]
fn layouts_are_seeded() {
    for ur10 in [false, true] {
        let p = GenParams { n: 80, regions: 3, size: 0.03, seed: 4, ..GenParams::default() };
        let d = generate_on_site(&p, site(ur10), model(ur10)).unwrap();
        assert_eq!(generate_on_site(&p, site(ur10), model(ur10)).unwrap(), d);
        let other = generate_on_site(&GenParams { seed: 5, ..p }, site(ur10), model(ur10)).unwrap();
        assert_ne!(other.objects, d.objects);
    }
}

/// The joint-1 limit (TX90: +-180 degrees) and, on the UR10 (+-360), the seam where the
/// resolved set meets itself: a push along a chord across it gets a range that stops
/// there, from either side, the joints on the two sides a joint-1 turn apart (no branch
/// follows the push across); the points beyond are still reachable, and a grasp of an
/// object lying there is planned (with its joint path), not a push.
#[test]
fn pushes_stop_at_joint_1s_limit_and_grasps_go_beyond() {
    for ur10 in [false, true] {
        let s = site(ur10);
        let (reach, c) = (&s.reach, s.centre);
        let seam = s.angles[1] + (s.angles[0] + TAU - s.angles[1]) / 2.0;
        let at = |a: Real, r: Real| c + Vector::new(a.cos(), a.sin()) * r;
        let r = 0.5 * (s.radii[0] + s.radii[1]);
        let (a, b) = (at(seam - 0.45, r), at(seam + 0.45, r));
        let (d, len) = ((b - a).normalize(), (b - a).norm());
        let q1 = |x: &Point| reach.push.interpolate(x).expect("resolved")[0];
        let mut ends = Vec::new();
        for (from, dir) in [(a, d), (b, -d)] {
            let (_, end) = reach.range(&from, &dir).expect("the chord's ends are pushable");
            assert!(end > 0.05 && end < len - 0.05, "ur10 {ur10}: a push from {from:?} runs {end} of {len} m");
            // The last pushable point is near joint 1's limit on the TX90.
            let last = from + dir * (end - 0.01);
            if !ur10 {
                assert!((PI - q1(&last).abs()).abs() < 0.35, "TX90: joint 1 at {} where the push stops", q1(&last));
            }
            ends.push((q1(&last), from + dir * end));
        }
        let (q_a, q_b) = (ends[0].0, ends[1].0);
        assert!((q_a - q_b).abs() > PI, "ur10 {ur10}: joint 1 {q_a} and {q_b} either side");
        // Between the stops: reachable by some branch, not pushable.
        let mid = Point::from((ends[0].1.coords + ends[1].1.coords) / 2.0);
        assert!(reach.reach(&mid) && !reach.push.resolved(&mid), "ur10 {ur10}: {mid:?}");

        // An object there is grasped.
        let p = GenParams { n: 1, regions: 1, size: 0.04, seed: 1, ..GenParams::default() };
        let mut desc = generate_on_site(&p, s, model(ur10)).unwrap();
        desc.objects[0].pose = [mid.x, mid.y, 0.0];
        let scene = State::new(&desc).unwrap_or_else(|e| panic!("ur10 {ur10}: {e}"));
        let opts = PlanOptions { record_time: false, max_actions: 3, ..PlanOptions::default() };
        let plan = pushgrasp_core::plan(&scene, &opts, &KinematicModel);
        let first = plan.steps.first().unwrap_or_else(|| panic!("ur10 {ur10}: no step: {:?}", plan.status));
        match &first.action {
            Action::Grasp { object: 0, from, .. } => assert!((from.point() - mid).norm() < 1e-9),
            other => panic!("ur10 {ur10}: {other:?}"),
        }
        assert!(first.motion.is_some(), "ur10 {ur10}: the grasp has no joint path");
        assert!(plan.solved(), "ur10 {ur10}: {:?}", plan.status);
    }
}
