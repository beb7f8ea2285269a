"""``circuitc compile`` (C firmware for a target) and ``circuitc verify`` (software in the loop)."""

from __future__ import annotations

import json
import sys
from pathlib import Path

from circuitc import bounds, notices, outputs
from circuitc.cli.inputs import load_controller
from circuitc.codegen import netlist
from circuitc.codegen.buildrecord import build_settings
from circuitc.codegen.fixedpoint import exact
from circuitc.codegen.firmware import build_firmware, write_firmware
from circuitc.codegen.motors import check_table, load_table
from circuitc.codegen.ports import parse_port_option
from circuitc.codegen.request import FirmwareRequest, control_period_ms
from circuitc.codegen.targets import TARGETS, get_target
from circuitc.codegen.toolchains import check_target
from circuitc.errors import CircuitcError
from circuitc.tree.printer import to_text
from circuitc.cli import options
from circuitc.codegen.verify import verify


def register(subparsers) -> None:
    """Add the ``compile`` and ``verify`` commands to *subparsers*."""
    p = subparsers.add_parser(
        "compile", help="emit C firmware for a robot target",
        description="Simplify a controller to a shared-gate netlist and emit C firmware for a target: circuit.h "
                    "and circuit.c (the C89 core), main.c (the robot's glue), a Makefile and a README.")
    p.add_argument("file", help="tree file, individual .json, or - for standard input")
    p.add_argument("--target", "-t", required=True, choices=list(TARGETS), metavar="TARGET",
                   help=f"one of: {', '.join(TARGETS)}")
    p.add_argument("-o", "--output", required=True, metavar="DIR", type=options.output_folder,
                   help="folder to write the files into")
    p.add_argument("--force", action="store_true", help="write into DIR even when it holds files this command did not make")
    p.add_argument("--check", action="store_true",
                   help="compile the output with the target's cross compiler when it is installed")
    p.add_argument("--sdk", metavar="DIR", type=options.input_folder,
                   help="the target SDK's root folder as unpacked (brickOS tree, nxtOSEK root, ev3dev-c root, built "
                        "libkhepera root, KOS folder), for checking main.c too; the include folders are derived from it")
    p.add_argument("--json", action="store_true", help="print a JSON report, with object sizes per section")
    p.add_argument("--task", metavar="TASK", type=options.nonempty,
                   help="the task whose motor table and control period to use (default: the individual's task, "
                        "else obstacle avoidance for its body)")
    p.add_argument("--motor-table", metavar="JSON|FILE", type=options.nonempty,
                   help="normalized motor table: 2^K [left, right] rows in [-1, 1] (default: the task's)")
    p.add_argument("--period-ms", type=int, metavar="MS",
                   help="control period in milliseconds (default: the task's time step, else 100)")
    p.add_argument("--port", action="append", default=[], metavar="SENSOR=PORT[:MODE]",
                   help="wire a sensor to a given port (repeatable), e.g. \"IR 0.97=S2\" or \"IR3=S4:sonar\"")
    p.add_argument("--command-scale", metavar="X",
                   help="multiply every motor command by X in (0, 1] (default: the build record's, else 1)")
    p.add_argument("--motor-filter-s", type=float, metavar="TAU",
                   help="low-pass every motor command with a first-order filter of TAU seconds (default: the "
                        "build record's firmware_time_constant_s, else none)")
    p.add_argument("--no-simplify", action="store_true", help="emit the netlist without logic minimization")
    p.set_defaults(func=run_compile)

    p = subparsers.add_parser(
        "verify", help="software in the loop: tree, netlist and compiled C in the same simulated trials",
        description="Drive the simulator with the original tree (reference interpreter), the simplified netlist "
                    "and the compiled host C (built with gcc, loaded with ctypes), same seeds, and report whether "
                    "their motor-command sequences and trajectories are identical. Exit status 1 if not.")
    p.add_argument("file", help="tree file, individual .json, or - for standard input")
    p.add_argument("--task", metavar="TASK", type=options.nonempty,
                   help="built-in task or task TOML (default: the individual's task, else obstacle avoidance for its body)")
    p.add_argument("--trials", type=int, default=5, metavar="N", help="trials per controller (default 5)")
    p.add_argument("--seed", type=options.seed, default=0, metavar="S", help="seed of the trials (default 0)")
    p.add_argument("--steps", type=int, metavar="T", help="steps per trial (default: the task's)")
    p.add_argument("--json", action="store_true", help="print the report as JSON")
    bounds.add_options(p)
    p.set_defaults(func=run_verify)


def _table_for(args, controller, n_outputs: int):
    """Return ``(table, source text, task or None)``: the option's table, else the task's."""
    if args.motor_table:
        return load_table(args.motor_table, n_outputs), f"motor table from {args.motor_table}", None
    task = controller.task(args.task, default=controller.default_task())
    where = f"task {task.name}: motors.table"
    return check_table(list(task.motor_table), n_outputs, where), f"the motor table of task {task.name}", task


def run_compile(args) -> int:
    """Compile ``args.file`` for ``args.target`` into ``args.output``; return the exit status."""
    target = get_target(args.target)
    folder = outputs.OutputFolder(args.output, "compile", force=args.force, option="--output",
                                  known=("circuit.h", "circuit.c"))
    folder.check()
    controller = load_controller(args.file)
    request = _firmware_request(args, controller, target.name)
    result = netlist.compile_for_firmware(controller.tree, simplify=not args.no_simplify)
    ir = result.ir
    request = request.for_circuit(ir)
    table, source, task = _table_for(args, controller, ir.n_outputs)
    period = args.period_ms
    if period is None and task is not None:
        period = control_period_ms(task.dt)
    fw = build_firmware(ir, target, table=table, table_source=source, period_ms=period, ports=request.ports,
                        title=to_text(controller.tree), command_scale=request.command_scale,
                        motor_filter_s=request.motor_filter_s)
    _warn_filter_off(fw)
    report = None
    if args.check or args.json:
        if args.sdk and not target.is_sdk_root(Path(args.sdk)):
            raise CircuitcError("--sdk", f"{args.sdk} is not a {target.name} SDK root: it has no {target.sdk_marker}")
        report = check_target(target, fw.files, Path(args.sdk) if args.sdk else None)
    if args.json:  # printed before the folder is written: a failure to print leaves no folder
        out = {"output": str(Path(args.output)), **fw.summary(), "check": report.as_dict() if report else None,
               "sizes": {o.source.replace(".c", ".o"): o.sections for o in (report.objects if report else ()) if o.ok}}
        sys.stdout.write(json.dumps(out, indent=2) + "\n")
        sys.stdout.flush()
    with folder:
        written = write_firmware(fw, args.output)
    if not args.json:
        _print_compiled(args, fw, written, request, report)
    if report is not None and report.status == "failed" and args.check:
        return 1
    return 0


def _warn_filter_off(fw) -> None:
    """Warn when the motor filter's integer coefficient gives a time constant more than 5 % off the one asked."""
    f = fw.motor_filter
    if f is None or abs(f.effective_tau_s - f.tau_s) <= 0.05 * f.tau_s:
        return
    notices.warn("--motor-filter-s", f"at a {fw.period_ms} ms period the filter's coefficient {f.coefficient}/4096 "
                                     f"gives a time constant of {f.effective_tau_s:.3g} s, not {f.tau_s:g} s; a longer "
                                     "--period-ms comes closer")


def _firmware_request(args, controller, target_name: str) -> FirmwareRequest:
    """The ports, scale and filter of the command line laid over the individual's build record."""
    ports = [parse_port_option(p) for p in args.port]
    build = None
    if controller.individual is not None:
        build = build_settings(controller.individual.extra, target_name, controller.source)
    scale = None
    if args.command_scale is not None:
        try:
            scale = exact(args.command_scale)
        except (TypeError, ValueError, ZeroDivisionError):
            raise CircuitcError("--command-scale", f"must be a number in (0, 1], got {args.command_scale!r}") from None
    return FirmwareRequest.merged(build, ports, scale, args.motor_filter_s)


def _print_compiled(args, fw, written, request: FirmwareRequest, report) -> None:
    """Print what was written: the circuit, the wiring, the build record's settings, the check."""
    ir, target, build = fw.ir, fw.target, request.build
    print(f"wrote {len(written)} files to {args.output} for {target.name} ({target.title})")
    print(f"  circuit: {ir.n_outputs} outputs, {len(ir.sensors_read)} of {ir.n_sensors} inputs read, "
          f"{len(ir.gates)} gates, {ir.n_state} state bits")
    for note in fw.notes:
        print(f"  wire: {note}")
    if build is not None:
        print(f"  build record ({build.kit}): command scale {fw.summary()['command_scale']}, "
              f"motor filter {'none' if fw.motor_filter is None else f'{fw.motor_filter.tau_s:g} s'}")
    if report is not None:
        _print_check(report)


def _print_check(report) -> None:
    if report.status == "skipped":
        print(f"  check: skipped ({report.reason})")
        return
    parts = []
    for o in report.objects:
        if o.ok:
            sec = ", ".join(f"{k} {v}" for k, v in o.sections.items())
            parts.append(f"{o.source.replace('.c', '.o')}: {sec or 'empty'}")
        else:
            parts.append(f"{o.source}: FAILED")
    print(f"  check ({report.compiler}): {report.status}" + (f"; {report.reason}" if report.reason else ""))
    for p in parts:
        print(f"    {p}")
    for o in report.objects:
        if not o.ok:
            print(o.stderr.rstrip(), file=sys.stderr)


def _task_and_body(args, controller):
    """Return ``(task, body)`` for verify: the option, the individual's task, or one for the body."""
    body = controller.body
    if body is None:
        raise CircuitcError(controller.source, "a tree with positioned sensors needs its body: give an individual "
                                               ".json file (brain and body)")
    return controller.task(args.task, default=controller.default_task()), body


def run_verify(args) -> int:
    """Run ``circuitc verify``; return 0 when all three controllers agree, else 1."""
    options.positive_int(args.trials, "--trials")
    options.positive_int(args.steps, "--steps")
    controller = load_controller(args.file)
    task, body = _task_and_body(args, controller)
    if args.task:
        notices.other_task(controller.individual, task.name)
    notices.light_without_lights(controller.tree, task.world, controller.source)
    steps = args.steps or task.steps
    est = bounds.estimate(args.trials, steps, batches=3, record=True,
                          sizes=f"3 controllers x {args.trials} trials x {steps} steps")
    bounds.check(est, "verify", args.max_memory, args.max_hours)
    report = verify(controller.tree, task, body, trials=args.trials, seed=args.seed, steps=args.steps,
                    on_step=bounds.step_progress(est, "verify", 3 * steps))
    if args.json:
        json.dump(report.as_dict(), sys.stdout, indent=2)
        sys.stdout.write("\n")
    else:
        print(f"verify: task {report.task}, {report.trials} trials x {report.steps} steps, seed {report.seed}")
        header = ("controller", "same commands", "same trajectory", "mean penalty", "bumps", "first difference")
        rows = [header]
        for i, r in enumerate(report.runs):
            if i == 0:
                same_c = same_t = "(reference)"
            else:
                same_c = "yes" if report.same_commands(r) else "NO"
                same_t = "yes" if report.same_trajectory(r) else "NO"
            diff = report.first_difference(r) if i else None
            rows.append((r.name, same_c, same_t, f"{float(r.penalty.mean()):.6g}", str(int(r.bumps.sum())),
                         "-" if diff is None else f"trial {diff[0]} step {diff[1]}"))
        widths = [max(len(row[k]) for row in rows) for k in range(len(header))]
        for row in rows:
            print("  ".join(cell.ljust(w) for cell, w in zip(row, widths)).rstrip())
        print("identical: " + ("yes" if report.identical else "NO"))
    return 0 if report.identical else 1
