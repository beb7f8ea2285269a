"""A Gymnasium-style single-robot environment on the batched core (a :class:`~sim.core.Batch` of one).

It follows Gymnasium's API without depending on it (the real ``gymnasium.Env``, with spaces,
``np_random`` and rendering, is :class:`sim.gym.SimEnv`): ``reset(seed=, options=) -> (obs, info)`` and
``step(action) -> (obs, reward, terminated, truncated, info)``. The physics is the batched
core's, never a copy. Observations are the raw readings (int32, 0 ... 1023) of the robot's
sensors; an action is a motor-table index (an int, when a table is given) or a pair of normalized
wheel commands in [-1, 1].
"""

from __future__ import annotations

from typing import Any, Callable, Mapping

import numpy as np

from sim.bodies import RobotSpec, khepera
from sim.core import DEFAULT_DT, DEFAULT_FRONT, Batch
from sim.noise import NOISE_LEVEL
from sim.rollout import RECORD_NAMES
from sim.starts import check_start_poses, given_start_poses, reset_options
from sim.world import load_world


class RobotEnv:
    """One robot in one world, Gymnasium style.

    *robot* and *world* are as for :class:`~sim.core.Batch` (robot None: the Khepera, with its
    light sensors only where the world has lights); *motor_table* a [k, 2] table (then
    actions are ints in [0, k)); *max_steps* the episode length (``truncated`` turns True at it);
    *reward* a function of the step's info dict (the records of :meth:`Batch.step` as floats)
    returning a float (default: reward 0.0; fitness is the caller's business).
    """

    def __init__(self, robot: RobotSpec | None, world, *, motor_table=None, dt: float = DEFAULT_DT,
                 max_steps: int = 1000, reward: Callable[[Mapping[str, Any]], float] | None = None,
                 front_sensors=DEFAULT_FRONT, ir_table=None, noise: float = NOISE_LEVEL):
        if not isinstance(max_steps, int) or max_steps < 1:
            raise ValueError(f"max_steps must be a whole number >= 1, got {max_steps!r}")
        self.world = load_world(world)
        if robot is None:  # the Khepera, its light sensors only where the world has lights
            robot = khepera(light=bool(self.world.base.lights))
        self.robot = robot
        self.motor_table = None if motor_table is None else np.asarray(motor_table, dtype=np.float64)
        self.dt, self.max_steps, self.reward_fn = dt, max_steps, reward
        self._options = dict(front_sensors=front_sensors, ir_table=ir_table, noise=noise)
        self.observation_shape = (len(robot.sensors),)
        self.n_actions = None if self.motor_table is None else len(self.motor_table)
        self.batch: Batch | None = None
        self._next_seed = 0

    def reset(self, *, seed=None, options: Mapping[str, Any] | None = None):
        """Start an episode; return ``(obs, info)``.

        *seed* (an int or SeedSequence) fixes the episode's noise, random layout and start pose;
        without one, episodes use seeds 0, 1, 2, ... in turn, or s + 1, s + 2, ... after an
        episode with the int seed s. ``options["start_pose"]`` may give
        the (x, y, heading) to start from (checked by :mod:`sim.starts`: ValueError for a pose off the floor).
        """
        if seed is None:
            seed = self._next_seed
        if isinstance(seed, (int, np.integer)):
            self._next_seed = int(seed) + 1
        start = given_start_poses(reset_options(options, ("start_pose",)), 1)
        self.batch = Batch(self.robot, self.world, [seed], motor_table=self.motor_table, dt=self.dt,
                           start_poses=start, **self._options)
        check_start_poses(self.batch, start)
        self.seed = seed
        obs = self.batch.observe()[0].copy()
        return obs, {"pose": self.batch.poses()[0], "step": 0}

    def step(self, action):
        """Apply *action* for one control period; return ``(obs, reward, terminated, truncated, info)``.

        *info* holds this step's records (``max_ir``, ``v``, ``w``, ``bump``, ... as Python
        scalars), ``pose`` (x, y, heading) after the step and ``step`` (steps taken). An episode
        never terminates on its own; it is truncated after ``max_steps`` steps.
        """
        if self.batch is None:
            raise RuntimeError("call reset() before step()")
        if self.batch.steps >= self.max_steps:
            raise RuntimeError(f"the episode was truncated after {self.max_steps} steps: call reset() before step()")
        act: np.ndarray
        if isinstance(action, (int, np.integer)):
            act = np.array([int(action)], dtype=np.int64)
        else:
            act = np.asarray(action, dtype=np.float64).reshape(1, 2)
        rec = self.batch.step(act)
        info: dict[str, Any] = {name: rec[name][0].item() for name in RECORD_NAMES}
        info["command"] = tuple(float(v) for v in rec["command"][0])
        info["pose"] = self.batch.poses()[0]
        info["step"] = self.batch.steps
        obs = self.batch.observe()[0].copy()
        reward = float(self.reward_fn(info)) if self.reward_fn is not None else 0.0
        truncated = self.batch.steps >= self.max_steps
        return obs, reward, False, truncated, info

    def close(self) -> None:
        """Release the episode's state."""
        self.batch = None
