"""``circuitc run TASK --out DIR``: evolve, simplify, prove, verify, export firmware, build sheet, report."""

from __future__ import annotations

import shlex
import sys
from pathlib import Path

from circuitc.errors import CircuitcError
from circuitc import notices, outputs
from circuitc.cli.evolving import (add_task_options, check_run_size, executor_from_args, load_task_from_args, print_json,
                                   progress_lines, show_progress)
from circuitc.cli import options
from circuitc.pipeline.run import run_pipeline
from circuitc.pipeline.stages import RunContext


def register(subparsers) -> None:
    """Add the ``run`` command to *subparsers*."""
    p = subparsers.add_parser(
        "run", help="evolve a robot and take it all the way to firmware, build sheet and report",
        description="Evolve a robot for TASK, simplify and prove its circuit, verify it in the simulator (tree, "
                    "netlist and compiled C), emit firmware for every target, make the LEGO build sheet and write "
                    "DIR/report.html. A failed stage keeps what earlier stages wrote; --resume carries on.")
    add_task_options(p)
    p.add_argument("--out", required=True, metavar="DIR", type=options.output_folder, help="run folder")
    p.add_argument("--resume", action="store_true", help="carry on an interrupted or failed run in DIR")
    p.add_argument("--kit", default="nxt", choices=("rcx", "nxt", "ev3"), help="LEGO kit of the build sheet (default nxt)")
    p.add_argument("--verify-trials", type=int, default=10, metavar="N",
                   help="trials of the test, verification and re-simulation stages (default 10)")
    p.set_defaults(func=run)


def run(args) -> int:
    """Run the whole pipeline; return 0 (a failed stage raises the one-line error)."""
    options.positive_int(args.verify_trials, "--verify-trials")
    task = load_task_from_args(args)
    executor_from_args(args).close()  # check --workers / --scheduler before hours of work
    out = Path(args.out)
    if args.resume and not out.exists():
        raise CircuitcError("--resume", f"{out}: no run to resume (no such folder); leave out --resume to start one")
    folder = outputs.OutputFolder(out, "run", force=args.force, known=("evolve/stage.json", "evolve/checkpoint.json"))
    folder.check()
    notices.task_light_without_lights(task)
    lines = progress_lines(args, check_run_size(task, args, "run"), "run: evolve", task.evolution.generations)
    ctx = RunContext(evolution_task=task, out=out, seed=args.seed, workers=args.workers, scheduler=args.scheduler,
                     kit=args.kit, verify_trials=args.verify_trials, resume=args.resume, progress=show_progress(args),
                     worker_timeout=args.worker_timeout,
                     log=lambda line: print(line, file=sys.stderr, flush=True) if not args.quiet else None,
                     warn=notices.warn_line, on_generation=lines)
    argv = ["circuitc"] + [a for a in sys.argv[1:] if a != "--resume"] + ["--resume"]
    hint = (shlex.join(argv) if sys.argv[1:2] == ["run"]
            else f"circuitc run {shlex.quote(args.task)} --out {shlex.quote(str(out))} --resume")
    with folder:
        outputs.resume_hint = hint
        summaries = run_pipeline(ctx, resume_hint=hint)
    if args.json:
        print_json({"task": task.name, "out": str(out), "report": str(out / "report.html"), "stages": summaries})
        return 0
    print(f"{out / 'report.html'}")
    return 0
