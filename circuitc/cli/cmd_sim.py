"""``circuitc sim``: run a tree or an individual in a task's world and report every trial."""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np

from circuitc import bounds, notices
from circuitc.body import KHEPERA, PAPER_BODY, body_from_json
from circuitc.errors import CircuitcError
from circuitc.cli import options
from circuitc.cli.inputs import load_controller
from circuitc.evolve.evaluate import evaluate_controllers
from circuitc.individual import parse_json_text
from circuitc.tasks.config import builtin_tasks
from circuitc.tree.interpret import BatchInterpreter
from circuitc.tree.validate import validate
from sim.plot import plot_trajectory
from sim.replay import replay_from_rollout, write_replay
from sim.world import load_world


def register(subparsers) -> None:
    """Add the ``sim`` command to *subparsers*."""
    p = subparsers.add_parser(
        "sim", help="simulate a tree or an individual on a task and report each trial",
        description="Run FILE (a tree, or an individual .json) with the reference interpreter as its controller "
                    "for --trials trials of the task and print, per trial, the penalty, bumps, distance and "
                    "coverage. Trial j of seed S always starts from the same pose, in the same world and noise.")
    p.add_argument("file", help="tree file, individual .json, or - for standard input")
    p.add_argument("--task", type=options.nonempty,
                   help=f"the task ({', '.join(builtin_tasks())}, or a TOML file; default: the individual's). "
                        "An individual's own motor_table, when it has one, replaces the task's")
    p.add_argument("--body", type=options.nonempty,
                   help="the body: 'khepera', 'paper' (the paper's evolved body), an individual or body "
                        ".json file, or inline JSON {\"motor_time_constant\": ...} (default: the file's)")
    p.add_argument("--trials", type=int, default=10, metavar="N", help="trials (default: 10)")
    p.add_argument("--steps", type=int, metavar="N", help="time steps per trial (default: the task's)")
    p.add_argument("--seed", type=options.seed, default=0, metavar="S", help="seed of the trials (default: 0)")
    p.add_argument("--test", action="store_true", help="use the task's test world (the coupling test's changed "
                                                       "environments) instead of its training world")
    p.add_argument("--plot", metavar="OUT.png", type=options.picture_file, help="draw the trajectory of one trial (PNG or SVG)")
    p.add_argument("--animate", metavar="OUT", type=options.replay_file,
                   help="write a replay of one trial: an animated .gif, an .mp4 (needs ffmpeg) or an .html page "
                        "that plays it (body, sensor rays coloured by reading, the output word of every step)")
    p.add_argument("--plot-trial", type=int, default=0, metavar="J",
                   help="the trial --plot and --animate draw (default: 0)")
    p.add_argument("--json", action="store_true", help="print the trials as JSON")
    bounds.add_options(p)
    p.set_defaults(func=run)


def parse_body(text: str, option: str = "--body"):
    """Return the body named by a --body value (see the option's help)."""
    if text == "khepera":
        return KHEPERA
    if text == "paper":
        return PAPER_BODY
    if text.lstrip().startswith("{"):
        return body_from_json(parse_json_text(text, option), where=option)
    path = Path(text)
    try:
        data = parse_json_text(path.read_text(encoding="utf-8"), text)
    except FileNotFoundError:
        raise CircuitcError(option, f"{text}: no such file (or give khepera, paper, or inline JSON)") from None
    except UnicodeDecodeError:
        raise CircuitcError(option, f"{text}: not UTF-8 text (give a JSON file, khepera, paper, or inline JSON)") from None
    except OSError as err:
        raise CircuitcError(option, f"{text}: cannot read: {err.strerror or err}") from None
    if isinstance(data, dict) and "body" in data:
        data = data["body"]
    return body_from_json(data, where=f"{text}: body")


def _has_grid(task, world) -> bool:
    """Return True when the world the trials ran in has an exploration grid."""
    return load_world(task.world if world is None else world).base.grid is not None


def run(args) -> int:
    """Simulate and print one line per trial (or JSON)."""
    ctl = load_controller(args.file)
    task = ctl.task(args.task)
    options.positive_int(args.trials, "--trials")
    options.positive_int(args.steps, "--steps")
    body = parse_body(args.body) if args.body else ctl.body
    if body is None:
        raise CircuitcError("--body", f"{ctl.source} uses positioned sensors: give the body it runs on (--body paper, "
                                      "or an individual or body .json)")
    validate(ctl.tree, body.sensor_rules, where=ctl.source)
    if not 0 <= args.plot_trial < args.trials:
        raise CircuitcError("--plot-trial", f"must be a trial 0..{args.trials - 1}, got {args.plot_trial}")
    steps = args.steps or task.steps
    est = bounds.estimate(args.trials, steps, record=bool(args.plot), sizes=f"{args.trials} trials x {steps} steps")
    bounds.check(est, "sim", args.max_memory, args.max_hours)
    controller = BatchInterpreter(ctl.tree)
    world = task.test_world if args.test else None
    if args.task:
        notices.other_task(ctl.individual, task.name)
    notices.light_without_lights(ctl.tree, task.world if world is None else world, ctl.source)
    res = evaluate_controllers(task, [controller], [body], trials=args.trials, seed=args.seed, steps=args.steps,
                               world=world, rollout=bool(args.plot or args.animate),
                               on_step=bounds.step_progress(est, "sim", steps))
    trials = res.trial_dicts(0)
    _write_pictures(args, task, res)
    summary = _summary(args, task, res)
    if args.json:
        print(json.dumps({"summary": summary, "trials": trials}, indent=2))
        return 0
    _print_trials(args, task, world, res, trials, summary)
    return 0


def _write_pictures(args, task, res) -> None:
    """Write the --plot trajectory picture and the --animate replay of the chosen trial, if asked."""
    if args.plot:
        title = f"{task.name}, trial {args.plot_trial} (seed {args.seed})"
        plot_trajectory(res.rollout, args.plot, robot=args.plot_trial, title=title)
    if args.animate:
        title = f"{task.name}, trial {args.plot_trial} (seed {args.seed})"
        try:
            write_replay(replay_from_rollout(res.rollout, args.plot_trial, title=title), args.animate)
        except ValueError as err:  # no ffmpeg for an .mp4
            raise CircuitcError("--animate", str(err)) from None


def _summary(args, task, res) -> dict:
    """The JSON-ready means over the trials of controller 0."""
    return {
        "task": task.name, "trials": args.trials, "seed": args.seed, "steps": args.steps or task.steps,
        "world": "test" if args.test else "training",
        "mean_penalty": float(res.penalty[0].mean()), "successes": int(res.successes[0]),
        "mean_bumps": float(res.bumps[0].mean()), "mean_distance": float(res.distance[0].mean()),
        "mean_coverage": float(res.coverage[0].mean()),
        "mean_box_distance": float(res.box_distance[0].mean()),
        "mean_box_steps": float(res.box_steps[0].mean()),
    }


def _print_trials(args, task, world, res, trials: list[dict], summary: dict) -> None:
    """Print one line per trial (coverage and box columns where they mean something), then the means."""
    box = bool(np.any(res.box_distance > 0) or task.fitness.function == "box-pushing")
    grid = _has_grid(task, world)  # coverage means something only where the world has a grid
    head = f"{'trial':>5}  {'penalty':>10}  {'bumps':>5}  {'distance/m':>10}" + (f"  {'coverage':>8}" if grid else "")
    print(head + (f"  {'box/m':>6}  {'pushing':>7}" if box else ""))
    steps = args.steps or task.steps
    for t in trials:
        line = f"{t['trial']:>5}  {t['penalty']:>10.4f}  {t['bumps']:>5}  {t['distance']:>10.3f}"
        if grid:
            line += f"  {t['coverage']:>8.1%}"
        if box:
            line += f"  {t['box_distance']:>6.3f}  {t['box_steps'] / steps:>7.1%}"
        print(line)
    tail = f"; mean coverage {summary['mean_coverage']:.1%}" if grid else ""
    tail += f"; box moved {summary['mean_box_distance']:.3f} m on average" if box else ""
    print(f"{task.name}: mean penalty {summary['mean_penalty']:.4f}; {summary['successes']}/{args.trials} trials "
          f"without a bump; mean distance {summary['mean_distance']:.3f} m{tail}")
    if args.plot:
        print(f"trajectory of trial {args.plot_trial}: {args.plot}")
    if args.animate:
        print(f"replay of trial {args.plot_trial}: {args.animate}")
