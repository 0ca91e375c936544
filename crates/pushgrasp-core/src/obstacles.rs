//! The objects of a state as obstacles: placed polygons in a uniform grid, for fast
//! "what does this footprint touch" queries.

use crate::math::{Point, Pose, Real};
use crate::polygon::ConvexPolygon;
use crate::scene::State;

/// Grid cells per object at most: objects spread over a large table get coarser cells
/// rather than a grid mostly empty.
const CELLS_PER_OBJECT: usize = 16;

/// Placed polygons of every object, indexed by a uniform grid of their centres. The grid
/// is dense (compressed rows: the objects of cell k are `members[start[k]..start[k + 1]]`,
/// ascending), since a hash map's lookups were most of a query among mixed shapes.
pub struct Obstacles {
    /// Every object's placed polygon, in scene order.
    pub polygons: Vec<ConvexPolygon>,
    centres: Vec<Point>,
    radii: Vec<Real>,
    max_radius: Real,
    origin: Point,
    cell: Real,
    nx: i64,
    ny: i64,
    start: Vec<usize>,
    members: Vec<usize>,
}

/// `(row, item)` pairs as compressed rows: the items of row k are
/// `items[starts[k]..starts[k + 1]]`, in the order the pairs came (a counting sort).
pub(crate) fn compressed_rows(rows: usize, pairs: &[(usize, usize)]) -> (Vec<usize>, Vec<usize>) {
    let mut starts = vec![0; rows + 1];
    for &(k, _) in pairs {
        starts[k + 1] += 1;
    }
    for k in 0..rows {
        starts[k + 1] += starts[k];
    }
    let (mut fill, mut items) = (starts.clone(), vec![0; pairs.len()]);
    for &(k, i) in pairs {
        items[fill[k]] = i;
        fill[k] += 1;
    }
    (starts, items)
}

impl Obstacles {
    /// The objects of the scene's state, indexed.
    pub fn new(scene: &State) -> Obstacles {
        let n = scene.objects().len();
        let polygons: Vec<ConvexPolygon> = (0..n).map(|i| scene.placed(i)).collect();
        let centres: Vec<Point> = scene.poses().iter().map(|p| p.point()).collect();
        let radii: Vec<Real> = scene.objects().iter().map(|o| scene.shapes()[o.shape].bounding_radius()).collect();
        let max_radius = radii.iter().copied().fold(5e-4, Real::max);
        let (mut lo, mut hi) = (Point::new(0.0, 0.0), Point::new(0.0, 0.0));
        if let Some(c0) = centres.first() {
            (lo, hi) = (*c0, *c0);
        }
        for c in &centres {
            (lo, hi) = (lo.inf(c), hi.sup(c));
        }
        let (w, h) = (hi.x - lo.x, hi.y - lo.y);
        let most = (CELLS_PER_OBJECT * n).max(1) as Real;
        let mut cell = (2.0 * max_radius).max((w * h / most).sqrt());
        // Objects along a line have no area: widen the cells until the count is bounded.
        while (w / cell + 1.0) * (h / cell + 1.0) > 4.0 * most {
            cell *= 2.0;
        }
        let (nx, ny) = ((w / cell).floor() as i64 + 1, (h / cell).floor() as i64 + 1);
        let mut grid = Obstacles {
            polygons,
            centres,
            radii,
            max_radius,
            origin: lo,
            cell,
            nx,
            ny,
            start: Vec::new(),
            members: Vec::new(),
        };
        let pairs: Vec<(usize, usize)> =
            grid.centres.iter().enumerate().map(|(i, c)| (grid.index(grid.cell_of(c)), i)).collect();
        (grid.start, grid.members) = compressed_rows((nx * ny) as usize, &pairs);
        grid
    }

    /// The cell holding `p`, clamped to the grid (every centre lies inside it).
    fn cell_of(&self, p: &Point) -> (i64, i64) {
        // Truncating a non-negative value is its floor, without a libm call (no SSE4.1).
        let x = ((p.x - self.origin.x) / self.cell).max(0.0) as i64;
        let y = ((p.y - self.origin.y) / self.cell).max(0.0) as i64;
        (x.min(self.nx - 1), y.min(self.ny - 1))
    }

    fn index(&self, (x, y): (i64, i64)) -> usize {
        (y * self.nx + x) as usize
    }

    /// The largest bounding radius of an object.
    pub(crate) fn max_radius(&self) -> Real {
        self.max_radius
    }

    /// Object `i`'s reference point and bounding radius.
    pub fn disc(&self, i: usize) -> (Point, Real) {
        (self.centres[i], self.radii[i])
    }

    /// Whether object `i`'s bounding disc comes closer than `gap` to a disc of `radius`
    /// about `centre`: only such objects can touch a footprint there.
    pub(crate) fn is_near(&self, i: usize, centre: &Point, radius: Real, gap: Real) -> bool {
        (self.centres[i] - centre).norm() < self.radii[i] + radius + gap
    }

    /// Every object whose centre lies in the axis-aligned box `[lo, hi]`, and some
    /// nearby ones, ascending.
    pub(crate) fn around_box(&self, lo: &Point, hi: &Point) -> Vec<usize> {
        let (x0, y0) = self.cell_of(lo);
        let (x1, y1) = self.cell_of(&Point::new(hi.x.max(lo.x), hi.y.max(lo.y)));
        let mut out = Vec::new();
        for cy in y0..=y1 {
            let row = self.index((x0, cy));
            out.extend_from_slice(&self.members[self.start[row]..self.start[row + (x1 - x0) as usize + 1]]);
        }
        out.sort_unstable();
        out
    }

    /// Objects (ascending index) whose polygon comes closer than `gap` to `shape` placed
    /// at `pose`; stops after `limit` of them. The placed polygon is only built when some
    /// object is near enough to matter.
    pub fn touching(&self, shape: &ConvexPolygon, pose: &Pose, gap: Real, limit: usize) -> Vec<usize> {
        let centre = pose.point();
        let radius = shape.bounding_radius();
        let reach = (radius + self.max_radius + gap).max(0.0);
        let lo = Point::new(centre.x - reach, centre.y - reach);
        let hi = Point::new(centre.x + reach, centre.y + reach);
        let near: Vec<usize> =
            self.around_box(&lo, &hi).into_iter().filter(|&i| self.is_near(i, &centre, radius, gap)).collect();
        self.touching_among(shape, pose, gap, limit, &near)
    }

    /// `touching`, given the objects (ascending) that `is_near` the footprint's disc.
    pub(crate) fn touching_among(
        &self,
        shape: &ConvexPolygon,
        pose: &Pose,
        gap: Real,
        limit: usize,
        near: &[usize],
    ) -> Vec<usize> {
        if near.is_empty() {
            return Vec::new();
        }
        let poly = shape.transformed(&pose.isometry());
        let mut hits = Vec::new();
        for &i in near {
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

#[cfg(test)]
mod tests {
    use super::*;
    use crate::generate::{generate, GenParams, Labels, Shapes};
    use proptest::prelude::*;

    proptest! {
        #![proptest_config(ProptestConfig::with_cases(256))]
        /// Twin: the grid finds exactly the objects that a test against every object finds,
        /// in ascending order, for footprints anywhere (on the pile, beside it, far off).
        #[test]
        fn touching_matches_every_object(
            seed in 0u64..1000, n in 1usize..120, cluster in 0.0..1.0f64,
            x in -1.5..1.5f64, y in -0.5..2.0f64, theta in 0.0..6.3f64,
            gap in 0.0..0.05f64, limit in 1usize..4, shape in 0usize..1000,
            at_object in 0usize..1000, dx in -0.08..0.08f64, dy in -0.08..0.08f64, near in proptest::bool::ANY,
        ) {
            let p = GenParams { n, shapes: Shapes::Mixed, labels: Labels::Unlabelled, cluster, seed, ..GenParams::default() };
            let scene = State::new(&generate(&p).unwrap()).unwrap();
            let obstacles = Obstacles::new(&scene);
            let shape = &scene.shapes()[shape % scene.shapes().len()];
            // Half the footprints right beside an object, where every neighbouring cell counts.
            let c = scene.pose(at_object % n).point();
            let pose = if near { Pose::new(c.x + dx, c.y + dy, theta) } else { Pose::new(x, y, theta) };
            let placed = shape.transformed(&pose.isometry());
            let want: Vec<usize> =
                (0..n).filter(|&i| placed.closer_than(&scene.placed(i), gap)).take(limit).collect();
            prop_assert_eq!(obstacles.touching(shape, &pose, gap, limit), want);
        }
    }

    /// Objects on one line, far apart on a huge table: the grid stays small, and queries
    /// anywhere (far off the objects too) find what a test of every object finds.
    #[test]
    fn collinear_objects_far_apart() {
        let poses = [[-9999.0, 1.0, 0.0], [0.0, 1.0, 0.0], [9999.0, 1.0, 0.0]];
        let scene = crate::scene::boxes_scene(0.001, &poses, vec![[0.5, 0.5], [1.0, 0.5], [1.0, 1.0]], [0.0, 1.0e4]);
        let obstacles = Obstacles::new(&scene);
        assert!(obstacles.start.len() <= 4 * CELLS_PER_OBJECT * 3 + 1, "{} cells", obstacles.start.len() - 1);
        let shape = &scene.shapes()[0];
        for x in [-1.0e5, -9999.0005, -5000.0, 0.0, 0.0004, 9999.0, 1.0e5] {
            for gap in [0.0, 0.002, 1.0] {
                let pose = Pose::new(x, 1.0, 0.3);
                let placed = shape.transformed(&pose.isometry());
                let want: Vec<usize> = (0..3).filter(|&i| placed.closer_than(&scene.placed(i), gap)).collect();
                assert_eq!(obstacles.touching(shape, &pose, gap, 3), want, "x = {x}, gap = {gap}");
            }
        }
        // A negative gap is not a query callers make, but it must not panic.
        assert!(obstacles.touching(shape, &Pose::new(0.0, 1.0, 0.0), -1.0, 3).is_empty());
    }
}
