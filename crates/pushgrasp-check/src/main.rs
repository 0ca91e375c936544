//! `pushgrasp-check SCENE PLAN`: checks a plan against the contract. Prints one line per
//! violation and a summary; exit 0 when there is none, 1 when there are, 2 when the files
//! cannot be read.

use std::path::Path;
use std::process::ExitCode;

fn read(path: &str) -> Result<serde_json::Value, String> {
    let text = std::fs::read_to_string(path).map_err(|e| format!("{path}: {e}"))?;
    serde_json::from_str(&text).map_err(|e| format!("{path}: not JSON ({e})"))
}

fn run(scene_path: &str, plan_path: &str) -> Result<pushgrasp_check::Report, String> {
    let scene = read(scene_path)?;
    // A URDF is named relative to the scene file (FORMATS.md, "Arms").
    let urdf = match scene["robot"]["reach"]["arm"]["model"]["urdf"].as_str() {
        Some(rel) => {
            let p = Path::new(scene_path).parent().unwrap_or(Path::new(".")).join(rel);
            Some(std::fs::read_to_string(&p).map_err(|e| format!("{}: {e}", p.display()))?)
        }
        None => None,
    };
    pushgrasp_check::check(&scene, &read(plan_path)?, urdf.as_deref())
}

fn main() -> ExitCode {
    let args: Vec<String> = std::env::args().skip(1).collect();
    let [scene, plan] = &args[..] else {
        eprintln!("usage: pushgrasp-check SCENE PLAN");
        return ExitCode::from(2);
    };
    match run(scene, plan) {
        Ok(r) => {
            for v in &r.violations {
                println!("violation: {v}");
            }
            println!(
                "{} steps, final J {:.6}, {}, {} violations",
                r.steps,
                r.final_cost,
                if r.sorted { "sorted" } else { "not sorted" },
                r.violations.len()
            );
            ExitCode::from(u8::from(!r.violations.is_empty()))
        }
        Err(e) => {
            eprintln!("pushgrasp-check: {e}");
            ExitCode::from(2)
        }
    }
}
