"""Evaluating controllers on bodies in a task's world: many robots, one batched rollout.

:func:`evaluate_controllers` is the one entry point, used by evolution, ``circuitc sim``, the
coupling test and anything else that needs to know how a controller does in a task. It runs
every (controller, trial) pair as one robot of a single :class:`sim.core.Batch`, in its own
copy of the world, and steps them together:

* a **tree** (``Prog``) is compiled once to truth tables (or gate blocks) and all trees are
  stepped by one :class:`~circuitc.evolve.brains.PopulationController`: one compiled call per
  time step for the whole population (or, for evolution, the whole trial in one call);
* any other **controller object** -- something with ``.layout`` (a
  :class:`~circuitc.tree.interpret.SensorLayout`), ``.n_delays`` and
  ``.step(raw[n, m] int, state[n, d] bool) -> (words[n], next_state)``, like
  :class:`~circuitc.tree.interpret.BatchInterpreter` or a wrapped compiled C circuit -- is
  stepped once per time step for the robots running it.

Trial j of every controller uses the robot seed ``SeedSequence(seed).spawn_key + (j,)``
(:func:`circuitc.evolve.seeds.trial_seeds`): its start pose, its random obstacles (in worlds
that have them) and its noise. So a result depends on the task, the controller's function, the
body, the trial index and the seed only -- never on which other robots share the batch, on
their order, or on how a population is split into chunks.
"""

from __future__ import annotations

from dataclasses import dataclass
from fractions import Fraction
from typing import Any, Sequence, cast

import numba
import numpy as np

from circuitc.body import KHEPERA, Body, BodyPlan, FixedBody
from circuitc.errors import CircuitcError
from circuitc.evolve import caches, seeds as seeding
from circuitc.evolve.brains import PopulationController, compile_brain
from circuitc.tasks.config import Task
from circuitc.tasks.fitness import Penalty
from circuitc.tasks.worlds import world_error
from circuitc.tree.ast import Prog, SensorKind
from circuitc.tree.interpret import BatchInterpreter, SensorLayout
from circuitc.tree.validate import distinct_sensors
from sim import bodies as simbodies
from sim.core import Batch
from sim.errors import SimConfigError
from sim.rollout import Rollout
from sim.world import load_world, start_pose

_NO_SENSORS = SensorLayout(())


@dataclass
class TrialResults:
    """Per-controller, per-trial outcomes of :func:`evaluate_controllers`; arrays ``[n, trials]``.

    ``penalty``: the task's fitness (SPEC.md section 5; lower is better); ``bumps``: collisions
    (a run of consecutive steps in contact with a wall or obstacle counts once);
    ``bump_steps``: steps in contact; ``distance``: path length (m); ``coverage``: fraction of
    the exploration grid visited by the end (0 without a grid); ``box_distance``: how far the
    box ended from its start (m; 0 without a box); ``box_steps``: steps in which the robot moved
    the box forward; ``mean_speed``: mean normalized forward speed; ``commands`` ``[n, trials, 2**K]``: how many
    steps each motor command was issued;
    ``poses`` ``[n, trials, T + 1, 3]`` (x, y, heading) when asked for, else None.
    """

    penalty: np.ndarray
    bumps: np.ndarray
    bump_steps: np.ndarray
    distance: np.ndarray
    coverage: np.ndarray
    box_distance: np.ndarray
    mean_speed: np.ndarray
    commands: np.ndarray
    box_steps: np.ndarray
    poses: np.ndarray | None = None
    rollout: Any = None

    @property
    def fitness(self) -> np.ndarray:
        """Mean penalty over trials, per controller ``[n]``."""
        return self.penalty.mean(axis=1)

    @property
    def successes(self) -> np.ndarray:
        """Trials without a single bump, per controller ``[n]``."""
        return (self.bumps == 0).sum(axis=1)

    def trial_dicts(self, i: int) -> list[dict]:
        """Return controller *i*'s trials as JSON-ready dicts."""
        out = []
        for j in range(self.penalty.shape[1]):
            out.append({"trial": j, "penalty": float(self.penalty[i, j]), "bumps": int(self.bumps[i, j]),
                        "bump_steps": int(self.bump_steps[i, j]), "distance": float(self.distance[i, j]),
                        "coverage": float(self.coverage[i, j]), "box_distance": float(self.box_distance[i, j]),
                        "mean_speed": float(self.mean_speed[i, j]), "box_steps": int(self.box_steps[i, j]),
                        "commands": [int(c) for c in self.commands[i, j]]})
        return out


# ----------------------------------------------------------------------------- robots

def _positions(layout: SensorLayout, kind: SensorKind) -> list[float]:
    return [float(cast(Fraction, s.position)) for s in layout.sensors if s.kind is kind]  # positioned sensors


def robot_for(body: Body, layout: SensorLayout, light: bool = False):
    """Return the simulator robot for *body* carrying the sensors of *layout*, and the column of
    the robot's readings that feeds each layout input.

    The Khepera has its fixed IR0..IR7 (columns 0-7) and, with *light* (or when the layout
    reads one), LIGHT0..LIGHT7 (columns 8-15). An evolved body gets a sensor at each position
    the layout names: the simulator lists IR sensors first, then light sensors.
    """
    if isinstance(body, FixedBody):
        if any(s.positioned for s in layout.sensors):
            raise CircuitcError("brain", "positioned sensors (IR <p>) need an evolved body, not the Khepera")
        uses_light = light or any(s.kind is SensorKind.LIGHT for s in layout.sensors)
        robot = simbodies.khepera(light=uses_light)
        cols = [cast(int, s.index) + (8 if s.kind is SensorKind.LIGHT else 0) for s in layout.sensors]  # numbered
        return robot, cols
    if any(not s.positioned for s in layout.sensors):
        raise CircuitcError("brain", "numbered sensors (IR<k>) belong to the Khepera; an evolved body takes "
                                     "positioned sensors (IR <p>)")
    ir = _positions(layout, SensorKind.IR)
    lights = _positions(layout, SensorKind.LIGHT)
    robot = simbodies.parametric_robot(body.motor_time_constant, body.wheel_radius, body.body_size, body.wheel_base,
                                       ir_positions=ir, light_positions=lights)
    cols, n_ir, n_light = [], 0, 0
    for s in layout.sensors:
        if s.kind is SensorKind.IR:
            cols.append(n_ir)
            n_ir += 1
        else:
            cols.append(len(ir) + n_light)
            n_light += 1
    return robot, cols


def _compiled(tree: Prog):
    """The compiled brain of *tree*, compiled once per run (reused across generations and calls)."""
    cache = caches.active().brains
    hit = cache.get(tree)
    if hit is None:
        if len(cache) >= caches.BRAINS_SIZE:
            cache.clear()
        hit = compile_brain(tree)
        cache[tree] = hit
    return hit


class _ObjectGroup:
    """Robots driven by one controller object (stepped once per time step)."""

    def __init__(self, controller, rows: np.ndarray, cols: list[int]):
        self.controller, self.rows, self.cols = controller, rows, np.asarray(cols, np.int64)
        self.state = np.zeros((len(rows), int(controller.n_delays)), dtype=bool)
        # the reference interpreter reads normalized floats unless told the readings are raw
        self.options = {"raw": True} if isinstance(controller, BatchInterpreter) else {}

    def step(self, raw: np.ndarray) -> np.ndarray:
        words, self.state = self.controller.step(raw[np.ix_(self.rows, self.cols)], self.state, **self.options)
        return np.asarray(words, dtype=np.int64)


def _world_source(task: Task, world):
    return task.world if world is None else world


def _layouts_and_starts(world_spec, robots, trial_seeds, trial_of: Sequence[int]):
    """Per-trial layouts and start poses (robot k runs trial ``trial_of[k]``), shared by every
    robot of equal radius."""
    layouts = [world_spec.layout(s) for s in trial_seeds]
    cache: dict[tuple[int, float], tuple[float, float, float]] = {}
    starts = []
    for j, robot in zip(trial_of, robots):
        key = (j, robot.radius)
        if key not in cache:
            cache[key] = start_pose(layouts[j], robot.radius, trial_seeds[j])
        starts.append(cache[key])
    return [layouts[j] for j in trial_of], np.asarray(starts, dtype=np.float64)


def evaluate_controllers(task: Task, controllers: Sequence, bodies: Body | Sequence[Body] | None = None,
                         trials: int | None = None, seed: int | np.random.SeedSequence = 0, *,
                         steps: int | None = None, world=None, record_poses: bool = False,
                         rollout: bool = False, stats: bool = True, on_step=None) -> TrialResults:
    """Run each controller on its body for *trials* trials of *task*; return the results.

    *controllers*: trees (``Prog``) or controller objects (see the module docstring), in any
    mix. *bodies*: one body for all or one per controller (default: the Khepera for a fixed-body
    task). *trials* (default: the task's), *seed*: trial j uses the robot seed
    :func:`~circuitc.evolve.seeds.trial_seeds` ``(seed, trials)[j]``. *steps* (default: the
    task's), *world* (default: the task's; e.g. ``task.test_world``). *record_poses* keeps every
    robot's poses; *rollout* keeps a :class:`sim.rollout.Rollout` (poses, records) for plotting.
    ``stats=False`` computes the penalty alone (the other result arrays stay zero): what
    evolution needs, a little faster. *on_step*: called with no argument after every time step of
    the step-by-step loop (progress lines; evolution's whole-trial rollout does not call it).
    """
    controllers = list(controllers)
    n = len(controllers)
    if n == 0:
        raise ValueError("no controllers to evaluate")
    trials = task.trials if trials is None else int(trials)
    steps = task.steps if steps is None else int(steps)
    body_list = _body_list(task, bodies, n)
    tseeds = seeding.trial_seeds(_seed_sequence(seed), trials)
    world_spec = _load_world_spec(task, world)

    # a tree's compiled brain (cached across calls) carries its layout
    brains = {i: _compiled(c) for i, c in enumerate(controllers) if isinstance(c, Prog)}
    robots_of, cols_of = _robots_and_columns(task, controllers, body_list, brains)
    table = np.asarray(task.motor_table, dtype=np.float64)
    _check_outputs(task, controllers, len(table))

    tree_ids = [i for i, c in enumerate(controllers) if isinstance(c, Prog)]
    keep = record_poses or rollout
    whole_trials = _whole_trials(task, stats or keep, len(tree_ids) == n)
    order = _batch_order(n, trials, max(1, numba.get_num_threads()) if whole_trials else 1)
    robots = [robots_of[r // trials] for r in order]
    batch = _make_batch(task, world_spec, robots, tseeds, order, trials, table)
    pop = _population(brains, tree_ids, cols_of, order, trials)
    groups = [_ObjectGroup(controllers[i], np.arange(i * trials, (i + 1) * trials), cols_of[i])
              for i in range(n) if not isinstance(controllers[i], Prog)]

    R = n * trials
    acc = _Accumulator(task, batch, R, steps, len(table), keep, stats or keep)
    if whole_trials:
        assert pop is not None  # every controller is a tree
        _run_whole_trials(acc, batch, pop[0], steps, order)
    else:
        light_cols = _light_columns(robots, batch.m) if acc.fitness.needs_light else None
        _run_step_by_step(acc, batch, pop, groups, steps, light_cols, on_step)
    return acc.results(n, trials, batch)


def _seed_sequence(seed: int | np.random.SeedSequence) -> np.random.SeedSequence:
    """*seed* as the SeedSequence the trial seeds spawn from."""
    return seed if isinstance(seed, np.random.SeedSequence) else np.random.SeedSequence(int(seed))


def _whole_trials(task: Task, stats: bool, all_trees: bool) -> bool:
    """True when the trials can run in one compiled call each: only the penalty is wanted (no
    *stats*, poses or rollout), every controller is a tree, and the fitness needs no light."""
    return not stats and task.fitness.function != "phototaxis" and all_trees


def _body_list(task: Task, bodies: Body | Sequence[Body] | None, n: int) -> list[Body]:
    """The body of each of the *n* controllers: one given for all, one each, or the Khepera."""
    if bodies is None:
        if task.coevolve:
            raise CircuitcError("body", f"task {task.name} evolves the body: give a body for each controller")
        out: list[Body] = [KHEPERA] * n
    elif isinstance(bodies, (BodyPlan, FixedBody)):
        out = [bodies] * n
    else:
        out = list(bodies)
    if len(out) != n:
        raise ValueError(f"{n} controllers but {len(out)} bodies")
    return out


def _load_world_spec(task: Task, world):
    """The simulator's world for *world* (default: the task's), user errors as CircuitcError."""
    try:
        return load_world(_world_source(task, world))
    except SimConfigError as err:
        raise world_error(task, "world", err) from None


def _robots_and_columns(task: Task, controllers: list, bodies: list[Body], brains: dict) -> tuple[list, list]:
    """Per controller: the simulator robot of its body with its sensors, and the reading column
    of each of its inputs (robots of equal body and layout shared)."""
    light = any(k is SensorKind.LIGHT for k in task.rules.terminals.kinds)
    layouts = [brains[i].layout if i in brains else c.layout for i, c in enumerate(controllers)]
    # a tree that reads no sensor has the Khepera's layout; on an evolved body it reads nothing
    layouts = [_NO_SENSORS if i in brains and not isinstance(b, FixedBody) and not distinct_sensors(controllers[i])
               else lay for i, (lay, b) in enumerate(zip(layouts, bodies))]
    robots_of, cols_of = [], []
    spec_cache: dict = {}
    for ctrl_layout, body in zip(layouts, bodies):
        key = (body, ctrl_layout)
        if key not in spec_cache:
            spec_cache[key] = robot_for(body, ctrl_layout, light=light)
        robot, cols = spec_cache[key]
        robots_of.append(robot)
        cols_of.append(cols)
    return robots_of, cols_of


def _check_outputs(task: Task, controllers: list, n_commands: int) -> None:
    """Raise CircuitcError when a controller has more outputs than the motor table has commands."""
    for c in controllers:
        outs = len(c.outputs) if isinstance(c, Prog) else getattr(c, "n_outputs", None)
        if outs is not None and 2 ** outs > n_commands:
            raise CircuitcError("brain", f"the controller has {outs} outputs ({2 ** outs} commands) but task "
                                         f"{task.name}'s motor table has {n_commands} commands")


def _batch_order(n: int, trials: int, blocks: int) -> list[int]:
    """The robot row at each batch place. Robot r = controller r // trials, trial r % trials.

    Evolution's whole-trial rollout gives each thread one contiguous range of the batch (its
    tiles, :func:`sim.core.rollout_tiles`): there the batch holds the robots interleaved
    (controllers 0, B, 2B, ..., then 1, B + 1, ..., B the *blocks*, one a thread), so that every
    thread gets a like share of the population; a robot's result does not depend on its place
    in a batch.
    """
    return sorted(range(n * trials), key=lambda r: ((r // trials) % blocks, r))


def _make_batch(task: Task, world_spec, robots: list, tseeds, order: list[int], trials: int, table: np.ndarray):
    """The :class:`sim.core.Batch` of *robots* (in batch *order*), each in its trial's world."""
    robot_seeds = [tseeds[r % trials] for r in order]
    try:
        world_layouts, starts = _layouts_and_starts(world_spec, robots, tseeds, [r % trials for r in order])
    except SimConfigError as err:  # no room for the robot
        raise world_error(task, "world", err) from None
    return Batch(robots, world_layouts, robot_seeds, motor_table=table, dt=task.dt, start_poses=starts,
                 robust=task.robust)


def _population(brains: dict, tree_ids: list[int], cols_of: list, order: list[int], trials: int):
    """The population controller of the tree-driven robots and their batch places (None without trees)."""
    if not tree_ids:
        return None
    brain_index = {i: k for k, i in enumerate(tree_ids)}
    # the controller steps the tree-driven robots in batch order
    rows = [k for k, r in enumerate(order) if r // trials in brain_index]
    brain_of = [brain_index[order[k] // trials] for k in rows]
    return (PopulationController([brains[i] for i in tree_ids], brain_of, [cols_of[i] for i in tree_ids]),
            np.asarray(rows, np.int64))


def _run_whole_trials(acc: "_Accumulator", batch, pop: PopulationController, steps: int, order: list[int]) -> None:
    """Run the whole trial in one compiled call, summing the penalty as it goes (the same steps
    and sums as the step-by-step loop, to the last bit); leave the sums in robot-row order."""
    fit = acc.fitness
    if steps > 0:
        fit.set_sums(batch.rollout_sums(pop.table_policy(), steps, fit.terms() or (), fit.start_sums()), steps)
    fit.reorder(np.argsort(order))  # back to robot rows


def _run_step_by_step(acc: "_Accumulator", batch, pop, groups: list, steps: int, light_cols, on_step) -> None:
    """Step every robot *steps* times: observe, let each controller choose its command, move,
    and add the step's records to *acc*."""
    R = acc.R
    words = np.zeros(R, np.int64)
    for _ in range(steps):
        raw = batch.observe()
        if pop is not None:
            words[pop[1]] = pop[0].step(raw[pop[1]] if len(pop[1]) != R else raw)
        for g in groups:
            words[g.rows] = g.step(raw)
        light_now = None
        if light_cols is not None:
            light_now = (raw * light_cols).max(axis=1) / 1023.0
        rec = batch.step(words)
        acc.add(rec, light_now, raw)
        if on_step is not None:
            on_step()


def _light_columns(robots, m: int) -> np.ndarray:
    mask = np.zeros((len(robots), m), dtype=np.int32)
    for r, robot in enumerate(robots):
        for j, s in enumerate(robot.sensors):
            if s.kind == "light":
                mask[r, j] = 1
    return mask


class _Accumulator:
    """Sums a task's penalty (:class:`circuitc.tasks.fitness.Penalty`) and the trial statistics
    step by step, element-wise, so each robot's sums depend on its own records only."""

    def __init__(self, task: Task, batch, R: int, steps: int, n_commands: int, keep_poses: bool,
                 stats: bool = True):
        self.task, self.batch, self.R, self.steps, self.stats = task, batch, R, steps, stats
        self.fitness = Penalty(task.fitness, R)
        self.bumps = np.zeros(R, np.int64)
        self.bump_steps = np.zeros(R, np.int64)
        self.prev_bump = np.zeros(R, bool)
        self.distance = np.zeros(R)
        self.speed = np.zeros(R)
        self.coverage = np.zeros(R)
        self.box = np.zeros(R)
        self.box_steps = np.zeros(R, np.int64)
        self.commands = np.zeros((R, n_commands), np.int64)
        self.rows = np.arange(R)
        self.last_x, self.last_y = batch.x.copy(), batch.y.copy()
        self.keep = keep_poses
        # filled only when keeping poses
        self.poses: list[np.ndarray] = [batch.poses()] if keep_poses else []
        self.boxes: list[np.ndarray] = [batch.boxes()] if keep_poses else []
        self.records: dict[str, list] = {}
        self.sensors: list[np.ndarray] = []  # the readings each step started from

    def add(self, rec: dict, light: np.ndarray | None, raw: np.ndarray | None = None) -> None:
        self.fitness.add(rec, light)
        if not self.stats:
            return
        bump = rec["bump"]
        v = rec["v"]
        self.bump_steps += bump
        self.bumps += bump & ~self.prev_bump
        self.prev_bump = bump
        self.speed += v
        self.coverage = rec["coverage"]
        self.box = rec["box_dist"]
        self.box_steps += rec["box_push"] > 0
        self.commands[self.rows, rec["index"]] += 1
        x, y = self.batch.x, self.batch.y
        self.distance += np.hypot(x - self.last_x, y - self.last_y)
        self.last_x, self.last_y = x.copy(), y.copy()
        if self.keep:
            self.poses.append(self.batch.poses())
            self.boxes.append(self.batch.boxes())
            for k, val in rec.items():
                self.records.setdefault(k, []).append(np.array(val, copy=True))
            if raw is not None:
                self.sensors.append(np.array(raw, copy=True))

    def results(self, n: int, trials: int, batch) -> TrialResults:
        mean_speed = self.speed / max(self.steps, 1)
        penalty = self.fitness.value()
        shape = (n, trials)
        poses = None
        rollout = None
        if self.keep:
            stacked = np.stack(self.poses)  # [T+1, R, 3]
            poses = stacked.transpose(1, 0, 2).reshape(n, trials, self.steps + 1, 3)
            rollout = _make_rollout(stacked, np.stack(self.boxes), self.records, batch, self.sensors)
        return TrialResults(
            penalty=penalty.reshape(shape), bumps=self.bumps.reshape(shape), bump_steps=self.bump_steps.reshape(shape),
            distance=self.distance.reshape(shape), coverage=np.asarray(self.coverage, float).reshape(shape),
            box_distance=np.asarray(self.box, float).reshape(shape), mean_speed=mean_speed.reshape(shape),
            commands=self.commands.reshape(n, trials, -1), box_steps=self.box_steps.reshape(shape), poses=poses,
            rollout=rollout)


def _make_rollout(poses: np.ndarray, boxes: np.ndarray, records: dict, batch, sensors: list | None = None):
    """A :class:`sim.rollout.Rollout` of the run, for :mod:`sim.plot` and :mod:`sim.replay`
    (*sensors*: the readings [n, m] each step started from, if kept)."""
    stacked = {k: np.stack(v) for k, v in records.items()}
    readings = np.stack(sensors) if sensors else None
    # a run of no steps records no command or index (None)
    return Rollout({k: v for k, v in stacked.items() if k not in ("command", "index")}, poses, boxes,
                   cast(np.ndarray, stacked.get("command")), cast(np.ndarray, stacked.get("index")), readings, None,
                   batch)
