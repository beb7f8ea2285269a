"""Task configs: the TOML format, its checking, and the :class:`Task` it becomes.

A task config says what robot is evolved, in which world, for how long and under which
fitness function, and with which evolutionary settings. The built-in tasks live in
``circuitc/tasks/configs/*.toml``; a user's file has the same format and may start from a
built-in task with ``base = "obstacle-avoidance"``, giving only the keys it changes. Every key
is described in ``docs/task-toml.md``.

Checking is strict: an unknown key, a value of the wrong type or out of range raises
:class:`~circuitc.errors.CircuitcError` naming the file and the key path
(``my.toml: evolution.population: must be a whole number >= 4, got 1``).
"""

from __future__ import annotations

import copy
import dataclasses
import math
import tomllib
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any, Mapping

from circuitc.body import json_type
from circuitc.errors import CircuitcError
from circuitc.tree.ast import SensorKind
from circuitc.tree.rules import FUNCTIONS, Terminals, TreeRules
from sim.errors import SimConfigError
from sim.robust import RobustModel

CONFIG_DIR = Path(__file__).resolve().parent / "configs"

BODIES = ("khepera", "evolved")
FITNESS_FUNCTIONS = ("obstacle-avoidance", "box-pushing", "exploration", "phototaxis")
RESPONSES = ("ir", "virtual-ir")

#: the motor table used when a config gives none (3 outputs, 8 commands); see docs/task-toml.md
DEFAULT_MOTOR_TABLE = (
    (1.0, 1.0),    # 0: forward, full speed
    (-1.0, 1.0),   # 1: spin left
    (1.0, -1.0),   # 2: spin right
    (-1.0, -1.0),  # 3: backward
    (0.5, 0.5),    # 4: forward, half speed
    (0.2, 1.0),    # 5: curve left
    (1.0, 0.2),    # 6: curve right
    (0.0, 0.0),    # 7: stop
)


@dataclass(frozen=True)
class FitnessSpec:
    """The penalty of a trial (SPEC.md section 5); see :mod:`circuitc.tasks.fitness`."""

    function: str
    alpha: float
    beta: float
    gamma: float
    response: str = "ir"
    bump: float = 0.0
    bump_trial: float = 0.0

    @property
    def counts_contact(self) -> bool:
        """True when the penalty needs the steps spent in contact (``bump`` or ``bump_trial``)."""
        return self.bump > 0.0 or self.bump_trial > 0.0


@dataclass(frozen=True)
class EvolutionSpec:
    """Settings of the evolutionary run (defaults: the paper's, SPEC.md sections 2-3)."""

    islands: int = 2
    population: int = 50
    generations: int = 50
    tournament: int = 4
    elitism: int = 1
    reproduction: float = 0.10
    crossover: float = 0.85
    mutation: float = 0.05
    averaging: float = 0.25
    body_rate: float = 0.5
    migration_interval: int = 10
    migration_rate: float = 0.10


@dataclass(frozen=True)
class Task:
    """A checked task config.

    ``world`` / ``test_world`` are what the simulator loads (a built-in world name, a TOML path
    or an inline table). ``config`` is the full merged config as a plain dict (what
    ``circuitc evolve`` writes to ``DIR/config.toml``).
    """

    name: str
    description: str
    body: str
    rules: TreeRules
    motor_table: tuple[tuple[float, float], ...]
    world: Any
    test_world: Any
    steps: int
    trials: int
    final_trials: int
    dt: float
    fitness: FitnessSpec
    evolution: EvolutionSpec
    test_trials: int
    config: Mapping[str, Any] = field(default_factory=dict, compare=False, repr=False)
    #: where the config came from (a TOML path, ``task NAME``, ``command line``), for errors
    source: str = field(default="", compare=False, repr=False)
    #: the robust sensor and motor model (``[robust]``, :class:`sim.robust.RobustModel`); None: plain
    robust: Any = None
    #: where a run's best candidates are compared (``evaluation.final_world``): ``"train"`` in
    #: ``world``, ``"test"`` in ``test_world`` (new trials of the changed environments)
    final_world: str = "train"

    @property
    def coevolve(self) -> bool:
        """True when the body evolves with the brain."""
        return self.body == "evolved"

    def for_final_choice(self) -> "Task":
        """Return the task in which a run's best candidates are compared: this task, or with
        ``final_world = "test"`` this task with its test world as its world."""
        return dataclasses.replace(self, world=self.test_world) if self.final_world == "test" else self

    def with_overrides(self, where: str = "command line", **values) -> "Task":
        """Return this task with config keys replaced (``evolution__population=20``-style names
        become ``evolution.population``) and checked again."""
        cfg = copy.deepcopy(dict(self.config))
        for key, value in values.items():
            if value is None:
                continue
            section, _, name = key.partition("__")
            cfg.setdefault(section, {})[name] = value
        return dataclasses.replace(task_from_config(cfg, where=where), source=self.source)


    def for_individual(self, extra: Mapping[str, Any], where: str = "individual") -> "Task":
        """Return this task with the motor table an individual file carries (its ``motor_table``
        key, written by ``circuitc evolve``), so the brain drives the commands it evolved with."""
        table = extra.get("motor_table") if extra else None
        if table is None:
            return self
        if [list(r) for r in self.motor_table] == table:
            return self
        cfg = copy.deepcopy(dict(self.config))
        cfg.setdefault("motors", {})["table"] = table
        try:
            return task_from_config(cfg, where=where)
        except CircuitcError as err:
            raise CircuitcError(f"{where}: motor_table", err.what) from None


# ----------------------------------------------------------------------------- the schema

def _key_error(where: str, key: str, what: str) -> CircuitcError:
    return CircuitcError(f"{where}: {key}" if where else key, what)


class _Reader:
    """Reads one table of a config, checking each key and remembering which were read."""

    def __init__(self, table: Any, path: str, where: str):
        self.path, self.where = path, where
        if not isinstance(table, Mapping):
            raise _key_error(where, path or "config", f"must be a table, got {_tname(table)}")
        self.table = table
        self.used: set[str] = set()

    def key(self, name: str) -> str:
        return f"{self.path}.{name}" if self.path else name

    def fail(self, name: str, what: str) -> CircuitcError:
        return _key_error(self.where, self.key(name), what)

    def get(self, name: str, default: Any = ...) -> Any:
        self.used.add(name)
        if name not in self.table:
            if default is ...:
                raise self.fail(name, "missing required key")
            return default
        return self.table[name]

    def integer(self, name: str, default: Any = ..., lo: int | None = None, hi: int | None = None) -> int:
        value = self.get(name, default)
        if isinstance(value, bool) or not isinstance(value, int):
            raise self.fail(name, f"must be a whole number{_range(lo, hi)}, got {value!r}")
        if (lo is not None and value < lo) or (hi is not None and value > hi):
            raise self.fail(name, f"must be a whole number{_range(lo, hi)}, got {value}")
        return value

    def number(self, name: str, default: Any = ..., lo: float | None = None, hi: float | None = None,
               positive: bool = False) -> float:
        value = self.get(name, default)
        if isinstance(value, bool) or not isinstance(value, (int, float)) or not math.isfinite(value):
            raise self.fail(name, f"must be a number{_range(lo, hi)}, got {value!r}")
        if positive and not value > 0:
            raise self.fail(name, f"must be a number > 0, got {value}")
        if (lo is not None and value < lo) or (hi is not None and value > hi):
            raise self.fail(name, f"must be a number{_range(lo, hi)}, got {value}")
        return float(value)

    def string(self, name: str, default: Any = ..., choices: tuple[str, ...] | None = None) -> str:
        value = self.get(name, default)
        if not isinstance(value, str):
            raise self.fail(name, f"must be a string, got {_tname(value)}")
        if choices is not None and value not in choices:
            raise self.fail(name, f"must be one of {', '.join(repr(c) for c in choices)}, got {value!r}")
        return value

    def finish(self) -> None:
        unknown = sorted(set(self.table) - self.used)
        if unknown:
            raise self.fail(unknown[0], f"unknown key; expected one of {', '.join(sorted(self.used))}")


def _range(lo, hi) -> str:
    if lo is not None and hi is not None:
        return f" from {lo} to {hi}"
    if lo is not None:
        return f" >= {lo}"
    if hi is not None:
        return f" <= {hi}"
    return ""


def _tname(value: Any) -> str:
    if isinstance(value, Mapping):
        return "a table"
    if value is None or isinstance(value, (bool, int, float, str, list)):
        return json_type(value)
    return type(value).__name__


SECTIONS = ("robot", "brain", "motors", "world", "evaluation", "fitness", "evolution", "test", "robust")
TOP_KEYS = ("base", "name", "description") + SECTIONS


def task_from_config(config: Mapping[str, Any], where: str = "") -> Task:
    """Check a config (a dict as read from TOML, ``base`` already merged) and return its Task.

    Each section has its own reader below, called in the order the sections' errors are
    reported; the top table's unknown keys are reported last.
    """
    top = _Reader(config, "", where)
    name = top.string("name")
    description = top.string("description", "")
    top.get("base", None)
    body, kinds = _robot_section(top, where)
    rules = _brain_section(top, where, body, kinds)
    rows = _motors_section(top, where, rules.outputs)
    world, test_world = _world_section(top, where)
    steps, trials, final_trials, final_world, dt = _evaluation_section(top, where)
    fitness = _fitness_section(top, where, rules.terminals.kinds)
    evolution = _evolution_section(top, where)
    test = _Reader(top.get("test", {}), "test", where)
    test_trials = test.integer("trials", 100, lo=1, hi=100000)
    test.finish()
    robust = _robust_model(top.get("robust", None), where)
    top.finish()
    return Task(name=name, description=description, body=body, rules=rules, motor_table=rows,
                world=world, test_world=test_world, steps=steps, trials=trials, final_trials=final_trials,
                dt=dt, fitness=fitness, evolution=evolution, test_trials=test_trials,
                config=copy.deepcopy(dict(config)), source=where, robust=robust, final_world=final_world)


def _robot_section(top: _Reader, where: str) -> tuple[str, list[str]]:
    """``[robot]``: return the body (``khepera`` or ``evolved``) and the sensor kind names."""
    robot = _Reader(top.get("robot", {}), "robot", where)
    body = robot.string("body", "khepera", BODIES)
    kinds_raw = robot.get("sensors", ["IR"])
    if (not isinstance(kinds_raw, list) or not kinds_raw
            or not all(isinstance(k, str) and k in ("IR", "LIGHT") for k in kinds_raw)
            or len(set(kinds_raw)) != len(kinds_raw)):
        raise robot.fail("sensors", f"must be a non-empty list of distinct \"IR\" and \"LIGHT\", got {kinds_raw!r}")
    robot.finish()
    return body, kinds_raw


def _brain_section(top: _Reader, where: str, body: str, kinds: list[str]) -> TreeRules:
    """``[brain]``: return the tree rules for a robot of *body* with the sensor *kinds*."""
    brain = _Reader(top.get("brain", {}), "brain", where)
    outputs = brain.integer("outputs", 3, lo=1, hi=8)
    functions = brain.get("functions", list(FUNCTIONS))
    if (not isinstance(functions, list) or not functions
            or not all(isinstance(f, str) and f in FUNCTIONS for f in functions)
            or len(set(functions)) != len(functions)):
        raise brain.fail("functions", f"must be a non-empty list of distinct names from {', '.join(FUNCTIONS)}, "
                                      f"got {functions!r}")
    init = _init_depth(brain)
    max_depth = brain.integer("max_depth", 13, lo=2, hi=64)
    if init[1] > max_depth:
        raise brain.fail("init_depth", f"the initial depth {init[1]} exceeds max_depth {max_depth}")
    terminals = Terminals(
        kinds=tuple(SensorKind(k) for k in kinds),
        positioned=body == "evolved",
        position_digits=brain.integer("position_digits", 2, lo=1, hi=4),
        threshold_digits=brain.integer("threshold_digits", 2, lo=1, hi=4),
        sensor_rate=brain.number("sensor_rate", 0.5, lo=0.0, hi=1.0),
    )
    max_sensors = brain.integer("max_sensors", 0, lo=0, hi=64)
    if max_sensors and body != "evolved":
        raise brain.fail("max_sensors", "limits the sensors an evolved body carries; the fixed body has its own")
    if max_sensors and max_sensors < len(terminals.kinds):
        raise brain.fail("max_sensors", f"must be 0 (no limit) or at least the {len(terminals.kinds)} sensor kinds, "
                                        f"got {max_sensors}")
    brain.finish()
    return TreeRules(terminals=terminals, outputs=outputs, functions=tuple(functions),
                     init_depth=(init[0], init[1]), max_depth=max_depth, max_sensors=max_sensors or None)


def _init_depth(brain: _Reader) -> list[int]:
    """``brain.init_depth``: the [low, high] depths of a first generation's trees."""
    init = brain.get("init_depth", [2, 6])
    if (not isinstance(init, list) or len(init) != 2 or not all(isinstance(d, int) and not isinstance(d, bool) for d in init)
            or not 2 <= init[0] <= init[1]):
        raise brain.fail("init_depth", f"must be [low, high] whole numbers with 2 <= low <= high, got {init!r}")
    return init


def _motors_section(top: _Reader, where: str, outputs: int) -> tuple[tuple[float, float], ...]:
    """``[motors]``: return the 2^*outputs* wheel commands (left, right) of the motor table."""
    motors = _Reader(top.get("motors", {}), "motors", where)
    table = motors.get("table", [list(r) for r in DEFAULT_MOTOR_TABLE] if outputs == 3 else ...)
    if not isinstance(table, list) or len(table) != 2 ** outputs:
        raise motors.fail("table", f"must list 2^outputs = {2 ** outputs} commands [left, right], "
                                   f"got {len(table) if isinstance(table, list) else _tname(table)}")
    rows = []
    for i, row in enumerate(table):
        if (not isinstance(row, list) or len(row) != 2
                or not all(isinstance(v, (int, float)) and not isinstance(v, bool) and math.isfinite(v) and -1 <= v <= 1
                           for v in row)):
            raise _key_error(where, f"motors.table[{i}]", f"must be [left, right] with numbers in -1..1, got {row!r}")
        rows.append((float(row[0]), float(row[1])))
    motors.finish()
    return tuple(rows)


def _world_section(top: _Reader, where: str) -> tuple[Any, Any]:
    """``[world]``: return the evolution world and the test world (the first when none is given)."""
    world_sec = _Reader(top.get("world", {}), "world", where)
    world = _world_source(world_sec, "name", "inline", where)
    test_world = _world_source(world_sec, "test", "test_inline", where, default=world)
    world_sec.finish()
    return world, test_world


def _evaluation_section(top: _Reader, where: str) -> tuple[int, int, int, str, float]:
    """``[evaluation]``: return steps per trial, trials, final trials, the final choice's world
    (``train`` or ``test``) and the time step dt."""
    ev = _Reader(top.get("evaluation", {}), "evaluation", where)
    steps = ev.integer("steps", 400, lo=1, hi=100000)
    trials = ev.integer("trials", 4, lo=1, hi=10000)
    final_trials = ev.integer("final_trials", 20, lo=0, hi=10000)
    final_world = ev.string("final_world", "train", ("train", "test"))
    dt = ev.number("dt", 0.1, hi=1.0, positive=True)
    ev.finish()
    return steps, trials, final_trials, final_world, dt


def _fitness_section(top: _Reader, where: str, kinds: tuple[SensorKind, ...]) -> FitnessSpec:
    """``[fitness]``: return the penalty's spec, checked against the robot's sensor *kinds*."""
    fit = _Reader(top.get("fitness", {}), "fitness", where)
    function = fit.string("function", choices=FITNESS_FUNCTIONS)
    response = fit.string("response", "ir", RESPONSES)
    if response == "virtual-ir" and function != "obstacle-avoidance":
        raise fit.fail("response", "\"virtual-ir\" applies to the obstacle-avoidance function only")
    fitness = FitnessSpec(function=function, alpha=fit.number("alpha", lo=0.0), beta=fit.number("beta", lo=0.0),
                          gamma=fit.number("gamma", 0.0, lo=0.0), response=response,
                          bump=fit.number("bump", 0.0, lo=0.0), bump_trial=fit.number("bump_trial", 0.0, lo=0.0))
    fit.finish()
    if function == "phototaxis" and SensorKind.LIGHT not in kinds:
        raise _key_error(where, "robot.sensors", "the phototaxis function needs \"LIGHT\" among the sensors")
    return fitness


def _evolution_section(top: _Reader, where: str) -> EvolutionSpec:
    """``[evolution]``: return the run's settings (the paper's where a key is left out)."""
    evo = _Reader(top.get("evolution", {}), "evolution", where)
    d = EvolutionSpec()
    islands = evo.integer("islands", d.islands, lo=1, hi=1024)
    if islands & (islands - 1):
        raise evo.fail("islands", f"must be a power of two (islands sit on the corners of an n-cube), got {islands}")
    population = evo.integer("population", d.population, lo=4, hi=100000)
    evolution = EvolutionSpec(
        islands=islands,
        population=population,
        generations=evo.integer("generations", d.generations, lo=1, hi=100000),
        tournament=evo.integer("tournament", d.tournament, lo=1, hi=population),
        elitism=evo.integer("elitism", d.elitism, lo=0, hi=population - 1),
        reproduction=evo.number("reproduction", d.reproduction, lo=0.0, hi=1.0),
        crossover=evo.number("crossover", d.crossover, lo=0.0, hi=1.0),
        mutation=evo.number("mutation", d.mutation, lo=0.0, hi=1.0),
        averaging=evo.number("averaging", d.averaging, lo=0.0, hi=1.0),
        body_rate=evo.number("body_rate", d.body_rate, lo=0.0, hi=1.0),
        migration_interval=evo.integer("migration_interval", d.migration_interval, lo=1),
        migration_rate=evo.number("migration_rate", d.migration_rate, lo=0.0, hi=0.5),
    )
    total = evolution.reproduction + evolution.crossover + evolution.mutation
    if abs(total - 1.0) > 1e-9:
        raise evo.fail("reproduction", f"reproduction + crossover + mutation must be 1, got {total:g}")
    n_dims = islands.bit_length() - 1
    k = max(1, int(round(evolution.migration_rate * population)))
    if islands > 1 and n_dims * k >= population:
        raise evo.fail("migration_rate", f"{n_dims} neighbours x {k} migrants would replace the whole population")
    evo.finish()
    return evolution


def _world_source(reader: _Reader, name: str, inline: str, where: str, default: Any = ...) -> Any:
    """A world given by name (a built-in world or a TOML path) or as an inline table."""
    has_name, has_inline = name in reader.table, inline in reader.table
    reader.used.update((name, inline))
    if has_name and has_inline:
        raise reader.fail(inline, f"give {reader.key(name)} or {reader.key(inline)}, not both")
    if has_inline:
        value = reader.table[inline]
        if not isinstance(value, Mapping):
            raise reader.fail(inline, f"must be a world table, got {_tname(value)}")
        return copy.deepcopy(dict(value))
    value = reader.get(name, default)
    if isinstance(value, str):
        if not value:
            raise reader.fail(name, "must name a world")
        return value
    if isinstance(value, Mapping):
        return copy.deepcopy(dict(value))
    raise reader.fail(name, f"must be a built-in world name or a world TOML path, got {_tname(value)}")


# ----------------------------------------------------------------------------- loading

def builtin_tasks() -> list[str]:
    """Return the names of the tasks shipped with circuitc."""
    return sorted(p.stem for p in CONFIG_DIR.glob("*.toml"))


def _read_toml(path: Path, where: str) -> dict:
    try:
        text = path.read_text(encoding="utf-8")
    except FileNotFoundError:
        raise CircuitcError(where, "no such task file") from None
    except OSError as err:
        raise CircuitcError(where, f"cannot read the task file: {err.strerror}") from None
    except UnicodeDecodeError:
        raise CircuitcError(where, "not a UTF-8 text file") from None
    try:
        return tomllib.loads(text)
    except tomllib.TOMLDecodeError as err:
        raise CircuitcError(where, f"not valid TOML: {err}") from None


def merge(base: Mapping[str, Any], over: Mapping[str, Any]) -> dict:
    """Return *base* with *over* laid on top: tables merge key by key, other values replace."""
    out = copy.deepcopy(dict(base))
    for key, value in over.items():
        if isinstance(value, Mapping) and isinstance(out.get(key), Mapping) and key != "world":
            out[key] = merge(out[key], value)
        elif key == "world" and isinstance(value, Mapping) and isinstance(out.get(key), Mapping):
            # a world is replaced whole, never merged: a new name drops an inherited inline
            # table and the other way round
            merged = copy.deepcopy(dict(out[key]))
            for a, b in (("name", "inline"), ("test", "test_inline")):
                if a in value or b in value:
                    merged.pop(a, None)
                    merged.pop(b, None)
            merged.update(copy.deepcopy(dict(value)))
            out[key] = merged
        else:
            out[key] = copy.deepcopy(value)
    return out


def raw_config(source: str | Path, _seen: tuple[str, ...] = ()) -> tuple[dict, str]:
    """Return the merged config dict of *source* (a task name or a TOML path) and its label.

    A file's ``base`` names a built-in task (or another file, relative to it) under it.
    Relative world paths are made absolute against the file's folder.
    """
    text = str(source)
    if isinstance(source, Path) or text.endswith(".toml") or "/" in text:
        path = Path(text)
        where = text
    else:
        path = CONFIG_DIR / f"{text}.toml"
        where = f"task {text}"
        if not path.is_file():
            raise CircuitcError("task", f"unknown task {text!r}; built-in tasks: {', '.join(builtin_tasks())} "
                                        "(or give a TOML file)")
    key = str(path.resolve())
    if key in _seen:
        raise CircuitcError(where, "base: the chain of bases loops back on itself")
    data = _read_toml(path, where)
    _absolute_worlds(data, path.parent)
    base = data.get("base")
    if base is not None:
        if not isinstance(base, str) or not base:
            raise CircuitcError(f"{where}: base", "must name a built-in task or a task TOML file")
        base_source = base if not (base.endswith(".toml") or "/" in base) else str(path.parent / base)
        try:
            base_cfg, _ = raw_config(base_source, _seen + (key,))
        except CircuitcError as err:
            if err.where != "task":  # an unknown built-in name: say which file names it
                raise
            raise CircuitcError(f"{where}: base", err.what) from None
        base_cfg.pop("base", None)
        data = merge(base_cfg, data)
        data.pop("base", None)
    return data, where


def _absolute_worlds(data: dict, folder: Path) -> None:
    world = data.get("world")
    if not isinstance(world, dict):
        return
    for k in ("name", "test"):
        v = world.get(k)
        if isinstance(v, str) and (v.endswith(".toml") or "/" in v) and not Path(v).is_absolute():
            world[k] = str((folder / v).resolve())


def load_task(source: str | Path, config: str | Path | None = None) -> Task:
    """Return the Task for *source* (a built-in task name or a TOML path), with the keys of the
    TOML file *config* (if given) laid over it."""
    data, where = raw_config(source)
    if config is not None:
        over, over_where = raw_config(config)
        if "base" in _read_toml(Path(config), str(config)):
            data = over  # the overriding file names its own base: it is complete already
        else:
            data = merge(data, over)
        where = over_where
    return task_from_config(data, where=where)


def task_from_dict(config: Mapping[str, Any], where: str = "config") -> Task:
    """Return the Task of an already merged config dict (as stored in a run's config.toml)."""
    return task_from_config(config, where=where)




#: the [robust] keys that are [low, high] ranges, and those that are single numbers (docs/task-toml.md)
ROBUST_RANGES = ("ir_offset", "ir_gain", "ir_range", "ir_curve", "ir_aperture", "ray_side_weight",
                 "ray_centre_weight", "motor_time_constant", "speed_gain")
ROBUST_NUMBERS = ("ir_floor", "wheel_imbalance")


def _robust_model(table, where: str):
    """Return the :class:`sim.robust.RobustModel` of a ``[robust]`` table (None without one, or
    with ``enabled = false``); a key left out keeps its plain value (no variation)."""
    if table is None:
        return None
    sec = _Reader(table, "robust", where)
    enabled = sec.get("enabled", True)
    if not isinstance(enabled, bool):
        raise sec.fail("enabled", f"must be true or false, got {enabled!r}")
    values: dict[str, Any] = {}
    for name in ROBUST_RANGES:
        if name in table:
            pair = sec.get(name)
            if (not isinstance(pair, list) or len(pair) != 2
                    or not all(isinstance(v, (int, float)) and not isinstance(v, bool) for v in pair)):
                raise sec.fail(name, f"must be [low, high], got {pair!r}")
            values[name] = (float(pair[0]), float(pair[1]))
    for name in ROBUST_NUMBERS:
        if name in table:
            values[name] = sec.number(name, lo=0.0)
    sec.finish()
    try:
        model = RobustModel(**values)
    except SimConfigError as err:
        raise _key_error(where, err.where, err.what) from None
    return model if enabled else None
