#!/usr/bin/env bash
# The large-scale arm rows of docs/results/arm-large.csv (issue 21): one seed per row, the
# 2D plans (`plan`, with and without pushes) and the closed loops in the 3D world (`run`,
# with and without pushes). Usage: docs/results/arm-large.sh ARM N LABELS SEED [OUTDIR]
# (ARM tx90: 2 cm cubes; ur10: tests/data/ur10.urdf, 5 cm cubes). Release build first.
set -euo pipefail
root=$(cd "$(dirname "$0")/../.." && pwd)
bin=${PUSHGRASP:-$root/target/release/pushgrasp}
arm=$1 n=$2 labels=$3 seed=$4 out=${5:-.}
s="$out/${arm}_${n}_${labels}_${seed}"
case $arm in
  tx90) "$bin" gen --arm tx90 --n "$n" --size 0.02 --regions 2 --labels "$labels" --seed "$seed" --out "$s.json" ;;
  ur10) "$bin" gen --arm-urdf "$root/tests/data/ur10.urdf" --tip tool0 --n "$n" --size 0.05 --regions 2 \
          --labels "$labels" --seed "$seed" --out "$s.json" ;;
esac
for mode in full grasp; do
  extra=(); [ "$mode" = grasp ] && extra=(--grasp-only)
  "$bin" plan "$s.json" "${extra[@]}" --out "$s.plan-$mode.json" --quiet || true
  "$bin" run "$s.json" --world 3d "${extra[@]}" --max-actions 400 > "$s.run-$mode.json" || true
done
python3 - "$s" "$arm" "$n" "$labels" "$seed" <<'PY'
import json, sys
s, arm, n, labels, seed = sys.argv[1:]
row = [arm, n, labels, seed]
for mode in ("full", "grasp"):
    t = json.load(open(f"{s}.plan-{mode}.json"))["totals"]
    r = json.load(open(f"{s}.run-{mode}.json"))
    row += [t["actions"], round(t["duration"], 1), round(t["transit"], 2), r["solved"], r["actions"], round(r["duration"], 1), r["lost"], r["knocked"]]
print(",".join(str(v).lower() if isinstance(v, bool) else str(v) for v in row))
PY
