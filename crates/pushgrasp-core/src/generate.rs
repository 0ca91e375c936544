//! Seeded scenes like the paper's experiments (§7). (Being written.)

use crate::math::Real;
use crate::scene::SceneDesc;

/// How objects are labelled (paper §7).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Labels {
    /// C = 1, capacity N/T per region (rounded up).
    Unlabelled,
    /// C = N: each object its own category, capacity 1 in one region.
    Labelled,
    /// C = 2, capacities 0.8 N/T and 0.2 N/T per region (rounded up).
    Mixed,
}

/// Object shapes.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Shapes {
    /// 5 cm cubes (the paper's bricks), `size` wide.
    Cubes,
    /// A seeded mix of convex polygons (triangles to hexagons, boxes), about `size` wide.
    Mixed,
}

/// Parameters of [`generate`].
#[derive(Clone, Debug)]
pub struct GenParams {
    pub n: usize,
    /// T, 1 to 4.
    pub regions: usize,
    pub labels: Labels,
    pub shapes: Shapes,
    /// Object size in metres (default 0.05).
    pub size: Real,
    /// How tightly objects are clustered: 0 spread over the work area, 1 packed tightly.
    pub cluster: Real,
    pub seed: u64,
}

impl Default for GenParams {
    fn default() -> Self {
        Self { n: 50, regions: 2, labels: Labels::Unlabelled, shapes: Shapes::Cubes, size: 0.05, cluster: 0.5, seed: 0 }
    }
}

/// Why parameters cannot make a scene.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
#[non_exhaustive]
pub enum GenError {
    #[error("{param}: {problem}")]
    BadParam { param: &'static str, problem: String },
}

/// A seeded scene; the same parameters always give the same scene.
pub fn generate(p: &GenParams) -> Result<SceneDesc, GenError> {
    Err(GenError::BadParam { param: "n", problem: format!("generator not written yet ({})", p.n) })
}
