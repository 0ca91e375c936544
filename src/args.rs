//! The planner's command-line arguments that `plan`, `next`, `serve` and `run` share, and the
//! value checks every command's flags use: a leaf that subcommands import (never cli.rs).

use clap::ValueEnum;
use pushgrasp_core::{Branching, PlanOptions, PushOptions, PushSearch, RateBy};

/// Options shared by `plan`, `next` and `serve`.
#[derive(Debug, clap::Args)]
pub(crate) struct PlannerArgs {
    /// High-level horizon H (1 = greedy by J_rate; H > 1 searches H actions ahead).
    #[arg(long, value_name = "H", default_value_t = PlanOptions::default().horizon, value_parser = at_least_one)]
    horizon: usize,
    /// Use grasps only (the paper's baseline).
    #[arg(long)]
    grasp_only: bool,
    /// No high level (the baseline of the paper's second experiment): G or P by the low-level
    /// planners' larger reduction of J, without transit, region focus or physics in the choice.
    #[arg(long, conflicts_with_all = ["horizon", "branching", "time_budget", "rate_by", "per_misplaced", "motion_rerank"])]
    low_level_only: bool,
    /// How pushes are searched: the exact planner, or dense sampling (an ablation).
    #[arg(long, value_enum, default_value_t = SearchArg::Exact)]
    push_search: SearchArg,
    /// The high-level search's branching (H > 1): G, P and every G_j, P_j (`all`); per
    /// region only the better of G_j and P_j (the paper's cheaper variant); both with the
    /// greedy step's choice weighed at the root. `paper`: the paper's tree exactly, every
    /// G_j and P_j (2T), no G, P or runners-up.
    #[arg(long, value_enum, default_value_t = BranchingArg::All)]
    branching: BranchingArg,
    /// What J_rate divides a cost reduction by: metres of end-effector transit (the
    /// paper's metric) or seconds of motion (the arm's timing applied to the end
    /// effector's path). Default: time on a scene with an arm, not fully labelled, when the
    /// plan pushes; else transit.
    #[arg(long, value_enum)]
    rate_by: Option<RateByArg>,
    /// Metres of J that each object outside its assigned region adds in the greedy
    /// step's choice (H = 1): an action is rated by (ΔJ + M Δm) / transit (or seconds),
    /// m the objects outside their regions, so that one which leaves objects just short of
    /// a border (each then costs a further action) rates lower. 0 is the paper's J_rate.
    /// Default: 0.05 where `--rate-by` defaults to time, else 0. Not in the paper.
    #[arg(long, value_name = "M", value_parser = non_negative)]
    per_misplaced: Option<f64>,
    /// With J_rate by time on an arm (the default there unless C = N): how many of the best candidates by estimated
    /// seconds the greedy step (H = 1) rates again by the seconds of their real joint paths
    /// from where the arm is (in `next` and `serve` the joints given, else where the
    /// answer's path starts); 0, the default: the estimate alone. Not in the paper.
    #[arg(long, value_name = "K", default_value_t = PlanOptions::default().motion_rerank, value_parser = whole::<usize>)]
    motion_rerank: usize,
    /// Seconds the high-level search may take per decision; when it runs out the best
    /// action found so far is taken and the plan's step records `out_of_time`.
    #[arg(long, value_name = "SECONDS", value_parser = non_negative)]
    time_budget: Option<f64>,
    /// Plan on one thread: the tree search, the push planner and the physics of the
    /// candidate pushes (the result is the same).
    #[arg(long)]
    serial: bool,
    /// Runner-up pushes that the greedy step (H = 1, and the root of a search) also plays
    /// in physics and judges by J_rate: of the 4K next best after P by model reduction,
    /// the K with the best model reduction per transit; 0 keeps to G, G_j, P and P_j. The
    /// dense push search (`--push-search dense`) has none.
    #[arg(long, value_name = "K", default_value_t = PlanOptions::default().runners_up, value_parser = whole::<usize>)]
    runners_up: usize,
    /// Where physics or the reach margins refuse some of the runner-up pushes played, play
    /// the pool's next ones (by model J_rate) in their place until `--runners-up` are taken
    /// or the pool is spent (`--refill-runners-up=false`: never). Default: on where
    /// `--rate-by` defaults to time, else off. Not in the paper.
    #[arg(long, value_name = "BOOL", num_args = 0..=1, require_equals = true, default_missing_value = "true")]
    refill_runners_up: Option<bool>,
    /// Metres inside the reachable set where every object a push moves must end, as
    /// predicted, unless it started nearer the edge: a margin for the real push's
    /// difference from the prediction, so that no object leaves reach (0: reachable is enough).
    /// Default 0.02; 0.06 in `run --world 3d`'s closed loop, whose pushes differ more.
    #[arg(long, value_name = "M", value_parser = non_negative)]
    pub(crate) reach_margin: Option<f64>,
    /// Number of push directions D.
    #[arg(long, value_name = "D", default_value_t = PushOptions::default().directions, value_parser = at_least_one)]
    directions: usize,
    /// Accepted for the contract (FORMATS.md), but it seeds nothing: the planner makes no
    /// random choice (ties are broken in a fixed order, buffer locations are a fixed
    /// lattice), so every seed gives the same plan; giving one prints a note saying so.
    #[arg(long, value_name = "S", value_parser = whole::<u64>)]
    pub(crate) seed: Option<u64>,
    /// Refuse a scene with a field this version does not know (exit 2) instead of warning
    /// about each one and ignoring it.
    #[arg(long)]
    pub(crate) strict: bool,
}

#[derive(Clone, Copy, Debug, ValueEnum)]
pub(crate) enum RateByArg {
    Transit,
    Time,
}

#[derive(Clone, Copy, Debug, ValueEnum)]
pub(crate) enum BranchingArg {
    All,
    BestPerRegion,
    Paper,
}

#[derive(Clone, Copy, Debug, ValueEnum)]
pub(crate) enum SearchArg {
    Exact,
    Dense,
}

/// A whole number at least 0.
pub(crate) fn whole<T: std::str::FromStr>(s: &str) -> Result<T, String> {
    s.trim().parse::<T>().map_err(|_| "must be a whole number at least 0".into())
}

pub(crate) fn at_least_one(s: &str) -> Result<usize, String> {
    match whole::<usize>(s) {
        Ok(0) | Err(_) => Err("must be a whole number at least 1".into()),
        Ok(h) => Ok(h),
    }
}

/// A finite number (not NaN, not infinite).
pub(crate) fn finite(s: &str) -> Result<f64, String> {
    match s.trim().parse::<f64>() {
        Ok(x) if x.is_finite() => Ok(x),
        Ok(_) => Err("must be a finite number".into()),
        Err(_) => Err("must be a number".into()),
    }
}

pub(crate) fn non_negative(s: &str) -> Result<f64, String> {
    match finite(s) {
        Ok(m) if m >= 0.0 => Ok(m),
        _ => Err("must be a finite number at least 0".into()),
    }
}

pub(crate) fn options(p: &PlannerArgs) -> PlanOptions {
    PlanOptions {
        grasp_only: p.grasp_only,
        low_level_only: p.low_level_only,
        horizon: p.horizon,
        branching: match p.branching {
            BranchingArg::All => Branching::All,
            BranchingArg::BestPerRegion => Branching::BestPerRegion,
            BranchingArg::Paper => Branching::Paper,
        },
        time_budget: p.time_budget,
        rate_by: p.rate_by.map(|r| match r {
            RateByArg::Transit => RateBy::Transit,
            RateByArg::Time => RateBy::Time,
        }),
        per_misplaced: p.per_misplaced,
        motion_rerank: p.motion_rerank,
        parallel: !p.serial,
        runners_up: p.runners_up,
        refill_runners_up: p.refill_runners_up,
        reach_margin: p.reach_margin.unwrap_or(PlanOptions::default().reach_margin),
        push: PushOptions {
            directions: p.directions,
            parallel: !p.serial,
            search: match p.push_search {
                SearchArg::Exact => PushSearch::Exact,
                SearchArg::Dense => PushSearch::Dense,
            },
            ..PushOptions::default()
        },
        ..PlanOptions::default()
    }
}
