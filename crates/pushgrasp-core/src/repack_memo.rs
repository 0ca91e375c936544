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

use crate::math::Point;
use crate::outcome::Outcome;
use crate::scene::State;
use std::collections::HashMap;
use std::sync::Mutex;

/// A state's poses and the end effector's position, bits.
pub(crate) type StateKey = (Vec<u64>, [u64; 2]);

/// The key of `scene`'s state with the end effector at `ee`.
pub(crate) fn state_key(scene: &State, ee: &Point) -> StateKey {
    (scene.pose_bits(), [ee.x.to_bits(), ee.y.to_bits()])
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

#[cfg(test)]
mod tests {
    use super::*;
    use crate::math::Pose;
    use crate::plan::Action;

    /// One box in a square, and a decision that sets it down at `x`.
    fn scene() -> State {
        crate::scene::boxes_scene(
            0.05,
            &[[0.6, 0.0, 0.0]],
            vec![[0.5, -0.25], [1.0, -0.25], [1.0, 0.25], [0.5, 0.25]],
            [0.1, 2.0],
        )
    }

    fn set_down(scene: &State, x: f64) -> Outcome {
        let to = Pose::new(x, 0.0, 0.0);
        let action = Action::Grasp { object: 0, from: scene.pose(0), to };
        Outcome { action, state: vec![to], cost_after: 0.0, transit: 0.0, seconds: 0.0, region: None }
    }

    fn x(o: &Option<Outcome>) -> Option<f64> {
        o.as_ref().map(|o| o.state[0].x)
    }

    /// A kept decision is returned without deciding again, by its repack's key, the state
    /// and where the arm is, bit for bit; one that is not pure is not kept; only an accepted
    /// way's decisions answer the plan, and another repack's key forgets the last one's.
    /// Catches a key without the end effector or the repack, `pure` not read, `accepted`
    /// answering what no accepted play-out passed through, and two repacks' entries mixed.
    #[test]
    fn decisions_are_kept_by_state_and_repack_and_answer_only_on_an_accepted_way() {
        let (s, memo) = (scene(), RepackMemo::default());
        let (a, b) = (state_key(&s, &Point::new(0.0, 0.0)), state_key(&s, &Point::new(0.0, 1e-12)));
        let never = || -> Option<Outcome> { panic!("decided again") };
        assert_eq!(x(&memo.decision(7, &a, || Some(set_down(&s, 0.7)), || true)), Some(0.7));
        assert_eq!(x(&memo.decision(7, &a, never, || true)), Some(0.7));
        // Another end effector position is another state; a decision a stop cut short is not kept.
        assert_eq!(x(&memo.decision(7, &b, || Some(set_down(&s, 0.8)), || false)), Some(0.8));
        assert_eq!(x(&memo.decision(7, &b, || Some(set_down(&s, 0.9)), || true)), Some(0.9));
        // Kept but not on an accepted way: not the plan's answer.
        assert!(memo.accepted(&a).is_none() && memo.accepted(&b).is_none());
        memo.accept(7, std::slice::from_ref(&a));
        assert_eq!(x(&memo.accepted(&a)), Some(0.7));
        assert!(memo.accepted(&b).is_none(), "b is off the accepted way");
        // Accepting under another key marks nothing; a decision of another repack forgets
        // the last one's, accepted or not.
        memo.accept(8, std::slice::from_ref(&b));
        assert!(memo.accepted(&b).is_none());
        assert_eq!(x(&memo.decision(8, &a, || Some(set_down(&s, 0.6)), || true)), Some(0.6));
        assert!(memo.accepted(&a).is_none());
        assert_eq!(x(&memo.decision(8, &b, || Some(set_down(&s, 0.5)), || true)), Some(0.5), "7's entries forgotten");
    }
}
