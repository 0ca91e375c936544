"""A pushgrasp arm scene executed in MuJoCo by the arm's own joint-position actuators.

The model is ``pushgrasp export mjcf``'s: the table, the objects as free prisms of their
heights, the arm from its chain with a position actuator per joint, the tool with its bar,
and the suction as one inactive weld per object. A step is executed as a robot would: the
actuators' targets follow the step's timed joint path (``joints``, linear between
waypoints); the weld of the object under the cup is made active at the pick waypoint (with
the relative pose of that instant) and inactive at the place. Nothing is teleported.

Open loop (``--plan PLAN``) runs a plan's steps; closed loop (the default) asks
``pushgrasp.Planner`` for each next action from the poses MuJoCo shows and the joints the
arm is at (``Planner.next(poses, joints=q)``), and executes the answer's joint path.

    pip install . mujoco imageio
    python examples/mujoco_arm.py SCENE.json [--plan PLAN] [--max-actions K]
        [--video OUT.gif|OUT.mp4] [--json]

Prints one line per action and a summary (``--json``: one JSON line); exit status 0 when
the scene ends sorted with nothing lost. ``--video`` renders with MuJoCo's offscreen
renderer (EGL, else OSMesa); where neither is available it says so and writes no video.
"""

from __future__ import annotations

import argparse
import json
import math
import os
import shutil
import subprocess
import sys
import tempfile
from typing import Any, Dict, List, Optional, Tuple

# MuJoCo picks its OpenGL back end at import: offscreen EGL unless the user chose one.
os.environ.setdefault("MUJOCO_GL", "egl")

import mujoco  # noqa: E402
import numpy as np  # noqa: E402

SETTLE = 0.3  # s held at the end of each step
TIP_OVER = 0.2  # rad from upright: lost
CUP_REACH = 0.01  # m: the object's top within this of the tip at a pick
FRAME_DT = 1.0 / 15.0  # s between video frames
MOVED = 1e-3  # m: a push moved an object this far (predicted or seen), as bench execute counts


def push_error(
    before: List[List[float]], predicted: List[List[float]], seen: List[List[float]], predicted_before=None
) -> List[float]:
    """Position errors (m) of the objects a push moved (in the prediction, from predicted_before, or
    as seen, from before), predicted against seen: bench execute's and pushgrasp run's measure."""
    pb = predicted_before if predicted_before is not None else before
    return [
        math.dist(p[:2], q[:2])
        for b, c, p, q in zip(before, pb, predicted, seen)
        if math.dist(p[:2], c[:2]) > MOVED or math.dist(q[:2], b[:2]) > MOVED
    ]


def cost_of(scene: Dict[str, Any], poses: List[List[float]]) -> Optional[float]:
    """J of poses by the planner's own solver (pushgrasp.plan with no action); None without the
    package or where the state is no valid scene state (an object out of reach)."""
    try:
        import pushgrasp
    except ImportError:
        return None
    s = json.loads(json.dumps(scene))
    for o, p in zip(s["objects"], poses):
        o["pose"] = p
    try:
        return float(pushgrasp.plan(s, max_actions=0, no_timings=True)["initial_cost"])
    except Exception:
        return None


def predicted_push(scene: Dict[str, Any], poses: List[List[float]], action: Dict[str, Any], **options: Any):
    """The 2D prediction of a push from poses: the state after the first step of a plan from
    them, when that step is the same push (a closed-loop answer carries no predicted state)."""
    import pushgrasp

    s = json.loads(json.dumps(scene))
    for o, p in zip(s["objects"], poses):
        o["pose"] = p
    try:
        steps = pushgrasp.plan(s, max_actions=1, no_timings=True, **options)["steps"]
    except Exception:
        return None
    if not steps or steps[0]["action"] != action:
        return None
    return steps[0]["state"]


def pushgrasp_bin() -> str:
    """The pushgrasp command: $PUSHGRASP_BIN, else on PATH, else this repository's build."""
    for cand in (os.environ.get("PUSHGRASP_BIN"), shutil.which("pushgrasp")):
        if cand:
            return cand
    here = os.path.dirname(os.path.abspath(__file__))
    for profile in ("release", "debug"):
        cand = os.path.join(here, "..", "target", profile, "pushgrasp")
        if os.path.exists(cand):
            return cand
    raise SystemExit("pushgrasp not found: set PUSHGRASP_BIN or build it (cargo build --release)")


def export_model(scene_path: str) -> mujoco.MjModel:
    with tempfile.TemporaryDirectory() as tmp:
        out = os.path.join(tmp, "scene.xml")
        r = subprocess.run([pushgrasp_bin(), "export", "mjcf", scene_path, "--out", out], capture_output=True, text=True)
        if r.returncode != 0:
            raise SystemExit(f"pushgrasp export mjcf failed: {r.stderr.strip()}")
        return mujoco.MjModel.from_xml_path(out)


def inside(poly: List[List[float]], p: Tuple[float, float]) -> bool:
    """Whether p is in the convex polygon (either winding), boundary included."""
    n, sign = len(poly), 0
    for k in range(n):
        (ax, ay), (bx, by) = poly[k], poly[(k + 1) % n]
        c = (bx - ax) * (p[1] - ay) - (by - ay) * (p[0] - ax)
        if abs(c) <= 1e-9 * max(1.0, math.hypot(bx - ax, by - ay)):
            continue
        s = 1 if c > 0 else -1
        if sign and s != sign:
            return False
        sign = s
    return True


def sorted_state(scene: Dict[str, Any], poses: List[List[float]]) -> bool:
    count: Dict[Tuple[int, int], int] = {}
    for o, p in zip(scene["objects"], poses):
        where = [j for j, r in enumerate(scene["regions"]) if inside(r["polygon"], (p[0], p[1]))]
        if len(where) != 1:
            return False
        key = (where[0], o["category"])
        count[key] = count.get(key, 0) + 1
    return all(n <= scene["regions"][j]["capacity"][k] for (j, k), n in count.items())


class Arm:
    """The MuJoCo model and data, the arm's joints and actuators, the suction welds."""

    def __init__(self, scene: Dict[str, Any], model: mujoco.MjModel):
        self.scene, self.m = scene, model
        self.d = mujoco.MjData(model)
        # Poses are read from xpos/xmat, which only forward kinematics fills in.
        mujoco.mj_forward(model, self.d)
        self.scratch = mujoco.MjData(model)
        self.ids = [o["id"] for o in scene["objects"]]
        self.body = [model.body(i).id for i in self.ids]
        self.qadr = [model.jnt_qposadr[model.body_jntadr[b]] for b in self.body]
        self.weld = [model.equality(f"suction_{i}").id for i in self.ids]
        self.arm_joints = [j for j in range(model.njnt) if model.jnt_type[j] == mujoco.mjtJoint.mjJNT_HINGE]
        self.arm_qadr = [model.jnt_qposadr[j] for j in self.arm_joints]
        self.joint_names = [model.joint(j).name for j in self.arm_joints]
        self.tool = model.body("tool").id
        self.tip = model.site("tip").id
        self.links = {model.body(f"link{k + 1}").id for k in range(len(self.arm_joints))}
        arm = scene["robot"]["reach"]["arm"]
        self.grasp_z = arm.get("grasp_z", 0.05)
        self.held: Optional[int] = None
        self.knocked: set = set()
        self.missed = 0
        self.frames: List[np.ndarray] = []
        self.renderer = None
        self.next_frame = 0.0

    def height(self, i: int) -> float:
        return self.scene["objects"][i].get("height", self.grasp_z)

    def start(self, q: List[float]) -> None:
        for a, v in zip(self.arm_qadr, q):
            self.d.qpos[a] = v
        self.d.ctrl[:] = q
        mujoco.mj_forward(self.m, self.d)
        self.settle(0.5)

    def tip_at(self, q: List[float]) -> np.ndarray:
        for a, v in zip(self.arm_qadr, q):
            self.scratch.qpos[a] = v
        mujoco.mj_kinematics(self.m, self.scratch)
        return self.scratch.site_xpos[self.tip].copy()

    def joints(self) -> List[float]:
        return [float(self.d.qpos[a]) for a in self.arm_qadr]

    def poses(self) -> List[List[float]]:
        out = []
        for b in self.body:
            x, y, _ = self.d.xpos[b]
            r = self.d.xmat[b].reshape(3, 3)
            out.append([float(x), float(y), math.atan2(r[1, 0], r[0, 0])])
        return out

    def lost(self) -> List[str]:
        bad = []
        for i, b in enumerate(self.body):
            up = self.d.xmat[b].reshape(3, 3)[2, 2]
            if self.d.xpos[b][2] < -0.05 or math.acos(max(-1.0, min(1.0, up))) > TIP_OVER:
                bad.append(self.ids[i])
        return bad

    def grip(self, i: int) -> None:
        """The suction takes object i if its top is at the cup, with the relative pose now."""
        tip = self.d.site_xpos[self.tip]
        top = self.d.xpos[self.body[i]] + self.d.xmat[self.body[i]].reshape(3, 3)[:, 2] * self.height(i)
        if np.linalg.norm(tip - top) > CUP_REACH:
            self.missed += 1
            return
        t, o = self.tool, self.body[i]
        r1 = self.d.xmat[t].reshape(3, 3)
        pos = r1.T @ (self.d.xpos[o] - self.d.xpos[t])
        qi, qr = np.zeros(4), np.zeros(4)
        mujoco.mju_negQuat(qi, self.d.xquat[t])
        mujoco.mju_mulQuat(qr, qi, self.d.xquat[o])
        e = self.weld[i]
        self.m.eq_data[e, 3:6] = pos
        self.m.eq_data[e, 6:10] = qr
        self.d.eq_active[e] = 1
        self.held = i

    def release(self) -> None:
        if self.held is not None:
            self.d.eq_active[self.weld[self.held]] = 0
            self.held = None

    def step_physics(self) -> None:
        mujoco.mj_step(self.m, self.d)
        for c in self.d.contact[: self.d.ncon]:
            b1, b2 = self.m.geom_bodyid[c.geom1], self.m.geom_bodyid[c.geom2]
            for a, b in ((b1, b2), (b2, b1)):
                if a in self.links and b in self.body:
                    self.knocked.add(self.ids[self.body.index(b)])
        if self.renderer is not None and self.d.time >= self.next_frame:
            self.renderer.update_scene(self.d, camera=self.camera)
            self.frames.append(self.renderer.render().copy())
            self.next_frame += FRAME_DT

    def settle(self, seconds: float) -> None:
        end = self.d.time + seconds
        while self.d.time < end:
            self.step_physics()

    def execute(self, action: Dict[str, Any], path: List[List[float]]) -> None:
        """The actuators follow the timed path; a grasp grips at its pick and lets go at its place."""
        w = np.array(path)
        t0 = self.d.time
        pick = place = None
        if action["type"] == "grasp":
            i = self.ids.index(action["object"])
            h = self.height(i)
            fr = np.array([action["from"][0], action["from"][1], h])
            to = np.array([action["to"][0], action["to"][1], h])
            tips = [self.tip_at(list(row[1:])) for row in w]
            pick = int(np.argmin([np.linalg.norm(p - fr) for p in tips]))
            place = pick + int(np.argmin([np.linalg.norm(p - to) for p in tips[pick:]]))
        k, tried = 0, False
        while self.d.time - t0 < w[-1, 0]:
            t = self.d.time - t0
            while k + 1 < len(w) - 1 and w[k + 1, 0] <= t:
                k += 1
            a, b = w[k], w[k + 1]
            s = min(1.0, max(0.0, (t - a[0]) / (b[0] - a[0])))
            self.d.ctrl[:] = a[1:] + s * (b[1:] - a[1:])
            if pick is not None and not tried and t >= w[pick, 0] and k < place:
                # One try per pick: a cup over nothing counts one missed grasp.
                tried = True
                self.grip(i)
            if place is not None and self.held is not None and t >= w[place, 0]:
                self.release()
            self.step_physics()
        self.d.ctrl[:] = w[-1, 1:]
        self.release()
        self.settle(SETTLE)


def open_renderer(arm: Arm, path: str) -> None:
    try:
        arm.renderer = mujoco.Renderer(arm.m, 360, 480)
    except Exception as e:  # no offscreen GL here: say so, write no video
        reason = (str(e).splitlines() or ["unknown"])[0]
        print(
            f"mujoco_arm: no offscreen OpenGL ({os.environ['MUJOCO_GL']}: {reason}); {path} not written "
            "(MUJOCO_GL=osmesa with Debian's libosmesa6 is another way)",
            file=sys.stderr,
        )
        return
    # From behind and above the arm, looking at the middle of the objects and regions.
    pts = [o["pose"][:2] for o in arm.scene["objects"]] + [v for r in arm.scene["regions"] for v in r["polygon"]]
    lo, hi = np.min(pts, axis=0), np.max(pts, axis=0)
    cam = mujoco.MjvCamera()
    cam.lookat[:] = [(lo[0] + hi[0]) / 2, (lo[1] + hi[1]) / 2, 0.05]
    cam.distance = 0.8 + 1.0 * float(np.max(hi - lo))
    cam.azimuth, cam.elevation = -90.0, -50.0
    arm.camera = cam


def write_video(arm: Arm, path: str) -> None:
    if not arm.frames:
        return
    try:
        import imageio.v2 as imageio
    except ImportError:
        print(f"mujoco_arm: imageio is not installed (pip install imageio); {path} not written", file=sys.stderr)
        return
    if path.endswith(".gif"):
        imageio.mimsave(path, arm.frames[::2], duration=2 * FRAME_DT, loop=0)
    else:
        imageio.mimsave(path, arm.frames, fps=round(1 / FRAME_DT))
    print(f"mujoco_arm: wrote {path} ({len(arm.frames)} frames)", file=sys.stderr)


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("scene")
    ap.add_argument("--plan", help="run this plan open loop (default: closed loop through pushgrasp.Planner)")
    ap.add_argument("--max-actions", type=int, default=200)
    ap.add_argument("--horizon", type=int, default=1)
    ap.add_argument(
        "--reach-margin",
        type=float,
        default=0.06,
        help="closed loop: the planner's reach margin (m; default 0.06, pushgrasp run's fixed part; "
        "run also adds 10 bounding radii per metre of a push, which Planner does not expose)",
    )
    ap.add_argument("--video", help="OUT.gif or OUT.mp4")
    ap.add_argument("--json", action="store_true", help="print the summary as one JSON line")
    a = ap.parse_args()
    scene = json.load(open(a.scene))
    if "arm" not in scene["robot"]["reach"]:
        raise SystemExit("mujoco_arm: the scene has no arm (robot.reach.arm); see mujoco_closed_loop.py")
    arm = Arm(scene, export_model(a.scene))
    if a.video:
        open_renderer(arm, a.video)
    actions = grasps = pushes = 0
    duration, errors, unpredicted = 0.0, [], 0
    if a.plan:
        plan = json.load(open(a.plan))
        arm.start(plan["steps"][0]["joints"][0][1:] if plan["steps"] else [0.0] * len(arm.arm_joints))
        planned = [o["pose"] for o in scene["objects"]]
        for step in plan["steps"][: a.max_actions]:
            before = arm.poses()
            arm.execute(step["action"], step["joints"])
            actions += 1
            grasps += step["action"]["type"] == "grasp"
            duration += step["duration"]
            if step["action"]["type"] == "push":
                # Against the plan's state: open loop, the drift of earlier steps included.
                errors += push_error(before, step["state"], arm.poses(), planned)
            planned = step["state"]
            print(f"{actions:3d} {step['action']['type']:5s} lost {len(arm.lost())}", file=sys.stderr)
    else:
        import pushgrasp

        options = {"horizon": a.horizon, "reach_margin": a.reach_margin}
        planner = pushgrasp.Planner(os.path.abspath(a.scene), **options)
        started = False
        for _ in range(a.max_actions):
            before = arm.poses()
            answer = planner.next(before, joints=arm.joints() if started else None)
            if answer.get("action") is None:
                break
            if "joints" not in answer:
                raise SystemExit("mujoco_arm: this pushgrasp answers without joint paths (an arm scene needs them)")
            if not started:
                arm.start(answer["joints"][0][1:])
                started = True
            predicted = None
            if answer["action"]["type"] == "push":
                predicted = predicted_push(scene, planner.poses, answer["action"], **options)
                unpredicted += predicted is None
            arm.execute(answer["action"], answer["joints"])
            actions += 1
            grasps += answer["action"]["type"] == "grasp"
            duration += answer["duration"]
            if predicted is not None:
                errors += push_error(planner.poses, predicted, arm.poses())
            print(f"{actions:3d} {answer['action']['type']:5s} predicted J {answer['predicted_cost']:.3f}", file=sys.stderr)
            if arm.lost():
                break
    pushes = actions - grasps
    lost = arm.lost()
    solved = sorted_state(scene, arm.poses()) and not lost
    final = arm.poses()
    summary = {
        "solved": solved,
        "actions": actions,
        "grasps": grasps,
        "pushes": pushes,
        "duration": round(duration, 3),
        "lost": len(lost),
        "knocked": len(arm.knocked),
        "missed_grasps": arm.missed,
        "final_cost": None if (j := cost_of(scene, final)) is None else round(j, 4),
        "moved": len(errors),
        "push_error_median_mm": round(1000 * float(np.median(errors)), 2) if errors else None,
        "push_error_p90_mm": round(1000 * float(np.quantile(errors, 0.9, method="nearest")), 2) if errors else None,
        "push_error_max_mm": round(1000 * max(errors), 2) if errors else None,
        "pushes_unpredicted": unpredicted,
    }
    for i in lost:
        print(f"mujoco_arm: lost {i}", file=sys.stderr)
    if a.video:
        write_video(arm, a.video)
    print(json.dumps(summary) if a.json else " ".join(f"{k} {v}" for k, v in summary.items()))
    return 0 if solved else 1


if __name__ == "__main__":
    sys.exit(main())
