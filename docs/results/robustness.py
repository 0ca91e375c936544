#!/usr/bin/env python3
"""Random generated arm scenes, each sorted closed loop in the 3D world (`pushgrasp run
--world 3d`): what a new user's scenes meet, beyond the benchmarks' cubes.

Each case draws an arm (TX90 or the UR10 of tests/data), T = 1-4 regions, a labelling,
cubes or mixed shapes, N = 20-80, a size, a clustering, the regions' layout and a seed,
generates the scene with `gen` and runs it. One CSV line per case: the case's name (its
parameters), solved, actions, lost, knocked, seconds of arm motion, and why a loop stopped.

Usage: docs/results/robustness.py SEED COUNT OUT.csv [PUSHGRASP] (a release build first;
the scenes are written beside OUT.csv). Python's standard library only.
"""
import json
import os
import random
import subprocess
import sys

root = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
seed, count, out = int(sys.argv[1]), int(sys.argv[2]), os.path.abspath(sys.argv[3])
binary = sys.argv[4] if len(sys.argv) > 4 else os.path.join(root, "target", "release", "pushgrasp")
ur10 = os.path.join(root, "tests", "data", "ur10.urdf")
here = os.path.dirname(out)
rng = random.Random(seed)
for _ in range(count):
    arm = rng.choice(["tx90", "ur10"])
    t = rng.choice([1, 2, 3, 4])
    labels = rng.choice(["unlabelled", "mixed", "labelled"])
    shapes = rng.choice(["cubes", "mixed"])
    n = rng.choice([20, 40, 60, 80])
    size = rng.choice([0.02, 0.025, 0.03, 0.04]) if arm == "tx90" else rng.choice([0.03, 0.04, 0.05])
    cluster = rng.choice([0.2, 0.5, 0.9])
    layout = rng.choice(["spread", "side-by-side"])
    s = rng.randrange(1000)
    name = f"{arm}_T{t}_{labels}_{shapes}_n{n}_s{size}_c{cluster}_{layout}_{s}"
    scene = os.path.join(here, name + ".json")
    which = ["--arm", "tx90"] if arm == "tx90" else ["--arm-urdf", ur10, "--tip", "tool0"]
    gen = subprocess.run(
        [binary, "gen", *which, "--n", str(n), "--size", str(size), "--regions", str(t), "--labels", labels,
         "--shapes", shapes, "--cluster", str(cluster), "--arm-regions", layout, "--seed", str(s), "--out", scene],
        capture_output=True, text=True)
    if gen.returncode != 0:
        last = gen.stderr.strip().splitlines()[-1] if gen.stderr.strip() else ""
        line = f"{name},gen failed,,,,,{last}"
    else:
        run = subprocess.run([binary, "run", scene, "--world", "3d", "--serial", "--max-actions", "400"],
                             capture_output=True, text=True)
        try:
            r = json.loads(run.stdout)
            why = [l for l in run.stderr.splitlines() if "stopped" in l or "lost:" in l or "knocked:" in l]
            line = (f"{name},{str(r['solved']).lower()},{r['actions']},{r['lost']},{r['knocked']},"
                    f"{r['duration']:.1f},{' | '.join(why)[:300]}")
        except (ValueError, KeyError):
            line = f"{name},run failed,,,,,{run.stderr.strip()[-300:]}"
    with open(out, "a") as f:
        f.write(line + "\n")
