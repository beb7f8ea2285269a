"""Start poses given to ``reset(options={"start_pose": ...})``: the options read, the poses checked.

Shared by :class:`sim.env.RobotEnv` and the Gymnasium environments of :mod:`sim.gym`: a pose
must be (x, y, heading), finite, and put its robot inside its world's walls and on nothing (a
wall, an obstacle, the box), as a drawn start pose does; an option the environment does not
take is refused rather than ignored.
"""

from __future__ import annotations

from typing import Any, Mapping

import numpy as np

from sim.core import Batch
from sim.world import pose_is_free, pose_is_inside, walls_box


def reset_options(options, allowed: tuple[str, ...]) -> dict[str, Any]:
    """Return *options* (None: none) as a dict; raise TypeError for a non-mapping, ValueError for a key not in
    *allowed* (a misspelt option would otherwise be ignored)."""
    if options is None:
        return {}
    if not isinstance(options, Mapping):
        raise TypeError(f"options must be a dict, got {type(options).__name__}")
    unknown = sorted(str(k) for k in options if k not in allowed)
    if unknown:
        raise ValueError(f"unknown reset option {unknown[0]!r}; the options are {', '.join(allowed)}")
    return dict(options)


def given_start_poses(options: Mapping[str, Any], n: int):
    """The [n, 3] start poses that ``options["start_pose"]`` gives (one (x, y, heading) for all, or one a robot),
    or None; raise ValueError for any other shape or a value that is not finite."""
    pose = options.get("start_pose")
    if pose is None:
        return None
    shapes = "(x, y, heading)" + (f" or an [{n}, 3] array of them" if n > 1 else "")
    try:
        poses = np.asarray(pose, dtype=np.float64)
    except (TypeError, ValueError):
        raise ValueError(f"options['start_pose'] must be {shapes}, got {pose!r}") from None
    if poses.shape not in ((3,), (n, 3)) or not np.all(np.isfinite(poses)):
        raise ValueError(f"options['start_pose'] must be finite {shapes}, got {pose!r}")
    return np.broadcast_to(poses, (n, 3)).copy()


def check_start_poses(batch: Batch, poses) -> None:
    """Raise ValueError when a given start pose puts its robot outside its world's walls or on a wall, an obstacle
    or the box of its trial's layout."""
    if poses is None:
        return
    for (x, y, _), layout, robot in zip(poses, batch.layouts, batch.robots):
        where = f"options['start_pose'] ({x:g}, {y:g})"
        if not pose_is_inside(layout, x, y, robot.radius):
            x0, y0, x1, y1 = walls_box(layout)
            raise ValueError(f"{where} puts the robot (radius {robot.radius:g} m) beyond the world's walls "
                             f"(x {x0:g} .. {x1:g}, y {y0:g} .. {y1:g} m)")
        if not pose_is_free(layout, x, y, robot.radius):
            raise ValueError(f"{where} puts the robot (radius {robot.radius:g} m) on a wall, an obstacle or the box")
