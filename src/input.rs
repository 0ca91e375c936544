//! Reading the commands' input files (`-`: standard input) and naming them in messages: a leaf
//! that subcommands import (never cli.rs).

use anyhow::{anyhow, Context, Result};
use pushgrasp_core::State;
use std::io::{Read, Write};
use std::path::Path;

/// How a file is named in messages.
pub(crate) fn label(path: &Path) -> String {
    if is_stdin(path) {
        "<stdin>".into()
    } else {
        path.display().to_string()
    }
}

pub(crate) fn is_stdin(path: &Path) -> bool {
    path.as_os_str() == "-"
}

/// The bytes of `path` (`-`: standard input).
pub(crate) fn read_input(path: &Path) -> Result<Vec<u8>> {
    let mut bytes = Vec::new();
    let read = if is_stdin(path) {
        std::io::stdin().lock().read_to_end(&mut bytes).map(|_| ())
    } else {
        std::fs::File::open(path).and_then(|mut f| f.read_to_end(&mut bytes)).map(|_| ())
    };
    read.map_err(|e| anyhow!("cannot read: {e}")).with_context(|| label(path))?;
    Ok(bytes)
}

/// Reads and validates a scene; errors name the file and the field. Each unknown field is
/// a warning on stderr, or with `strict` the error. An arm given as a URDF is read from its
/// path relative to the scene file (to the working directory for stdin).
pub(crate) fn read_scene(path: &Path, strict: bool) -> Result<State> {
    let bytes = read_input(path)?;
    let text =
        std::str::from_utf8(&bytes).map_err(|e| anyhow!("not UTF-8 text (invalid byte at offset {})", e.valid_up_to()));
    let text = text.with_context(|| label(path))?;
    let (mut desc, warnings) = pushgrasp_json::parse_scene_with_warnings(text).with_context(|| label(path))?;
    if strict {
        if let Some(first) = warnings.first() {
            let more: Vec<&str> = warnings[1..].iter().map(|w| w.field()).collect();
            let more = if more.is_empty() { String::new() } else { format!("; also {}", more.join(", ")) };
            return Err(anyhow!("{}: unknown field (refused by --strict{more})", first.field()))
                .with_context(|| label(path));
        }
    }
    // Before validation: a typo (`robot.hom`) is most often why a scene is invalid.
    let mut stderr = std::io::stderr().lock();
    for w in &warnings {
        // If stderr is gone there is nobody to warn.
        let _ = writeln!(stderr, "pushgrasp: {}: warning: {w}", label(path));
    }
    drop(stderr);
    let dir = if is_stdin(path) { Path::new(".") } else { path.parent().unwrap_or(Path::new(".")) };
    pushgrasp_json::resolve_urdf(&mut desc, |urdf| {
        std::fs::read_to_string(dir.join(urdf)).map_err(|e| format!("cannot read {}: {e}", dir.join(urdf).display()))
    })
    .with_context(|| label(path))?;
    let state = State::new(&desc).map_err(pushgrasp_json::JsonError::from).with_context(|| label(path))?;
    if let Some(w) = low_travel(&state) {
        let _ = writeln!(std::io::stderr().lock(), "pushgrasp: {}: warning: {w}", label(path));
    }
    Ok(state)
}

/// A warning where an arm's travel is too low for its objects: the floor travel keeps above
/// stops 1 mm under `transit_z` (`arm::motion::floor`), so a carried object clears the
/// tallest top by `CLEARANCE` only if `transit_z` stands two tallest heights, that and the
/// 1 mm up. The contract asks only that `transit_z` exceed every height, so this is no error.
pub(crate) fn low_travel(state: &State) -> Option<String> {
    let arm = state.reach().arm()?;
    let tallest = (0..state.objects().len()).map(|i| state.height(i)).fold(0.0, f64::max);
    let need = 2.0 * tallest + pushgrasp_core::arm::motion::CLEARANCE + 1e-3;
    (arm.heights.transit < need).then(|| {
        format!(
            "robot.reach.arm.transit_z: {} m is under {need:.3} m, two of the tallest object's {tallest} m and \
             1.1 cm: an object the tool carries may sweep through the others' tops",
            arm.heights.transit
        )
    })
}
