"""One robot in circuitc's simulator and in Enki, on the same starts, figures side by side.

:func:`transfer` runs the robot's compiled ``circuit.c`` (the code its firmware holds) in
circuitc's simulator, through the host build, and in Enki (:mod:`circuitc.transfer.enki`), trial
for trial from the same start pose in the same world layout, and returns the task's figures of
both: trials without a bump, path length, coverage of the exploration grid, how far the box moved.
Enki's own noise is seeded from each trial's robot seed, so a seed gives the same figures again.
"""

from __future__ import annotations

from dataclasses import dataclass
import math

import numpy as np

from circuitc.atomic import atomic_open
from circuitc.body import FixedBody
from circuitc.codegen.cemit import emit_core
from circuitc.codegen.host import HostCircuit
from circuitc.codegen.netlist import compile_for_firmware
from circuitc.errors import CircuitcError
from circuitc.evolve import seeds as seeding
from circuitc.evolve.evaluate import evaluate_controllers, robot_for
from circuitc.transfer import enki, scenario
from sim.geometry import rect_corners
from sim.noise import robot_key
from sim.world import load_world, start_pose

SIMULATORS = ("enki",)


@dataclass(frozen=True)
class SimFigures:
    """A simulator's per-trial figures: bump steps, path length (m), coverage, box moved (m), poses."""

    name: str
    bumps: np.ndarray
    distance: np.ndarray
    coverage: np.ndarray
    box_distance: np.ndarray
    poses: np.ndarray | None

    def summary(self) -> dict:
        """Return the task's figures over the trials, JSON-ready."""
        return {"simulator": self.name, "bump_free": int((self.bumps == 0).sum()),
                "mean_bumps": float(self.bumps.mean()), "mean_distance": float(self.distance.mean()),
                "mean_coverage": float(self.coverage.mean()),
                "coverage_at_least_80": int((self.coverage >= 0.8).sum()),
                "mean_box_distance": float(self.box_distance.mean()),
                "box_over_1m": int((self.box_distance > 1.0).sum())}


@dataclass(frozen=True)
class TransferReport:
    """Both simulators' figures for one robot; ``layouts`` and ``radii`` for the pictures."""

    source: str
    task: str
    trials: int
    steps: int
    seed: int
    circuitc: SimFigures
    enki: SimFigures
    layouts: list
    radii: tuple[float, float]
    enki_steps_per_s: float

    def as_dict(self) -> dict:
        """Return the report as JSON-ready data (summaries and per-trial figures)."""
        def trials(f: SimFigures):
            return [{"trial": j, "bumps": int(f.bumps[j]), "distance": float(f.distance[j]),
                     "coverage": float(f.coverage[j]), "box_distance": float(f.box_distance[j])}
                    for j in range(self.trials)]
        c, e = self.circuitc.summary(), self.enki.summary()
        ratio = e["mean_distance"] / c["mean_distance"] if c["mean_distance"] > 0 else None
        return {"source": self.source, "task": self.task, "trials": self.trials, "steps": self.steps,
                "seed": self.seed, "circuitc": c, "enki": e, "distance_ratio": ratio,
                "conversion": f"readings and motor table as the {enki.CONVERSION_TARGET} firmware converts them",
                "enki_robot_steps_per_s": self.enki_steps_per_s,
                "per_trial": {"circuitc": trials(self.circuitc), "enki": trials(self.enki)}}


def enki_robot_for(body, robot) -> scenario.EnkiRobot:
    """Return the Enki robot of a circuitc *body* (Enki's own Khepera, or the parametric body)."""
    if isinstance(body, FixedBody):
        return scenario.enki_khepera()
    return scenario.enki_parametric(robot)


def trial_starts(task, robot, trials: int, seed: int, world=None):
    """Return ``(trial seeds, layouts, starts)`` of *trials* trials: the very layouts and start poses
    circuitc's evaluation gives trial j under *seed*."""
    tseeds = seeding.trial_seeds(np.random.SeedSequence(int(seed)), trials)
    spec = load_world(task.world if world is None else world)
    layouts = [spec.layout(s) for s in tseeds]
    starts = [start_pose(lay, robot.radius, s) for lay, s in zip(layouts, tseeds)]
    return tseeds, layouts, starts


def enki_seed(trial_seed) -> int:
    """Return the seed of Enki's random generator for a trial: the low 32 bits of its noise key."""
    return int(robot_key(trial_seed)) & 0xFFFFFFFF


def transfer(tree, body, task, *, source: str = "robot", trials: int = 100, seed: int = 1, steps: int | None = None,
             poses: bool = True, stale: bool = False, world=None, compiled=None) -> TransferReport:
    """Run brain *tree* on *body* for *task* in circuitc's simulator and in Enki; return the
    :class:`TransferReport` (*source* names the robot in errors). *stale* keeps libenki's stale rays;
    *world* replaces the task's (e.g. ``task.test_world``); *compiled* is the tree's
    :class:`~circuitc.logic.compile.CompiledCircuit` where the caller has it already."""
    enki.require_enki()
    if body is None:
        raise CircuitcError(source, "positioned sensors need a body: give an individual file")
    steps = task.steps if steps is None else int(steps)
    compiled = compile_for_firmware(tree, compiled=compiled)
    ir, layout = compiled.ir, compiled.layout
    robot, cols = robot_for(body, layout)
    if any(robot.sensors[cols[i]].kind != "ir" for i in ir.sensors_read):
        raise CircuitcError(source, "the brain reads a light sensor; the Enki check models IR sensors only")
    host = HostCircuit.build(emit_core(ir), layout=layout)
    res = evaluate_controllers(task, [host], body, trials=trials, seed=seed, steps=steps, record_poses=poses,
                               world=world)
    ours = SimFigures("circuitc", res.bumps[0], res.distance[0], res.coverage[0], res.box_distance[0],
                      np.asarray(res.poses[0]) if poses and res.poses is not None else None)

    tseeds, layouts, starts = trial_starts(task, robot, trials, seed, world)
    erobot = enki_robot_for(body, robot)
    wiring = [enki.Wiring(i, cols[i]) for i in ir.sensors_read]
    prog = enki.build_program(ir, wiring, task.motor_table, top_speed_cm_s=100.0 * robot.max_speed)
    text = prog.run(scenario.trials_scenario(erobot, layouts, starts, [enki_seed(s) for s in tseeds], dt=task.dt,
                                             steps=steps, stale=stale, poses=poses))
    got = enki.parse_trials(text, trials, steps, poses)
    theirs = SimFigures("enki", got.bump_steps, got.distance, got.coverage, got.box_distance, got.poses)
    rate = got.robot_steps / got.seconds if got.seconds > 0 else float("inf")
    return TransferReport(source, task.name, trials, steps, int(seed), ours, theirs, layouts,
                          (robot.radius, erobot.radius / 100.0), rate)


def plot_transfer(report: TransferReport, path, trials=(0, 1, 2, 3)) -> None:
    """Draw the trajectories of *trials* in both simulators, one panel per trial (PNG or SVG)."""
    # late: matplotlib costs start-up time and only drawing needs it
    from matplotlib.figure import Figure
    from matplotlib.patches import Circle, Polygon

    trials = [t for t in trials if t < report.trials]
    fig = Figure(figsize=(4 * len(trials), 4.4))
    for k, t in enumerate(trials):
        ax = fig.add_subplot(1, len(trials), k + 1)
        lay = report.layouts[t]
        for x1, y1, x2, y2 in lay.walls:
            ax.plot([x1, x2], [y1, y2], color="black", lw=2)
        for cx, cy, r in lay.circles:
            ax.add_patch(Circle((cx, cy), r, facecolor="0.6", edgecolor="black"))
        for rect in lay.rects:
            ax.add_patch(Polygon(rect_corners(rect), closed=True, facecolor="0.6", edgecolor="black"))
        if lay.box is not None:
            ax.add_patch(Polygon(rect_corners(lay.box), closed=True, fill=False, edgecolor="tab:brown", ls="--"))
        for fig_sim, color, radius in ((report.circuitc, "tab:blue", report.radii[0]),
                                       (report.enki, "tab:red", report.radii[1])):
            if fig_sim.poses is None:
                raise ValueError("plot_transfer needs a report run with poses=True")
            p = fig_sim.poses[t]
            ax.plot(p[:, 0], p[:, 1], color=color, lw=0.8,
                    label=f"{fig_sim.name}: {int(fig_sim.bumps[t])} bumps, {fig_sim.distance[t]:.2f} m")
            x, y, th = p[-1]
            ax.add_patch(Circle((x, y), radius, fill=False, edgecolor=color))
            ax.plot([x, x + radius * math.cos(th)], [y, y + radius * math.sin(th)], color=color)
        x0, y0, x1, y1 = lay.bounds
        ax.set_xlim(x0, x1)
        ax.set_ylim(y0, y1)
        ax.set_aspect("equal")
        ax.set_title(f"trial {t}", fontsize=9)
        ax.legend(fontsize=6, loc="upper right")
    fig.suptitle(f"{report.task}: circuitc's simulator (blue) and Enki (red), seed {report.seed}", fontsize=10)
    fig.tight_layout()
    fmt = str(path).rsplit(".", 1)[-1].lower()
    with atomic_open(path, "wb", encoding=None) as fh:
        fig.savefig(fh, format=fmt, dpi=120)
