"""Gymnasium environments on the batched core: :class:`SimEnv` (one robot, a ``gymnasium.Env``)
and :class:`SimVectorEnv` (N robots stepped in one call, a ``gymnasium.vector.VectorEnv``).

This module needs ``gymnasium`` (``pip install 'circuitc[gym]'``); the rest of ``sim`` does not.

* Observations: the robot's raw sensor readings, ``Box(0, 1023, (m,), int32)``, m its sensor
  count (virtual sensors are never shown).
* Actions: normalized wheel commands ``Box(-1, 1, (2,), float32)`` (left, right), or, with
  ``discrete=True``, an index into the motor table, ``Discrete(k)``.
* Reward: minus the step's penalty, as the *penalty* factory computes it from the step's
  records (default: reward 0). ``penalty(n)`` returns a function of ``(records, raw)`` (the
  records of :meth:`sim.core.Batch.step`, arrays [n] -- or, for one :class:`SimEnv`, Python
  numbers -- and the readings [n, m] the step started from) that returns the penalty [n] (or
  a number); it may keep state over an episode (a new one is made for every episode). Doing the
  same arithmetic on numbers as on arrays, it gives a SimEnv and a SimVectorEnv the same bits.
* Episodes never terminate (no task has a terminal state: a trial is a fixed time); they are
  truncated after *max_steps* steps. A step after that raises until :meth:`reset` is called.
* Seeding: ``reset(seed=s)`` seeds ``np_random``; each episode's robot seed (its noise, random
  obstacles and start pose) is drawn from it, so ``reset()`` without a seed continues the
  sequence an earlier seed started.

:class:`SimVectorEnv` steps its robots in one :class:`~sim.core.Batch` (robots reset together
share one; a robot reset alone gets its own until the others reset), with Gymnasium's
next-step autoreset. Robot i's episodes are those of a :class:`SimEnv` reset with seed
``s + i``: it gives the same observations, rewards and flags as a ``SyncVectorEnv`` of
:class:`SimEnv`.
"""

from __future__ import annotations

import os
import sys
from typing import TYPE_CHECKING, Any, Callable, Mapping

import numpy as np

try:
    import gymnasium
except ImportError as err:  # the core runs without it
    raise ImportError("sim.gym needs Gymnasium: pip install 'circuitc[gym]'") from err
from gymnasium import spaces
from gymnasium.utils import seeding
from gymnasium.vector import AutoresetMode, VectorEnv
from gymnasium.vector.utils import batch_space

from sim.bodies import RobotSpec, khepera
from sim.core import DEFAULT_DT, DEFAULT_FRONT, Batch
from sim.noise import NOISE_LEVEL
from sim.rollout import RECORD_NAMES
from sim.single import SingleRobot
from sim.starts import check_start_poses, given_start_poses, reset_options
from sim.world import load_world

if TYPE_CHECKING:  # matplotlib loads only when rendering
    from sim.frames import FrameDrawer

Penalty = Callable[[Mapping[str, np.ndarray], np.ndarray], np.ndarray]
PenaltyFactory = Callable[[int], Penalty]

#: the largest robot seed an episode draws (robot seeds are ints >= 0)
SEED_LIMIT = 2 ** 62


def _no_penalty(n: int) -> Penalty:
    return lambda records, raw: np.zeros(n)


def display_available() -> bool:
    """True when a window can be opened (a display on X11 or Wayland, or macOS / Windows)."""
    return sys.platform in ("darwin", "win32") or bool(os.environ.get("DISPLAY") or os.environ.get("WAYLAND_DISPLAY"))


def render_modes() -> list[str]:
    """Return the render modes this machine supports: ``rgb_array``, and ``human`` with a display."""
    return ["rgb_array", "human"] if display_available() else ["rgb_array"]


def default_robot(world) -> RobotSpec:
    """Return the Khepera for *world* (a WorldSpec): with its light sensors only where the world
    has lights, so an IR-only world gives 8 readings, not 16."""
    return khepera(light=bool(world.base.lights))


def draw_seed(rng: np.random.Generator) -> int:
    """Return the robot seed of an episode, drawn from *rng*."""
    return int(rng.integers(0, SEED_LIMIT))


class _Setup:
    """What a SimEnv and a SimVectorEnv share: the robot, world, table, spaces and options."""

    def __init__(self, robot: RobotSpec | None, world, motor_table, discrete: bool, max_steps: int,
                 penalty: PenaltyFactory | None, dt: float, front_sensors, ir_table, noise: float):
        if isinstance(max_steps, bool) or not isinstance(max_steps, (int, np.integer)) or max_steps < 1:
            raise ValueError(f"max_steps must be a whole number >= 1, got {max_steps!r}")
        self.world = load_world(world)
        if robot is None:
            robot = default_robot(self.world)
        if not isinstance(robot, RobotSpec):
            raise TypeError(f"robot must be a sim RobotSpec, got {type(robot).__name__}")
        self.robot = robot
        self.motor_table = None if motor_table is None else np.asarray(motor_table, dtype=np.float64)
        if discrete and self.motor_table is None:
            raise ValueError("a discrete action space needs a motor table")
        self.discrete = bool(discrete)
        self.max_steps = int(max_steps)
        self.penalty = penalty or _no_penalty
        self.dt = float(dt)
        self.options = dict(front_sensors=front_sensors, ir_table=ir_table, noise=noise)
        self.observation_space = spaces.Box(0, 1023, (len(robot.sensors),), np.int32)
        self.action_space: spaces.Discrete | spaces.Box
        if self.discrete:
            assert self.motor_table is not None  # refused above
            self.action_space = spaces.Discrete(len(self.motor_table))
        else:
            self.action_space = spaces.Box(-1.0, 1.0, (2,), np.float32)

    def batch(self, seeds, start_poses=None) -> Batch:
        """Return a fresh Batch of len(seeds) robots started from *seeds*."""
        return Batch(self.robot, self.world, seeds, motor_table=self.motor_table, dt=self.dt,
                     start_poses=start_poses, **self.options)

    def actions(self, actions, n: int) -> np.ndarray:
        """Return *n* actions as Batch.step takes them: indices [n] int64 or commands [n, 2]. Raises ValueError
        for a discrete action that is not a whole number (2.7 would otherwise be taken as 2)."""
        if self.discrete:
            words = np.asarray(actions)
            if words.dtype.kind not in "iu":
                raise ValueError(f"a discrete action must be a whole number (an index into the motor table), "
                                 f"got {actions!r}")
            if words.size != n:
                raise ValueError(f"expected {n} discrete action{'s' if n > 1 else ''}, got {actions!r}")
            return words.astype(np.int64).reshape(n)
        try:
            commands = np.asarray(actions, dtype=np.float64)
        except (TypeError, ValueError):
            commands = np.empty(0)
        if commands.size != 2 * n:
            shape = "(left, right)" if n == 1 else f"[{n}, 2] (left, right)"
            raise ValueError(f"a continuous action must be {shape} wheel commands in [-1, 1], got {actions!r}")
        return commands.reshape(n, 2)


def _started(setup: "_Setup", seeds, options: Mapping[str, Any]) -> Batch:
    """A fresh Batch for *seeds*, from the start poses in *options* (checked) or drawn from the seeds."""
    poses = given_start_poses(options, len(seeds))
    batch = setup.batch(seeds, poses)
    check_start_poses(batch, poses)
    return batch


class SimEnv(gymnasium.Env):
    """One robot in one world as a Gymnasium environment (see the module docstring).

    *robot* a :class:`~sim.bodies.RobotSpec` (None: :func:`default_robot`); *world* a built-in world name, TOML path, config
    dict or WorldSpec; *motor_table* a [k, 2] table of (left, right) commands (needed when
    *discrete*); *max_steps* the episode length; *penalty* a penalty factory (module
    docstring); *render_mode* None, ``"rgb_array"`` or ``"human"`` (a window; needs a display);
    *dt*, *front_sensors*, *ir_table*, *noise* as for :class:`~sim.core.Batch`.
    ``reset(options={"start_pose": (x, y, heading)})`` starts the robot there.
    """

    metadata = {"render_modes": ["rgb_array", "human"], "render_fps": round(1.0 / DEFAULT_DT)}

    def __init__(self, robot: RobotSpec | None, world, *, motor_table=None, discrete: bool = False, max_steps: int = 1000,
                 penalty: PenaltyFactory | None = None, render_mode: str | None = None, dt: float = DEFAULT_DT,
                 front_sensors=DEFAULT_FRONT, ir_table=None, noise: float = NOISE_LEVEL):
        self._setup = _Setup(robot, world, motor_table, discrete, max_steps, penalty, dt, front_sensors, ir_table, noise)
        self.metadata = {"render_modes": render_modes(), "render_fps": round(1.0 / self._setup.dt)}
        if render_mode is not None and render_mode not in self.metadata["render_modes"]:
            raise ValueError(f"render_mode must be one of {self.metadata['render_modes']}, got {render_mode!r}"
                             + (" (no display here)" if render_mode == "human" else ""))
        self.render_mode = render_mode
        self.observation_space = self._setup.observation_space
        self.action_space = self._setup.action_space
        self.batch: Batch | None = None
        self._robot: SingleRobot | None = None
        self._penalty: Penalty | None = None
        self._drawer: FrameDrawer | None = None
        self._window: tuple[Any, Any] | None = None  # (figure, image) of the human window
        self._last_word: int | None = None

    @property
    def robot(self) -> RobotSpec:
        """The robot this environment steps."""
        return self._setup.robot

    @property
    def max_steps(self) -> int:
        """The episode length (steps)."""
        return self._setup.max_steps

    def reset(self, *, seed: int | None = None, options: dict[str, Any] | None = None):
        """Start an episode; return ``(obs, info)``. *seed* seeds ``np_random`` (module
        docstring); ``options["start_pose"]`` fixes the start (x, y, heading)."""
        options = reset_options(options, ("start_pose",))
        super().reset(seed=seed)
        robot_seed = draw_seed(self.np_random)
        self.batch = _started(self._setup, [robot_seed], options)
        self._robot = SingleRobot(self.batch)  # one compiled call a step, the Batch's bits
        self._penalty = self._setup.penalty(1)
        self._drawer = None
        self._last_word = None
        obs = self._robot.observation().copy()
        info = {"pose": self.batch.poses()[0], "robot_seed": robot_seed}
        if self.render_mode == "human":
            self.render()
        return obs, info

    def step(self, action):
        """Apply *action* for one control period; return ``(obs, reward, terminated, truncated, info)``.

        *info* holds the step's records (``max_ir``, ``v``, ``w``, ``bump``, ... as floats),
        ``penalty`` (= -reward) and ``pose`` after the step.
        """
        robot, penalty = self._robot, self._penalty
        if robot is None or penalty is None:
            raise gymnasium.error.ResetNeeded("call reset() before step()")
        if robot.steps >= self._setup.max_steps:
            raise gymnasium.error.ResetNeeded(f"the episode was truncated after {self._setup.max_steps} steps: "
                                              "call reset() before step()")
        raw = robot.observation()[None].copy()
        if self._setup.discrete:
            self._last_word = int(self._setup.actions(action, 1)[0])
            robot.step_index(self._last_word)
        else:
            a = self._setup.actions(action, 1)[0]
            robot.step_wheels(float(a[0]), float(a[1]))
        info: dict[str, Any] = robot.record_values()  # plain floats: the penalty's arithmetic is the same
        value = penalty(info, raw)
        pen = float(value if np.ndim(value) == 0 else np.asarray(value).reshape(-1)[0])
        obs = robot.observation().copy()
        truncated = robot.steps >= self._setup.max_steps
        for name in ("bump", "box_contact"):
            info[name] = float(info[name])
        info["penalty"] = pen
        info["pose"] = robot.pose()
        if self.render_mode == "human":
            self.render()
        return obs, -pen, False, truncated, info

    def render(self):
        """Return the current frame as an [H, W, 3] uint8 array (``rgb_array``), or show it in a
        window (``human``, returns None); None without a render mode."""
        if self.render_mode is None or self._robot is None:
            if self.render_mode is not None:
                gymnasium.logger.warn("call reset() before render()")
            return None
        frame = self._frame()
        if self.render_mode == "rgb_array":
            return frame
        self._show(frame)
        return None

    def _frame(self) -> np.ndarray:
        from sim.frames import FrameDrawer  # matplotlib, only when rendering

        b, robot = self.batch, self._robot
        assert b is not None and robot is not None  # render() checks reset() came first
        if self._drawer is None:
            self._drawer = FrameDrawer(b.robots[0], b.layouts[0])
        box = (b.bcx[0], b.bcy[0], float(np.arctan2(b.bsin[0], b.bcos[0]))) if b.has_box[0] else None
        visited = b.visited[0][:int(b.grid_n[0].prod())] if b.layouts[0].grid is not None else None
        caption = f"step {robot.steps}" + (f"  word {self._last_word}" if self._last_word is not None else "")
        self._drawer.draw(b.poses()[0], robot.observation(), box=box, visited=visited, caption=caption)
        return self._drawer.rgb()

    def _show(self, frame: np.ndarray) -> None:
        import matplotlib.pyplot as plt  # a window needs pyplot's interactive backend

        if self._window is None:
            plt.ion()
            fig = plt.figure("circuitc")
            self._window = (fig, fig.add_axes((0, 0, 1, 1)).imshow(frame))
            fig.axes[0].set_axis_off()
        else:
            self._window[1].set_data(frame)
        plt.pause(1.0 / self.metadata["render_fps"])

    def close(self) -> None:
        """Release the episode's state and any window."""
        if self._window is not None:
            # late: pyplot only for a window, and matplotlib only when rendering
            import matplotlib.pyplot as plt

            plt.close(self._window[0])
            self._window = None
        self.batch = None
        self._robot = None
        self._drawer = None


class _Cohort:
    """Robots reset together: one Batch, its penalty, and which vector slot each row serves."""

    def __init__(self, batch: Batch, penalty: Penalty, slots: np.ndarray):
        self.batch, self.penalty, self.slots = batch, penalty, slots
        self.live = np.ones(len(slots), dtype=bool)  # rows whose slot still runs this cohort's episode


class SimVectorEnv(VectorEnv):
    """*num_envs* copies of one robot in one world as a Gymnasium vector environment (see the
    module docstring); the other arguments are :class:`SimEnv`'s (``render_mode`` only
    ``"rgb_array"``: :meth:`render` returns one frame per robot)."""

    def __init__(self, num_envs: int, robot: RobotSpec | None, world, *, motor_table=None, discrete: bool = False,
                 max_steps: int = 1000, penalty: PenaltyFactory | None = None, render_mode: str | None = None,
                 dt: float = DEFAULT_DT, front_sensors=DEFAULT_FRONT, ir_table=None, noise: float = NOISE_LEVEL):
        if isinstance(num_envs, bool) or not isinstance(num_envs, (int, np.integer)) or num_envs < 1:
            raise ValueError(f"num_envs must be a whole number >= 1, got {num_envs!r}")
        self._setup = _Setup(robot, world, motor_table, discrete, max_steps, penalty, dt, front_sensors, ir_table, noise)
        self.num_envs = int(num_envs)
        self.metadata = {"render_modes": ["rgb_array"], "render_fps": round(1.0 / self._setup.dt),
                         "autoreset_mode": AutoresetMode.NEXT_STEP}
        if render_mode not in (None, "rgb_array"):
            raise ValueError(f"render_mode must be None or 'rgb_array', got {render_mode!r}")
        self.render_mode = render_mode
        self.single_observation_space = self._setup.observation_space
        self.single_action_space = self._setup.action_space
        self.observation_space = batch_space(self.single_observation_space, self.num_envs)
        self.action_space = batch_space(self.single_action_space, self.num_envs)
        self._rngs: list[np.random.Generator | None] = [None] * self.num_envs
        self._cohorts: list[_Cohort] = []
        self._where = np.zeros((self.num_envs, 2), dtype=np.int64)  # slot -> (cohort, row)
        self._steps = np.zeros(self.num_envs, dtype=np.int64)
        self._autoreset = np.zeros(self.num_envs, dtype=bool)
        self._started = False
        self._words = np.full(self.num_envs, -1, dtype=np.int64)
        self._drawers: dict[int, Any] = {}

    # ------------------------------------------------------------------ episodes
    def _seed_slots(self, slots: np.ndarray, seeds: list) -> None:
        for i in slots:
            s = seeds[i]
            if s is not None or self._rngs[i] is None:
                self._rngs[i], _ = seeding.np_random(s)

    def _start(self, slots: np.ndarray, options: Mapping[str, Any] | None = None) -> dict[str, Any]:
        """Start new episodes for *slots* (one new cohort); return their reset infos (vector form)."""
        robot_seeds = [draw_seed(self._rngs[i]) for i in slots]
        batch = _started(self._setup, robot_seeds, options or {})
        cohort = _Cohort(batch, self._setup.penalty(len(slots)), slots.copy())
        for old in self._cohorts:
            old.live &= ~np.isin(old.slots, slots)
        self._cohorts = [c for c in self._cohorts if c.live.any()] + [cohort]
        for k, c in enumerate(self._cohorts):
            rows = np.flatnonzero(c.live)
            self._where[c.slots[rows]] = np.stack([np.full(len(rows), k), rows], axis=1)
        self._steps[slots] = 0
        self._words[slots] = -1
        for i in slots:
            self._drawers.pop(int(i), None)
        return {"pose": batch.poses(), "robot_seed": np.asarray(robot_seeds, dtype=np.int64)}

    def _observations(self) -> np.ndarray:
        obs = np.empty((self.num_envs, len(self._setup.robot.sensors)), dtype=np.int32)  # the observation space's width
        for c in self._cohorts:
            rows = np.flatnonzero(c.live)
            obs[c.slots[rows]] = c.batch.observe()[rows]
        return obs

    def reset(self, *, seed: int | list[int | None] | None = None, options: dict[str, Any] | None = None):
        """Reset every robot (or those of ``options["reset_mask"]``); return ``(obs, infos)``.

        *seed*: None, an int s (robot i gets s + i) or a list of num_envs ints or Nones, as
        for ``SyncVectorEnv``. ``options["start_pose"]`` fixes every start pose.
        """
        n = self.num_envs
        seeds: list[int | None]
        if seed is None:
            seeds = [None] * n
        elif isinstance(seed, (int, np.integer)):
            seeds = [int(seed) + i for i in range(n)]
        else:
            seeds = list(seed)
            if len(seeds) != n:
                raise ValueError(f"expected {n} seeds (one per robot), got {len(seeds)}")
        options = reset_options(options, ("start_pose", "reset_mask"))
        mask = options.pop("reset_mask", None)
        if mask is not None:
            mask = np.asarray(mask)
            if mask.shape != (n,) or mask.dtype != np.bool_ or not mask.any():
                raise ValueError(f"options['reset_mask'] must be a bool array of shape ({n},) with a True value")
            slots = np.flatnonzero(mask)
        else:
            slots = np.arange(n)
        self._seed_slots(slots, seeds)
        started = self._start(slots, options)
        self._autoreset[slots] = False
        self._started = True
        infos = self._vector_info({k: v for k, v in started.items()}, slots)
        return self._observations(), infos

    def step(self, actions):
        """Step every robot once (robots whose episode ended last step are reset instead, with
        reward 0); return ``(obs, rewards, terminations, truncations, infos)``, arrays [num_envs]."""
        if not self._started:
            raise gymnasium.error.ResetNeeded("call reset() before step()")
        n = self.num_envs
        acts = self._setup.actions(actions, n)
        rewards = np.zeros(n)
        truncations = np.zeros(n, dtype=bool)
        infos: dict[str, Any] = {}
        restart = np.flatnonzero(self._autoreset)
        stepping = ~self._autoreset
        records: dict[str, np.ndarray] = {name: np.zeros(n) for name in RECORD_NAMES}
        penalty = np.zeros(n)
        poses = np.zeros((n, 3))
        for c in self._cohorts:
            rows = np.flatnonzero(c.live & stepping[c.slots])
            if len(rows) == 0:
                continue
            raw = c.batch.observe()
            act = np.zeros((len(c.slots),) + acts.shape[1:], dtype=acts.dtype)
            act[rows] = acts[c.slots[rows]]
            rec = c.batch.step(act)
            pen = np.asarray(c.penalty(rec, raw), dtype=np.float64)
            slots = c.slots[rows]
            for name in RECORD_NAMES:
                records[name][slots] = rec[name][rows]
            penalty[slots] = pen[rows]
            poses[slots] = c.batch.poses()[rows]
            if self._setup.discrete:
                self._words[slots] = act[rows]
        moved = np.flatnonzero(stepping)
        self._steps[moved] += 1
        rewards[moved] = -penalty[moved]
        truncations[moved] = self._steps[moved] >= self._setup.max_steps
        if len(moved):
            step_info = {name: records[name][moved] for name in RECORD_NAMES}
            step_info.update(penalty=penalty[moved], pose=poses[moved])
            infos = self._vector_info(step_info, moved)
        if len(restart):
            self._seed_slots(restart, [None] * n)
            infos = self._vector_info(self._start(restart), restart, infos)
        self._autoreset = truncations.copy()
        return self._observations(), rewards, np.zeros(n, dtype=bool), truncations, infos

    def _vector_info(self, values: Mapping[str, np.ndarray], slots: np.ndarray, into: dict | None = None) -> dict:
        """Add per-robot *values* (arrays over *slots*) to *into* in Gymnasium's vector-info form:
        ``infos[key]`` an array [num_envs], ``infos["_" + key]`` the mask of robots that have it."""
        out = {} if into is None else into
        for key, v in values.items():
            v = np.asarray(v)
            if key not in out:
                out[key] = np.zeros((self.num_envs,) + v.shape[1:], dtype=v.dtype)
                out["_" + key] = np.zeros(self.num_envs, dtype=bool)
            out[key][slots] = v
            out["_" + key][slots] = True
        return out

    def render(self):
        """Return a tuple of num_envs frames ([H, W, 3] uint8) under ``rgb_array``, else None."""
        if self.render_mode is None or not self._started:
            return None
        from sim.frames import FrameDrawer  # matplotlib, only when rendering

        frames = []
        for i in range(self.num_envs):
            k, row = self._where[i]
            b = self._cohorts[k].batch
            drawer = self._drawers.get(i)
            if drawer is None:
                drawer = self._drawers[i] = FrameDrawer(b.robots[row], b.layouts[row])
            box = (b.bcx[row], b.bcy[row], float(np.arctan2(b.bsin[row], b.bcos[row]))) if b.has_box[row] else None
            word = f"  word {self._words[i]}" if self._words[i] >= 0 else ""
            drawer.draw(b.poses()[row], b.observe()[row], box=box, caption=f"step {self._steps[i]}{word}")
            frames.append(drawer.rgb())
        return tuple(frames)

    def close_extras(self, **kwargs) -> None:
        """Release the robots' state."""
        self._cohorts = []
        self._drawers = {}
        self._started = False
