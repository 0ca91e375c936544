//! The tab10 palette (matplotlib's), the colours of categories and regions in every
//! picture: the binary's scene pictures and replay page (`src/render/colours.rs`) and the
//! bench crate's charts (`crates/pushgrasp-bench/src/charts.rs`).
//!
//! It lives in the core, which plans nothing with it, because the core is the one crate
//! that both of them depend on and that speaks of categories; a palette is plain data, no
//! I/O. (The MuJoCo export keeps its own rounded copy, `src/mjcf.rs`, whose bytes are
//! its output's.)

/// tab10 as RGB bytes, in matplotlib's order.
pub const TAB10: [[u8; 3]; 10] = [
    [31, 119, 180],
    [255, 127, 14],
    [44, 160, 44],
    [214, 39, 40],
    [148, 103, 189],
    [140, 86, 75],
    [227, 119, 194],
    [127, 127, 127],
    [188, 189, 34],
    [23, 190, 207],
];
