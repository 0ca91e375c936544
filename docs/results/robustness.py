#!/usr/bin/env python3
"""Random generated scenes, each sorted closed loop in the 3D world (`pushgrasp run --world
3d`): what a new user's scenes meet, beyond the benchmarks' cubes. docs/results/robustness.md.

MODE `arm`: an arm (TX90 or the UR10 of tests/data), T = 1-4 regions, a labelling, cubes or
mixed shapes, N = 20-80, a size, a clustering, the regions' layout and a seed.
MODE `arm-heights`: the same with N = 40-150 and objects of their size's height, or 0.5 or
0.6 of it (`gen --height`). MODE `annulus`: no arm (the floating end effector), N =
20-150, sizes 3-6 cm, heights the size's, half of it or 8 cm.

Each case generates its scene with `gen` and runs it. One CSV line per case: the case's
name (its parameters), solved, actions, pushes, lost, knocked, seconds of arm motion, and
why a loop stopped.

Usage: docs/results/robustness.py MODE SEED COUNT OUT.csv [PUSHGRASP] (a release build
first; the scenes are written beside OUT.csv). Python's standard library only.
"""
import json
import os
import random
import subprocess
import sys

root = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
mode, seed, count, out = sys.argv[1], int(sys.argv[2]), int(sys.argv[3]), os.path.abspath(sys.argv[4])
binary = sys.argv[5] if len(sys.argv) > 5 else os.path.join(root, "target", "release", "pushgrasp")
ur10 = os.path.join(root, "tests", "data", "ur10.urdf")
here = os.path.dirname(out)
rng = random.Random(seed)


def case():
    """The next case's name and `gen` arguments."""
    if mode == "annulus":
        t, labels = rng.choice([1, 2, 3, 4]), rng.choice(["unlabelled", "mixed", "labelled"])
        shapes, cluster, s = rng.choice(["cubes", "mixed"]), rng.choice([0.2, 0.5, 0.9, 1.0]), rng.randrange(1000)
        n, size = rng.choice([20, 50, 100, 150]), rng.choice([0.03, 0.04, 0.05, 0.06])
        height = rng.choice([None, None, size * 0.5, 0.08])
        name = f"annulus_T{t}_{labels}_{shapes}_n{n}_s{size}_h{height}_c{cluster}_{s}"
        where = []
    elif mode == "arm-heights":
        t, labels = rng.choice([1, 2, 3, 4]), rng.choice(["unlabelled", "mixed", "labelled"])
        shapes, cluster, s = rng.choice(["cubes", "mixed"]), rng.choice([0.2, 0.5, 0.9, 1.0]), rng.randrange(1000)
        arm, n = rng.choice(["tx90", "ur10"]), rng.choice([40, 100, 150])
        size = rng.choice([0.02, 0.025, 0.03]) if arm == "tx90" else rng.choice([0.03, 0.04, 0.05])
        height = rng.choice([size * 0.5, size * 0.6, None])
        layout = rng.choice(["spread", "side-by-side"])
        which = ["--arm", "tx90"] if arm == "tx90" else ["--arm-urdf", ur10, "--tip", "tool0"]
        where = which + ["--arm-regions", layout]
        name = f"{arm}_T{t}_{labels}_{shapes}_n{n}_s{size}_h{height}_c{cluster}_{layout}_{s}"
    else:
        arm, t = rng.choice(["tx90", "ur10"]), rng.choice([1, 2, 3, 4])
        labels, shapes = rng.choice(["unlabelled", "mixed", "labelled"]), rng.choice(["cubes", "mixed"])
        n = rng.choice([20, 40, 60, 80])
        size = rng.choice([0.02, 0.025, 0.03, 0.04]) if arm == "tx90" else rng.choice([0.03, 0.04, 0.05])
        cluster, layout, s = rng.choice([0.2, 0.5, 0.9]), rng.choice(["spread", "side-by-side"]), rng.randrange(1000)
        height = None
        which = ["--arm", "tx90"] if arm == "tx90" else ["--arm-urdf", ur10, "--tip", "tool0"]
        where = which + ["--arm-regions", layout]
        name = f"{arm}_T{t}_{labels}_{shapes}_n{n}_s{size}_c{cluster}_{layout}_{s}"
    tall = ["--height", str(round(height, 4))] if height else []
    args = [*where, "--n", str(n), "--size", str(size), "--regions", str(t), "--labels", labels, "--shapes", shapes,
            "--cluster", str(cluster), "--seed", str(s), *tall]
    return name, args


for _ in range(count):
    name, args = case()
    scene = os.path.join(here, name + ".json")
    gen = subprocess.run([binary, "gen", *args, "--out", scene], capture_output=True, text=True)
    if gen.returncode != 0:
        last = gen.stderr.strip().splitlines()[-1] if gen.stderr.strip() else ""
        line = f"{name},gen failed,,,,,,{last}"
    else:
        run = subprocess.run([binary, "run", scene, "--world", "3d", "--serial", "--max-actions", "600"],
                             capture_output=True, text=True)
        try:
            r = json.loads(run.stdout)
            why = [l for l in run.stderr.splitlines() if "stopped" in l or "lost:" in l or "knocked:" in l]
            line = (f"{name},{str(r['solved']).lower()},{r['actions']},{r['pushes']},{r['lost']},{r['knocked']},"
                    f"{r['duration']:.1f},{' | '.join(why)[:300]}")
        except (ValueError, KeyError):
            line = f"{name},run failed,,,,,,{run.stderr.strip()[-300:]}"
    with open(out, "a") as f:
        f.write(line + "\n")
