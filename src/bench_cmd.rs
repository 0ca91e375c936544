//! `pushgrasp bench ...`: a thin entry to the benchmark suites, which are their own binary
//! (crates/pushgrasp-bench), so that this one links none of what only they need. It runs
//! the `pushgrasp-bench` found beside this executable with the same arguments and exits
//! with its exit code.

use anyhow::{anyhow, Context, Result};
use std::ffi::OsString;

/// Runs the benchmark suites (`pushgrasp-bench`, built with `cargo build --release -p
/// pushgrasp-bench`); every argument is passed on, `pushgrasp bench --help` is its help.
#[derive(Debug, clap::Args)]
#[command(disable_help_flag = true)]
pub struct BenchArgs {
    /// The arguments of `pushgrasp-bench`: SUITE [--quick] [--out DIR].
    #[arg(value_name = "ARGS", trailing_var_arg = true, allow_hyphen_values = true, num_args = 0..)]
    args: Vec<OsString>,
}

/// Runs `pushgrasp-bench` beside the current executable; a missing one is an error that
/// says how to build it.
pub fn run(a: BenchArgs) -> Result<u8> {
    let exe = std::env::current_exe().map_err(|e| anyhow!("cannot find this executable: {e}")).context("bench")?;
    let bench = exe.with_file_name(format!("pushgrasp-bench{}", std::env::consts::EXE_SUFFIX));
    if !bench.is_file() {
        return Err(anyhow!(
            "the benchmarks are their own binary and there is no {} (build it with `cargo build --release -p pushgrasp-bench`, or run `cargo run --release -p pushgrasp-bench -- SUITE`)",
            bench.display()
        ))
        .context("bench");
    }
    let status = std::process::Command::new(&bench)
        .args(&a.args)
        .status()
        .map_err(|e| anyhow!("cannot run {}: {e}", bench.display()))
        .context("bench")?;
    // A suite killed by a signal has no exit code: report it as a failure, never as success.
    status
        .code()
        .and_then(|c| u8::try_from(c).ok())
        .ok_or_else(|| anyhow!("{} ended without an exit code ({status})", bench.display()))
        .context("bench")
}
