"""sim: a batched, noisy 2D simulator of Khepera and LEGO-sized differential-drive robots.

It depends on numpy and numba (matplotlib for pictures) and knows nothing of circuitc. The parts:

* bodies: :func:`khepera`, :func:`parametric_robot`, :func:`robot_from_body`, :class:`RobotSpec`, :class:`SensorMount`;
* worlds: :func:`load_world` (built-in name, TOML path or dict), :func:`builtin_config`, :data:`BUILTIN_WORLDS`;
* the batched core: :class:`Batch` (n robots, each in its own world) and :func:`run` (a T-step rollout);
* one robot, Gymnasium style: :class:`RobotEnv`; one robot, one compiled call a step:
  :class:`sim.single.SingleRobot`;
* with Gymnasium installed, a real ``gymnasium.Env`` and vector env: :mod:`sim.gym`;
* pictures: :func:`plot_trajectory`; replays (GIF, MP4, an HTML player): :mod:`sim.replay`;
* errors: :class:`SimConfigError` for user mistakes.
* benchmarks: :mod:`sim.bench`, and :mod:`sim.bound` (a rollout's ray tests replayed alone, its bound).

See ``docs/simulator.md`` for the model, units, sources and formats.
"""

from sim.bodies import BODY_BOUNDS, RobotSpec, SensorMount, khepera, parametric_robot, robot_from_body
from sim.core import DEFAULT_DT, Batch
from sim.env import RobotEnv
from sim.errors import SimConfigError
from sim.plot import plot_trajectory as draw
from sim.rollout import RECORD_NAMES, Rollout, run
from sim.world import Layout, WorldSpec, load_world, parse_world, start_pose
from sim.builtin_worlds import BUILTIN_WORLDS, builtin_config


def plot_trajectory(rollout, path, robot: int = 0, **options):
    """Draw one robot's path in its world to a PNG or SVG file; see :func:`sim.plot.plot_trajectory`."""
    return draw(rollout, path, robot, **options)


__all__ = [
    "BODY_BOUNDS", "BUILTIN_WORLDS", "Batch", "DEFAULT_DT", "Layout", "RECORD_NAMES", "RobotEnv", "RobotSpec",
    "Rollout", "SensorMount", "SimConfigError", "WorldSpec", "builtin_config", "khepera", "load_world",
    "parametric_robot", "parse_world", "plot_trajectory", "robot_from_body", "run", "start_pose",
]
