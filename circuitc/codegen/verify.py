"""Software in the loop: the tree, the netlist and the compiled host C driving the same robot.

:func:`verify` runs three controllers on one task with the same seeds, trial for trial:

* ``tree`` -- the original tree through the reference interpreter
  (:class:`~circuitc.tree.interpret.BatchInterpreter`);
* ``netlist`` -- the simplified shared-gate netlist of :mod:`circuitc.logic`
  (``Netlist.evaluate_batch``);
* ``host C`` -- ``circuit.c`` emitted from that netlist, built with the host compiler and
  loaded with ctypes (:class:`~circuitc.codegen.host.HostCircuit`).

Each is one controller object of the task evaluation (``circuitc.evolve.evaluate``); trial j of
every controller gets the same robot seed, so the same start pose, obstacles and noise. Equal
controllers must then issue the same motor command at every step and leave the same
trajectory; :class:`VerifyReport` says whether they did, per controller against the tree.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from circuitc.codegen.cemit import emit_core
from circuitc.codegen.host import HostCircuit
from circuitc.codegen.netlist import compile_for_firmware
from circuitc.evolve.evaluate import evaluate_controllers
from circuitc.tree.interpret import BatchInterpreter


class NetlistController:
    """A logic netlist as a controller object (``layout``, ``n_delays``, ``step``)."""

    def __init__(self, netlist, layout):
        self.netlist = netlist
        self.layout = layout
        self.n_delays = int(netlist.n_state)

    def step(self, raw, state=None):
        """One step for n robots: ``(words[n], next_state[n, d])`` from ``evaluate_batch``."""
        words, nxt = self.netlist.evaluate_batch(np.asarray(raw), None if state is None else np.asarray(state, bool))
        return np.asarray(words, np.int64), np.asarray(nxt, bool)


@dataclass(frozen=True)
class ControllerRun:
    """One controller's trials: the commands it issued ``[T, trials]``, poses ``[trials, T+1, 3]``."""

    name: str
    indices: np.ndarray
    poses: np.ndarray
    penalty: np.ndarray
    bumps: np.ndarray


@dataclass(frozen=True)
class VerifyReport:
    """The three runs and how each compares with the tree's."""

    task: str
    trials: int
    steps: int
    seed: int
    runs: tuple[ControllerRun, ...]

    def same_commands(self, run: ControllerRun) -> bool:
        """True when *run* issued the tree's command at every step of every trial."""
        return bool(np.array_equal(run.indices, self.runs[0].indices))

    def same_trajectory(self, run: ControllerRun) -> bool:
        """True when *run*'s poses equal the tree's exactly, at every step of every trial."""
        return bool(np.array_equal(run.poses, self.runs[0].poses))

    def first_difference(self, run: ControllerRun) -> tuple[int, int] | None:
        """Return ``(trial, step)`` of the first command that differs from the tree's, or None."""
        diff = np.argwhere(run.indices != self.runs[0].indices)
        if len(diff) == 0:
            return None
        step, trial = min((int(t), int(s)) for s, t in diff)[::-1]
        return trial, step

    @property
    def identical(self) -> bool:
        """True when every controller matches the tree in commands and trajectory."""
        return all(self.same_commands(r) and self.same_trajectory(r) for r in self.runs[1:])

    def as_dict(self) -> dict:
        """Return the report for JSON output."""
        rows = []
        for r in self.runs:
            rows.append({"controller": r.name, "same_commands": self.same_commands(r),
                         "same_trajectory": self.same_trajectory(r), "mean_penalty": float(r.penalty.mean()),
                         "bumps": int(r.bumps.sum()), "first_difference": self.first_difference(r)})
        return {"task": self.task, "trials": self.trials, "steps": self.steps, "seed": self.seed,
                "identical": self.identical, "controllers": rows}


def verify(tree, task, body, *, trials: int, seed: int, steps: int | None = None, on_step=None,
           compiled=None) -> VerifyReport:
    """Run the tree, its netlist and its host C build on *task* with the same seeds; compare them.

    *on_step*: called after every simulated time step of the three runs (progress lines).
    *compiled* is the tree's :class:`~circuitc.logic.compile.CompiledCircuit` where the caller
    has it already (otherwise the tree is compiled here).
    """
    compiled = compile_for_firmware(tree, compiled=compiled)
    reference = BatchInterpreter(tree, compiled.layout)
    layout = reference.layout
    netlist = NetlistController(compiled.compiled.netlist, layout)
    host = HostCircuit.build(emit_core(compiled.ir), layout=layout)
    runs = []
    for name, ctrl in (("tree (interpreter)", reference), ("netlist", netlist), ("host C", host)):
        res = evaluate_controllers(task, [ctrl], body, trials=trials, seed=seed, steps=steps, rollout=True,
                                   on_step=on_step)
        roll = res.rollout
        assert res.poses is not None  # kept with the rollout
        runs.append(ControllerRun(name, np.asarray(roll.indices), np.asarray(res.poses[0]), res.penalty[0],
                                  res.bumps[0]))
    n_steps = runs[0].indices.shape[0]
    return VerifyReport(task.name, trials, n_steps, seed, tuple(runs))
