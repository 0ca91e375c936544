#!/usr/bin/env python3
"""The rough ceiling of labelled sorting on the arms' sweep layouts (large3d.md, sessions 23-24).

For each labelled scene of the sweep (T = 2; TX90 with 2 cm cubes, UR10 with 5 cm; N = 50-200;
seeds 1-3), plans grasps alone in 2D and sums the seconds its grasps spend on "far" objects:
those that start nearer another region than their own. Were every other object sorted for free
and every far one grasped as grasps alone grasp it, pushes and grasps would take 1/share of
grasps alone's time: a rough ceiling on the execution-time ratio (not a strict bound).

    python3 docs/results/labelled-ceiling.py target/release/pushgrasp spread side-by-side

Needs shapely (pip install shapely); the scenes and plans go to a temporary folder.
"""
import json
import os
import statistics
import subprocess
import sys
import tempfile

from shapely.geometry import Point, Polygon

ARMS = {
    "TX90": ["--arm", "tx90", "--size", "0.02"],
    "UR10": ["--arm-urdf", os.path.join(os.path.dirname(os.path.abspath(__file__)), "../../tests/data/ur10.urdf"),
             "--tip", "tool0", "--size", "0.05"],
}


def far_share(bin, gen_args, name):
    subprocess.run([bin, "gen", *gen_args, "--out", name + ".json"], check=True)
    subprocess.run([bin, "plan", name + ".json", "--grasp-only", "--out", name + "-grasps.json"],
                   check=True, capture_output=True)
    scene = json.load(open(name + ".json"))
    plan = json.load(open(name + "-grasps.json"))
    regions = [Polygon(r["polygon"]) for r in scene["regions"]]
    home = {o["id"]: next(j for j, r in enumerate(scene["regions"]) if r["capacity"][o["category"]] > 0)
            for o in scene["objects"]}
    start = {o["id"]: Point(o["pose"][0], o["pose"][1]) for o in scene["objects"]}
    far = total = 0.0
    for step in plan["steps"]:
        total += step["duration"]
        o = step["action"]["object"]
        mine = regions[home[o]].distance(start[o])
        if any(r.distance(start[o]) < mine for j, r in enumerate(regions) if j != home[o]):
            far += step["duration"]
    return far / total


def main():
    bin, layouts = os.path.abspath(sys.argv[1]), sys.argv[2:] or ["spread"]
    os.chdir(tempfile.mkdtemp(prefix="labelled-ceiling-"))
    for layout in layouts:
        for arm, args in ARMS.items():
            for n in [50, 100, 150, 200]:
                shares = [far_share(bin, [*args, "--n", str(n), "--labels", "labelled", "--arm-regions", layout,
                                          "--seed", str(seed)], f"{arm}-{layout}-{n}-{seed}")
                          for seed in [1, 2, 3]]
                print(f"{layout} {arm} N = {n}: far share {' / '.join(f'{s:.2f}' for s in shares)}, "
                      f"ceiling (1 / median) {1 / statistics.median(shares):.2f}x", flush=True)


if __name__ == "__main__":
    main()
