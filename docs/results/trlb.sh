#!/usr/bin/env bash
# pushgrasp beside TRLB (arc-l/TRLB, Gao et al., ICRA 2022) on TRLB's own published
# instances, in one run: TRLB's Python planner through trlb_driver.py, as its demo configures
# it (RBM-SP-BST) and with its preprocessing (RBM-SP-BST-PP), then `pushgrasp-bench trlb`
# on the same arrangement pairs.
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
args=("$limit" "$sizes" "$densities" "$pairs")
TRLB_ROOT=$trlb "$venv/bin/python" "$here/trlb_driver.py" "$out/trlb-bst.csv" "${args[@]}"
TRLB_PP=1 TRLB_ROOT=$trlb "$venv/bin/python" "$here/trlb_driver.py" "$out/trlb-bst-pp.csv" "${args[@]}"
(cat "$out/trlb-bst.csv"; tail -n +2 "$out/trlb-bst-pp.csv") > "$out/trlb-results.csv"
cargo run --release -q -p pushgrasp-bench -- trlb --trlb "$trlb/disk_experiments/arrangements" \
  --trlb-results "$out/trlb-results.csv" --out "$out"
