"""Roll a batch out for T control steps under a batched policy and collect the records.

``policy(raw)`` takes the readings ``raw`` [n, m] (int32, 0 ... 1023; normalized = raw / 1023)
and returns wheel commands [n, 2] (floats in [-1, 1]) or motor-table indices [n] (ints).
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Callable

import numpy as np

from sim.core import Batch

#: the per-step records :func:`run` returns, each an array [T, n]
RECORD_NAMES = ("max_ir", "max_virtual_ir", "front", "v", "w", "wheel_diff", "bump", "box_contact",
                "box_dist", "box_push", "coverage")


@dataclass
class Rollout:
    """What a rollout returns.

    ``records``: name -> array [T, n] (see :meth:`sim.core.Batch.step` for each meaning);
    ``poses`` [T+1, n, 3] (x, y, heading); ``boxes`` [T+1, n, 2] box centres; ``commands``
    [T, n, 2] normalized wheel commands issued; ``indices`` [T, n] motor-table indices (-1 when
    the policy gave wheel commands); ``sensors`` [T, n, m] raw readings the policy saw (or None);
    ``virtual`` [T, n, mv] raw virtual readings (or None); ``batch`` the Batch (its ``layouts``
    and ``robots`` are what :mod:`sim.plot` draws).
    """

    records: dict[str, np.ndarray]
    poses: np.ndarray
    boxes: np.ndarray
    commands: np.ndarray
    indices: np.ndarray
    sensors: np.ndarray | None
    virtual: np.ndarray | None
    batch: Batch

    def __getitem__(self, name: str) -> np.ndarray:
        """Return the record *name* [T, n]."""
        return self.records[name]

    @property
    def bumps(self) -> np.ndarray:
        """Return the number of bump steps per robot [n]."""
        return self.records["bump"].sum(axis=0)


def run(batch: Batch, policy: Callable[[np.ndarray], np.ndarray], steps: int, *, record_sensors: bool = True) -> Rollout:
    """Step *batch* *steps* times under *policy* and return the :class:`Rollout`.

    *record_sensors* keeps the readings seen at every step ([T, n, m] int32); turn it off to
    save memory in long, wide runs.
    """
    if not isinstance(steps, (int, np.integer)) or steps < 0:
        raise ValueError(f"steps must be a whole number >= 0, got {steps!r}")
    n, T = batch.n, int(steps)
    records = {name: np.zeros((T, n), dtype=bool if name in ("bump", "box_contact") else np.float64)
               for name in RECORD_NAMES}
    poses = np.zeros((T + 1, n, 3))
    boxes = np.zeros((T + 1, n, 2))
    commands = np.zeros((T, n, 2))
    indices = np.zeros((T, n), dtype=np.int64)
    sensors = np.zeros((T, n, batch.m), dtype=np.int32) if record_sensors else None
    virtual = np.zeros((T, n, batch.mv), dtype=np.int32) if record_sensors else None
    poses[0], boxes[0] = batch.poses(), batch.boxes()
    for t in range(T):
        raw = batch.observe()
        if record_sensors:
            assert sensors is not None and virtual is not None
            sensors[t] = raw
            virtual[t] = batch.virtual_readings()
        rec = batch.step(policy(raw))
        for name in RECORD_NAMES:
            records[name][t] = rec[name]
        commands[t] = rec["command"]
        indices[t] = rec["index"]
        poses[t + 1], boxes[t + 1] = batch.poses(), batch.boxes()
    return Rollout(records, poses, boxes, commands, indices, sensors, virtual, batch)
