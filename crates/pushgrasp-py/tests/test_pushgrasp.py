"""The Python package against FORMATS.md "Commands": plan and Planner answer as the
command line does (the same JSON, as dicts), numpy input, errors naming the field, the GIL
released while planning, and the MuJoCo example on a 20-object scene.

Comparisons with the command line need its binary: $PUSHGRASP_BIN, or the repository's
target/release or target/debug build; without one they are skipped, unless
PUSHGRASP_REQUIRE_ALL=1 (CI), which also makes a missing mujoco a failure.
"""

import copy
import json
import os
import pathlib
import subprocess
import sys
import threading

import numpy as np
import pytest

import pushgrasp

HERE = pathlib.Path(__file__).resolve().parent
ROOT = HERE.parents[2]
SCENES = ROOT / "tests" / "data" / "scenes"
CUBES_20 = HERE / "data" / "cubes_n20.json"
REQUIRE_ALL = os.environ.get("PUSHGRASP_REQUIRE_ALL") == "1"


def load(path):
    with open(path) as f:
        return json.load(f)


def binary():
    candidates = [os.environ.get("PUSHGRASP_BIN")] + [str(ROOT / "target" / p / "pushgrasp") for p in ("release", "debug")]
    for c in candidates:
        if c and os.path.exists(c):
            return c
    if REQUIRE_ALL:
        pytest.fail("no pushgrasp binary (set PUSHGRASP_BIN)")
    pytest.skip("no pushgrasp binary to compare with")


def cli(args, stdin=None):
    r = subprocess.run([binary()] + args, input=stdin, capture_output=True, text=True)
    assert r.returncode in (0, 1), r.stderr
    return json.loads(r.stdout)


def poses_of(scene):
    return [o["pose"] for o in scene["objects"]]


def with_poses(scene, poses):
    s = copy.deepcopy(scene)
    for o, p in zip(s["objects"], poses):
        o["pose"] = [float(v) for v in p]
    return s


def end_of(action):
    if action["type"] == "grasp":
        return action["to"][:2]
    d = action["distance"]
    return [action["start"][0] + d * action["direction"][0], action["start"][1] + d * action["direction"][1]]


# --- plan ---------------------------------------------------------------------------


def test_plan_is_the_commands_plan():
    path = SCENES / "unlabeled_n30.json"
    ours = pushgrasp.plan(str(path), horizon=2, branching="best-per-region", no_timings=True)
    theirs = cli(["plan", str(path), "--horizon", "2", "--branching", "best-per-region", "--no-timings"])
    assert ours == theirs
    assert list(ours) == list(theirs), "keys in the JSON's order"
    assert ours["format"] == "pushgrasp-plan/1" and ours["solved"] is True


def test_plan_takes_dicts_and_paths_alike():
    path = SCENES / "small_valid.json"
    a = pushgrasp.plan(load(path), no_timings=True)
    assert a == pushgrasp.plan(path, no_timings=True) == pushgrasp.plan(str(path), no_timings=True)
    assert isinstance(a["steps"][0]["state"][0][0], float)
    assert isinstance(a["totals"]["actions"], int)


def test_plan_options():
    path = SCENES / "unlabeled_n30.json"
    p = pushgrasp.plan(path, grasp_only=True, max_actions=3, no_timings=True)
    assert p["status"] == "out_of_actions" and len(p["steps"]) == 3
    assert all(s["action"]["type"] == "grasp" for s in p["steps"])
    assert all(s["planning_seconds"] == 0 for s in p["steps"])


# --- Planner ------------------------------------------------------------------------


def test_planner_answers_as_next_in_a_closed_loop():
    """Several states of a plan, the end effector given or defaulted: each answer is
    `pushgrasp next --ee` on the same state, exactly."""
    path = SCENES / "mixed_n40_t3.json"
    scene = load(path)
    flags = ["--horizon", "2"]
    states = [s["state"] for s in cli(["plan", str(path), "--max-actions", "4", "--no-timings"] + flags)["steps"]]
    planner = pushgrasp.Planner(scene, horizon=2)
    answer = planner.next()
    assert answer == cli(["next", str(path)] + flags)
    ee = end_of(answer["action"])
    for k, state in enumerate(states):
        told = [0.1, 0.45] if k == 1 else None
        answer = planner.next(state, ee=told)
        ee = told or ee
        assert list(planner.ee) == ee
        expected = cli(["next", "-", "--ee", f"{ee[0]!r},{ee[1]!r}"] + flags, stdin=json.dumps(with_poses(scene, state)))
        assert answer == expected, f"state {k}"
        if answer["action"] is None:
            break
        ee = end_of(answer["action"])
    assert planner.last_seconds > 0


def test_planning_ahead_changes_no_answer():
    """prepare() in a thread beside the 'execution' of each action, finished or stopped by
    next; the same answers as a planner that does not plan ahead, on states as predicted
    and on others."""
    scene = load(SCENES / "unlabeled_n30.json")
    steps = pushgrasp.plan(scene, horizon=2, max_actions=4, no_timings=True)["steps"]
    ahead, plain = pushgrasp.Planner(scene, horizon=2), pushgrasp.Planner(scene, horizon=2)
    assert ahead.prepare() is False, "nothing answered yet"
    assert ahead.next() == plain.next()
    for k, step in enumerate(steps):
        t = threading.Thread(target=ahead.prepare)
        t.start()
        assert len(ahead.ee) == 2 and len(ahead.poses) == len(scene["objects"]), "readable while it plans ahead"
        if k < 2:
            t.join()  # later, next stops the planning ahead under way, as serve does
        state = np.array(step["state"])
        if k % 2:
            state[:, 0] += 1e-4  # not quite what was predicted
        assert ahead.next(state) == plain.next(state), f"step {k}"
        t.join()


def test_snap_takes_near_observations_at_the_prediction():
    """With snap, a state observed within the deadband of the last answer's prediction is
    planned on as predicted (the answer `next`'s on the predicted state); farther off, as
    observed. Without snap, answers carry no "snapped"."""
    path = SCENES / "unlabeled_n30.json"
    scene = load(path)
    predicted = pushgrasp.plan(scene, max_actions=1, no_timings=True)["steps"][0]["state"]
    snapping, plain = pushgrasp.Planner(scene, snap=0.001), pushgrasp.Planner(scene)
    first = snapping.next()
    assert first == {**plain.next(), "snapped": 0}
    near = np.array(predicted)
    near[:, 1] -= 3e-4
    answer = snapping.next(near)
    assert answer.pop("snapped") == len(predicted) == snapping.snapped
    assert snapping.poses == predicted
    assert answer == plain.next(predicted)
    assert "snapped" not in plain.next(near)
    assert snapping.next()["snapped"] == 0, "no observation, nothing snapped"
    with pytest.raises(TypeError):
        pushgrasp.Planner(scene, 0.001)  # snap is a keyword
    raises("snap", pushgrasp.Planner, scene, snap=-0.001)
    raises("snap", pushgrasp.Planner, scene, snap="1mm")


def test_sorted_scene_has_no_action():
    scene = load(SCENES / "small_valid.json")
    final = pushgrasp.plan(scene, no_timings=True)
    assert final["solved"]
    planner = pushgrasp.Planner(scene)
    assert planner.next(final["steps"][-1]["state"]) == {"action": None}
    assert len(planner) == len(scene["objects"])


# --- numpy --------------------------------------------------------------------------


def test_numpy_poses_are_lists():
    scene = load(SCENES / "labeled_n30.json")
    state = pushgrasp.plan(scene, max_actions=2, no_timings=True)["steps"][-1]["state"]
    a = pushgrasp.Planner(scene).next(state)
    assert pushgrasp.Planner(scene).next(np.array(state)) == a
    assert pushgrasp.Planner(scene).next(np.array(state).T.copy().T) == a, "a non-contiguous array"
    assert pushgrasp.Planner(scene).next([tuple(p) for p in state]) == a
    b = pushgrasp.Planner(scene).next(np.array(state, dtype=np.float32))
    assert b["action"] is not None


def test_numpy_in_scene_dicts():
    scene = load(SCENES / "small_valid.json")
    s = copy.deepcopy(scene)
    s["objects"][0]["pose"] = np.array(s["objects"][0]["pose"])
    s["regions"][0]["capacity"] = np.array(s["regions"][0]["capacity"], dtype=np.int64)
    assert pushgrasp.plan(s, no_timings=True) == pushgrasp.plan(scene, no_timings=True)


# --- errors -------------------------------------------------------------------------


def raises(field, f, *args, **kwargs):
    with pytest.raises(ValueError) as e:
        f(*args, **kwargs)
    assert isinstance(e.value, pushgrasp.InvalidInput)
    assert e.value.field == field, str(e.value)
    if field:
        assert field in str(e.value)
    return e.value


def test_bad_options_name_the_option():
    scene = load(SCENES / "small_valid.json")
    raises("horizn", pushgrasp.Planner, scene, horizn=2)
    raises("horizon", pushgrasp.Planner, scene, horizon=0)
    raises("horizon", pushgrasp.Planner, scene, horizon="3")
    raises("horizon", pushgrasp.Planner, scene, horizon=2.5)
    raises("grasp_only", pushgrasp.plan, scene, grasp_only=1)
    raises("max_actions", pushgrasp.Planner, scene, max_actions=3)
    raises("branching", pushgrasp.Planner, scene, branching="best")
    raises("reach_margin", pushgrasp.Planner, scene, reach_margin=float("nan"))
    raises("time_budget", pushgrasp.plan, scene, time_budget=-1.0)
    raises("low_level_only", pushgrasp.plan, scene, low_level_only=True, horizon=2)


def test_bad_scenes_name_the_field():
    scene = load(SCENES / "small_valid.json")
    bad = copy.deepcopy(scene)
    bad["objects"][1]["pose"][1] = float("nan")
    raises("objects[1].pose[1]", pushgrasp.plan, bad)
    bad = copy.deepcopy(scene)
    bad["objects"][0]["shape"] = {"polygon": [[0, 0], [0.05, 0.05], [0.05, 0], [0, 0.05]]}
    raises("objects[0].shape.polygon", pushgrasp.Planner, bad)
    bad = copy.deepcopy(scene)
    del bad["pusher"]
    raises("pusher", pushgrasp.plan, bad)
    bad = copy.deepcopy(scene)
    bad["objects"][0]["pose"] = [0.1, "x", 0]
    e = raises("objects[0].pose[1]", pushgrasp.plan, bad)
    assert "line" not in str(e), "no position in a dict"
    raises("format", pushgrasp.plan, dict(scene, format="pushgrasp-plan/1"))
    raises("scene", pushgrasp.plan, 42)
    with pytest.raises(FileNotFoundError):
        pushgrasp.plan("no/such/scene.json")


def test_bad_poses_name_the_field_and_change_nothing():
    scene = load(SCENES / "unlabeled_n30.json")
    planner = pushgrasp.Planner(scene)
    first = planner.next()
    poses = poses_of(scene)
    n = len(poses)
    raises("poses", planner.next, poses[:-1])
    raises("poses", planner.next, np.zeros((n, 2)))
    raises("poses", planner.next, np.zeros(3 * n))
    raises("poses", planner.next, 7)
    raises("poses[2]", planner.next, poses[:2] + [[0.1, 0.2]] + poses[3:])
    nan = np.array(poses)
    nan[4, 1] = np.nan
    raises("poses[4][1]", planner.next, nan)
    inf = np.array(poses)
    inf[0, 2] = np.inf
    raises("poses[0][2]", planner.next, inf)
    far = np.array(poses)
    far[5] = (40.0, 0.0, 0.0)
    raises("poses[5]", planner.next, far)
    raises("ee[1]", planner.next, poses, ee=[0.0, float("nan")])
    raises("ee", planner.next, poses, ee=[0.0])
    raises("ee[0]", planner.next, poses, ee=["a", 0.0])
    assert planner.ee == tuple(scene["robot"]["home"])
    assert planner.next() == first


# --- the GIL ------------------------------------------------------------------------


def test_planning_releases_the_gil():
    """Another Python thread runs while a plan is being computed."""
    scene = load(SCENES / "dense_unlabeled_n60.json")
    counted = [0]
    done = threading.Event()

    def count():
        while not done.is_set():
            counted[0] += 1

    # Short slices: with the GIL held during planning, the counter could only run in the
    # few slices before and after it (about 50 000 counts here, against over a million
    # with it released).
    interval = sys.getswitchinterval()
    sys.setswitchinterval(1e-5)
    try:
        t = threading.Thread(target=count)
        t.start()
        before = counted[0]
        pushgrasp.plan(scene, horizon=2, max_actions=4, serial=True)
        during = counted[0] - before
        done.set()
        t.join()
    finally:
        sys.setswitchinterval(interval)
    assert during > 250_000, during


# --- MuJoCo -------------------------------------------------------------------------


def test_mujoco_closed_loop_sorts_20_cubes(capsys):
    if REQUIRE_ALL:
        import mujoco  # noqa: F401  (a missing mujoco is a failure in CI)
    else:
        pytest.importorskip("mujoco")
    sys.path.insert(0, str(ROOT / "examples"))
    try:
        import mujoco_closed_loop
    finally:
        sys.path.pop(0)
    scene = load(CUBES_20)
    assert len(scene["objects"]) == 20
    summary = mujoco_closed_loop.run(scene, horizon=1)
    assert summary["solved"], summary
    assert summary["final_cost"] == 0
    assert summary["pushes"] > 0 and summary["actions"] <= 3 * 20
    assert "solved" in capsys.readouterr().out


# --- arms ---------------------------------------------------------------------------


def tx90_scene(tmp_path, n=8):
    """A `gen --arm tx90` scene, and its twin whose arm is tests/data/tx90.urdf (the
    built-in chain written as a URDF), copied beside it under arms/."""
    r = subprocess.run([binary(), "gen", "--arm", "tx90", "--n", str(n), "--regions", "2", "--seed", "5"],
                       capture_output=True, text=True, check=True)
    builtin = json.loads(r.stdout)
    (tmp_path / "arms").mkdir()
    (tmp_path / "arms" / "tx90.urdf").write_text((ROOT / "tests" / "data" / "tx90.urdf").read_text())
    twin = copy.deepcopy(builtin)
    twin["robot"]["reach"]["arm"]["model"] = {"urdf": "arms/tx90.urdf", "tip": "flange"}
    return builtin, twin


def test_a_urdf_arm_is_read_relative_to_the_scene_file(tmp_path, monkeypatch):
    builtin, twin = tx90_scene(tmp_path)
    path = tmp_path / "scene.json"
    path.write_text(json.dumps(twin))
    expected = pushgrasp.plan(builtin, max_actions=2, no_timings=True)
    assert expected["steps"][0]["joints"], "an arm plan carries joint paths"
    monkeypatch.chdir("/")
    assert pushgrasp.plan(path, max_actions=2, no_timings=True) == expected
    # A dict's URDF path is relative to the working directory.
    with pytest.raises(ValueError, match="robot.reach.arm.model.urdf"):
        pushgrasp.plan(twin, max_actions=2)
    monkeypatch.chdir(tmp_path)
    assert pushgrasp.plan(twin, max_actions=2, no_timings=True) == expected
    poses = poses_of(builtin)
    assert pushgrasp.Planner(twin).next(poses) == pushgrasp.Planner(builtin).next(poses)


# --- arm answers: joint paths (issue 23) ---------------------------------------------

def arm_scene():
    return cli(["gen", "--arm", "tx90", "--n", "8", "--regions", "2", "--seed", "5"])


def test_arm_answers_carry_the_plans_joint_paths():
    """Planner.next in an arm scene answers as `next` does, with the action's joint path:
    from home the plan's first step, from the plan's joints after step 0 its second; bad
    joints name the field and change nothing."""
    scene = arm_scene()
    plan = pushgrasp.plan(scene, grasp_only=True, max_actions=2, no_timings=True)
    planner = pushgrasp.Planner(scene, grasp_only=True)
    first = planner.next()
    assert first == cli(["next", "-", "--grasp-only"], stdin=json.dumps(scene))
    assert first["joint_names"] == ["joint_1", "joint_2", "joint_3", "joint_4", "joint_5", "joint_6"]
    assert first["joints"] == plan["steps"][0]["joints"] and first["duration"] == plan["steps"][0]["duration"]
    state = plan["steps"][0]["state"]
    q = plan["steps"][0]["joints"][-1][1:]
    raises("joints", planner.next, state, joints=q[:5])
    raises("joints[4]", planner.next, state, joints=q[:4] + [9.0, q[5]])
    raises("joints[2]", planner.next, state, joints=q[:2] + [float("nan")] + q[3:])
    raises("ee", planner.next, state, ee=[q[0] + 1.0, 0.0], joints=q)
    second = planner.next(state, joints=np.array(q))
    assert second["joints"] == plan["steps"][1]["joints"]
    csv = ",".join(repr(v) for v in q)
    assert second == cli(["next", "-", "--grasp-only", "--joints", csv], stdin=json.dumps(with_poses(scene, state)))


def test_unknown_fields_are_python_warnings_even_when_the_scene_is_invalid():
    scene = load(SCENES / "unlabeled_n30.json")
    scene["robot"]["hom"] = scene["robot"].pop("home", [0.0, 0.5])
    with pytest.warns(UserWarning, match=r"robot\.hom: unknown field"):
        pushgrasp.Planner(scene)
    scene["objects"][1]["pose"] = scene["objects"][0]["pose"]
    with pytest.warns(UserWarning, match=r"robot\.hom"):
        with pytest.raises(ValueError):
            pushgrasp.Planner(scene)


def test_the_readmes_python_snippet_runs(tmp_path, monkeypatch):
    """README.md's Python block, as written, on the Quick start's scene."""
    text = (ROOT / "README.md").read_text()
    blocks = text.split("```python\n")[1:]
    assert blocks, "the README has a Python snippet"
    cli_scene = cli(["gen", "--arm", "tx90", "--n", "24", "--regions", "2", "--labels", "mixed", "--seed", "1"])
    (tmp_path / "scene.json").write_text(json.dumps(cli_scene))
    monkeypatch.chdir(tmp_path)
    for block in blocks:
        exec(compile(block.split("```")[0], "README.md", "exec"), {})


# --- MuJoCo with the arm -----------------------------------------------------------


def mujoco_arm(args):
    """examples/mujoco_arm.py's summary line for ARGS, run as a user would."""
    if REQUIRE_ALL:
        import mujoco  # noqa: F401  (a missing mujoco is a failure in CI)
    else:
        pytest.importorskip("mujoco")
    env = dict(os.environ, PUSHGRASP_BIN=binary())
    r = subprocess.run([sys.executable, str(ROOT / "examples" / "mujoco_arm.py")] + args + ["--json"],
                       capture_output=True, text=True, env=env, timeout=900)
    assert r.returncode in (0, 1), r.stderr
    return json.loads(r.stdout.strip().splitlines()[-1])


def test_mujoco_arm_executes_a_grasp_plan_with_the_arms_actuators(tmp_path):
    scene = tmp_path / "scene.json"
    plan = tmp_path / "plan.json"
    subprocess.run([binary(), "gen", "--arm", "tx90", "--n", "6", "--regions", "2", "--seed", "5", "--out", str(scene)],
                   check=True, capture_output=True)
    subprocess.run([binary(), "plan", str(scene), "--grasp-only", "--out", str(plan), "--quiet"], check=True)
    s = mujoco_arm([str(scene), "--plan", str(plan)])
    assert s["actions"] == len(load(plan)["steps"]) and s["grasps"] == s["actions"]
    # Every pick found its object under the cup, nothing was lost or knocked, and the
    # scene ended sorted in MuJoCo's physics.
    assert (s["missed_grasps"], s["lost"], s["knocked"]) == (0, 0, 0), s
    assert s["solved"], s


def test_mujoco_arm_closed_loop_through_the_planners_joint_answers(tmp_path):
    # Issue 23: the closed loop had never run: before the first mj_forward MuJoCo showed every
    # object at the origin, and Planner refused the state. Now each answer's joint path is
    # executed from the joints the arm is at, and the scene sorts in MuJoCo.
    scene = tmp_path / "scene.json"
    subprocess.run([binary(), "gen", "--arm", "tx90", "--n", "6", "--regions", "2", "--seed", "5", "--out", str(scene)],
                   check=True, capture_output=True)
    s = mujoco_arm([str(scene), "--max-actions", "30"])
    assert s["actions"] >= 1 and s["actions"] == s["grasps"] + s["pushes"], s
    assert (s["lost"], s["knocked"]) == (0, 0), s
    # One miss per failed pick at most (it was counted once per physics step).
    assert s["missed_grasps"] <= s["grasps"], s
    assert s["solved"] and s["final_cost"] == 0.0, s
