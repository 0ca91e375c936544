//! What every push planner shares: the options, a push and the choice (P, every P_j,
//! runners-up) it returns, a bar placement (candidate), and the per-state setup (placed
//! polygons, the model's frames per direction, the reach limits of a travel).

use crate::cost::Cost;
use crate::math::{unit, Point, Real, Vector};
use crate::polygon::ConvexPolygon;
use crate::push::model::Frame;
#[cfg(test)]
use crate::reach::Reachability;
use crate::scene::State;

/// How pushes are searched.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum PushSearch {
    /// The exact semi-discrete enumeration (the paper's method).
    Exact,
    /// Dense sampling of bar position and distance under the same model (an ablation).
    Dense,
}

/// Push planner settings.
#[derive(Clone, Debug)]
pub struct PushOptions {
    /// D, the number of evenly spaced push directions.
    pub directions: usize,
    /// Exact enumeration (the paper's) or dense sampling.
    pub search: PushSearch,
    /// Sample spacing of the dense search, metres.
    pub dense_step: Real,
    /// How much further (m) a push goes while its objective stays optimal: once every
    /// moved object is inside its region the objective is flat, and stopping at the
    /// first optimal distance leaves objects on the border, where physics' small
    /// deviations put them back outside.
    pub overshoot: Real,
    /// How many runner-up overall pushes to return besides P, the next best by model
    /// reduction (the planner's greedy step plays some of them in physics too, see
    /// `PlanOptions::runners_up`; there 0 means its default pool); 0 for the paper's
    /// decision, P and every P_j.
    pub alternatives: usize,
    /// Enumerate the directions in parallel (rayon); the candidates, and so the choice,
    /// are the serial ones.
    pub parallel: bool,
}

impl Default for PushOptions {
    fn default() -> Self {
        Self {
            directions: 16,
            search: PushSearch::Exact,
            dense_step: 0.01,
            overshoot: 0.05,
            alternatives: 0,
            parallel: true,
        }
    }
}

/// One push as the model predicts it.
#[derive(Clone, Debug, PartialEq)]
pub struct Push {
    /// The bar's centre where the push begins (metres).
    pub start: Point,
    /// The push direction, a unit vector.
    pub direction: Vector,
    /// How far the bar moves (metres).
    pub distance: Real,
    /// Model reduction of J, assignment fixed: sum over affected objects.
    pub reduction: Real,
    /// Model reduction of the focused region's share (equals `reduction` for P).
    pub focused_reduction: Real,
    /// Objects the model moves (ascending index) and how far along `direction`.
    pub moved: Vec<(usize, Real)>,
}

/// P and every P_j.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct PushChoice {
    /// P: the push that lowers J the most under the model, if any does.
    pub overall: Option<Push>,
    /// P_j for each region j.
    pub per_region: Vec<Option<Push>>,
    /// The next best overall pushes by model reduction (best first), for the caller to
    /// judge by physics and transit; at most `PushOptions::alternatives`.
    pub runners_up: Vec<Push>,
}

/// A bar placement with its affected objects and their compression distances.
pub(crate) struct BarPlacement {
    pub dir: usize,
    pub alpha: Real,
    pub beta: Real,
    /// Longest bar travel ([`travel_limit`]): reach along the line, no moved object leaves
    /// reach, and none that tips is moved.
    pub max_travel: Real,
    pub affected: Vec<usize>,
    pub dbar: Vec<Real>,
}

/// Candidates in the order the exact choice evaluates them: bound descending, ties in
/// enumeration order.
pub(crate) trait Ordered {
    /// The next candidate's bound and index (for [`Ordered::get`]), if its bound is above
    /// `floor`; `None` when no candidate left is (the choice's thresholds only rise).
    fn next_above(&mut self, floor: Real) -> Option<(Real, usize)>;
    fn get(&self, k: usize) -> &BarPlacement;
}

/// The push planner's shared setup: placed polygons, the assignment, reach limits.
pub(crate) struct Setup<'a> {
    pub scene: &'a State,
    pub cost: &'a Cost,
    pub polygons: Vec<ConvexPolygon>,
    pub frames: Vec<Frame>,
    /// Per direction and object: the most the object's cost can drop when pushed along d
    /// (its share minus the distance from the ray to its region).
    pub gain: Vec<Vec<Real>>,
}

/// Distance from the ray `o + u d` (u >= 0) to a convex polygon: 0 if it meets it, else
/// attained at the ray's origin or at one of the polygon's vertices.
fn ray_distance(poly: &ConvexPolygon, o: &Point, d: &Vector) -> Real {
    use parry2d_f64::query::{Ray, RayCast};
    if poly.parry().intersects_local_ray(&Ray::new(*o, *d), Real::MAX) {
        return 0.0;
    }
    poly.vertices()
        .iter()
        .map(|v| {
            let u = (v - o).dot(d).max(0.0);
            (v - (o + d * u)).norm()
        })
        .fold(poly.distance(o), Real::min)
}

impl<'a> Setup<'a> {
    pub fn new(scene: &'a State, cost: &'a Cost, directions: usize) -> Setup<'a> {
        let polygons: Vec<ConvexPolygon> = (0..scene.objects().len()).map(|i| scene.placed(i)).collect();
        let frames: Vec<Frame> = (0..directions)
            .map(|k| Frame::new(&polygons, unit(std::f64::consts::TAU * k as Real / directions as Real)))
            .collect();
        let gain = frames
            .iter()
            .map(|f| {
                (0..scene.objects().len())
                    .map(|i| {
                        let share = cost.share(i);
                        if share <= 0.0 {
                            return 0.0;
                        }
                        let region = &scene.regions()[cost.region[i]].polygon;
                        (share - ray_distance(region, &scene.pose(i).point(), &f.d)).max(0.0)
                    })
                    .collect()
            })
            .collect();
        Setup { scene, cost, polygons, frames, gain }
    }

    /// The largest bar travel from `start` along the frame's d ([`travel_limit`]): reach
    /// along the line, no affected object pushed out of reach (the paper's third
    /// limitation), and none that tips moved.
    #[cfg(test)]
    pub fn max_travel(&self, dir: usize, start: &Point, affected: &[usize], dbar: &[Real]) -> Option<Real> {
        let d = self.frames[dir].d;
        let (_, line) = self.scene.reach().range(start, &d)?;
        let ext = |i: usize| self.scene.reach().range(&self.scene.pose(i).point(), &d).map(|r| r.1);
        travel_limit(self.scene, line, affected, dbar, ext)
    }

    /// Upper bound of a candidate's reduction (of the objects assigned to `region`, or of
    /// all): nothing gets closer than it moves, nor closer than its ray comes to its region.
    pub fn bound(&self, c: &BarPlacement, region: Option<usize>) -> Real {
        let gain = &self.gain[c.dir];
        c.affected
            .iter()
            .zip(&c.dbar)
            .filter(|(&i, _)| region.is_none_or(|j| self.cost.region[i] == j))
            .map(|(&i, &db)| gain[i].min((c.max_travel - db).max(0.0)))
            .sum()
    }

    pub fn push(&self, c: &BarPlacement, s: Real, reduction: Real, focused_reduction: Real) -> Push {
        let f = &self.frames[c.dir];
        let mut moved: Vec<(usize, Real)> =
            c.affected.iter().zip(&c.dbar).filter(|(_, &db)| s > db).map(|(&i, &db)| (i, s - db)).collect();
        moved.sort_by_key(|m| m.0);
        Push { start: f.point(c.alpha, c.beta), direction: f.d, distance: s, reduction, focused_reduction, moved }
    }
}

/// The longest bar travel: `line`, the reach along the line beyond the start, cut so that
/// no affected object (compression distances `dbar`) is carried beyond its own forward
/// reach `ext(i)` (`None` if some object has none, one that tips too: the exact planner's
/// sweep drops those candidates before compressing), and so that none the bar may tip over
/// (`scene.tips`) moves at all: the bar stops where the model says it would start to carry
/// one (beyond the paper, whose cubes never tip; physics refuses what the model misses, see
/// `outcome::played`).
pub(crate) fn travel_limit(
    scene: &State,
    line: Real,
    affected: &[usize],
    dbar: &[Real],
    mut ext: impl FnMut(usize) -> Option<Real>,
) -> Option<Real> {
    let mut b = line;
    for (&i, &db) in affected.iter().zip(dbar) {
        let ahead = ext(i)?;
        b = b.min(if scene.tips(i) { db } else { db + ahead });
    }
    Some(b.max(0.0))
}
