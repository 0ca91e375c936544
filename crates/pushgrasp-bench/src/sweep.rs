//! The paper's sweep on arms (issue 21): N = 50 to 200, T = 2, on the TX90 with small cubes
//! and on the UR10 (tests/data/ur10.urdf, built in) with the paper's 5 cm cubes; the scenes
//! `bench arm` and `bench execute` plan and execute.

use anyhow::{anyhow, Result};
use pushgrasp_core::arm::{Arm, Chain, Heights};
use pushgrasp_core::{generate_on_site, GenParams, Labels, PlanOptions, Rating, Shapes};
use pushgrasp_core::{ArmModel, ReachDesc, SceneDesc, DEFAULT_TOOL};
use pushgrasp_core::{ArmRegions, ArmSite};
use std::sync::OnceLock;

/// The sweep's N.
pub const SWEEP_N: [usize; 4] = [50, 100, 150, 200];

/// `--arm-regions`: `spread` or `side-by-side`.
pub fn parse_regions(s: &str) -> Result<ArmRegions> {
    match s {
        "spread" => Ok(ArmRegions::Spread),
        "side-by-side" => Ok(ArmRegions::SideBySide),
        other => Err(anyhow!("--arm-regions {other:?}: expected spread or side-by-side")),
    }
}

/// How the sweep's tables and charts name a layout: nothing for the default.
pub fn regions_note(regions: ArmRegions) -> &'static str {
    match regions {
        ArmRegions::Spread => "",
        ArmRegions::SideBySide => ", regions side by side",
    }
}

/// What the sweep's file names add for a layout, so that one `--out` holds both.
pub fn regions_file(regions: ArmRegions) -> &'static str {
    match regions {
        ArmRegions::Spread => "",
        ArmRegions::SideBySide => "-side-by-side",
    }
}

/// The UR10's URDF, shipped in tests/data.
const UR10_URDF: &str = include_str!("../../../tests/data/ur10.urdf");

/// Which J_rate the sweep's plans use (`--rating`), so that the arm's defaults can be
/// measured against the paper's in one build.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum RatingRule {
    /// The scene's defaults (`PlanOptions::for_scene`).
    Scene,
    /// `Rating::PAPER` (by transit, no κ, no refill) for every plan.
    Paper,
    /// `Rating::ARM` (by time, κ, refill) for every plan with pushes, labelled or not; grasps
    /// alone keep the scene's.
    Arm,
}

impl RatingRule {
    /// `scene`, `paper` or `arm`.
    pub fn parse(s: &str) -> Result<RatingRule> {
        match s {
            "scene" => Ok(RatingRule::Scene),
            "paper" => Ok(RatingRule::Paper),
            "arm" => Ok(RatingRule::Arm),
            other => Err(anyhow!("--rating {other:?}: expected scene, paper or arm")),
        }
    }

    /// `opts` with this rule's rating set.
    pub fn apply(self, opts: PlanOptions) -> PlanOptions {
        match self {
            RatingRule::Paper => opts.rated(Rating::PAPER),
            RatingRule::Arm if !opts.grasp_only && !opts.low_level_only => opts.rated(Rating::ARM),
            RatingRule::Scene | RatingRule::Arm => opts,
        }
    }
}

/// One arm of the sweep and its cubes.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum SweepArm {
    /// The built-in TX90 with 2 cm cubes.
    Tx90,
    /// The UR10 with 5 cm cubes.
    Ur10,
}

impl SweepArm {
    pub const ALL: [SweepArm; 2] = [SweepArm::Tx90, SweepArm::Ur10];

    pub fn name(self) -> &'static str {
        match self {
            SweepArm::Tx90 => "TX90",
            SweepArm::Ur10 => "UR10",
        }
    }

    /// The cubes' edge (m).
    pub fn size(self) -> f64 {
        match self {
            SweepArm::Tx90 => 0.02,
            SweepArm::Ur10 => 0.05,
        }
    }

    /// The tool's heights: a small cube is grasped at its top and pushed at half its
    /// height (FORMATS.md: push_z below an object's top; the bar then presses at mid-height
    /// and does not topple it), the 5 cm cubes at the defaults.
    pub fn heights(self) -> Heights {
        let d = Heights::default();
        let s = self.size();
        if s < d.grasp {
            Heights { grasp: s, push: s / 2.0, transit: d.transit }
        } else {
            d
        }
    }

    fn model(self) -> Result<ArmModel> {
        Ok(match self {
            SweepArm::Tx90 => ArmModel::Builtin("tx90".into()),
            SweepArm::Ur10 => {
                let chain = pushgrasp_urdf::chain_from_urdf(UR10_URDF, "tool0", "tests/data/ur10.urdf")
                    .map_err(|e| anyhow!("the UR10's URDF: {e}"))?;
                ArmModel::Chain { chain, source: "tests/data/ur10.urdf".into(), tip: "tool0".into() }
            }
        })
    }

    /// The arm's site at its heights, built once.
    fn site(self) -> Result<&'static ArmSite> {
        static SITES: [OnceLock<ArmSite>; 2] = [OnceLock::new(), OnceLock::new()];
        let cell = &SITES[self as usize];
        if let Some(s) = cell.get() {
            return Ok(s);
        }
        let chain = match self.model()? {
            ArmModel::Chain { chain, .. } => chain,
            _ => Chain::tx90(),
        };
        let arm = Arm::new(chain, [0.0, -0.1], 0.0, 0.0, DEFAULT_TOOL);
        let site = ArmSite::new(&arm, self.heights()).map_err(|e| anyhow!("{}: {e}", self.name()))?;
        Ok(cell.get_or_init(|| site))
    }

    /// The sweep's scene: N cubes, T = 2 placed as `regions` says, these labels and seed,
    /// the heights written.
    pub fn scene(self, n: usize, labels: Labels, seed: u64, regions: ArmRegions) -> Result<SceneDesc> {
        let p = GenParams {
            n,
            regions: 2,
            labels,
            shapes: Shapes::Cubes,
            size: self.size(),
            seed,
            arm_regions: regions,
            ..GenParams::default()
        };
        let mut desc = generate_on_site(&p, self.site()?, self.model()?)?;
        let (h, d) = (self.heights(), Heights::default());
        if let ReachDesc::Arm(a) = &mut desc.reach {
            if h != d {
                a.grasp_z = Some(h.grasp);
                a.push_z = Some(h.push);
            }
        }
        Ok(desc)
    }
}
