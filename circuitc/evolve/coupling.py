"""The brain-body coupling test (the paper's Table 1, SPEC.md section 6).

The evolved brain runs on its own body and on a grid of other bodies -- combinations of body
size, wheel base and wheel radius levels, the motor time constant kept -- for N trials each,
from different start poses in changed environments (the task's test world, whose obstacles
are drawn anew for every trial). A trial succeeds when the robot never bumps. The paper found
the evolved body best (100 %).

Default levels: body size {evolved, 17.5, 25} cm; wheel base {the 8 cm floor, evolved, equal to the body
size}; wheel radius {1, 2, 3 cm, evolved}. Levels that break a bound (a wheel base larger
than the body) are left out.
"""

from __future__ import annotations

import json
from pathlib import Path
from typing import Sequence

from jinja2 import Environment, FileSystemLoader, StrictUndefined

from circuitc import atomic
from circuitc.body import BOUNDS, BodyPlan, check_body_plan
from circuitc.errors import CircuitcError
from circuitc.evolve import seeds
from circuitc.evolve.evaluate import evaluate_controllers
from circuitc.individual import Individual
from circuitc.resources import templates_dir
from circuitc.tasks.config import Task
from circuitc.tree.printer import to_text

#: spawn-key purpose of the coupling test's trials
TEST = 4


def _resolve(level, evolved: float, size: float | None = None) -> float:
    if level == "evolved":
        return evolved
    if level == "body":
        if size is None:
            raise ValueError("the level 'body' needs the body size")
        return size
    return float(level)


def body_grid(evolved: BodyPlan, sizes: Sequence | None = None, bases: Sequence | None = None,
              radii: Sequence | None = None) -> list[BodyPlan]:
    """Return the bodies of the grid (evolved body included), sorted by size, base, radius."""
    sizes = sizes or ["evolved", 17.5, 25.0]
    bases = bases or [BOUNDS["wheel_base"][0], "evolved", "body"]
    radii = radii or [1.0, 2.0, 3.0, "evolved"]
    out: dict[tuple, BodyPlan] = {}
    for s in sizes:
        size = _resolve(s, evolved.body_size)
        for b in bases:
            base = _resolve(b, evolved.wheel_base, size)
            if base > size:
                continue
            for r in radii:
                radius = _resolve(r, evolved.wheel_radius)
                plan = BodyPlan(evolved.motor_time_constant, base, radius, size)
                check_body_plan(plan, where="coupling grid")
                out[plan.genes()] = plan
    out[evolved.genes()] = evolved
    return sorted(out.values(), key=lambda p: (p.body_size, p.wheel_base, p.wheel_radius))


def coupling_table(task: Task, ind: Individual, trials: int = 100, seed: int = 0, sizes=None, bases=None,
                   radii=None, steps: int | None = None) -> dict:
    """Run the coupling test; return the table as a JSON-ready dict (see :func:`table_markdown`)."""
    if not isinstance(ind.body, BodyPlan):
        raise CircuitcError("coupling", "the individual has the fixed Khepera body; the coupling test needs an "
                                        "evolved body plan")
    grid = body_grid(ind.body, sizes, bases, radii)
    base_seed = seeds.sequence(seed, TEST)
    res = evaluate_controllers(task, [ind.brain] * len(grid), grid, trials=trials, seed=base_seed,
                               world=task.test_world, steps=steps)
    rows = []
    for i, body in enumerate(grid):
        rows.append({
            "motor_time_constant": body.motor_time_constant, "body_size": body.body_size,
            "wheel_base": body.wheel_base, "wheel_radius": body.wheel_radius,
            "successes": int(res.successes[i]), "trials": trials,
            "mean_bumps": float(res.bumps[i].mean()), "mean_distance": float(res.distance[i].mean()),
            "mean_penalty": float(res.penalty[i].mean()), "evolved": body == ind.body,
        })
    evolved = next(r for r in rows if r["evolved"])
    others = [r for r in rows if not r["evolved"]]
    best_other = max(others, key=lambda r: r["successes"]) if others else None
    world = task.test_world if isinstance(task.test_world, str) else "inline"
    return {
        "task": task.name, "brain": to_text(ind.brain), "trials": trials, "seed": seed, "world": world,
        "steps": steps or task.steps, "dt": task.dt, "rows": rows,
        "evolved_successes": evolved["successes"],
        "best_other": best_other,
        "evolved_is_best": best_other is None or evolved["successes"] >= best_other["successes"],
        "evolved_rank": 1 + sum(r["successes"] > evolved["successes"] for r in others),
    }


def _num(x: float) -> str:
    return f"{x:g}"


def table_markdown(table: dict) -> str:
    """Return the coupling table as Markdown (rows: body size and wheel base; columns: radius)."""
    rows = table["rows"]
    radii = sorted({r["wheel_radius"] for r in rows})
    keys = sorted({(r["body_size"], r["wheel_base"]) for r in rows})
    cell = {(r["body_size"], r["wheel_base"], r["wheel_radius"]): r for r in rows}
    table_rows = []
    for size, base in keys:
        cells = []
        for rad in radii:
            r = cell.get((size, base, rad))
            cells.append("" if r is None else f"{r['successes']}{'*' if r['evolved'] else ''}")
        table_rows.append({"size": _num(size), "base": _num(base), "cells": cells})
    ev = next(r for r in rows if r["evolved"])
    other = table["best_other"]
    if other is None:
        verdict = f"The evolved body scores {ev['successes']}/{table['trials']}."
    elif ev["successes"] == other["successes"]:
        verdict = (f"The evolved body ties for the highest score: {ev['successes']}/{table['trials']} "
                   f"(as does size {_num(other['body_size'])} cm, base {_num(other['wheel_base'])} cm, "
                   f"radius {_num(other['wheel_radius'])} cm).")
    elif table["evolved_is_best"]:
        verdict = (f"The evolved body scores highest: {ev['successes']}/{table['trials']} "
                   f"(best other body: {other['successes']}, size {_num(other['body_size'])} cm, base "
                   f"{_num(other['wheel_base'])} cm, radius {_num(other['wheel_radius'])} cm).")
    else:
        verdict = (f"The evolved body scores {ev['successes']}/{table['trials']}, rank {table['evolved_rank']}; "
                   f"the best body is size {_num(other['body_size'])} cm, base {_num(other['wheel_base'])} cm, "
                   f"radius {_num(other['wheel_radius'])} cm with {other['successes']}.")
    env = Environment(loader=FileSystemLoader(str(templates_dir())), undefined=StrictUndefined,
                      keep_trailing_newline=True, trim_blocks=False)
    return env.get_template("reports/coupling.md.j2").render(
        task=table["task"], trials=table["trials"], world=table["world"], seed=table["seed"], steps=table["steps"],
        dt=_num(table["dt"]), brain=table["brain"], time_constant=_num(ev["motor_time_constant"]),
        radii=[_num(r) for r in radii], table_rows=table_rows, verdict=verdict)


def write_outputs(table: dict, folder: str | Path) -> tuple[Path, Path]:
    """Write ``coupling.md`` and ``coupling.json`` into *folder* atomically."""
    folder = Path(folder)
    md, js = folder / "coupling.md", folder / "coupling.json"
    atomic.write_text(md, table_markdown(table))
    atomic.write_text(js, json.dumps(table, indent=2) + "\n")
    return md, js

