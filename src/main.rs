//! The `pushgrasp` command (FORMATS.md). (Being written.)
mod render;
fn main() {}
