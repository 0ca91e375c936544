//! What `plan` says on stderr while it works: a progress bar (step, J, elapsed time) once a
//! plan has taken about a second, and one summary line at the end, in the demo's words.
//! stdout stays the plan's alone.

use indicatif::{ProgressBar, ProgressDrawTarget, ProgressStyle};
use pushgrasp_core::{math::Real, Plan, Status, Step};
use std::sync::atomic::{AtomicBool, AtomicUsize, Ordering};
use std::sync::mpsc;
use std::thread::JoinHandle;
use std::time::Duration;

/// A plan shorter than this shows no bar (it would only flicker).
const SHOW_AFTER: Duration = Duration::from_secs(1);

/// The bar's length: the fraction of J removed, in thousandths.
const SCALE: u64 = 1000;

/// The progress bar of one planning run. It draws to stderr only, and only when stderr is a
/// terminal (indicatif's stderr target hides itself otherwise).
pub struct Progress {
    bar: ProgressBar,
    initial_cost: Real,
    steps: AtomicUsize,
    done: Option<mpsc::Sender<()>>,
    shower: Option<JoinHandle<()>>,
}

impl Progress {
    /// A bar that appears after [`SHOW_AFTER`] unless `quiet` (then it never does).
    pub fn new(initial_cost: Real, quiet: bool) -> Self {
        let bar = ProgressBar::with_draw_target(Some(SCALE), ProgressDrawTarget::hidden());
        let style = ProgressStyle::with_template("[{elapsed_precise}] {bar:30} {msg}").expect("template");
        bar.set_style(style);
        bar.set_message(format!("step 0, J {initial_cost:.3}"));
        let (done, shower) = if quiet {
            (None, None)
        } else {
            let (tx, rx) = mpsc::channel::<()>();
            let shown = bar.clone();
            // Until the plan has taken SHOW_AFTER; a closed channel means it is over.
            let shower = std::thread::spawn(move || {
                if rx.recv_timeout(SHOW_AFTER) == Err(mpsc::RecvTimeoutError::Timeout) {
                    shown.set_draw_target(ProgressDrawTarget::stderr());
                    shown.enable_steady_tick(Duration::from_millis(200));
                }
            });
            (Some(tx), Some(shower))
        };
        Self { bar, initial_cost, steps: AtomicUsize::new(0), done, shower }
    }

    /// Called after each executed step (`pushgrasp_core::Control::on_step`).
    pub fn step(&self, step: &Step) {
        let k = self.steps.fetch_add(1, Ordering::Relaxed) + 1;
        let removed = if self.initial_cost > 0.0 { 1.0 - step.cost_after / self.initial_cost } else { 1.0 };
        self.bar.set_position((removed.clamp(0.0, 1.0) * SCALE as Real) as u64);
        self.bar.set_message(format!("step {k}, J {:.3} (from {:.3})", step.cost_after, self.initial_cost));
    }

    /// Removes the bar (and stops it from appearing).
    pub fn finish(mut self) {
        drop(self.done.take());
        if let Some(shower) = self.shower.take() {
            // The thread only waits and switches the bar on; it cannot panic.
            let _ = shower.join();
        }
        self.bar.finish_and_clear();
    }
}

/// Set by the first Ctrl-C of a `plan`: the planner stops at the next step boundary.
static STOP: AtomicBool = AtomicBool::new(false);

/// Installs the Ctrl-C handler of `plan`: the first Ctrl-C asks the planner to stop after
/// the step under way (the partial plan is then written); a second one quits at once.
/// Returns the flag for `pushgrasp_core::Control::stop`, or `None` if no handler could be set.
pub fn stop_on_ctrl_c(progress: &Progress) -> Option<&'static AtomicBool> {
    let bar = progress.bar.clone();
    let handler = move || {
        if STOP.swap(true, Ordering::SeqCst) {
            bar.abandon();
            eprintln!("pushgrasp: interrupted twice: quit without writing the plan");
            std::process::exit(130);
        }
        bar.set_message("Ctrl-C: stopping after this step (Ctrl-C again quits without a plan)");
    };
    ctrlc::set_handler(handler).ok().map(|()| &STOP)
}

/// The one line that ends a plan: "24 actions (2 grasps, 22 pushes), transit 22.33 m,
/// J 19.680 -> 0.000, solved, planning 0.28 s", as the demo says it.
pub fn summary(plan: &Plan, seconds: Real) -> String {
    let outcome = match &plan.status {
        Status::Solved => "solved".to_string(),
        Status::OutOfActions { limit } => format!("NOT solved (stopped at the limit of {limit} actions)"),
        Status::Stuck { reason } => format!("NOT solved (stuck: {reason})"),
        Status::Interrupted => "NOT solved (interrupted)".to_string(),
        other => format!("NOT solved ({other:?})"),
    };
    format!(
        "{} ({}, {}),{} transit {:.2} m, J {:.3} -> {:.3}, {outcome}, planning {seconds:.2} s",
        count(plan.steps.len(), "action"),
        count(plan.grasps(), "grasp"),
        count(plan.pushes(), "push"),
        arm_motion(plan),
        plan.transit(),
        plan.initial_cost,
        plan.final_cost(),
    )
}

/// " arm motion 30.7 s," for a plan of an arm scene (its steps carry joint paths), else "".
pub fn arm_motion(plan: &Plan) -> String {
    if plan.steps.iter().any(|s| s.motion.is_some()) {
        format!(" arm motion {:.1} s,", plan.duration())
    } else {
        String::new()
    }
}

/// "1 grasp", "2 grasps", "0 pushes".
pub fn count(n: usize, noun: &str) -> String {
    match (n, noun.ends_with('h') || noun.ends_with('s')) {
        (1, _) => format!("1 {noun}"),
        (_, true) => format!("{n} {noun}es"),
        _ => format!("{n} {noun}s"),
    }
}
