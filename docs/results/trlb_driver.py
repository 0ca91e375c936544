"""Runs TRLB (arc-l/TRLB, a checkout given by TRLB_ROOT) on pairs of its own published
arrangements and writes one CSV row per instance: configuration, n, D, start id, goal id,
solved, actions, CPU seconds. Pairs are (2k, 2k + 1). TRLB is run as its demo configures it
(RBM-SP-BST, no preprocessing), or with its preprocessing where TRLB_PP=1 (RBM-SP-BST-PP); Python's random is seeded per instance, and each instance gets
at most LIMIT seconds of CPU time (argv[2]) before it counts as not solved."""
import csv, os, random, signal, sys, time, types
root = os.environ["TRLB_ROOT"]
sys.path.insert(0, os.path.join(root, "disk_experiments"))
# Buffer_Generation imports gurobipy at load; the SP configuration never calls it.
sys.modules.setdefault("gurobipy", types.ModuleType("gurobipy"))
from math import sqrt, pi
from tools.util import generate_instance
from planner import TRLB_components_selector
import numpy

class Timeout(Exception):
    pass

def alarm(_s, _f):
    raise Timeout()

def main():
    out, limit = sys.argv[1], float(sys.argv[2])
    sizes = [int(x) for x in sys.argv[3].split(",")]
    densities = [float(x) for x in sys.argv[4].split(",")]
    pairs = int(sys.argv[5])
    signal.signal(signal.SIGVTALRM, alarm)
    with open(out, "w", newline="") as f:
        w = csv.writer(f)
        config = "RBM-SP-BST-PP" if os.environ.get("TRLB_PP") == "1" else "RBM-SP-BST"
        w.writerow(["config", "n", "density", "start", "goal", "solved", "actions", "cpu_s"])
        for n in sizes:
            for d in densities:
                folder = os.path.join(root, "disk_experiments", "arrangements", f"D={d}", f"n={n}")
                if not os.path.isdir(folder):
                    continue  # TRLB published no instances of this size at this density
                for k in range(pairs):
                    ids = [2 * k, 2 * k + 1]
                    random.seed(k)
                    numpy.random.seed(k)
                    radius = sqrt(d * 1000 * 1000 / pi / n)
                    devnull = open(os.devnull, "w")
                    old = sys.stdout
                    sys.stdout = devnull
                    t0 = time.process_time()
                    solved, actions = False, ""
                    signal.setitimer(signal.ITIMER_VIRTUAL, limit)
                    try:
                        s, g = generate_instance(n, d, ids)
                        p = TRLB_components_selector(s, g, 1000, 1000, radius, high_level="BST",
                                                     primitive_plan="RBM", buffer_generation="SP",
                                                     robust_sampling=False, PP=os.environ.get("TRLB_PP") == "1")
                        solved = len(p.action_list) > 0
                        actions = len(p.action_list) if solved else ""
                    except Timeout:
                        pass
                    finally:
                        signal.setitimer(signal.ITIMER_VIRTUAL, 0)
                        sys.stdout = old
                        devnull.close()
                    cpu = time.process_time() - t0
                    w.writerow([config, n, d, ids[0], ids[1], solved, actions, f"{cpu:.3f}"])
                    f.flush()
                    print(n, d, ids, solved, actions, f"{cpu:.2f}", flush=True)

main()
