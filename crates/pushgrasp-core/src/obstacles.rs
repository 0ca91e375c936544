//! The objects of a state as obstacles: placed polygons in a uniform grid, for fast
//! "what does this footprint touch" queries.

use crate::math::{Point, Pose, Real};
use crate::polygon::ConvexPolygon;
use crate::scene::Scene;
use rustc_hash::FxHashMap;

/// Placed polygons of every object, indexed by a uniform grid of their bounding discs.
pub struct Obstacles {
    pub polygons: Vec<ConvexPolygon>,
    centres: Vec<Point>,
    radii: Vec<Real>,
    cell: Real,
    // Fx: SipHash cost 15% of a decision among mixed shapes, and keys are not hostile.
    grid: FxHashMap<(i64, i64), Vec<u32>>,
}

impl Obstacles {
    pub fn new(scene: &Scene) -> Obstacles {
        let polygons: Vec<ConvexPolygon> = (0..scene.objects.len()).map(|i| scene.placed(i)).collect();
        let centres: Vec<Point> = scene.objects.iter().map(|o| o.pose.point()).collect();
        let radii: Vec<Real> = scene.objects.iter().map(|o| scene.shapes[o.shape].bounding_radius()).collect();
        let cell = 2.0 * radii.iter().copied().fold(1e-3, Real::max);
        let mut grid: FxHashMap<(i64, i64), Vec<u32>> = FxHashMap::default();
        for (i, c) in centres.iter().enumerate() {
            grid.entry(Self::key(cell, c)).or_default().push(i as u32);
        }
        Obstacles { polygons, centres, radii, cell, grid }
    }

    fn key(cell: Real, p: &Point) -> (i64, i64) {
        ((p.x / cell).floor() as i64, (p.y / cell).floor() as i64)
    }

    /// Objects (ascending index) whose polygon comes closer than `gap` to `shape` placed
    /// at `pose`; stops after `limit` of them. The placed polygon is only built when some
    /// object is near enough to matter.
    pub fn touching(&self, shape: &ConvexPolygon, pose: &Pose, gap: Real, limit: usize) -> Vec<usize> {
        let centre = pose.point();
        let radius = shape.bounding_radius();
        let reach = radius + self.cell / 2.0 + gap;
        let (x0, y0) = Self::key(self.cell, &Point::new(centre.x - reach, centre.y - reach));
        let (x1, y1) = Self::key(self.cell, &Point::new(centre.x + reach, centre.y + reach));
        let mut near: Vec<usize> = Vec::new();
        for cx in x0..=x1 {
            for cy in y0..=y1 {
                if let Some(v) = self.grid.get(&(cx, cy)) {
                    for &i in v {
                        let i = i as usize;
                        if (self.centres[i] - centre).norm() < self.radii[i] + radius + gap {
                            near.push(i);
                        }
                    }
                }
            }
        }
        if near.is_empty() {
            return near;
        }
        let poly = shape.transformed(&pose.isometry());
        near.sort_unstable();
        let mut hits = Vec::new();
        for i in near {
            if poly.closer_than(&self.polygons[i], gap) {
                hits.push(i);
                if hits.len() >= limit {
                    break;
                }
            }
        }
        hits
    }
}
