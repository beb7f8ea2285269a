"""``circuitc evolve``, ``circuitc experiment`` and ``circuitc coupling``: evolving robots and
measuring them as the paper does."""

from __future__ import annotations

import json
import shlex
import sys

from circuitc import bounds, notices, outputs
from circuitc.body import BOUNDS, BodyPlan
from circuitc.cli import options
from circuitc.cli.evolving import (add_task_options, check_run_size, executor_from_args, load_task_from_args, print_json,
                                   progress_lines, show_progress)
from circuitc.errors import CircuitcError
from circuitc.evolve.coupling import (case_trajectories, coupling_table, paper_bodies, size_base_pairs,
                                      table_markdown, write_outputs)
from circuitc.evolve.executors import ClusterLost
from circuitc.evolve.experiment import run_experiment as experiment
from circuitc.evolve.run import evolve
from circuitc.individual import load_individual
from circuitc.tasks.config import builtin_tasks, load_task
from circuitc.tasks.worlds import check_worlds
from circuitc.tree.printer import to_text

def register(subparsers) -> None:
    """Add ``evolve``, ``experiment`` and ``coupling`` to *subparsers*."""
    tasks = ", ".join(builtin_tasks())
    p = subparsers.add_parser(
        "evolve", help="evolve a robot (brain, and body where the task says) for a task",
        description=f"Evolve a robot for TASK ({tasks}, or a TOML file). DIR receives config.toml, log.csv, "
                    "checkpoint.json (every generation), best.json and fitness.png.")
    add_task_options(p)
    p.add_argument("--out", required=True, metavar="DIR", type=options.output_folder, help="the run folder")
    p.add_argument("--resume", action="store_true", help="continue the run in DIR from its checkpoint")
    p.set_defaults(func=run_evolve)

    p = subparsers.add_parser(
        "experiment", help="repeat a run (the paper's ten runs) and average the fitness curves",
        description="Run TASK --runs times with seeds S, S+1, ...; write curves.csv and curves.png (best and "
                    "population mean per generation, averaged over runs), the best robot of all runs as best.json "
                    "and its trajectory as trajectory.png. Finished runs are kept: run it again to resume.")
    add_task_options(p)
    p.add_argument("--runs", type=int, default=10, metavar="N", help="independent runs (default: 10)")
    p.add_argument("--out", required=True, metavar="DIR", type=options.output_folder,
                   help="the experiment folder (one run-NN folder per run)")
    p.set_defaults(func=run_experiment)

    p = subparsers.add_parser(
        "coupling", help="the paper's Table 1: the evolved brain on its body and on other bodies",
        description="Run the brain of FILE on its own body and on other bodies, each for --trials trials from "
                    "different starts in changed environments (the task's test world), and count the successes: "
                    "trials with no bump at all. The paper layout (the default) changes one and two body "
                    "parameters at a time and adds the paper's cases a-e, whose trajectories --out draws (Fig. 10); "
                    "the grid layout (or any of --sizes, --bases, --radii) runs every combination of levels.")
    p.add_argument("file", help="an individual .json with an evolved body")
    p.add_argument("--task", type=options.nonempty, help="the task (default: the individual's)")
    p.add_argument("--trials", type=int, metavar="N", help="trials per body (default: the task's test.trials, 100)")
    p.add_argument("--steps", type=int, metavar="N", help="time steps per trial (default: the task's)")
    p.add_argument("--seed", type=options.seed, default=0, metavar="S", help="seed of the test trials (default: 0)")
    p.add_argument("--layout", choices=("paper", "grid"),
                   help="the bodies: 'paper' (Table 1's structure, the default) or 'grid' (the default with --sizes, "
                        "--bases or --radii)")
    p.add_argument("--sizes", metavar="LIST", help="grid: body sizes, cm (default: evolved, 17.5, 25)")
    p.add_argument("--bases", metavar="LIST",
                   help="grid: wheel bases, cm (default: 8, the smallest buildable; evolved; = body size)")
    p.add_argument("--radii", metavar="LIST", help="grid: wheel radii, cm (default: 1, 2, 3, evolved)")
    p.add_argument("--out", metavar="DIR", type=options.output_folder,
                   help="write coupling.md and coupling.json there (paper layout: and trajectory-*.png)")
    p.add_argument("--force", action="store_true", help="write into --out even when it holds files this command did not make")
    p.add_argument("--json", action="store_true", help="print the table as JSON")
    bounds.add_options(p)
    p.set_defaults(func=run_coupling)


def resume_command(command: str, args) -> str:
    """Return the command line that resumes this *command* (``evolve`` adds ``--resume``;
    ``experiment`` is resumed by running it again)."""
    argv = [a for a in sys.argv[1:] if a != "--resume"]
    if argv[:1] != [command]:  # called from Python, not the shell: name the essentials
        argv = [command, args.task, "--out", str(args.out)]
    return shlex.join(["circuitc"] + argv + (["--resume"] if command != "experiment" else []))


def _cluster_lost(err, command: str, args) -> CircuitcError:
    what = f"{err.what}; the checkpoint in {args.out} is kept; resume with: {resume_command(command, args)}"
    return CircuitcError(err.where, what)


def run_evolve(args) -> int:
    """Evolve, then print where the results are and the best individual's penalty."""
    task = load_task_from_args(args)
    folder = outputs.OutputFolder(args.out, "evolve", force=args.force, known=("checkpoint.json",))
    folder.check()
    check_worlds(task)
    notices.task_light_without_lights(task)
    lines = progress_lines(args, check_run_size(task, args, "evolve"), "evolve", task.evolution.generations)
    executor = executor_from_args(args)
    try:
        with folder:
            outputs.resume_hint = outputs.resume_command("--resume")
            result = evolve(task, seed=args.seed, out=args.out, executor=executor, resume=args.resume,
                            progress=show_progress(args), on_generation=lines)
    except ClusterLost as err:
        raise _cluster_lost(err, "evolve", args) from None
    finally:
        executor.close()
    best = result.best
    if args.json:
        print_json({"task": task.name, "out": str(args.out), "best_penalty": best.fitness,
                    "fitness_trials": best.extra["fitness_trials"], "generation": best.extra["generation"],
                    "seconds": result.seconds, "brain": to_text(best.brain),
                    "body": best.body.as_dict() if task.coevolve else None,
                    "files": ["best.json", "log.csv", "fitness.png", "config.toml", "checkpoint.json"]})
        return 0
    print(f"{task.name}: best penalty {best.fitness:.6g} over {best.extra['fitness_trials']} trials "
          f"(found in generation {best.extra['generation']}), {result.seconds:.1f} s")
    print(f"  brain  {to_text(best.brain)}")
    if task.coevolve:
        b = best.body
        assert isinstance(b, BodyPlan)  # an evolved body
        print(f"  body   time constant {b.motor_time_constant:g} s, wheel base {b.wheel_base:g} cm, "
              f"wheel radius {b.wheel_radius:g} cm, body size {b.body_size:g} cm")
    print(f"  files  {args.out}/best.json, log.csv, fitness.png, config.toml, checkpoint.json")
    return 0


def run_experiment(args) -> int:
    """Run the repeated experiment and print the averaged final figures."""
    options.positive_int(args.runs, "--runs")
    task = load_task_from_args(args)
    folder = outputs.OutputFolder(args.out, "experiment", force=args.force, known=("curves.csv", "run-00"))
    folder.check()
    check_run_size(task, args, "experiment", runs=args.runs)
    executor = executor_from_args(args)
    log = (lambda line: print(line, file=sys.stderr, flush=True)) if args.json else print
    try:
        with folder:
            outputs.resume_hint = outputs.resume_command(None)  # finished runs are kept: the same command resumes
            summary = experiment(task, runs=args.runs, out=args.out, seed=args.seed, executor=executor,
                                 progress=show_progress(args), log=log)
    except ClusterLost as err:
        raise _cluster_lost(err, "experiment", args) from None
    finally:
        executor.close()
    trials = summary.get("compared_trials", task.trials)
    if args.json:
        print_json({"task": task.name, "out": str(args.out), "runs": args.runs, **summary,
                    "files": ["curves.csv", "curves.png", "best.json", "trajectory.png", "summary.json"]})
        return 0
    print(f"{task.name}: {args.runs} runs, {summary['seconds']:.1f} s of run time; last generation: best penalty "
          f"{summary['final_best']:.6g}, population mean {summary['final_mean']:.6g} (means over runs, on that "
          "generation's trials)")
    print(f"  best robot: run {summary['best_run']}, penalty {summary['best_fitness']:.6g} on {trials} trials "
          f"common to all runs; files in {args.out}: curves.csv, curves.png, best.json, trajectory.png")
    return 0


#: the body parameter each coupling option gives levels of
_LEVEL_GENE = {"--sizes": "body_size", "--bases": "wheel_base", "--radii": "wheel_radius"}


def _levels(text: str | None, option: str):
    if text is None:
        return None
    lo, hi = BOUNDS[_LEVEL_GENE[option]]
    words = ("evolved", "body") if option == "--bases" else ("evolved",)
    out: list[float | str] = []
    for item in text.split(","):
        item = item.strip()
        if item in words:
            out.append(item)
            continue
        try:
            value = float(item)
        except ValueError:
            named = " or ".join(repr(w) for w in words)
            raise CircuitcError(option, f"{item!r} is not a number (or {named})") from None
        if not lo <= value <= hi:
            raise CircuitcError(option, f"{item} is outside the buildable range {lo:g} ... {hi:g} cm")
        out.append(value)
    if not out:
        raise CircuitcError(option, "give at least one level")
    return out


def _say_too_wide(evolved: BodyPlan, sizes, bases) -> None:
    """Warn of the grid's level pairs left out for a wheel base wider than the body; refuse a
    grid that would hold no body but the evolved one for that reason."""
    pairs = size_base_pairs(evolved, sizes, bases)
    wide = [(size, base) for size, base in pairs if base > size]
    if not wide:
        return
    what = f"a wheel base wider than the body (e.g. {wide[0][1]:g} cm on {wide[0][0]:g} cm)"
    if len(wide) == len(pairs):
        raise CircuitcError("--bases", f"every body of the grid would have {what}; give bases up to the body sizes")
    notices.warn_line(f"coupling: {len(wide)} of the grid's {len(pairs)} size and base pairs left out: {what}")


def run_coupling(args) -> int:
    """Print the coupling table (Markdown, or JSON) and write it to --out."""
    folder = None
    if args.out:
        folder = outputs.OutputFolder(args.out, "coupling", force=args.force, known=("coupling.json",))
    if folder is not None:
        folder.check()
    ind = load_individual(args.file)
    name = args.task or ind.task
    if name is None:
        raise CircuitcError("--task", f"{args.file} names no task; give --task")
    task = load_task(name).for_individual(ind.extra, where=args.file)
    if args.task:
        notices.other_task(ind, task.name)
    if args.steps is not None:
        task = task.with_overrides(evaluation__steps=options.positive_int(args.steps, "--steps"))
    trials = task.test_trials if args.trials is None else options.positive_int(args.trials, "--trials")
    levels = [_levels(getattr(args, k), f"--{k}") for k in ("sizes", "bases", "radii")]
    given = any(x is not None for x in levels)
    layout = args.layout or ("grid" if given else "paper")
    if layout == "paper" and given:
        raise CircuitcError("--layout", "--sizes, --bases and --radii give the levels of the grid layout, not the "
                                        "paper's")
    if layout == "paper":
        if not isinstance(ind.body, BodyPlan):
            raise CircuitcError("coupling", "the individual has the fixed Khepera body; the coupling test needs an "
                                            "evolved body plan")
        bodies = len(paper_bodies(ind.body))
    else:
        bodies = 1
        for level, default in zip(levels, (3, 3, 4)):
            bodies *= len(level) if level is not None else default
        if isinstance(ind.body, BodyPlan):
            _say_too_wide(ind.body, levels[0], levels[1])
    bounds.check(bounds.estimate(bodies * trials, task.steps, sizes=f"{bodies} bodies x {trials} trials x {task.steps} steps"),
                 "coupling", args.max_memory, args.max_hours)
    table = coupling_table(task, ind, trials=trials, seed=args.seed, sizes=levels[0], bases=levels[1],
                           radii=levels[2], layout=layout)
    # printed before the folder is written: a failure to print leaves no folder
    sys.stdout.write(json.dumps(table, indent=2) + "\n" if args.json else table_markdown(table))
    sys.stdout.flush()
    if folder is not None:
        with folder:
            write_outputs(table, args.out)
            if layout == "paper":
                case_trajectories(task, ind, table, args.out)
    return 0
