"""``circuitc bench sim``: the batched simulator against a plain per-robot loop of the same model.

The measurement itself lives in :mod:`sim.bench` (the simulator knows nothing of circuitc);
this module only turns its rows into :class:`~circuitc.bench.BenchRow`.
"""

from __future__ import annotations

from circuitc.bench import BenchRow


def run(quick: bool = False) -> list[BenchRow]:
    """Run the simulator benchmark; return one row per case (robot-steps per second, or ns per
    robot-step for the rows against the ray-test bound and the scaling rows)."""
    from sim import bench

    return [
        BenchRow(benchmark="sim", case=row["case"], value=row["value"], unit=row["unit"],
                 baseline=row["baseline"], baseline_name=row["baseline_name"],
                 higher_is_better=row.get("higher_is_better", True), note=row.get("note", ""))
        for row in bench.run(quick=quick)
    ]
