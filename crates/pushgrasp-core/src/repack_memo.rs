//! The decisions of a repack's play-out, remembered between the decisions of one run
//! (`planner::fallback`, issue 22).
//!
//! A repack is taken only if the planner's own next decisions, played out, bring J down;
//! the plan then follows that continuation, and each of its decisions that reached the
//! repack played out the tail of the play-out before it again: quadratic in the
//! continuation's length (fuzz seed 3081: 27 s of CPU, docs/results/fuzz.md). A play-out's
//! decision is a pure function of the state, where the arm is and the repack's key (the
//! scene, options and simulator are the run's), so it is kept here by those, bit for bit.
//! And once a play-out is accepted, the plan's own decision at each state on the way is
//! that play-out's decision there (ARCHITECTURE.md, Progress: each of them, checked, plays
//! out this one's tail, or takes a move before the repack's, as the play-out's decision
//! did), so those are answered from here. Both are what deciding would give: a plan, a
//! warm session and a fresh `decide` answer the same (tested).

use crate::math::{Point, Pose};
use crate::outcome::Outcome;
use crate::scene::State;
use std::collections::HashMap;
use std::sync::Mutex;

/// A state's poses and the end effector's position, bits.
pub(crate) type StateKey = (Vec<u64>, [u64; 2]);

/// The key of `scene`'s state with the end effector at `ee`.
pub(crate) fn state_key(scene: &State, ee: &Point) -> StateKey {
    (scene.poses().iter().flat_map(Pose::bits).collect(), [ee.x.to_bits(), ee.y.to_bits()])
}

/// A play-out's decision at a state (`None`: no action), and whether it lies on an
/// accepted play-out's way (then it is the plan's decision there too).
#[derive(Clone)]
struct Entry {
    decided: Option<Outcome>,
    accepted: bool,
}

/// The play-out decisions of the last repack looked at: its key and, by state, what the
/// planner decided there. Only one repack's are kept: an accepted play-out's repack moves
/// all have its key (one of another key ends a play-out), so the decisions along its
/// continuation look up only its own.
#[derive(Default)]
pub(crate) struct RepackMemo {
    entries: Mutex<(u64, HashMap<StateKey, Entry>)>,
}

impl RepackMemo {
    /// The play-out decision of repack `repack` at state `at`: the kept one, else
    /// `decide()`'s, kept if `pure()` says, once it is made, that it is a function of its
    /// key (no time budget cut it, no stop flag).
    pub(crate) fn decision(
        &self,
        repack: u64,
        at: &StateKey,
        decide: impl FnOnce() -> Option<Outcome>,
        pure: impl FnOnce() -> bool,
    ) -> Option<Outcome> {
        {
            let entries = self.entries.lock().expect("repack memo");
            if entries.0 == repack {
                if let Some(hit) = entries.1.get(at) {
                    return hit.decided.clone();
                }
            }
        }
        // Decided with the lock released: a decision takes long.
        let decided = decide();
        if pure() {
            let mut entries = self.entries.lock().expect("repack memo");
            if entries.0 != repack {
                *entries = (repack, HashMap::new());
            }
            entries.1.insert(at.clone(), Entry { decided: decided.clone(), accepted: false });
        }
        decided
    }

    /// Repack `repack`'s play-out through the states `way` was accepted: their kept
    /// decisions are the plan's own there.
    pub(crate) fn accept(&self, repack: u64, way: &[StateKey]) {
        let mut entries = self.entries.lock().expect("repack memo");
        if entries.0 == repack {
            for at in way {
                if let Some(e) = entries.1.get_mut(at) {
                    e.accepted = true;
                }
            }
        }
    }

    /// The plan's decision at `at` if it lies on an accepted play-out's way.
    pub(crate) fn accepted(&self, at: &StateKey) -> Option<Outcome> {
        let entries = self.entries.lock().expect("repack memo");
        entries.1.get(at).filter(|e| e.accepted).and_then(|e| e.decided.clone())
    }
}
