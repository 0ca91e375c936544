#!/usr/bin/env bash
# docs/results/mujoco.csv (issue 23): one arm scene per call, every way of executing it:
# the 2D prediction (`plan`), the project's 3D world open and closed loop (`run --world 3d`
# with and without --plan), MuJoCo open and closed loop (examples/mujoco_arm.py, the arm's
# own position actuators; closed loop through pushgrasp.Planner's joint answers).
# Usage: docs/results/mujoco.sh NAME OUTDIR -- GEN ARGS...   (NAME demo: `pushgrasp demo`'s scene)
# Needs the binary ($PUSHGRASP, default target/release/pushgrasp) and a Python ($PYTHON)
# with `pip install . mujoco numpy`. Prints CSV rows: name,run,solved,actions,grasps,
# pushes,final_cost,lost,knocked,missed_grasps,pushes_compared,moved,push_error_median_mm,
# push_error_p90_mm,push_error_max_mm (docs/results/mujoco.md says what each means).
set -euo pipefail
root=$(cd "$(dirname "$0")/../.." && pwd)
bin=${PUSHGRASP:-$root/target/release/pushgrasp}
py=${PYTHON:-python3}
name=$1 out=$2
shift 2
[ "${1:-}" = "--" ] && shift
s="$out/$name"
# ROWS_ONLY=1: only the CSV rows, from the outputs of an earlier call in OUTDIR.
if [ -n "${ROWS_ONLY:-}" ]; then :
elif [ "$name" = demo ]; then
  "$bin" demo --out "$s.demo" > /dev/null
  cp "$s.demo/scene.json" "$s.json"
  cp "$s.demo/plan.json" "$s.plan.json"
else
  "$bin" gen "$@" --out "$s.json"
  "$bin" plan "$s.json" --out "$s.plan.json" --quiet || true
fi
if [ -z "${ROWS_ONLY:-}" ]; then
  "$bin" run "$s.json" --world 3d --plan "$s.plan.json" > "$s.open3d.json" 2> "$s.open3d.err" || true
  "$bin" run "$s.json" --world 3d > "$s.closed3d.json" 2> "$s.closed3d.err" || true
  export PUSHGRASP_BIN=$bin
  "$py" "$root/examples/mujoco_arm.py" "$s.json" --plan "$s.plan.json" --json > "$s.openmj.json" 2> "$s.openmj.err" || true
  "$py" "$root/examples/mujoco_arm.py" "$s.json" --json > "$s.closedmj.json" 2> "$s.closedmj.err" || true
fi
"$py" - "$s" "$name" <<'PY'
import json, re, sys
s, name = sys.argv[1:]
def b(v):
    return str(v).lower() if isinstance(v, bool) else ("" if v is None else str(v))
p = json.load(open(f"{s}.plan.json"))
t = p["totals"]
rows = [[name, "2d-plan", p["solved"], t["actions"], t["grasps"], t["pushes"], round(p["final_cost"], 4), 0, 0, 0, "", "", "", "", ""]]
for run in ("open3d", "closed3d"):
    r = json.load(open(f"{s}.{run}.json"))
    err = open(f"{s}.{run}.err").read()
    m = re.search(r"(\d+) grasps found no object", err)
    e = re.search(r"moved (\d+) objects; .*median ([\d.]+) mm, 90th percentile ([\d.]+) mm, max ([\d.]+) mm", err)
    rows.append([name, run, r["solved"], r["actions"], r["grasps"], r["pushes"], round(r["final_cost"], 4), r["lost"], r["knocked"],
                 m.group(1) if m else 0, r["pushes"]] + (list(e.groups()) if e else ["", "", "", ""]))
for run in ("openmj", "closedmj"):
    r = json.load(open(f"{s}.{run}.json"))
    rows.append([name, run, r["solved"], r["actions"], r["grasps"], r["pushes"], r["final_cost"], r["lost"], r["knocked"], r["missed_grasps"],
                 r["pushes"] - r["pushes_unpredicted"], r["moved"], r["push_error_median_mm"], r["push_error_p90_mm"], r["push_error_max_mm"]])
for row in rows:
    print(",".join(b(v) for v in row))
PY
