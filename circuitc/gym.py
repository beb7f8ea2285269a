"""circuitc's built-in tasks as registered Gymnasium environments (needs ``pip install 'circuitc[gym]'``).

Importing this module registers, for every built-in task, two ids (the task name in
CamelCase): ``circuitc/ObstacleAvoidance-v0`` takes normalized wheel commands (``Box(-1, 1,
(2,), float32)``) and ``circuitc/ObstacleAvoidanceDiscrete-v0`` an index into the task's motor
table (``Discrete(8)``), the actions an evolved circuit's output word gives. Observations are the
robot's raw sensor readings (``Box(0, 1023, (m,), int32)``: 8 IR readings on the Khepera, 16 with
the light sensors phototaxis needs); an episode is the task's trial (``evaluation.steps``
steps, then truncated; it never terminates); the reward is minus the task's per-step penalty
(:mod:`circuitc.tasks.fitness`), so an episode's return is minus the trial's penalty
(exploration, scored after the trial: minus its growth from the penalty before the first step).

``gymnasium.make(id)`` gives one robot (:class:`sim.gym.SimEnv`); ``gymnasium.make_vec(id,
num_envs=N, vectorization_mode="vector_entry_point")`` gives N robots stepped in one call
(:class:`sim.gym.SimVectorEnv`). Keyword arguments: ``max_steps`` (the episode length),
``render_mode``, ``noise``; for the co-evolution task, ``body`` (a :class:`~circuitc.body.BodyPlan`,
default the paper's) and ``sensors`` (IR perimeter positions, default three facing forward).
"""

from __future__ import annotations

from typing import Any, Mapping

import gymnasium
import numpy as np

from circuitc.body import PAPER_BODY, BodyPlan
from circuitc.errors import CircuitcError
from circuitc.tasks import Task, builtin_tasks, load_task
from circuitc.tasks.fitness import Penalty
from circuitc.tree.ast import SensorKind
from sim import bodies as simbodies
from sim.gym import SimEnv, SimVectorEnv

NAMESPACE = "circuitc"
VERSION = 0
#: the IR perimeter positions of the co-evolution task's default robot: front-left, front, front-right
DEFAULT_EVOLVED_SENSORS = (0.125, 0.0, 0.875)


def env_name(task: str, discrete: bool = False) -> str:
    """Return the registered id of built-in *task* (``obstacle-avoidance`` ->
    ``circuitc/ObstacleAvoidance-v0``; ``...Discrete-v0`` for motor-table actions)."""
    camel = "".join(part.capitalize() for part in task.split("-"))
    return f"{NAMESPACE}/{camel}{'Discrete' if discrete else ''}-v{VERSION}"


def env_ids() -> list[str]:
    """Return every id this module registers, in task order, continuous before discrete."""
    return [env_name(t, d) for t in builtin_tasks() for d in (False, True)]


def task_robot(task: Task, body: BodyPlan | None = None, sensors=None) -> simbodies.RobotSpec:
    """Return the simulator robot a Gymnasium user drives in *task*: the Khepera (its light
    sensors only where the task reads light), or for the co-evolution task the round robot of
    *body* (default the paper's evolved body) with IR sensors at *sensors* (perimeter positions)."""
    if task.coevolve:
        plan = body if body is not None else PAPER_BODY
        if not isinstance(plan, BodyPlan):
            raise CircuitcError("body", f"expected a BodyPlan, got {type(plan).__name__}")
        ir = tuple(DEFAULT_EVOLVED_SENSORS if sensors is None else sensors)
        return simbodies.parametric_robot(plan.motor_time_constant, plan.wheel_radius, plan.body_size,
                                          plan.wheel_base, ir_positions=ir)
    if body is not None or sensors is not None:
        raise CircuitcError("body", f"task {task.name} has the fixed Khepera body")
    light = any(k is SensorKind.LIGHT for k in task.rules.terminals.kinds)
    return simbodies.khepera(light=light)


class TaskPenalty:
    """The per-step penalty of n robots in *task* (:mod:`circuitc.tasks.fitness`). For a task
    summed over steps: ``alpha * x' + beta * (1 - v) + gamma * y`` (its
    :meth:`~circuitc.tasks.fitness.Penalty.terms`) plus ``bump`` for a step in contact; for
    exploration, scored after the trial, how much the trial's penalty so far grew this step.
    *light_cols* marks the reading columns of light sensors (phototaxis reads the brightest).
    Records may be arrays [n] or, for one robot, numbers: the arithmetic is the same."""

    def __init__(self, task: Task, n: int, light_cols: np.ndarray):
        self.spec = task.fitness
        self.terms = Penalty(task.fitness, n).terms()
        self.light_cols = light_cols
        self.speed = self.contact = 0.0
        self.touched = np.zeros(n, dtype=bool)
        self.steps = 0
        f = self.spec
        self.before = f.alpha + f.beta  # exploration's penalty before the first step (nothing visited, speed 0)

    def __call__(self, records: Mapping[str, Any], raw: np.ndarray):
        """Add one step (its *records* and the readings *raw* [n, m] it started from); return
        the penalty of that step ([n], or a number)."""
        f = self.spec
        if self.terms is None:  # exploration
            self.steps += 1
            self.speed = self.speed + records["v"]
            steps = self.steps
            now = f.alpha * (1.0 - records["coverage"]) + f.beta * (1.0 - self.speed / steps)
            if f.bump:
                self.contact = self.contact + 1.0 * records["bump"]
                now = now + f.bump * self.contact / steps
            step, self.before = now - self.before, now
            return step + self._first_contact(records) if f.bump_trial else step
        total = 0.0
        for name, weight, complement in self.terms:
            if name == "light":
                x = (raw * self.light_cols).max(axis=1) / 1023.0
                x = x[0] if np.ndim(records["v"]) == 0 else x
            else:
                x = records[name]
            total = total + weight * (1.0 - x if complement else x)
        if f.bump:
            total = total + f.bump * (1.0 * records["bump"])
        return total + self._first_contact(records) if f.bump_trial else total

    def _first_contact(self, records: Mapping[str, Any]):
        """Return ``bump_trial`` for each robot touching something for the first time this trial,
        else 0 (so the step penalties still sum to the trial's penalty)."""
        bump = np.asarray(records["bump"], dtype=bool)
        first = bump & ~self.touched.reshape(bump.shape)
        self.touched = self.touched | first.reshape(self.touched.shape)
        out = self.spec.bump_trial * first
        return float(out) if np.ndim(out) == 0 else out


def task_penalty(task: Task, robot: simbodies.RobotSpec):
    """Return the penalty factory (:mod:`sim.gym`) of *task* for *robot*."""
    light_cols = np.array([s.kind == "light" for s in robot.sensors], dtype=np.int32)
    return lambda n: TaskPenalty(task, n, light_cols)


def _arguments(task_name: str, discrete: bool, body, sensors, max_steps) -> dict[str, Any]:
    task = load_task(task_name)
    robot = task_robot(task, body, sensors)
    return dict(robot=robot, world=task.world, motor_table=np.asarray(task.motor_table), discrete=discrete,
                max_steps=task.steps if max_steps is None else max_steps, penalty=task_penalty(task, robot),
                dt=task.dt)


def make_env(task: str, discrete: bool = False, *, body: BodyPlan | None = None, sensors=None,
             max_steps: int | None = None, **options) -> SimEnv:
    """Return one robot in built-in *task* as a :class:`sim.gym.SimEnv` (the entry point of the
    registered ids; *options*: ``render_mode``, ``noise``, ...)."""
    return SimEnv(**_arguments(task, discrete, body, sensors, max_steps), **options)


def make_vector_env(task: str, discrete: bool = False, num_envs: int = 1, *, body: BodyPlan | None = None,
                    sensors=None, max_steps: int | None = None, **options) -> SimVectorEnv:
    """Return *num_envs* robots in built-in *task* as a :class:`sim.gym.SimVectorEnv` (the vector
    entry point of the registered ids)."""
    options.pop("vectorization_mode", None)
    return SimVectorEnv(num_envs, **_arguments(task, discrete, body, sensors, max_steps), **options)


def register_all() -> list[str]:
    """Register every built-in task with Gymnasium (again, harmlessly); return the ids."""
    ids = []
    for task in builtin_tasks():
        for discrete in (False, True):
            env_id = env_name(task, discrete)
            if env_id not in gymnasium.registry:
                gymnasium.register(id=env_id, entry_point=f"{__name__}:make_env",
                                   vector_entry_point=f"{__name__}:make_vector_env",
                                   kwargs={"task": task, "discrete": discrete})
            ids.append(env_id)
    return ids


register_all()
