"""``circuitc transfer``: a robot's compiled circuit in another simulator (Enki) beside circuitc's."""

from __future__ import annotations

import json

from circuitc import bounds, notices
from circuitc.cli import options
from circuitc.cli.inputs import load_controller
from circuitc.transfer.compare import plot_transfer, transfer
from circuitc.transfer.enki import require_enki


def register(subparsers) -> None:
    """Add the ``transfer`` command to *subparsers*."""
    p = subparsers.add_parser(
        "transfer", help="run a robot's compiled circuit in Enki beside circuitc's simulator",
        description="Build a small C++ program that links the robot's circuit.c (the code its firmware holds) "
                    "with Enki (libenki-dev), set up the task's world in Enki, convert Enki's readings and the "
                    "motor table exactly as the khepera firmware does, and report the task's figures of both "
                    "simulators on the same starts.")
    p.add_argument("file", help="an individual .json (its task and body), or a tree file")
    p.add_argument("--sim", choices=("enki",), default="enki", help="the other simulator (default: enki)")
    p.add_argument("--task", type=options.nonempty, help="the task (default: the individual's)")
    p.add_argument("--trials", type=int, default=100, metavar="N", help="trials (default: 100)")
    p.add_argument("--steps", type=int, metavar="N", help="steps per trial (default: the task's)")
    p.add_argument("--seed", type=options.seed, default=1, metavar="S", help="seed of the trials (default: 1)")
    p.add_argument("--test", action="store_true", help="use the task's test world (the coupling test's changed "
                                                       "environments) instead of its training world")
    p.add_argument("--plot", metavar="OUT.png", type=options.picture_file,
                   help="draw the first four trials in both simulators (PNG or SVG)")
    p.add_argument("--json", action="store_true", help="print the report as JSON")
    bounds.add_options(p)
    p.set_defaults(func=run)


def run(args) -> int:
    """Run the transfer check and print both simulators' figures (or JSON); return 0."""
    require_enki()
    options.positive_int(args.trials, "--trials")
    options.positive_int(args.steps, "--steps")
    ctl = load_controller(args.file)
    task = ctl.task(args.task)
    if args.task:
        notices.other_task(ctl.individual, task.name)
    if args.steps is not None:  # (checked as the task's own steps are: at most 100 000)
        task = task.with_overrides(evaluation__steps=args.steps)
    steps = task.steps
    # circuitc's trials and Enki's, every step kept for the comparison
    bounds.check(bounds.estimate(args.trials, steps, batches=2, record=True,
                                 sizes=f"{args.trials} trials x {steps} steps in each simulator"),
                 "transfer", args.max_memory, args.max_hours)
    report = transfer(ctl.tree, ctl.body, task, source=ctl.source, trials=args.trials, seed=args.seed, steps=args.steps,
                      poses=bool(args.plot),
                      world=task.test_world if args.test else None)
    if args.plot:
        plot_transfer(report, args.plot)
    data = report.as_dict()
    if args.json:
        print(json.dumps(data, indent=2))
        return 0
    print(f"{ctl.source}: task {report.task}, {report.trials} trials x {report.steps} steps, seed {report.seed}; "
          f"{data['conversion']}")
    print(f"{'simulator':<10} {'bump-free':>9} {'bumps':>7} {'distance/m':>10} {'coverage':>8} {'>=80%':>5} "
          f"{'box/m':>6}")
    for s in (data["circuitc"], data["enki"]):
        print(f"{s['simulator']:<10} {s['bump_free']:>9} {s['mean_bumps']:>7.2f} {s['mean_distance']:>10.3f} "
              f"{s['mean_coverage']:>8.1%} {s['coverage_at_least_80']:>5} {s['mean_box_distance']:>6.3f}")
    if data["distance_ratio"] is not None:
        print(f"Enki's distance is {data['distance_ratio']:.1%} of circuitc's")
    if args.plot:
        print(f"trajectories: {args.plot}")
    return 0
