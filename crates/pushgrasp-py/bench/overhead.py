"""The Python call's overhead over the Rust session (`pushgrasp-bench session` runs this).

    python overhead.py SCENE.json

Replays the states of a plan of the scene through one `Planner` (H = 1: the overhead does
not depend on the search), with poses as numpy arrays, and times each `next` with
time.perf_counter against the time the session reports for the same call
(`Planner.last_seconds`: update and decision, inside Rust). Prints one line: the medians
of the call, of the Rust part and of their difference, and the largest difference, in ms.
"""

import json
import statistics
import sys
import time

import numpy as np

import pushgrasp


def main(path):
    with open(path) as f:
        scene = json.load(f)
    steps = pushgrasp.plan(scene, max_actions=15, no_timings=True)["steps"]
    planner = pushgrasp.Planner(scene)
    planner.next()
    calls, rust = [], []
    for step in steps:
        poses = np.array(step["state"])
        t0 = time.perf_counter()
        planner.next(poses)
        calls.append(time.perf_counter() - t0)
        rust.append(planner.last_seconds)
    over = [(c - r) * 1e3 for c, r in zip(calls, rust)]
    print(
        f"{len(calls)} calls at N = {len(scene['objects'])}: call {statistics.median(calls) * 1e3:.2f} ms, "
        f"inside Rust {statistics.median(rust) * 1e3:.2f} ms, overhead median {statistics.median(over):.3f} ms "
        f"(largest {max(over):.3f} ms)"
    )


if __name__ == "__main__":
    main(sys.argv[1])
