//! The fallback's caps: how much of each of its searches a decision may spend before it
//! gives up. Each bounds a decision's cost; below, how often each bound a search.
//!
//! Measured (issue 24) with the cases of `tests/fuzz_planner.rs` (6000 seeds, at most 10
//! objects), `tests/complete.rs` and `tests/rearrange.rs`, on the value each had when it
//! was written (plans are byte-identical to before the caps were named):
//! - the tidy move: the first candidate re-solved was always taken (370 moves, up to 530
//!   candidates each), since its J was predicted exactly;
//! - parking: 126 taken, the parked object at most the 6th of those tried (3 times), its
//!   spot at most the 4th of that object's; the play-out reached a lower (J, V) within 3
//!   decisions (once; 0 to 2 in the other 125);
//! - the overhang: 113 objects searched, 62 moves taken; the scan stopped at the cap of 16
//!   free poses for 5 objects.
//!
//! And at the neighbour values, each cap alone (the caps read from the environment in a
//! build not committed), the CI fuzzer's 2000 cases (`tests/fuzz_planner.rs`) end stuck
//! exactly as `fuzz::STUCK_SEEDS` lists, but with 5 parking objects: seed 768 then ends
//! stuck. Unchanged: 1 tidy try; 15 or 17 overhang poses; 1 or 3 parking spots; 7 parking
//! objects; a 2T + 3 play-out. (No play-out at all leaves seeds 22, 768 and 792 stuck.)
//! Only stuck or not was compared, not the plans.

/// The caps of the make-room fallback (`make_room.rs`, `park.rs`, `overhang.rs`, and the
/// planner's play-out of a parking). Not user options: they bound work, and only tests
/// set other values (to show what the next value changes).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub(crate) struct FallbackCaps {
    /// Candidate tidy moves re-solved at most (best first) before giving up. Each try
    /// re-solves J; the move's J is predicted exactly (the move deltas, as the grasp
    /// planner's J_post), so a try fails only by rounding and the first is taken
    /// (measured: always); 64 bounds a decision with no tidy move to 64 solves.
    pub most_tries: usize,
    /// Free poses of the overhang's scan at most per misplaced object, each re-solved for
    /// J, the best J_rate taken: bounds the last resort to 16 solves an object (reached
    /// for 5 of the 113 objects measured).
    pub overhang_free: usize,
    /// Buffers kept per object to park, by each of two orders (nearest its assigned region,
    /// nearest itself): two, so that a spot whose play-out fails has a second by each
    /// order; measured, the spot taken was at most the 4th an object had (2 x 2 kept).
    pub park_spots: usize,
    /// Objects tried for parking at most (the cycle's misplaced objects first, by the
    /// value of parking them, then those lying askew). Every candidate spot is played out
    /// before one is taken, the fallback's costliest step, so at most 6 x 2 x 2 are;
    /// measured, the object parked was the 6th tried in 3 of 126 parkings: 5 would have
    /// changed those plans.
    pub park_objects: usize,
    /// The play-out of a parking: the planner's own next `play_out_per_region` T +
    /// `play_out_extra` decisions (T regions), stopping at the first state lower in (J, V).
    /// A k-cycle of one-slot regions (k <= T) is undone in k decisions after the parking,
    /// and its J is already lower after the first; 2T + 4, set when parking was written,
    /// leaves room for tidy moves on the way and is far more than needed: measured, a
    /// lower (J, V) came within 3 decisions (0 to 2 in 125 of 126 parkings).
    pub play_out_per_region: usize,
    /// See [`FallbackCaps::play_out_per_region`].
    pub play_out_extra: usize,
    /// First moves of the two-move (`shift.rs`) looked at most, each by a whole decision
    /// from the state it leaves: 8 bounds that to 8 decisions. Measured (issue 22, a build
    /// not committed reading it from the environment): at 4, 8 and 16 `pushgrasp fuzz`
    /// seeds 0..5000 and 5000..10000 end the same (4999 solved, 1 stuck; 4998 solved, 1
    /// stuck, 1 out of actions), user CPU time within noise (96.1 and 96.0 s; 132.2 and
    /// 132.6 s at 4 and 16); only stuck or not was compared. No test at the next value.
    pub shift_moves: usize,
    /// The play-out of a repack (`repack.rs`): the planner's own next 2N decisions (N
    /// objects: room for each object of the region set aside once and onto the packing
    /// once, then the misplaced one), a parking's play-out (a parking may come on the way)
    /// and `repack_extra` more (0). Far more than needed where measured: the three repacks
    /// of the fuzz runs (seeds 3881, 6609, 7570) took 4, 4 and 2 moves before J dropped,
    /// against 26, 24 and 26 allowed. No test at the next value.
    pub repack_extra: usize,
}

impl FallbackCaps {
    /// The caps the planner uses.
    pub(crate) const DEFAULT: FallbackCaps = FallbackCaps {
        most_tries: 64,
        overhang_free: 16,
        park_spots: 2,
        park_objects: 6,
        play_out_per_region: 2,
        play_out_extra: 4,
        shift_moves: 8,
        repack_extra: 0,
    };

    /// Decisions a parking is played out for in a scene of `regions` regions.
    pub(crate) fn play_out(&self, regions: usize) -> usize {
        self.play_out_per_region * regions + self.play_out_extra
    }

    /// Decisions a repack is played out for in a scene of `objects` objects, `regions` regions.
    pub(crate) fn repack_play_out(&self, objects: usize, regions: usize) -> usize {
        2 * objects + self.play_out(regions) + self.repack_extra
    }
}

/// For the caps' tests: `k` one-slot regions 6 cm wide in a row, 1 cm apart, each of its
/// own category and holding the next one's 5 cm box (a k-cycle, case III-B of the
/// appendix); the reach a ring about (0, -10) of half-width `ring`.
#[cfg(test)]
pub(crate) fn cycle_row(k: usize, ring: crate::math::Real) -> crate::scene::State {
    use crate::scene::{ObjectDesc, ReachDesc, RegionDesc, SceneDesc, ShapeDesc, State};
    let one = |c: usize| (0..k).map(|cc| i64::from(cc == c)).collect::<Vec<_>>();
    use crate::math::Real;
    let x0 = -0.07 * k as Real / 2.0;
    let regions = (0..k)
        .map(|c| {
            let x = x0 + 0.07 * c as Real;
            RegionDesc {
                id: format!("r{c}"),
                polygon: vec![[x, -0.03], [x + 0.06, -0.03], [x + 0.06, 0.03], [x, 0.03]],
                capacity: one(c),
            }
        })
        .collect();
    // Object c belongs to region c and lies in region c + 1 (the last in region 0).
    let objects = (0..k)
        .map(|c| ObjectDesc {
            id: format!("o{c}"),
            category: c as i64,
            shape: ShapeDesc::Box { w: 0.05, h: 0.05 },
            pose: [x0 + 0.07 * ((c + 1) % k) as Real + 0.03, 0.0, 0.0],
            height: None,
        })
        .collect();
    State::new(&SceneDesc {
        categories: k as i64,
        objects,
        regions,
        base: [0.0, -10.0],
        reach: ReachDesc::Annulus([10.0 - ring, 10.0 + ring]),
        home: Some([0.0, 0.0]),
        pusher_width: 0.08,
        pusher_thickness: 0.02,
        friction: None,
    })
    .expect("a valid cycle")
}
