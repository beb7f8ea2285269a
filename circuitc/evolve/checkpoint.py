"""Checkpoints: the whole state of a run between two generations, as one JSON file.

Every random stream is a function of the run seed and its coordinates
(:mod:`circuitc.evolve.seeds`), so the state is small: the generation to evaluate next, every
island's members (tree text and body genes), the log rows so far and the hall of fame. Trees
print exactly and floats are written with ``repr``, so a resumed run continues with the very
same individuals and numbers as an uninterrupted one. The file is replaced atomically after
every generation, so a kill leaves the previous checkpoint or the new one, never half of one;
the one it replaces is kept beside it as ``checkpoint.prev.json`` (also written atomically), so
a checkpoint damaged later still leaves a run to resume from.

Loading validates everything: the format, every field's type and range, each brain parses and
each body is within bounds, and the population sizes match the run's config. A damaged file is
one :class:`CircuitcError` naming it, what is wrong, and what to do.
"""

from __future__ import annotations

import json
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

from circuitc import atomic
from circuitc.body import BodyPlan, check_body_plan
from circuitc.errors import CircuitcError
from circuitc.tree.ast import Prog
from circuitc.tree.parser import parse
from circuitc.tree.printer import to_text

FORMAT = "circuitc.checkpoint/1"
NAME = "checkpoint.json"
#: the checkpoint before the current one
PREVIOUS = "checkpoint.prev.json"
#: the figures of a log row (one island, one generation), as log.csv has them
LOG_FIELDS = ("generation", "island", "size", "best", "mean", "median", "worst", "best_tree_size",
              "mean_tree_size", "best_depth", "unique", "migrated")


@dataclass(frozen=True)
class Genome:
    """An individual's genes: its brain and, for a co-evolved robot, its body (else None)."""

    brain: Prog
    body: BodyPlan | None = None

    def key(self) -> tuple[str, tuple | None]:
        """(tree text, body genes): the genome as plain data, equal for equal genomes."""
        return to_text(self.brain), (self.body.genes() if self.body is not None else None)

    def to_json(self) -> dict:
        """Return this object as plain JSON data."""
        return {"brain": to_text(self.brain), "body": self.body.genes() if self.body is not None else None}

    @staticmethod
    def from_json(data: dict) -> "Genome":
        """Rebuild the object written by ``to_json``."""
        body = data.get("body")
        return Genome(parse(data["brain"]), BodyPlan.from_genes(body) if body is not None else None)


@dataclass
class HallEntry:
    """The best individual of one generation (all islands), with its penalty there."""

    generation: int
    island: int
    genome: Genome
    fitness: float

    def to_json(self) -> dict:
        """Return this object as plain JSON data."""
        return {"generation": self.generation, "island": self.island, "fitness": self.fitness, **self.genome.to_json()}

    @staticmethod
    def from_json(data: dict) -> "HallEntry":
        """Rebuild the object written by ``to_json``."""
        return HallEntry(int(data["generation"]), int(data["island"]), Genome.from_json(data), float(data["fitness"]))


@dataclass
class RunState:
    """A run between generations: ``generation`` is the next one to evaluate."""

    seed: int
    config: dict
    generation: int
    populations: list[list[Genome]]
    log: list[dict] = field(default_factory=list)
    hall: list[HallEntry] = field(default_factory=list)
    evaluations: int = 0
    done: bool = False

    def to_json(self) -> dict[str, Any]:
        """Return this object as plain JSON data."""
        return {
            "format": FORMAT,
            "seed": self.seed,
            "config": self.config,
            "generation": self.generation,
            "done": self.done,
            "evaluations": self.evaluations,
            "populations": [[g.to_json() for g in pop] for pop in self.populations],
            "log": self.log,
            "hall": [h.to_json() for h in self.hall],
        }

    @staticmethod
    def from_json(data: dict, where: str) -> "RunState":
        """Rebuild the object written by ``to_json``, checking every field (see the module docstring)."""
        if not isinstance(data, dict) or data.get("format") != FORMAT:
            raise CircuitcError(where, f"not a circuitc checkpoint (format {FORMAT!r} expected)")
        return _checked_state(data, where)


class _Damaged(Exception):
    """A field of a checkpoint that is not what it must be (the message says which)."""


def _int(data: dict, key: str, low: int = 0, high: int | None = None) -> int:
    value = data.get(key)
    if not isinstance(value, int) or isinstance(value, bool):
        raise _Damaged(f"{key} must be a whole number, got {value!r:.60}")
    if value < low or (high is not None and value > high):
        raise _Damaged(f"{key} must be {low} .. {high if high is not None else 'up'}, got {value}")
    return value


def _list(value, key: str) -> list:
    if not isinstance(value, list):
        raise _Damaged(f"{key} must be a list, got {type(value).__name__}")
    return value


def _genome(data, key: str, coevolve: bool) -> Genome:
    if not isinstance(data, dict) or not isinstance(data.get("brain"), str):
        raise _Damaged(f"{key} must be an object with a brain (tree text)")
    try:
        brain = parse(data["brain"], source=f"{key}.brain")
    except CircuitcError as err:
        raise _Damaged(err.one_line()) from None
    body = data.get("body")
    if coevolve != (body is not None):
        raise _Damaged(f"{key}.body: {'missing' if coevolve else 'present'}, but the task "
                       f"{'evolves' if coevolve else 'does not evolve'} the body")
    if body is None:
        return Genome(brain, None)
    if not isinstance(body, list) or len(body) != 4 or not all(isinstance(v, (int, float)) and not isinstance(v, bool)
                                                             for v in body):
        raise _Damaged(f"{key}.body must be four numbers (the body genes)")
    try:
        plan = check_body_plan(BodyPlan.from_genes(body), where=f"{key}.body")
    except CircuitcError as err:
        raise _Damaged(err.one_line()) from None
    return Genome(brain, plan)


def _number(value, key: str) -> float:
    if not isinstance(value, (int, float)) or isinstance(value, bool) or value != value:
        raise _Damaged(f"{key} must be a number, got {value!r:.60}")
    return float(value)


def _checked_state(data: dict, where: str) -> RunState:
    """The RunState of a checkpoint's JSON *data*; raises CircuitcError naming what is damaged."""
    try:
        config, islands, population, generations = _checked_config(data)
        robot = config.get("robot")
        coevolve = isinstance(robot, dict) and robot.get("body") == "evolved"
        seed = _int(data, "seed", 0, 2 ** 63 - 1)
        generation = _int(data, "generation", 0, generations)
        evaluations = _int(data, "evaluations", 0) if "evaluations" in data else 0
        done = data.get("done", False)
        if not isinstance(done, bool):
            raise _Damaged(f"done must be true or false, got {done!r:.60}")
        populations = _checked_populations(data, islands, population, coevolve)
        log = _list(data.get("log"), "log")
        if not all(isinstance(r, dict) for r in log):
            raise _Damaged("log must be a list of objects (one per island and generation)")
        for k, row in enumerate(log):
            for f in LOG_FIELDS:
                _number(row.get(f), f"log[{k}].{f}")
        if len(log) != generation * islands:
            raise _Damaged(f"log has {len(log)} rows, but {generation} generations x {islands} islands need "
                           f"{generation * islands}")
        hall = _checked_hall(data, generation, generations, islands, coevolve)
    except _Damaged as err:
        raise CircuitcError(where, f"damaged checkpoint: {err}; {what_to_do(where)}") from None
    return RunState(seed=seed, config=config, generation=generation, populations=populations, log=list(log),
                    hall=hall, evaluations=evaluations, done=done)


def _checked_config(data: dict) -> tuple[dict, int, int, int]:
    """The run's task config and its islands, population and generations (raises _Damaged)."""
    config = data.get("config")
    if not isinstance(config, dict) or not isinstance(config.get("evolution"), dict):
        raise _Damaged("config must be the run's task config (an object with an evolution table)")
    ev = config["evolution"]
    islands, population = ev.get("islands"), ev.get("population")
    generations = ev.get("generations")
    if not all(isinstance(v, int) and not isinstance(v, bool) and v >= 1 for v in (islands, population, generations)):
        raise _Damaged("config.evolution: islands, population and generations must be whole numbers >= 1")
    return config, islands, population, generations


def _checked_populations(data: dict, islands: int, population: int, coevolve: bool) -> list:
    """Each island's genomes, *islands* lists of *population* (raises _Damaged)."""
    pops = _list(data.get("populations"), "populations")
    if len(pops) != islands:
        raise _Damaged(f"{len(pops)} populations, but the config has {islands} islands")
    populations = []
    for i, pop in enumerate(pops):
        pop = _list(pop, f"populations[{i}]")
        if len(pop) != population:
            raise _Damaged(f"populations[{i}] has {len(pop)} individuals, but the config has {population}")
        populations.append([_genome(g, f"populations[{i}][{k}]", coevolve) for k, g in enumerate(pop)])
    return populations


def _checked_hall(data: dict, generation: int, generations: int, islands: int, coevolve: bool) -> list[HallEntry]:
    """The hall of fame, one best per generation so far (raises _Damaged)."""
    hall = []
    for k, h in enumerate(_list(data.get("hall"), "hall")):
        if not isinstance(h, dict):
            raise _Damaged(f"hall[{k}] must be an object")
        hall.append(HallEntry(_int(h, "generation", 0, generations), _int(h, "island", 0, islands - 1),
                              _genome(h, f"hall[{k}]", coevolve), _number(h.get("fitness"), f"hall[{k}].fitness")))
    if len(hall) != generation:
        raise _Damaged(f"hall has {len(hall)} entries, but the run is at generation {generation}")
    return hall


def what_to_do(where: str) -> str:
    """Return what to do about the damaged checkpoint *where*: copy the one before over it, where
    it is kept and sound, else start again."""
    path = Path(where)
    previous = path.with_name(PREVIOUS)
    if path.name == NAME and previous.is_file():
        try:
            load(path.parent, PREVIOUS)
        except CircuitcError:
            return f"the checkpoint of the generation before, {previous}, is damaged too: start the run again in a new folder"
        return (f"the checkpoint of the generation before is kept in {previous}: copy it over {path} to resume "
                "from there, or start the run again in a new folder")
    return "start the run again in a new folder"


def save(state: RunState, folder: str | Path) -> Path:
    """Write *state* to ``folder/checkpoint.json`` atomically, keeping the one it replaces as
    ``checkpoint.prev.json`` (also atomically); return the path."""
    path = Path(folder) / NAME
    try:
        current = path.read_bytes()
    except FileNotFoundError:
        current = None
    except OSError as err:
        raise CircuitcError(str(path), f"cannot read the checkpoint: {err.strerror or err}") from None
    if current is not None:
        atomic.write_bytes(Path(folder) / PREVIOUS, current)
    atomic.write_text(path, json.dumps(state.to_json(), separators=(",", ":")) + "\n")
    return path


def load(folder: str | Path, name: str = NAME) -> RunState:
    """Read and check the checkpoint *name* in *folder*; CircuitcError when it is missing or damaged."""
    path = Path(folder) / name
    try:
        raw = path.read_bytes()
    except FileNotFoundError:
        raise CircuitcError(str(path), "no checkpoint to resume from") from None
    except OSError as err:
        raise CircuitcError(str(path), f"cannot read the checkpoint: {err.strerror or err}") from None
    try:
        data = json.loads(raw.decode("utf-8"))
    except UnicodeDecodeError:
        raise CircuitcError(str(path), f"damaged checkpoint: not UTF-8 text; {what_to_do(str(path))}") from None
    except json.JSONDecodeError as err:
        raise CircuitcError(str(path), f"damaged checkpoint: {err.msg} at line {err.lineno} column {err.colno}; "
                                       f"{what_to_do(str(path))}") from None
    except RecursionError:
        raise CircuitcError(str(path), f"damaged checkpoint: nested too deeply; {what_to_do(str(path))}") from None
    return RunState.from_json(data, str(path))
