//! The README's headline tables are generated from the benchmark suites' CSVs in
//! docs/results, never typed: each block between `<!-- numbers: NAME -->` and
//! `<!-- /numbers -->` must be what `table(NAME)` makes of the CSVs. After rerunning a
//! suite, `PUSHGRASP_UPDATE_README=1 cargo test --test readme_numbers` rewrites the blocks.

use std::collections::BTreeMap;
use std::path::{Path, PathBuf};

fn root() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
}

/// A CSV of docs/results as rows of named fields (the suites write no quoted commas).
fn csv(name: &str) -> Vec<BTreeMap<String, String>> {
    let text =
        std::fs::read_to_string(root().join("docs/results").join(name)).unwrap_or_else(|e| panic!("{name}: {e}"));
    let mut lines = text.lines();
    let head: Vec<&str> = lines.next().expect("a header").split(',').collect();
    lines
        .filter(|l| !l.is_empty())
        .map(|l| head.iter().map(|h| h.to_string()).zip(l.split(',').map(str::to_string)).collect())
        .collect()
}

fn num(row: &BTreeMap<String, String>, k: &str) -> f64 {
    row.get(k).unwrap_or_else(|| panic!("no column {k}")).parse().unwrap_or_else(|e| panic!("{k}: {e}"))
}

fn median(mut v: Vec<f64>) -> f64 {
    assert!(!v.is_empty());
    v.sort_by(f64::total_cmp);
    let n = v.len();
    if n % 2 == 1 {
        v[n / 2]
    } else {
        (v[n / 2 - 1] + v[n / 2]) / 2.0
    }
}

/// `bench push-speedup`: per labels and N (the smallest and largest), each seed's ratios.
fn speedup() -> String {
    let rows = csv("speedup.csv");
    let sizes: Vec<f64> = rows.iter().map(|r| num(r, "n")).collect();
    let (lo, hi) = (sizes.iter().cloned().fold(f64::INFINITY, f64::min), sizes.iter().cloned().fold(0.0, f64::max));
    let mut out = String::from(
        "| labels | N | actions, grasps only / full (3 seeds) | transit, grasps only / full |\n|---|---:|---|---|\n",
    );
    for (labels, first) in [("unlabelled", "unlabelled (C = 1)"), ("labelled", "labelled (C = N)")] {
        for n in [lo, hi] {
            let sel: Vec<_> = rows.iter().filter(|r| r["labels"] == labels && num(r, "n") == n).collect();
            let ratios = |a: &str, b: &str| {
                sel.iter().map(|r| format!("{:.1}x", num(r, a) / num(r, b))).collect::<Vec<_>>().join(", ")
            };
            out += &format!(
                "| {} | {n} | {} | {} |\n",
                if n == lo { first } else { labels },
                ratios("actions_grasp", "actions_full"),
                ratios("transit_grasp", "transit_full")
            );
        }
    }
    out
}

/// `bench horizon`: per planner, medians over the tasks.
fn horizon() -> String {
    let rows = csv("horizon.csv");
    let mut out = String::from(
        "| planner | median actions | median transit (m) | median transit ratio, low level only / this | median decision (ms) |\n|---|---:|---:|---:|---:|\n",
    );
    let of = |p: &str, k: &str| median(rows.iter().filter(|r| r["planner"] == p).map(|r| num(r, k)).collect());
    // Per task, the baseline's transit over this planner's; the median of those ratios.
    let ratio = |p: &str| {
        let base: BTreeMap<&str, f64> = rows
            .iter()
            .filter(|r| r["planner"] == "low level only")
            .map(|r| (r["task"].as_str(), num(r, "transit")))
            .collect();
        median(
            rows.iter().filter(|r| r["planner"] == p).map(|r| base[r["task"].as_str()] / num(r, "transit")).collect(),
        )
    };
    for (p, label) in [
        ("low level only", "low level only (the paper's baseline)"),
        ("H = 1", "H = 1 (best J_rate, pushes played in physics)"),
        ("H = 2", "H = 2"),
        ("H = 3", "H = 3"),
    ] {
        out += &format!(
            "| {label} | {:.1} | {:.2} | {:.2}x | {:.0} |\n",
            of(p, "actions"),
            of(p, "transit"),
            ratio(p),
            of(p, "median_decision_ms")
        );
    }
    out
}

/// docs/results/arm-large.csv (docs/results/arm-large.sh): the arms at N = 200, 2D plans and
/// closed loops in the 3D world, grasps alone against pushes and grasps.
fn arm_large() -> String {
    let mut out = String::from(
        "| arm, cubes | labels | N | seed | actions, grasps only / full (2D) | arm time, grasps only / full (2D) | 3D closed loop, full | 3D closed loop, grasps only | execution time in 3D, grasps only / full |\n|---|---|---:|---:|---:|---:|---|---|---:|\n",
    );
    for r in csv("arm-large.csv") {
        let arm = if r["arm"] == "tx90" { "TX90, 2 cm" } else { "UR10, 5 cm" };
        let loop3d = |m: &str| {
            let solved = if r[&format!("solved3d_{m}")] == "true" { "sorted" } else { "stopped" };
            format!(
                "{solved} after {} actions, {} lost, {} knocked",
                r[&format!("actions3d_{m}")],
                r[&format!("lost_{m}")],
                r[&format!("knocked_{m}")]
            )
        };
        let exec = if r["solved3d_full"] == "true" && r["solved3d_grasp"] == "true" {
            format!("{:.2}x", num(&r, "execution_grasp") / num(&r, "execution_full"))
        } else {
            "-".into()
        };
        out += &format!(
            "| {arm} | {} | {} | {} | {:.2}x | {:.2}x | {} | {} | {exec} |\n",
            r["labels"],
            r["n"],
            r["seed"],
            num(&r, "actions_grasp") / num(&r, "actions_full"),
            num(&r, "duration_grasp") / num(&r, "duration_full"),
            loop3d("full"),
            loop3d("grasp")
        );
    }
    out
}

/// docs/results/execute.csv (`bench execute`): per arm, labelling and N, the median over
/// seeds of each seed's ratios, grasps alone over pushes and grasps, in 3D closed loops,
/// over the seeds whose both loops sorted.
fn execute() -> String {
    let rows = csv("execute.csv");
    let mut out = String::from(
        "| arm, cubes | labels | N | seeds (both loops sorted / run) | execution time in 3D, grasps only / full (median) | actions, grasps only / full (median) | loops sorted | lost | knocked |\n|---|---|---:|---:|---:|---:|---:|---:|---:|\n",
    );
    let mut keys: Vec<(String, String, u64)> = Vec::new();
    for r in &rows {
        let k = (r["arm"].clone(), r["labels"].clone(), num(r, "n") as u64);
        if !keys.contains(&k) {
            keys.push(k);
        }
    }
    for (arm, labels, n) in keys {
        let sel: Vec<_> =
            rows.iter().filter(|r| r["arm"] == arm && r["labels"] == labels && num(r, "n") as u64 == n).collect();
        let (time, seeds, all_seeds) = execute_ratio(&rows, &arm, &labels, n, "duration_s");
        let (actions, _, _) = execute_ratio(&rows, &arm, &labels, n, "actions");
        let sorted = sel.iter().filter(|r| r["solved"] == "true").count();
        let total = |k: &str| sel.iter().map(|r| num(r, k)).sum::<f64>();
        let cubes = if arm == "TX90" { "TX90, 2 cm" } else { "UR10, 5 cm" };
        out += &format!(
            "| {cubes} | {labels} | {n} | {seeds}/{all_seeds} | {time:.2}x | {actions:.2}x | {sorted}/{} | {} | {} |\n",
            sel.len(),
            total("lost"),
            total("knocked")
        );
    }
    out
}

/// Each seed's ratio, grasps alone over pushes and grasps, of column `k` in a `bench
/// execute` CSV's rows for `arm`, `labels` and `n`: the median over the seeds whose both
/// loops sorted, and how many sorted of how many seeds.
fn execute_ratio(rows: &[BTreeMap<String, String>], arm: &str, labels: &str, n: u64, k: &str) -> (f64, usize, usize) {
    let sel: Vec<_> =
        rows.iter().filter(|r| r["arm"] == arm && r["labels"] == labels && num(r, "n") as u64 == n).collect();
    let of = |seed: &str, planner: &str| {
        sel.iter()
            .find(|r| r["seed"] == seed && r["planner"] == planner)
            .unwrap_or_else(|| panic!("{arm} {n} {seed} {planner}"))
    };
    let mut seeds: Vec<&str> = sel.iter().map(|r| r["seed"].as_str()).collect();
    seeds.dedup();
    let all = seeds.len();
    seeds.retain(|s| of(s, "full")["solved"] == "true" && of(s, "grasps")["solved"] == "true");
    (median(seeds.iter().map(|s| num(of(s, "grasps"), k) / num(of(s, "full"), k)).collect()), seeds.len(), all)
}

/// Labelled (C = N) closed loops with the regions spread (execute.csv) and side by side
/// (execute-side-by-side.csv): the medians of the seeds' ratios, and what the loops lost.
fn labelled_layouts() -> String {
    let (spread, side) = (csv("execute.csv"), csv("execute-side-by-side.csv"));
    let mut out = String::from(
        "| arm, cubes | N | execution time in 3D, grasps only / full: spread | side by side | actions, side by side | seeds sorted | lost, knocked (side by side) |\n|---|---:|---:|---:|---:|---:|---:|\n",
    );
    for (arm, cubes) in [("TX90", "TX90, 2 cm"), ("UR10", "UR10, 5 cm")] {
        for n in [50, 100, 150, 200] {
            let (a, _, _) = execute_ratio(&spread, arm, "C = N", n, "duration_s");
            let (b, sorted, all) = execute_ratio(&side, arm, "C = N", n, "duration_s");
            let (c, _, _) = execute_ratio(&side, arm, "C = N", n, "actions");
            let sel = side.iter().filter(|r| r["arm"] == arm && r["labels"] == "C = N" && num(r, "n") as u64 == n);
            let (lost, knocked) = sel.fold((0.0, 0.0), |t, r| (t.0 + num(r, "lost"), t.1 + num(r, "knocked")));
            out += &format!("| {cubes} | {n} | {a:.2}x | {b:.2}x | {c:.2}x | {sorted}/{all} | {lost}, {knocked} |\n");
        }
    }
    out
}

fn table(name: &str) -> String {
    match name {
        "arm-large" => arm_large(),
        "execute" => execute(),
        "labelled-layouts" => labelled_layouts(),
        "speedup" => speedup(),
        "horizon" => horizon(),
        _ => panic!("README names an unknown generated table {name:?}"),
    }
}

/// The README with every generated block rewritten from the CSVs, and the names found.
fn regenerate(readme: &str) -> (String, Vec<String>) {
    let (open, close) = ("<!-- numbers: ", "<!-- /numbers -->");
    let (mut out, mut rest, mut names) = (String::new(), readme, Vec::new());
    while let Some(at) = rest.find(open) {
        let line_end = at + rest[at..].find('\n').expect("a marker ends its line") + 1;
        let name = rest[at + open.len()..line_end].trim().trim_end_matches("-->").trim().to_string();
        let end = line_end + rest[line_end..].find(close).unwrap_or_else(|| panic!("block {name:?} is not closed"));
        out += &rest[..line_end];
        out += &table(&name);
        out += close;
        rest = &rest[end + close.len()..];
        names.push(name);
    }
    out += rest;
    (out, names)
}

#[test]
fn readme_tables_are_the_csvs() {
    let path: &Path = &root().join("README.md");
    let readme = std::fs::read_to_string(path).unwrap();
    let (fresh, names) = regenerate(&readme);
    assert!(names.len() >= 2, "the README's headline tables are marked: {names:?}");
    if std::env::var_os("PUSHGRASP_UPDATE_README").is_some() {
        // Through a rename, so that the other test never reads a half-written README.
        let tmp = path.with_extension("md.new");
        std::fs::write(&tmp, &fresh).unwrap();
        std::fs::rename(&tmp, path).unwrap();
        return;
    }
    for (a, b) in readme.lines().zip(fresh.lines()) {
        assert_eq!(a, b, "README.md differs from docs/results (PUSHGRASP_UPDATE_README=1 regenerates it)");
    }
    assert_eq!(readme.lines().count(), fresh.lines().count(), "README.md differs from docs/results");
}

/// The check can fail: a number typed into a block is caught.
#[test]
fn a_typed_number_is_caught() {
    let readme = std::fs::read_to_string(root().join("README.md")).unwrap();
    let (fresh, _) = regenerate(&readme);
    let at = fresh.find("<!-- numbers: speedup -->").expect("the speedup block");
    let x = at + fresh[at..].find("x, ").expect("a ratio") - 1;
    let mut typed = fresh.clone();
    typed.replace_range(x..x + 1, if &fresh[x..x + 1] == "9" { "8" } else { "9" });
    assert_ne!(regenerate(&typed).0, typed);
}
