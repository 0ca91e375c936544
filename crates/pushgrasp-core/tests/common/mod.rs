//! Random feasible scenes for property tests, from a seed.
#![allow(dead_code)]

use pushgrasp_core::{ObjectDesc, ReachDesc, RegionDesc, SceneDesc, ShapeDesc, State};
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;

/// A small random scene that passes validation: 1-3 rectangular regions in a row on the
/// far side, up to `max_n` objects (boxes and triangles, some already inside regions, most
/// of them low, some the bar may tip over), 1-3 categories with capacities that hold every
/// category.
pub fn random_scene(seed: u64, max_n: usize) -> State {
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    loop {
        if let Some(s) = try_scene(&mut rng, max_n) {
            return s;
        }
    }
}

fn try_scene(rng: &mut ChaCha8Rng, max_n: usize) -> Option<State> {
    let t = rng.gen_range(1..=3usize);
    let c = rng.gen_range(1..=3usize);
    let n = rng.gen_range(1..=max_n);
    let mut regions = Vec::new();
    let mut x = -0.9;
    for j in 0..t {
        let w = rng.gen_range(0.2..0.5);
        let h = rng.gen_range(0.15..0.35);
        let y = rng.gen_range(1.0..1.3);
        regions.push(RegionDesc {
            id: format!("r{j}"),
            polygon: vec![[x, y], [x + w, y], [x + w, y + h], [x, y + h]],
            capacity: vec![0; c],
        });
        x += w + rng.gen_range(0.05..0.3);
    }
    let mut objects: Vec<ObjectDesc> = Vec::new();
    let mut count = vec![0i64; c];
    let mut tries = 0;
    while objects.len() < n && tries < 2000 {
        tries += 1;
        let s = rng.gen_range(0.03..0.06);
        let shape = if rng.gen_bool(0.7) {
            ShapeDesc::Box { w: s, h: rng.gen_range(0.6..1.0) * s }
        } else {
            ShapeDesc::Polygon(vec![[s / 2.0, 0.0], [-s / 4.0, s * 0.43], [-s / 4.0, -s * 0.43]])
        };
        let (px, py) = if rng.gen_bool(0.3) {
            let r = &regions[rng.gen_range(0..t)].polygon;
            (rng.gen_range(r[0][0]..r[1][0]), rng.gen_range(r[0][1]..r[2][1]))
        } else {
            (rng.gen_range(-0.9..0.9), rng.gen_range(0.3..0.95))
        };
        let k = rng.gen_range(0..c);
        // Mostly low objects, which the bar seldom tips; a quarter at the default height,
        // of which the thin boxes and the triangles do tip (`State::tips`).
        let height = rng.gen_bool(0.75).then(|| rng.gen_range(0.01..0.02));
        let cand = ObjectDesc {
            id: format!("o{}", objects.len()),
            category: k as i64,
            shape,
            pose: [px, py, rng.gen_range(-3.1..3.1)],
            height,
        };
        let mut trial = objects.clone();
        trial.push(cand.clone());
        if State::new(&desc(regions.clone(), trial, c, true)).is_ok() {
            objects.push(cand);
            count[k] += 1;
        }
    }
    // Capacities: every category fits, with random slack, spread over random regions.
    for (k, &nk) in count.iter().enumerate() {
        for _ in 0..nk + rng.gen_range(0..3) {
            let j = rng.gen_range(0..t);
            regions[j].capacity[k] += 1;
        }
    }
    State::new(&desc(regions, objects, c, false)).ok()
}

fn desc(mut regions: Vec<RegionDesc>, objects: Vec<ObjectDesc>, c: usize, loose: bool) -> SceneDesc {
    if loose {
        for r in &mut regions {
            r.capacity = vec![1000; c];
        }
    }
    SceneDesc {
        categories: c as i64,
        objects,
        regions,
        base: [0.0, 0.0],
        reach: ReachDesc::Annulus([0.1, 2.5]),
        home: Some([0.0, 0.5]),
        pusher_width: 0.08,
        pusher_thickness: 0.02,
        friction: None,
    }
}
