"""``circuitc bench sim``: the batched simulator against a plain per-robot loop of the same model.

The measurement itself lives in :mod:`sim.bench` (the simulator knows nothing of circuitc);
this module turns its rows into :class:`~circuitc.bench.BenchRow` and adds one row timed
against Enki (:func:`circuitc.bench.enki.enki_rate`): one Khepera in the obstacle arena stepped
by :class:`sim.single.SingleRobot`, one compiled call a step, against one Khepera in Enki.
Without ``g++`` or ``libenki-dev`` that row is left out and :func:`missing_rows` says why.
"""

from __future__ import annotations

from circuitc.bench import BenchRow
from circuitc.bench.enki import ENKI_NAME, enki_rate
from circuitc.transfer import enki
from sim import bench

#: the case of the row against Enki
ENKI_CASE = "obstacle arena, one robot, one call a step, against Enki"


def run(quick: bool = False) -> list[BenchRow]:
    """Run the simulator benchmark; return one row per case (robot-steps per second, or ns per
    robot-step for the rows against the ray-test bound and the scaling rows), the row against
    Enki after the single-robot row when Enki can be built here."""
    rows = [
        BenchRow(benchmark="sim", case=row["case"], value=row["value"], unit=row["unit"],
                 baseline=row["baseline"], baseline_name=row["baseline_name"],
                 higher_is_better=row.get("higher_is_better", True), note=row.get("note", ""))
        for row in bench.run(quick=quick)
    ]
    if enki.enki_available():
        at = next(i for i, r in enumerate(rows) if r.case == "obstacle arena, one robot, one call a step") + 1
        rows.insert(at, enki_row(quick))
    return rows


def enki_row(quick: bool = False) -> BenchRow:
    """Return the single-robot path's robot-steps/s against Enki's, one Khepera each in the
    obstacle arena, measured one after the other (*quick*: a few hundred steps). Needs Enki."""
    ours_steps, rounds = (200, 1) if quick else (5000, 5)
    trials, steps = (2, 50) if quick else (10, 400)
    ours = bench.single_rate("obstacle-avoidance", ours_steps, rounds)
    theirs = enki_rate(trials, steps, rounds=1 if quick else 3)
    return BenchRow("sim", ENKI_CASE, ours, bench.UNIT, theirs, ENKI_NAME,
                    note=(f"circuitc: SingleRobot.step_wheels, fixed wheel commands, {ours_steps} steps; "
                          f"Enki: the avoider's circuit.c, {trials} trials x {steps} steps"))


def missing_rows() -> dict[str, str]:
    """Return the rows this benchmark leaves out here: case -> why (one line naming the package)."""
    why = enki.enki_missing()
    return {ENKI_CASE: why} if why else {}
