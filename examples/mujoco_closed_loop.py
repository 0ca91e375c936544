"""A pushgrasp scene executed in MuJoCo, driven closed loop by ``pushgrasp.Planner``.

The objects (boxes, e.g. the 5 cm cubes of ``pushgrasp gen``) are free bodies on a table
with the scene's friction; the pusher bar is a mocap body that is lowered at a push's
start, moved along it at 0.25 m/s and lifted; a suction grasp is a teleport of the object
to its set-down pose. After every action the objects settle, their poses are read back
and the planner is asked again from what MuJoCo did, with the end effector where the
action ended. Pushes in MuJoCo do not go exactly as the planner's own physics predicts,
which is what a closed loop is for.

With ``--plan-ahead`` the planner plans, on a thread beside MuJoCo, for the state each
action is predicted to leave (``Planner.prepare``); with ``--snap M`` (metres) an object
MuJoCo leaves within M of its predicted pose is taken at it (``Planner(snap=M)``), so that
a grasp, which MuJoCo executes as predicted up to the box settling, finds that work done.
Here each action waits for the planning ahead to finish (a robot's action lasts longer
than a decision; MuJoCo's teleported grasp does not), so the decision after it is timed
as if the action had taken that long.

    pip install . mujoco
    python examples/mujoco_closed_loop.py SCENE.json [--horizon H] [--max-actions K]
        [--plan-ahead] [--snap M]

Prints one line per action and a summary; exit status 0 when the scene ends sorted.
"""

from __future__ import annotations

import argparse
import json
import math
import sys
import threading
from typing import Any, Dict, List, Optional

import mujoco
import numpy as np

import pushgrasp

HEIGHT = 0.05  # object height, m
BAR_HEIGHT = 0.04
BAR_SPEED = 0.25  # m/s
TIMESTEP = 0.002
SETTLE = 0.5  # s after each action


def box_size(obj: Dict[str, Any]) -> List[float]:
    shape = obj["shape"]
    if "box" not in shape:
        raise SystemExit(f"object {obj['id']}: this example simulates boxes only")
    return shape["box"]


def model_xml(scene: Dict[str, Any]) -> str:
    friction = scene.get("friction", 0.5)
    bodies = []
    for o in scene["objects"]:
        w, h = box_size(o)
        x, y, theta = o["pose"]
        bodies.append(
            f'<body name="{o["id"]}" pos="{x} {y} {HEIGHT / 2}" euler="0 0 {theta}">'
            f'<freejoint/><geom type="box" size="{w / 2} {h / 2} {HEIGHT / 2}" mass="0.1" '
            f'friction="{friction} 0.005 0.0001"/></body>'
        )
    bw, bt = scene["pusher"]["width"], scene["pusher"]["thickness"]
    return f"""
<mujoco model="pushgrasp">
  <option timestep="{TIMESTEP}" integrator="implicitfast"/>
  <worldbody>
    <geom name="table" type="plane" size="5 5 0.1" friction="{friction} 0.005 0.0001"/>
    <body name="bar" mocap="true" pos="0 0 1">
      <geom type="box" size="{bt / 2} {bw / 2} {BAR_HEIGHT / 2}" friction="0.3 0.005 0.0001"/>
    </body>
    {''.join(bodies)}
  </worldbody>
</mujoco>"""


class World:
    """The MuJoCo table: objects in the scene's order, the bar, the end effector."""

    def __init__(self, scene: Dict[str, Any]):
        self.model = mujoco.MjModel.from_xml_string(model_xml(scene))
        self.data = mujoco.MjData(self.model)
        self.ids = [o["id"] for o in scene["objects"]]
        joints = [self.model.body(i).jntadr[0] for i in self.ids]
        self.qpos = [self.model.jnt_qposadr[j] for j in joints]
        self.qvel = [self.model.jnt_dofadr[j] for j in joints]
        self.bar = self.model.body("bar").mocapid[0]
        mujoco.mj_forward(self.model, self.data)

    def poses(self) -> np.ndarray:
        """Every object's [x, y, theta] (yaw from the quaternion)."""
        out = np.empty((len(self.ids), 3))
        for k, a in enumerate(self.qpos):
            x, y = self.data.qpos[a], self.data.qpos[a + 1]
            w, qx, qy, qz = self.data.qpos[a + 3 : a + 7]
            out[k] = (x, y, math.atan2(2 * (w * qz + qx * qy), 1 - 2 * (qy * qy + qz * qz)))
        return out

    def step(self, seconds: float) -> None:
        for _ in range(max(1, round(seconds / TIMESTEP))):
            mujoco.mj_step(self.model, self.data)

    def set_bar(self, x: float, y: float, z: float, angle: float) -> None:
        self.data.mocap_pos[self.bar] = (x, y, z)
        self.data.mocap_quat[self.bar] = (math.cos(angle / 2), 0, 0, math.sin(angle / 2))

    def grasp(self, index: int, to: List[float]) -> None:
        """Suction as a teleport: the object is set down at `to`, at rest."""
        a, v = self.qpos[index], self.qvel[index]
        x, y, theta = to
        self.data.qpos[a : a + 7] = (x, y, HEIGHT / 2, math.cos(theta / 2), 0, 0, math.sin(theta / 2))
        self.data.qvel[v : v + 6] = 0
        mujoco.mj_forward(self.model, self.data)
        self.step(SETTLE)

    def push(self, start: List[float], direction: List[float], distance: float) -> None:
        """The bar, orthogonal to `direction`, lowered at `start` and moved `distance`."""
        angle = math.atan2(direction[1], direction[0])
        z = BAR_HEIGHT / 2 + 0.001
        self.set_bar(start[0], start[1], z, angle)
        steps = max(1, round(distance / BAR_SPEED / TIMESTEP))
        for k in range(1, steps + 1):
            s = distance * k / steps
            self.set_bar(start[0] + s * direction[0], start[1] + s * direction[1], z, angle)
            mujoco.mj_step(self.model, self.data)
        self.set_bar(0, 0, 1, 0)
        self.step(SETTLE)


def action_end(action: Dict[str, Any]) -> List[float]:
    if action["type"] == "grasp":
        return action["to"][:2]
    d = action["distance"]
    return [action["start"][0] + d * action["direction"][0], action["start"][1] + d * action["direction"][1]]


def with_poses(scene: Dict[str, Any], poses: np.ndarray) -> Dict[str, Any]:
    out = dict(scene)
    out["objects"] = [dict(o, pose=[float(v) for v in p]) for o, p in zip(scene["objects"], poses)]
    return out


def run(
    scene: Dict[str, Any],
    horizon: int = 1,
    max_actions: Optional[int] = None,
    out=sys.stdout,
    plan_ahead: bool = False,
    snap: float = 0.0,
) -> Dict[str, Any]:
    """The closed loop; returns a summary: solved, actions, grasps, pushes, final_cost,
    the planner's own time per decision (median, and the median over grasps and pushes
    apart: the action before the decision) and the objects snapped to their prediction."""
    world = World(scene)
    planner = pushgrasp.Planner(scene, horizon=horizon, snap=snap)
    limit = max_actions if max_actions is not None else 3 * len(scene["objects"])
    index = {o["id"]: k for k, o in enumerate(scene["objects"])}
    counts = {"grasp": 0, "push": 0}
    seconds: List[float] = []
    after = {"grasp": [], "push": []}  # decision times by the action executed before
    snapped = 0
    answer = planner.next()
    while answer["action"] is not None and sum(counts.values()) < limit:
        seconds.append(planner.last_seconds)
        a = answer["action"]
        ahead = threading.Thread(target=planner.prepare) if plan_ahead else None
        if ahead:
            ahead.start()
        if a["type"] == "grasp":
            world.grasp(index[a["object"]], a["to"])
        else:
            world.push(a["start"], a["direction"], a["distance"])
        if ahead:
            ahead.join()
        counts[a["type"]] += 1
        observed = world.poses()
        print(
            f"{sum(counts.values()):3d} {a['type']:5s} predicted J {answer['predicted_cost']:.3f}, "
            f"planning {planner.last_seconds * 1e3:.0f} ms",
            file=out,
        )
        try:
            answer = planner.next(observed, ee=action_end(a))
        except pushgrasp.InvalidInput as e:
            print(f"MuJoCo left a state the planner refuses: {e}", file=out)
            break
        if answer["action"] is not None:
            after[a["type"]].append(planner.last_seconds)
        snapped += planner.snapped
    # J and sortedness of the final state, by the planner's own rules (a plan of no action).
    final = pushgrasp.plan(with_poses(scene, world.poses()), max_actions=0)
    summary = {
        "solved": final["solved"],
        "actions": sum(counts.values()),
        "grasps": counts["grasp"],
        "pushes": counts["push"],
        "final_cost": final["final_cost"],
        "median_planning_ms": median_ms(seconds),
        "median_planning_ms_after_grasps": median_ms(after["grasp"]),
        "median_planning_ms_after_pushes": median_ms(after["push"]),
        "snapped": snapped,
    }
    print(json.dumps(summary), file=out)
    return summary


def median_ms(seconds: List[float]) -> float:
    return float(np.median(seconds) * 1e3) if seconds else 0.0


def main(argv: Optional[List[str]] = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("scene", help="a pushgrasp-scene/1 file of box-shaped objects")
    ap.add_argument("--horizon", type=int, default=1)
    ap.add_argument("--max-actions", type=int, default=None)
    ap.add_argument("--plan-ahead", action="store_true", help="Planner.prepare beside each action")
    ap.add_argument("--snap", type=float, default=0.0, help="observation deadband, metres (Planner(snap=M))")
    args = ap.parse_args(argv)
    with open(args.scene) as f:
        scene = json.load(f)
    summary = run(scene, args.horizon, args.max_actions, plan_ahead=args.plan_ahead, snap=args.snap)
    return 0 if summary["solved"] else 1


if __name__ == "__main__":
    sys.exit(main())
