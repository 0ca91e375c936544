//! What the exact push planner keeps between decisions of one problem, keyed by poses: a
//! grasp moves one object, yet every decision asked again for the contact gaps and forward
//! reaches of the same unmoved objects (a fifth of a sparse n = 200 rearrangement's time).
//!
//! Each direction's [`Kept`] holds answers that depend on the scene (shapes, reach), the
//! direction (of `directions` evenly spaced) and the poses of the objects they name only.
//! [`Memory::resume`] hands them to the next decision with every answer naming an object
//! whose pose bits changed forgotten, so a kept answer is the one computing it again would
//! give, bit for bit (the twin in `push/mod.rs`). The sweep's cells are checked by the
//! sweep itself against the supports they were found with ([`Cells`]). A leaf: plain data, no planner types, so
//! that the scene's cache can hold it.

use crate::math::Real;

/// Entries of gap rows kept at most (8 bytes each), so that large scenes stay bounded.
const GAP_BUDGET: usize = 1 << 22;

/// Sweep placements kept at most (48 bytes each), beyond which the cells are not kept.
const CELL_BUDGET: usize = 1 << 20;

/// One lateral cell of a direction's sweep (`sweep.rs`) as the last decision found it.
pub(crate) struct Cell {
    /// The cell's lower and upper keys.
    pub key: Real,
    pub next: Real,
    /// Its placements in `Cells::placements` and its in-strip objects in `Cells::strips`.
    pub placements: (usize, usize),
    pub strip: (usize, usize),
}

/// One bar placement of a kept cell: beta, alpha, the gap's end, the line's end, where its
/// affected set starts in the cell's strip, the set's hash.
pub(crate) type CellPlacement = (Real, Real, Real, Real, usize, u64);

/// A direction's sweep as the last decision found it: every object's supports (bits) and
/// whether it could gain, and the cells it looked at in key order. A cell's placements
/// depend on its keys and on the objects beside it alone, so `sweep.rs` takes a cell again
/// where no object whose supports or gain changed was beside it, before or now.
#[derive(Default)]
pub(crate) struct Cells {
    pub sup: Vec<[u64; 4]>,
    pub hopeful: Vec<bool>,
    pub cells: Vec<Cell>,
    pub placements: Vec<CellPlacement>,
    pub strips: Vec<usize>,
}

/// One direction's answers: the planner's own storage for them (`pending.rs`).
#[derive(Default)]
pub(crate) struct Kept {
    /// Contact gaps along d by the pair's first object: a row of N (NaN where not asked),
    /// empty where none was asked.
    pub gaps: Vec<Vec<Real>>,
    /// Each object's forward reach along d, as far as asked (`None`: not asked).
    pub ext: Vec<Option<Option<Real>>>,
    /// The sweep's cells.
    pub cells: Cells,
}

/// The kept answers of every direction and the poses they hold for.
pub(crate) struct Memory {
    directions: usize,
    poses: Vec<[u64; 3]>,
    kept: Vec<Kept>,
}

impl Memory {
    /// Per direction, the answers of `memory` still true at `poses` (bits), or empty ones
    /// where it holds none for these `directions` and this many objects.
    pub(crate) fn resume(memory: Option<Box<Memory>>, poses: &[[u64; 3]], directions: usize) -> Vec<Kept> {
        let n = poses.len();
        let fresh = || (0..directions).map(|_| Kept { ext: vec![None; n], ..Kept::default() }).collect();
        let Some(m) = memory.filter(|m| m.directions == directions && m.poses.len() == n) else {
            return fresh();
        };
        let moved: Vec<usize> = (0..n).filter(|&i| m.poses[i] != poses[i]).collect();
        let mut kept = m.kept;
        for k in &mut kept {
            for &i in &moved {
                k.ext[i] = None;
                if let Some(row) = k.gaps.get_mut(i) {
                    row.clear();
                }
            }
            for row in k.gaps.iter_mut().filter(|r| !r.is_empty()) {
                for &i in &moved {
                    row[i] = Real::NAN;
                }
            }
        }
        kept
    }

    /// How many contact gaps it holds.
    #[cfg(test)]
    pub(crate) fn gaps_held(&self) -> usize {
        self.kept.iter().flat_map(|k| &k.gaps).flatten().filter(|g| !g.is_nan()).count()
    }

    /// The answers of a decision at `poses` (bits), to resume from.
    /// Gaps or cells beyond their budget are not kept.
    pub(crate) fn keep(poses: Vec<[u64; 3]>, mut kept: Vec<Kept>) -> Box<Memory> {
        let gaps: usize = kept.iter().flat_map(|k| &k.gaps).map(Vec::len).sum();
        if gaps > GAP_BUDGET {
            kept.iter_mut().for_each(|k| k.gaps.clear());
        }
        let cells: usize = kept.iter().map(|k| k.cells.placements.len()).sum();
        if cells > CELL_BUDGET {
            kept.iter_mut().for_each(|k| k.cells = Cells::default());
        }
        Box::new(Memory { directions: kept.len(), poses, kept })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Moved objects' answers are forgotten, both ways round for gaps; the rest kept; a
    /// different count of directions or objects keeps nothing. Catches a column left
    /// stale (only the moved object's own row cleared) and a reach left stale.
    #[test]
    fn resuming_forgets_what_names_a_moved_object() {
        let poses = vec![[1, 2, 3], [4, 5, 6], [7, 8, 9]];
        let full = |v: Real| Kept { gaps: vec![vec![v; 3]; 3], ext: vec![Some(Some(v)); 3], cells: Cells::default() };
        let memory = Memory::keep(poses.clone(), vec![full(0.5), full(0.25)]);
        let mut now = poses.clone();
        now[1][2] ^= 1;
        let kept = Memory::resume(Some(memory), &now, 2);
        for k in &kept {
            assert!(k.gaps[1].is_empty() && k.ext[1].is_none());
            assert!(k.gaps[0][1].is_nan() && k.gaps[2][1].is_nan());
            assert!(k.gaps[0][2] > 0.0 && k.gaps[2][0] > 0.0 && k.ext[0].is_some() && k.ext[2].is_some());
        }
        for (directions, n) in [(3, 3), (2, 2)] {
            let memory = Memory::keep(poses.clone(), vec![full(0.5), full(0.25)]);
            let kept = Memory::resume(Some(memory), &poses[..n], directions);
            assert!(
                kept.len() == directions && kept.iter().all(|k| k.gaps.is_empty() && k.ext.iter().all(Option::is_none))
            );
        }
    }
}
