#!/usr/bin/env bash
# pushgrasp beside TRLB (arc-l/TRLB, Gao et al., ICRA 2022) on TRLB's own published
# instances, in one run: TRLB's Python planner (RBM-SP-BST, as its demo) through
# trlb_driver.py, then `pushgrasp-bench trlb` on the same arrangement pairs.
# Needs the network once (TRLB's code and its Python packages); TRLB is never vendored.
#   docs/results/trlb.sh OUT [SIZES] [DENSITIES] [PAIRS] [CPU_LIMIT_S]
set -euo pipefail
out=${1:?usage: trlb.sh OUT [SIZES] [DENSITIES] [PAIRS] [CPU_LIMIT_S]}
sizes=${2:-10,50,100,200}
densities=${3:-0.2,0.3,0.4,0.5,0.6}
pairs=${4:-3}
limit=${5:-60}
here=$(cd "$(dirname "$0")" && pwd)
mkdir -p "$out"
trlb=${TRLB_ROOT:-$out/TRLB}
[ -d "$trlb" ] || git clone --depth 1 https://github.com/arc-l/TRLB "$trlb"
venv=$out/venv
if [ ! -x "$venv/bin/python" ]; then
  python3 -m venv "$venv"
  # TRLB was written against numpy 1 and shapely 1 (it imports numpy.Inf).
  "$venv/bin/pip" install -q "numpy<2" "shapely<2" ujson matplotlib
fi
TRLB_ROOT=$trlb "$venv/bin/python" "$here/trlb_driver.py" "$out/trlb-results.csv" "$limit" "$sizes" "$densities" "$pairs"
cargo run --release -q -p pushgrasp-bench -- trlb --trlb "$trlb/disk_experiments/arrangements" \
  --trlb-results "$out/trlb-results.csv" --out "$out"
