//! The cost J (FORMATS.md, "Goal"), by the Hungarian method on expanded slots
//! (`pathfinding::kuhn_munkres`), one assignment per category; and sortedness, by counting.
//! Deliberately not the planner's transportation solver.

use crate::scene::Scene;
use pathfinding::prelude::{kuhn_munkres, Matrix};

/// Distances are integers of this many metres for the Hungarian method (1 nm: J is then
/// exact to N nm).
const UNIT: f64 = 1e-9;

/// J of the poses: the least summed distance from each object to its region, over
/// assignments that respect the capacities. `None` when no assignment exists.
pub fn cost(scene: &Scene, poses: &[[f64; 3]]) -> Option<f64> {
    let mut total = 0.0;
    for k in 0..scene.categories {
        let members: Vec<usize> = (0..poses.len()).filter(|&i| scene.objects[i].category == k).collect();
        if members.is_empty() {
            continue;
        }
        // A region takes at most as many of category k as there are.
        let slots: Vec<usize> = (0..scene.regions.len())
            .flat_map(|j| {
                std::iter::repeat_n(j, scene.regions[j].capacity.get(k).copied().unwrap_or(0).min(members.len()))
            })
            .collect();
        if slots.len() < members.len() {
            return None;
        }
        let dist = |i: usize, j: usize| scene.regions[j].polygon.distance([poses[i][0], poses[i][1]]);
        let weights = Matrix::from_rows(
            members.iter().map(|&i| slots.iter().map(|&j| -((dist(i, j) / UNIT).round() as i64)).collect::<Vec<_>>()),
        )
        .expect("rows of equal length");
        let (_, assignment) = kuhn_munkres(&weights);
        total += members.iter().zip(assignment).map(|(&i, s)| dist(i, slots[s])).sum::<f64>();
    }
    Some(total)
}

/// Whether every reference point lies in exactly one region (within 1e-9 m) and no region
/// holds more of a category than its capacity.
pub fn sorted(scene: &Scene, poses: &[[f64; 3]]) -> bool {
    let mut count = vec![vec![0usize; scene.categories]; scene.regions.len()];
    for (i, p) in poses.iter().enumerate() {
        let inside: Vec<usize> =
            (0..scene.regions.len()).filter(|&j| scene.regions[j].polygon.distance([p[0], p[1]]) <= 1e-9).collect();
        let [j] = inside[..] else { return false };
        count[j][scene.objects[i].category] += 1;
    }
    count
        .iter()
        .zip(&scene.regions)
        .all(|(c, r)| c.iter().enumerate().all(|(k, &n)| n <= r.capacity.get(k).copied().unwrap_or(0)))
}
