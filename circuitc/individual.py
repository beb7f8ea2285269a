"""The individual file: one evolved robot, brain and body, as JSON.

Format ``circuitc.individual/1`` (see ``docs/individual-json.md``)::

    {"format": "circuitc.individual/1",
     "brain": "(PROG ...)",
     "body": {"motor_time_constant": 0.68, "wheel_base": 10.53,
              "wheel_radius": 1.56, "body_size": 10.53}   or "khepera",
     "task": "obstacle-avoidance", "fitness": 123.4, "seed": 7}

``format``, ``brain`` and ``body`` are required; ``task``, ``fitness`` and ``seed`` may be
missing or null. Keys this version does not know are kept and written back unchanged.
"""

from __future__ import annotations

import json
import math
from dataclasses import dataclass, field, replace
from pathlib import Path
from typing import Any

from circuitc import atomic
from circuitc.body import Body, body_from_json, json_type
from circuitc.errors import CircuitcError
from circuitc.tree.ast import Prog
from circuitc.tree.parser import parse, read_text_file
from circuitc.tree.printer import to_text
from circuitc.tree.validate import validate

FORMAT = "circuitc.individual/1"
REQUIRED = ("format", "brain", "body")
KNOWN = REQUIRED + ("task", "fitness", "seed")
#: the largest seed: seeds are numpy SeedSequence entropy, as ``--seed`` takes it
MAX_SEED = 2 ** 63 - 1


@dataclass(frozen=True)
class Individual:
    """A robot: its brain (circuit tree), its body, and what is known of its evaluation."""

    brain: Prog
    body: Body
    task: str | None = None
    fitness: float | None = None
    seed: int | None = None
    extra: dict[str, Any] = field(default_factory=dict, compare=False)

    def to_dict(self) -> dict[str, Any]:
        """Return the JSON object of this individual (unknown keys from loading kept)."""
        out: dict[str, Any] = {
            "format": FORMAT,
            "brain": to_text(self.brain),
            "body": self.body.as_dict(),
            "task": self.task,
            "fitness": self.fitness,
            "seed": self.seed,
        }
        out.update(self.extra)
        return out

    def with_(self, **changes) -> "Individual":
        """Return a copy with the given fields replaced."""
        return replace(self, **changes)


def individual_from_dict(data: object, where: str = "individual") -> Individual:
    """Build an :class:`Individual` from a decoded JSON value, checking every field.

    *where* names the source (a file name) in errors, which read like
    ``ind.json: body.wheel_radius: 3.5 cm is outside 1 .. 3 cm``.
    """
    if not isinstance(data, dict):
        raise CircuitcError(where, f"an individual must be a JSON object, got {json_type(data)}")
    for key in REQUIRED:
        if key not in data:
            raise CircuitcError(f"{where}: {key}", "missing required key")
    if data["format"] != FORMAT:
        raise CircuitcError(f"{where}: format", f"expected {FORMAT!r}, got {data['format']!r}")
    brain_text = data["brain"]
    if not isinstance(brain_text, str):
        raise CircuitcError(f"{where}: brain", f"must be a string holding the tree, got {json_type(brain_text)}")
    brain = parse(brain_text, source=f"{where}: brain")
    body = body_from_json(data["body"], where=f"{where}: body")
    validate(brain, body.sensor_rules, where=f"{where}: brain")
    task = data.get("task")
    if task is not None and not isinstance(task, str):
        raise CircuitcError(f"{where}: task", f"must be a task name or null, got {json_type(task)}")
    fitness = data.get("fitness")
    if fitness is not None:
        if isinstance(fitness, bool) or not isinstance(fitness, (int, float)) or not math.isfinite(fitness):
            raise CircuitcError(f"{where}: fitness", f"must be a finite number or null, got {fitness!r}")
        fitness = float(fitness)
    seed = data.get("seed")
    if seed is not None and (isinstance(seed, bool) or not isinstance(seed, int) or not 0 <= seed <= MAX_SEED):
        raise CircuitcError(f"{where}: seed", f"must be an integer from 0 to 2**63 - 1 or null, got {seed!r}")
    extra = {k: v for k, v in data.items() if k not in KNOWN}
    return Individual(brain=brain, body=body, task=task, fitness=fitness, seed=seed, extra=extra)


#: integers in JSON files: at most this many digits (any more and they are no longer numbers
#: a double can hold)
MAX_JSON_DIGITS = 300


class _NumberTooLong(Exception):
    pass


def _json_int(text: str) -> int:
    if len(text.lstrip("-")) > MAX_JSON_DIGITS:
        raise _NumberTooLong(text)
    return int(text)


class _DuplicateKey(ValueError):
    """A JSON object with a key twice (``args[0]``: the key)."""


def _no_duplicate_keys(pairs: list[tuple[str, Any]]) -> dict[str, Any]:
    out: dict[str, Any] = {}
    for key, value in pairs:
        if key in out:
            raise _DuplicateKey(key)
        out[key] = value
    return out


def parse_json_text(text: str, where: str) -> object:
    """Decode JSON *text*; raise :class:`CircuitcError` at ``where:line:column`` if malformed."""
    try:
        return json.loads(text, parse_int=_json_int, object_pairs_hook=_no_duplicate_keys)
    except _DuplicateKey as err:
        raise CircuitcError(where, f"the key {err.args[0]!r} appears twice in one object (which one counts is "
                                   "not defined by JSON)") from None
    except _NumberTooLong as err:
        raise CircuitcError(where, f"number {err.args[0][:12]}... has {len(err.args[0])} digits "
                                   f"(at most {MAX_JSON_DIGITS})") from None
    except json.JSONDecodeError as err:
        raise CircuitcError(f"{where}:{err.lineno}:{err.colno}", f"not valid JSON: {err.msg}") from None
    except RecursionError:
        raise CircuitcError(where, "JSON nested too deeply") from None


def load_individual(path: str | Path) -> Individual:
    """Read and check the individual file at *path* (``-``: standard input); return it."""
    name = "<stdin>" if str(path) == "-" else str(path)
    return individual_from_dict(parse_json_text(read_text_file(path), name), where=name)


def individual_to_json(ind: Individual) -> str:
    """Return the individual file text of *ind* (indented JSON, ending in a newline)."""
    return json.dumps(ind.to_dict(), indent=2) + "\n"


def save_individual(ind: Individual, path: str | Path) -> None:
    """Write *ind* to *path* atomically (temporary file, then rename)."""
    atomic.write_text(path, individual_to_json(ind))
