"""The brain-body coupling test (the paper's Table 1, SPEC.md section 6).

The evolved brain runs on its own body and on a grid of other bodies -- combinations of body
size, wheel base and wheel radius levels, the motor time constant kept -- for N trials each,
from different start poses in changed environments (the task's test world, whose obstacles
are drawn anew for every trial). A trial succeeds when the robot never bumps. The paper found
the evolved body best (100 %).

Two layouts of bodies:

* ``paper`` (:func:`paper_bodies`, the default), the structure of the paper's Table 1: the evolved
  body, bodies with one parameter changed (body size, wheel base, wheel radius), bodies with two
  changed, and the five bodies the paper discusses by letter -- (a) a much wider wheel base with
  small wheels, (b) an enlarged body and wheel base, (c, d, e) a large body with large wheels on a
  medium, small and wide wheel base. Each row says what changed and its case letter.
* ``grid`` (:func:`body_grid`): every combination of body size, wheel base and wheel radius levels.
  Default levels: body size {evolved, 17.5, 25} cm; wheel base {the 8 cm floor, evolved, equal to
  the body size}; wheel radius {1, 2, 3 cm, evolved}. Levels that break a bound (a wheel base
  larger than the body) are left out.

:func:`case_trajectories` draws one trial of the evolved body and of each lettered case (the
paper's Fig. 10).
"""

from __future__ import annotations

import json
import math
from pathlib import Path
from typing import Any, Sequence

import numpy as np
from jinja2 import Environment, FileSystemLoader, StrictUndefined
from sim.plot import plot_trajectory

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


#: the grid's default levels (``"evolved"``: the evolved value; ``"body"``: the body size)
GRID_SIZES: tuple = ("evolved", 17.5, 25.0)
GRID_BASES: tuple = (BOUNDS["wheel_base"][0], "evolved", "body")
GRID_RADII: tuple = (1.0, 2.0, 3.0, "evolved")


def size_base_pairs(evolved: BodyPlan, sizes: Sequence | None = None,
                    bases: Sequence | None = None) -> list[tuple[float, float]]:
    """Return the grid's distinct (body size, wheel base) pairs, in level order, those that
    :func:`body_grid` leaves out (a wheel base above the body size) included."""
    out: list[tuple[float, float]] = []
    for s in sizes or GRID_SIZES:
        size = _resolve(s, evolved.body_size)
        for b in bases or GRID_BASES:
            pair = (size, _resolve(b, evolved.wheel_base, size))
            if pair not in out:
                out.append(pair)
    return out


def body_grid(evolved: BodyPlan, sizes: Sequence | None = None, bases: Sequence | None = None,
              radii: Sequence | None = None) -> list[BodyPlan]:
    """Return the bodies of the grid (evolved body included), sorted by size, base, radius.

    A level pair whose wheel base exceeds the body size is left out (see :func:`size_base_pairs`).
    """
    out: dict[tuple, BodyPlan] = {}
    for size, base in size_base_pairs(evolved, sizes, bases):
        if base > size:
            continue
        for r in radii or GRID_RADII:
            plan = BodyPlan(evolved.motor_time_constant, base, _resolve(r, evolved.wheel_radius), size)
            check_body_plan(plan, where="coupling grid")
            out[plan.genes()] = plan
    out[evolved.genes()] = evolved
    return sorted(out.values(), key=lambda p: (p.body_size, p.wheel_base, p.wheel_radius))


#: the body genes the coupling test varies (every body keeps the evolved motor time constant)
VARIED = ("body_size", "wheel_base", "wheel_radius")
#: what the paper says each lettered case is (section 5.2, Fig. 10)
CASES = {
    "a": "much wider wheel base, small wheels",
    "b": "enlarged body and wheel base",
    "c": "large body, medium wheel base, large wheels",
    "d": "large body, small wheel base, large wheels",
    "e": "large body, wide wheel base, large wheels",
}
#: a level closer than this to the evolved value (cm) is not a change
_SAME = 0.25


def paper_bodies(evolved: BodyPlan) -> list[tuple[BodyPlan, tuple[str, ...], str]]:
    """Return the bodies of the paper layout as (body, genes changed, case letter or ""), the
    evolved body first, then one gene changed, two changed, and the lettered cases.

    Levels: body size the midpoint between the evolved size and the 25 cm bound, and 25 cm;
    wheel base the 8 cm floor and the body size; wheel radius 1, 2 and 3 cm. A level within
    0.25 cm of the evolved value is left out; a body that repeats an earlier one keeps its first
    row and takes the later one's case letter.
    """
    lo_base = BOUNDS["wheel_base"][0]
    hi_size = BOUNDS["body_size"][1]
    lo_radius, hi_radius = BOUNDS["wheel_radius"]
    ev_size, ev_base, ev_radius = evolved.body_size, evolved.wheel_base, evolved.wheel_radius
    mid_size = round((ev_size + hi_size) / 2, 2)

    def body(size=None, base=None, radius=None) -> BodyPlan:
        return BodyPlan(evolved.motor_time_constant, ev_base if base is None else base,
                        ev_radius if radius is None else radius, ev_size if size is None else size)

    def differs(a: float, b: float) -> bool:
        return abs(a - b) > _SAME

    sizes = [x for x in (mid_size, hi_size) if differs(x, ev_size)]
    radii = [x for x in (lo_radius, 2.0, hi_radius) if differs(x, ev_radius)]
    wanted: list[tuple[BodyPlan, str]] = [(evolved, "")]
    # one gene changed
    wanted += [(body(size=x), "") for x in sizes]
    wanted += [(body(base=x), "") for x in (lo_base, ev_size) if differs(x, ev_base)]
    wanted += [(body(radius=x), "") for x in radii]
    # two genes changed
    wanted += [(body(size=x, base=x), "b" if x == mid_size else "") for x in sizes]
    wanted += [(body(size=x, radius=r), "d" if (x, r) == (hi_size, hi_radius) else "")
               for x in sizes for r in (lo_radius, hi_radius) if differs(r, ev_radius)]
    wanted += [(body(base=b, radius=r), "") for b in (lo_base, ev_size) if differs(b, ev_base)
               for r in (lo_radius, hi_radius) if differs(r, ev_radius)]
    # the lettered cases (section 5.2)
    wanted += [
        (body(size=hi_size, base=hi_size, radius=lo_radius), "a"),
        (body(size=mid_size, base=mid_size), "b"),
        (body(size=hi_size, base=round((ev_base + hi_size) / 2, 2), radius=hi_radius), "c"),
        (body(size=hi_size, radius=hi_radius), "d"),
        (body(size=hi_size, base=hi_size, radius=hi_radius), "e"),
    ]
    return _distinct_rows(wanted, evolved)


def _distinct_rows(wanted: list[tuple[BodyPlan, str]], evolved: BodyPlan) -> list[tuple[BodyPlan, tuple[str, ...], str]]:
    """One row per distinct body of *wanted* (checked), its first place kept and the first case
    letter any of its repeats carries; sorted (stably) by the number of genes changed."""
    rows: dict[tuple, list] = {}
    for plan, case in wanted:
        check_body_plan(plan, where="coupling bodies")
        row = rows.setdefault(plan.genes(), [plan, _changed(plan, evolved), ""])
        if case and not row[2]:
            row[2] = case
    # stable: within a number of genes changed, the order above
    return sorted(((plan, changed, case) for plan, changed, case in rows.values()), key=lambda r: len(r[1]))


def _changed(plan: BodyPlan, evolved: BodyPlan) -> tuple[str, ...]:
    return tuple(g for g in VARIED if getattr(plan, g) != getattr(evolved, g))


def coupling_table(task: Task, ind: Individual, trials: int = 100, seed: int = 0, sizes=None, bases=None,
                   radii=None, steps: int | None = None, layout: str = "paper") -> dict:
    """Run the coupling test; return the table as a JSON-ready dict (see :func:`table_markdown`).

    *layout* ``"paper"`` runs the bodies of :func:`paper_bodies`; ``"grid"`` the grid of
    :func:`body_grid` with the levels *sizes*, *bases*, *radii*. Every body meets the same
    trials (the TEST stream of *seed*).
    """
    if not isinstance(ind.body, BodyPlan):
        raise CircuitcError("coupling", "the individual has the fixed Khepera body; the coupling test needs an "
                                        "evolved body plan")
    if layout == "paper":
        bodies = paper_bodies(ind.body)
    elif layout == "grid":
        bodies = [(b, _changed(b, ind.body), "") for b in body_grid(ind.body, sizes, bases, radii)]
    else:
        raise ValueError(f"unknown coupling layout {layout!r}")
    grid = [b for b, _, _ in bodies]
    res = evaluate_controllers(task, [ind.brain] * len(grid), grid, trials=trials, seed=seeds.sequence(seed, TEST),
                               world=task.test_world, steps=steps)
    rows: list[dict[str, Any]] = []
    for i, (body, changed, case) in enumerate(bodies):
        rows.append({
            "motor_time_constant": body.motor_time_constant, "body_size": body.body_size,
            "wheel_base": body.wheel_base, "wheel_radius": body.wheel_radius,
            "successes": int(res.successes[i]), "trials": trials,
            "mean_bumps": float(res.bumps[i].mean()), "mean_distance": float(res.distance[i].mean()),
            "mean_penalty": float(res.penalty[i].mean()), "evolved": body == ind.body,
            "changed": list(changed), "case": case,
            "failed_trials": [int(j) for j in np.flatnonzero(res.bumps[i] > 0)],
        })
    evolved = next(r for r in rows if r["evolved"])
    for r in rows:
        r["vs_evolved"] = paired_difference(evolved["failed_trials"], r["failed_trials"], trials)
    others = [r for r in rows if not r["evolved"]]
    best_other = max(others, key=lambda r: r["successes"]) if others else None
    world = task.test_world if isinstance(task.test_world, str) else "inline"
    return {
        "task": task.name, "brain": to_text(ind.brain), "trials": trials, "seed": seed, "world": world,
        "steps": steps or task.steps, "dt": task.dt, "layout": layout, "rows": rows,
        "evolved_successes": evolved["successes"],
        "best_other": best_other,
        "evolved_is_best": best_other is None or evolved["successes"] >= best_other["successes"],
        "evolved_rank": 1 + sum(r["successes"] > evolved["successes"] for r in others),
    }


def mcnemar_exact(b: int, c: int) -> float:
    """Return the two-sided p-value of McNemar's exact test for *b* trials in which only the
    first of two paired bodies succeeded and *c* in which only the second did: the chance of a
    split at least this uneven when either is equally likely to be the one (1.0 for b == c == 0)."""
    n = b + c
    if n == 0:
        return 1.0
    tail = sum(math.comb(n, k) for k in range(min(b, c) + 1)) / 2.0 ** n
    return min(1.0, 2.0 * tail)


def paired_difference(evolved_failed: Sequence[int], failed: Sequence[int], trials: int) -> dict[str, Any]:
    """Compare a body with the evolved one over the same *trials* (their failed trial numbers):
    return ``evolved_only`` (trials only the evolved body got through safely), ``this_only``
    (the reverse) and ``p``, :func:`mcnemar_exact` of the two."""
    ev, this = set(evolved_failed), set(failed)
    if any(not 0 <= j < trials for j in ev | this):
        raise ValueError(f"a failed trial number outside 0 ... {trials - 1}")
    evolved_only, this_only = len(this - ev), len(ev - this)
    return {"evolved_only": evolved_only, "this_only": this_only, "p": mcnemar_exact(evolved_only, this_only)}


def _num(x: float) -> str:
    return f"{x:g}"


_GENE_WORDS = {"body_size": "body size", "wheel_base": "wheel base", "wheel_radius": "wheel radius"}


def _verdict(table: dict) -> str:
    rows = table["rows"]
    ev = next(r for r in rows if r["evolved"])
    other = table["best_other"]
    if other is None:
        return f"The evolved body scores {ev['successes']}/{table['trials']}."
    return f"{_ranking(table, ev, other)} {_chance(other)}"


def _chance(other: dict) -> str:
    """How far the evolved body's lead or lag on the best other body exceeds chance."""
    d = other["vs_evolved"]
    n = d["evolved_only"] + d["this_only"]
    if n == 0:
        return "The two bodies succeed and fail on the same trials."
    within = "within chance" if d["p"] >= 0.05 else "beyond chance (p < 0.05)"
    return (f"Over the same trials they differ in {n}: {d['evolved_only']} only the evolved body got through "
            f"safely, {d['this_only']} only the other; McNemar's exact test gives p = {d['p']:.2g}, "
            f"{within}.")


def _ranking(table: dict, ev: dict, other: dict) -> str:
    """Where the evolved body ranks, against the best other body."""
    if ev["successes"] == other["successes"]:
        return (f"The evolved body ties for the highest score: {ev['successes']}/{table['trials']} "
                f"(as does size {_num(other['body_size'])} cm, base {_num(other['wheel_base'])} cm, "
                f"radius {_num(other['wheel_radius'])} cm).")
    if table["evolved_is_best"]:
        return (f"The evolved body scores highest: {ev['successes']}/{table['trials']} "
                f"(best other body: {other['successes']}, size {_num(other['body_size'])} cm, base "
                f"{_num(other['wheel_base'])} cm, radius {_num(other['wheel_radius'])} cm).")
    return (f"The evolved body scores {ev['successes']}/{table['trials']}, rank {table['evolved_rank']}; "
            f"the best body is size {_num(other['body_size'])} cm, base {_num(other['wheel_base'])} cm, "
            f"radius {_num(other['wheel_radius'])} cm with {other['successes']}.")


def table_markdown(table: dict) -> str:
    """Return the coupling table as Markdown: for the paper layout one row per body (what
    changed, its case letter); for the grid, rows of body size and wheel base, columns of radius."""
    rows = table["rows"]
    ev = next(r for r in rows if r["evolved"])
    env = Environment(loader=FileSystemLoader(str(templates_dir())), undefined=StrictUndefined,
                      keep_trailing_newline=True, trim_blocks=False)
    common = dict(task=table["task"], trials=table["trials"], world=table["world"], seed=table["seed"],
                  steps=table["steps"], dt=_num(table["dt"]), brain=table["brain"],
                  time_constant=_num(ev["motor_time_constant"]), verdict=_verdict(table))
    if table["layout"] == "paper":
        table_rows = []
        for r in rows:
            name = "evolved *" if r["evolved"] else (f"({r['case']}) {CASES[r['case']]}" if r["case"] else "")
            changed = " + ".join(_GENE_WORDS[g] for g in r["changed"]) or "-"
            table_rows.append({"name": name, "changed": changed, "size": _num(r["body_size"]),
                               "base": _num(r["wheel_base"]), "radius": _num(r["wheel_radius"]),
                               "successes": f"**{r['successes']}**" if r["evolved"] else str(r["successes"]),
                               "bumps": f"{r['mean_bumps']:.2f}", "distance": f"{r['mean_distance']:.2f}"})
        return env.get_template("reports/coupling-paper.md.j2").render(table_rows=table_rows, **common)
    radii = sorted({r["wheel_radius"] for r in rows})
    keys = sorted({(r["body_size"], r["wheel_base"]) for r in rows})
    cell = {(r["body_size"], r["wheel_base"], r["wheel_radius"]): r for r in rows}
    grid_rows = []
    for size, base in keys:
        cells = []
        for rad in radii:
            r = cell.get((size, base, rad))
            cells.append("" if r is None else f"{r['successes']}{'*' if r['evolved'] else ''}")
        grid_rows.append({"size": _num(size), "base": _num(base), "cells": cells})
    return env.get_template("reports/coupling.md.j2").render(radii=[_num(r) for r in radii], table_rows=grid_rows,
                                                             **common)


def case_trajectories(task: Task, ind: Individual, table: dict, folder: str | Path) -> list[Path]:
    """Draw trials of the evolved body and of each lettered case of *table* (the paper's Fig. 10)
    into *folder*; return the paths written.

    For each such body: ``trajectory-LABEL-safe.png``, its first bump-free trial, and
    ``trajectory-LABEL-bump.png``, its first trial with a bump (each where one exists); LABEL is
    ``evolved`` or the case letter.
    """
    folder = Path(folder)
    paths = []
    for r in table["rows"]:
        if not (r["evolved"] or r["case"]):
            continue
        failed = set(r["failed_trials"])
        safe = next((j for j in range(r["trials"]) if j not in failed), None)
        bumped = min(failed) if failed else None
        body = BodyPlan(r["motor_time_constant"], r["wheel_base"], r["wheel_radius"], r["body_size"])
        last = max(j for j in (safe, bumped) if j is not None)
        res = evaluate_controllers(task, [ind.brain], [body], trials=last + 1, seed=seeds.sequence(table["seed"], TEST),
                                   world=task.test_world, steps=table["steps"], rollout=True)
        label = "evolved" if r["evolved"] else r["case"]
        name = "evolved body" if r["evolved"] else f"case ({r['case']}): {CASES[r['case']]}"
        for kind, trial in (("safe", safe), ("bump", bumped)):
            if trial is None:
                continue
            title = (f"{name}\nsize {_num(r['body_size'])}, base {_num(r['wheel_base'])}, radius "
                     f"{_num(r['wheel_radius'])} cm\n{r['successes']} of {r['trials']} trials bump-free; "
                     f"trial {trial}: {int(res.bumps[0, trial])} bumps, {res.distance[0, trial]:.2f} m")
            paths.append(plot_trajectory(res.rollout, folder / f"trajectory-{label}-{kind}.png", robot=trial,
                                         title=title))
    return paths


def write_outputs(table: dict, folder: str | Path) -> tuple[Path, Path]:
    """Write ``coupling.md`` and ``coupling.json`` into *folder* atomically."""
    folder = Path(folder)
    md, js = folder / "coupling.md", folder / "coupling.json"
    atomic.write_text(md, table_markdown(table))
    atomic.write_text(js, json.dumps(table, indent=2) + "\n")
    return md, js

