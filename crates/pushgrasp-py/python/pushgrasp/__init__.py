"""pushgrasp: sorts objects on a table into target regions with suction grasps and bar
pushes (Pan and Hauser, "Decision Making in Joint Push-Grasp Action Space for Large-Scale
Object Sorting").

- ``plan(scene, **options)`` plans until sorted and returns the plan (the
  pushgrasp-plan/1 JSON as a dict).
- ``Planner(scene, **options).next(poses, ee=None)`` is a warm session for closed loops:
  it answers as ``pushgrasp next`` does, keeping its work between decisions.

Scenes are dicts (the pushgrasp-scene/1 JSON) or paths; poses are lists or numpy arrays of
shape (N, 3). Invalid input raises ``InvalidInput``, a ``ValueError`` whose ``field`` names
what is wrong. The contract is docs/FORMATS.md in the repository.
"""

from ._native import InvalidInput, Planner, __version__, plan

__all__ = ["InvalidInput", "Planner", "plan", "__version__"]
