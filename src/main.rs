//! The `pushgrasp` command (FORMATS.md "Commands"): reads scenes, plans, writes plans.
//! A thin layer: the planning is pushgrasp-core's, the formats are pushgrasp-json's.

mod args;
mod arm_figure;
mod bench_cmd;
mod cli;
mod demo;
mod export;
mod fuzz;
mod input;
mod mjcf;
mod render;
mod replay;
mod replay_cmd;
mod replay_log;
mod run;
mod serve;
mod talk;

use std::process::ExitCode;

fn main() -> ExitCode {
    cli::run(cli::parse())
}
