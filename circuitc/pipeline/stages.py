"""The stages of ``circuitc run``, each a function of the run context.

A stage reads what earlier stages left in the run folder, writes its own files into its own
sub-folder and returns a JSON-ready summary. :mod:`circuitc.pipeline.run` records each summary
as ``<stage>/stage.json`` once the stage has finished, so a resumed run skips finished stages
and reads their summaries back.

The run reads the evolved robot once and compiles its brain once (:meth:`RunContext.best`,
:meth:`RunContext.compiled`): the circuit, verify, transfer, firmware and build stages all take
that one :class:`~circuitc.logic.compile.CompiledCircuit`, so what they check, emit and build is
the same circuit. A resumed run does the same for the stages it runs again.
"""

from __future__ import annotations

import json
import shutil
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any, Callable

from circuitc import atomic
from circuitc.body import BodyPlan
from circuitc.codegen.firmware import build_firmware, write_firmware
from circuitc.codegen.host import host_compiler
from circuitc.codegen.motors import check_table
from circuitc.codegen.netlist import compile_for_firmware
from circuitc.codegen.request import control_period_ms
from circuitc.codegen.targets import TARGETS
from circuitc.codegen.toolchains import check_target
from circuitc.codegen.verify import verify
from circuitc.errors import CircuitcError
from circuitc.evolve.evaluate import evaluate_controllers
from circuitc.evolve.executors import make_executor
from circuitc.evolve.run import evolve
from circuitc.individual import Individual, load_individual
from circuitc.lego.catalog import load_catalog
from circuitc.lego.resim import run_resim
from circuitc.lego.sensors import sensors_to_mount
from circuitc.lego.sheet import make_sheet, plan_build, wheel_base_record, write_sheet
from circuitc.logic import compile_tree
from circuitc.logic.export import aiger, blif, dot, verilog
from circuitc.pipeline.report import render_report
from circuitc.transfer.compare import plot_transfer, transfer
from circuitc.transfer.enki import ENKI_PACKAGE, enki_available
from circuitc.tree.printer import to_text
from sim.plot import plot_trajectory
from sim.replay import replay_fragment, replay_from_rollout, write_replay


@dataclass
class RunContext:
    """What every stage may read: the options, the run folder and earlier stages' summaries."""

    evolution_task: Any          # the Task to evolve on, command-line overrides applied
    out: Path
    seed: int = 0
    workers: int | None = None
    scheduler: str | None = None
    worker_timeout: float = 60.0  # s without a live Dask worker before the evolve stage stops
    kit: str = "nxt"
    verify_trials: int = 10
    resume: bool = False
    progress: bool = False
    log: Callable[[str], None] = print
    #: a valid run that is probably not what was meant, or will do less than asked (one line on stderr)
    warn: Callable[[str], None] = lambda line: None
    #: called with the evolution's state after each generation (progress lines), or None
    on_generation: Callable[[Any], None] | None = None
    summaries: dict[str, dict] = field(default_factory=dict)
    # the robot the evolve stage left, its compiled brain and its task, each made once a run
    _best: Individual | None = field(default=None, init=False, repr=False, compare=False)
    _compiled: Any = field(default=None, init=False, repr=False, compare=False)
    _task: Any = field(default=None, init=False, repr=False, compare=False)

    def options(self) -> dict:
        """Return what decides the run's outputs, JSON-ready: the evolution task's config (its
        command-line overrides applied), the seed, the kit and the verify trials. Workers and
        schedulers are left out: they change no result."""
        opts = {"task": dict(self.evolution_task.config), "seed": self.seed, "kit": self.kit,
                "verify_trials": self.verify_trials}
        return json.loads(json.dumps(opts, default=str))

    def stage_dir(self, stage: str) -> Path:
        """Return (creating it) the folder of *stage* inside the run folder."""
        path = self.out / stage
        path.mkdir(parents=True, exist_ok=True)
        return path

    def best(self) -> Individual:
        """Return the evolved individual the evolve stage left (read from ``evolve/best.json`` once)."""
        if self._best is None:
            self._best = load_individual(self.out / "evolve" / "best.json")
        return self._best

    def compiled(self):
        """Return the :class:`~circuitc.logic.compile.CompiledCircuit` of the best brain (compiled once).

        Every stage that needs the simplified circuit (circuit, verify, transfer, firmware,
        build) takes this one, so a run compiles its brain once.
        """
        if self._compiled is None:
            self._compiled = compile_tree(self.best().brain)
        return self._compiled

    def task(self):
        """Return the task with the motor table the best individual was evolved with."""
        if self._task is None:
            best = self.out / "evolve" / "best.json"
            self._task = self.evolution_task.for_individual(self.best().extra, where=str(best))
        return self._task

    def forget_robot(self) -> None:
        """Drop the loaded robot, its circuit and task (the evolve stage has just written a new one)."""
        self._best = self._compiled = self._task = None


def _relative(ctx: RunContext, path: Path) -> str:
    return path.relative_to(ctx.out).as_posix()


def stage_evolve(ctx: RunContext) -> dict[str, Any]:
    """Evolve a robot for the task; leave ``evolve/best.json``, ``log.csv`` and ``fitness.png``."""
    task = ctx.evolution_task
    folder = ctx.stage_dir("evolve")
    executor = make_executor(ctx.workers, ctx.scheduler, ctx.worker_timeout)
    try:
        resume = ctx.resume and (folder / "checkpoint.json").exists()
        result = evolve(task, seed=ctx.seed, out=folder, executor=executor, resume=resume, progress=ctx.progress,
                        on_generation=ctx.on_generation)
    finally:
        executor.close()
    ctx.forget_robot()
    best = result.best
    ev = task.evolution
    return {
        "task": task.name,
        "islands": ev.islands, "population": ev.population, "generations": ev.generations,
        "trials": task.trials, "steps": task.steps, "seed": ctx.seed,
        "seconds": result.seconds, "evaluations": result.evaluations,
        "best_fitness": best.fitness, "brain": best.to_dict()["brain"], "body": best.body.as_dict(),
        "log": "evolve/log.csv", "best": "evolve/best.json", "curve": "evolve/fitness.png",
    }


def stage_simplify(ctx: RunContext) -> dict[str, Any]:
    """Compile the best brain: simplify, prove, and export BLIF, AIGER, Verilog and pictures."""
    best = ctx.best()
    folder = ctx.stage_dir("circuit")
    compiled = ctx.compiled()
    if not compiled.proof.equivalent:
        cex = compiled.proof.counterexample
        raise CircuitcError("run: simplify", f"the simplified circuit differs from the tree at raw readings {cex.raw}")
    net = compiled.netlist
    atomic.write_text(folder / "circuit.blif", blif.netlist_blif(net))
    atomic.write_text(folder / "circuit.aag", aiger.netlist_aiger(net))
    atomic.write_text(folder / "circuit.v", verilog.netlist_verilog(net, header=f"circuitc: {to_text(best.brain)}"[:2000]))
    atomic.write_text(folder / "tree.dot", dot.tree_dot(compiled.tree, title="evolved tree"))
    atomic.write_text(folder / "netlist.dot", dot.netlist_dot(net, title="simplified circuit"))
    pictures: dict[str, str | None] = {"tree": None, "netlist": None}
    picture_note = ""
    if shutil.which("dot"):
        for name in ("tree", "netlist"):
            svg = dot.render((folder / f"{name}.dot").read_text(), "svg", where="run: simplify")
            atomic.write_bytes(folder / f"{name}.svg", svg)
            pictures[name] = f"circuit/{name}.svg"
    else:
        picture_note = "Graphviz (dot) is not installed: the pictures were not drawn; the .dot files are there."
    summary = compiled.as_dict()
    summary.update({
        "expressions": compiled.outputs,
        "latex": compiled.latex_outputs(),
        "sensors_read": [s.name for s in compiled.sensors_read],
        "sensors_dropped": [s.name for s in compiled.sensors_dropped],
        "equivalent": compiled.proof.equivalent,
        "proof_method": compiled.proof.method,
        "proof_seconds": compiled.proof.seconds,
        "before": compiled.metrics_before,
        "after": compiled.metrics_after,
        "files": {"blif": "circuit/circuit.blif", "aiger": "circuit/circuit.aag", "verilog": "circuit/circuit.v"},
        "pictures": pictures,
        "picture_note": picture_note,
    })
    return summary


def stage_trajectory(ctx: RunContext) -> dict[str, Any]:
    """Run the best robot on a few test trials and draw its first trajectory."""
    best = ctx.best()
    task = ctx.task()
    folder = ctx.stage_dir("trajectory")
    trials = max(1, ctx.verify_trials)
    res = evaluate_controllers(task, [best.brain], [best.body], trials=trials, seed=ctx.seed + 1,
                               world=task.test_world, rollout=True)
    title = f"{task.name}\ntest trial 0: penalty {res.penalty[0, 0]:.4g}, bumps {int(res.bumps[0, 0])}"
    plot_trajectory(res.rollout, folder / "trajectory.png", robot=0, title=title)
    replay = replay_from_rollout(res.rollout, 0, title=title.replace("\n", ", "))
    write_replay(replay, folder / "replay.html")
    atomic.write_text(folder / "replay.part.html", replay_fragment(replay, element_id="replay") + "\n")
    return {
        "picture": "trajectory/trajectory.png", "replay": "trajectory/replay.html",
        "replay_part": "trajectory/replay.part.html", "trials": trials, "seed": ctx.seed + 1,
        "mean_penalty": float(res.penalty[0].mean()), "successes": int(res.successes[0]),
        "mean_distance": float(res.distance[0].mean()), "mean_coverage": float(res.coverage[0].mean()),
    }


def _clean(value: float, scale: float = 1.0) -> float:
    """Return *value*, or 0.0 where it is floating-point noise (below 1e-9 of *scale*, at least 1)."""
    return 0.0 if abs(value) < 1e-9 * max(1.0, abs(scale)) else float(value)


def stage_build(ctx: RunContext) -> dict[str, Any]:
    """Make the LEGO build sheet of the best robot (skipped for the fixed Khepera body)."""
    best = ctx.best()
    if not isinstance(best.body, BodyPlan):
        return {"built": False, "reason": f"the {best.body.name} body is fixed: there is no body to build"}
    # a brain reading more sensors than the brick has ports is built with the kit's multiplexer
    # (plan_build still refuses a kit that has none)
    ports = load_catalog().kit(ctx.kit).brick.input_ports
    multiplexer = len(sensors_to_mount(best.brain, ctx.compiled())) > ports
    plan = plan_build(best, ctx.kit, multiplexer=multiplexer, compiled=ctx.compiled())
    resim = run_resim(best, plan.built, task=ctx.evolution_task, trials=max(1, ctx.verify_trials), seed=ctx.seed,
                      where="evolve/best.json")
    sheet = make_sheet(best, ctx.kit, source="evolve/best.json", multiplexer=multiplexer, resim=resim, plan=plan)
    folder = ctx.out / "build"
    write_sheet(sheet, folder)
    return {
        "built": True, "kit": plan.kit.name, "multiplexers": plan.multiplexers,
        "wheel": plan.wheel.lego_size or plan.wheel.id, **wheel_base_record(plan),
        "sensors": len(plan.sensors),
        "deviations": [{"parameter": d.name, "unit": d.unit, "evolved": _clean(d.evolved), "built": _clean(d.built),
                        "difference": _clean(d.difference, max(abs(d.evolved), abs(d.built))),
                        "relative": None if d.relative is None else _clean(d.relative), "flagged": d.flagged}
                       for d in plan.deviations],
        "warnings": list(plan.warnings),
        "resim": {"trials": resim.trials, "evolved_successes": resim.evolved_successes,
                  "built_successes": resim.built_successes, "evolved_penalty": resim.evolved_penalty,
                  "built_penalty": resim.built_penalty, "worse": resim.worse},
        "sheet": "build/sheet.html", "drawing": "build/top-view.svg", "bom": "build/bom.csv",
    }


def load_summary(path: Path) -> dict | None:
    """Return the summary a finished stage recorded at *path*, or None when there is none."""
    try:
        return json.loads(path.read_text())
    except (OSError, ValueError):
        return None


def stage_verify(ctx: RunContext) -> dict[str, Any]:
    """Drive the tree, the simplified netlist and the compiled host C in the same trials.

    Fails the run when the three do not issue identical motor commands and leave identical
    trajectories: firmware from a circuit that drives differently must not be exported.
    """
    best = ctx.best()
    try:
        host_compiler()
    except CircuitcError as err:
        raise CircuitcError("run: verify", f"{err.what} (a C compiler is needed to check the compiled circuit)") from None
    report = verify(best.brain, ctx.task(), best.body, trials=max(1, ctx.verify_trials), seed=ctx.seed,
                    compiled=ctx.compiled())
    summary = report.as_dict()
    atomic.write_text(ctx.stage_dir("verify") / "verify.json", json.dumps(summary, indent=2) + "\n")
    if not report.identical:
        bad = [r["controller"] for r in summary["controllers"] if not (r["same_commands"] and r["same_trajectory"])]
        raise CircuitcError("run: verify", f"{', '.join(bad)} drove differently from the tree (see {ctx.out}/verify/verify.json)")
    summary["line"] = (f"tree, netlist and host C identical over {report.trials} trials x {report.steps} steps")
    return summary


def stage_transfer(ctx: RunContext) -> dict[str, Any]:
    """Run the compiled circuit in Enki beside circuitc's simulator, on the same test starts.

    Skipped, not failed, where g++ or libenki-dev is missing (the run says so): it is a check of
    the robot, not a step that firmware depends on.
    """
    if not enki_available():
        return {"skipped": f"{ENKI_PACKAGE} or g++ is not installed",
                "line": f"skipped: {ENKI_PACKAGE} or g++ is not installed"}
    best = ctx.best()
    trials = max(1, ctx.verify_trials)
    report = transfer(best.brain, best.body, ctx.task(), source="best.json", trials=trials, seed=ctx.seed + 1,
                      compiled=ctx.compiled())
    folder = ctx.stage_dir("transfer")
    plot_transfer(report, folder / "trajectories.png")
    data = report.as_dict()
    atomic.write_text(folder / "transfer.json", json.dumps(data, indent=2) + "\n")
    c, e = data["circuitc"], data["enki"]
    return {"picture": "transfer/trajectories.png", "trials": trials, "steps": report.steps, "seed": ctx.seed + 1,
            "circuitc": c, "enki": e, "distance_ratio": data["distance_ratio"], "conversion": data["conversion"],
            "line": f"Enki: {e['bump_free']} of {trials} trials without a bump (circuitc {c['bump_free']}), "
                    f"{e['mean_distance']:.2f} m a trial (circuitc {c['mean_distance']:.2f} m)"}


def stage_firmware(ctx: RunContext) -> dict[str, Any]:
    """Emit firmware for every target and compile each circuit core where its compiler is installed.

    A target that cannot carry the circuit (more sensors than its ports) is reported as such,
    not as a failure of the run: the other targets are still emitted.
    """
    best = ctx.best()
    task = ctx.task()
    # the same settings as the circuit stage (the tree's own layout, simplified): one circuit
    compiled = compile_for_firmware(best.brain, compiled=ctx.compiled())
    ir = compiled.ir
    table = check_table(list(task.motor_table), ir.n_outputs, f"task {task.name}: motors.table")
    period = control_period_ms(task.dt)
    folder = ctx.stage_dir("firmware")
    targets = []
    for name, target in TARGETS.items():
        entry: dict[str, Any] = {"target": name, "title": target.title, "compiler": target.cc}
        try:
            fw = build_firmware(ir, target, table=table, table_source=f"the motor table of task {task.name}",
                                period_ms=period, title=to_text(best.brain))
        except CircuitcError as err:
            entry.update(status="not possible", reason=err.what)
            targets.append(entry)
            continue
        paths = write_firmware(fw, folder / name)
        report = check_target(target, fw.files, None, glue=False)
        core = report.object("circuit.c")
        entry.update(
            status={"ok": "compiled", "skipped": "emitted", "failed": "failed"}[report.status],
            reason=report.reason,
            files=[f"firmware/{name}/{p.name}" for p in paths],
            wiring=[w.as_dict() for w in fw.wires],
            sizes=core.sections if core is not None and core.ok else {},
            code_bytes=core.text if core is not None else None,
        )
        if report.status == "failed":
            raise CircuitcError("run: firmware", f"the {name} circuit core did not compile with {target.cc}")
        targets.append(entry)
    done = [t["target"] for t in targets if t["status"] in ("compiled", "emitted")]
    return {"targets": targets, "gates": len(ir.gates), "sensors_read": [ir.sensors[i] for i in ir.sensors_read],
            "line": f"{len(done)} of {len(targets)} targets: {', '.join(done)}"}


def stage_report(ctx: RunContext) -> dict[str, Any]:
    """Write ``report.html``: every stage's results on one self-contained page."""
    html = render_report(ctx.out, ctx.summaries)
    atomic.write_text(ctx.out / "report.html", html)
    return {"report": "report.html", "line": f"{ctx.out / 'report.html'}"}
