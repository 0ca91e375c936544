"""Type stubs of pushgrasp (the native module pushgrasp._native)."""

from os import PathLike
from typing import Any, Dict, List, Mapping, Optional, Sequence, Tuple, Union

__version__: str

#: A scene: the pushgrasp-scene/1 JSON as a dict, or a path to a scene file.
Scene = Union[Mapping[str, Any], str, "PathLike[str]"]
#: Every object's [x, y, theta] in scene order: a list, or a numpy array of shape (N, 3).
Poses = Union[Sequence[Sequence[float]], Any]

class InvalidInput(ValueError):
    """Invalid input: a scene, poses, an end-effector position or an option."""

    #: The field, as the JSON spells it (``objects[3].pose``, ``poses[2][1]``, ``horizon``).
    field: Optional[str]

def plan(scene: Scene, **options: Any) -> Dict[str, Any]:
    """Plans and simulates until sorted, stuck or out of actions; the plan as a dict.

    Options are ``pushgrasp plan``'s flags with ``_`` for ``-``: horizon, grasp_only,
    low_level_only, branching ("all", "best-per-region" or "paper"), rate_by ("transit" or
    "time"), push_search ("exact" or "dense"), time_budget, serial, runners_up,
    refill_runners_up, reach_margin, per_misplaced, motion_rerank, directions, seed,
    max_actions, no_timings. Left out, rate_by, per_misplaced and refill_runners_up are
    chosen for the scene as the flags' defaults are: on a scene with an arm that is not
    fully labelled (categories != objects), a plan with pushes rates by "time", with per_misplaced 0.05 and refill_runners_up True; else
    "transit", 0 and False.
    """

class Planner:
    """A warm planning session for a closed loop (``pushgrasp serve``)."""

    def __init__(self, scene: Scene, *, snap: Optional[float] = None, **options: Any) -> None:
        """Options are ``pushgrasp next``'s (see ``plan``, without max_actions and no_timings).
        ``snap`` (metres, default off) is ``serve --snap``'s observation deadband: an object
        observed within it of its predicted pose (every vertex) is taken at that pose, and
        answers carry ``"snapped"``, how many were."""
    def next(self, poses: Optional[Poses] = None, ee: Optional[Sequence[float]] = None) -> Dict[str, Any]:
        """The next action for the observed state: ``{"action": {...}, "predicted_cost": J}``,
        or ``{"action": None}`` (with ``"snapped": K`` when the planner snaps). ``ee``
        defaults to where the last answered action ends."""
    def prepare(self) -> bool:
        """Plans ahead for the state the last answered action is predicted to leave (call it
        from a thread while the action is executed; the GIL is released). A ``next``
        called meanwhile stops it at its next node and answers."""
    @property
    def ee(self) -> Tuple[float, float]:
        """Where the end effector is taken to be for the next decision."""
    @property
    def snapped(self) -> int:
        """How many objects the last ``next`` took at their predicted pose."""
    @property
    def poses(self) -> List[List[float]]:
        """The state the last ``next`` planned on (observed, or predicted where snapped), bit
        for bit: angles as the planner holds them, not turned into (-pi, pi]."""
    @property
    def last_seconds(self) -> float:
        """Seconds the last ``next`` took inside Rust (update and decision)."""
    def __len__(self) -> int:
        """The number of objects."""
