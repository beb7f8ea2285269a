"""``circuitc build-sheet``: turn an evolved individual into a LEGO build sheet."""

from __future__ import annotations

from circuitc.lego.catalog import load_catalog
from circuitc.lego.check import check_model
from circuitc.lego.library import load_file, resolve_library
from circuitc.lego.model import read_model
from circuitc.lego.render import renderer
from circuitc.lego.resim import DEFAULT_TRIALS, run_resim
from circuitc.lego.sheet import OUTPUT_FILES, make_sheet, plan_build, write_sheet
from circuitc.tasks.config import load_task
from circuitc import bounds, notices, outputs
from circuitc.cli.inputs import load_controller
from circuitc.errors import CircuitcError
from circuitc.cli import options

KITS = ("rcx", "nxt", "ev3")


def register(subparsers) -> None:
    """Add the ``build-sheet`` command to *subparsers*."""
    p = subparsers.add_parser(
        "build-sheet", help="make a LEGO build sheet for an evolved robot",
        description="Snap an evolved body (and the sensors its brain reads) to LEGO parts of one kit and write "
                    f"{', '.join(OUTPUT_FILES)} into DIR. Nothing is written if anything is wrong.")
    p.add_argument("file", help="individual .json with an evolved body")
    p.add_argument("--kit", required=True, metavar="KIT", help=f"the LEGO kit: {', '.join(KITS)}")
    p.add_argument("-o", "--output", required=True, metavar="DIR", type=options.output_folder,
                   help="folder to write the sheet into")
    p.add_argument("--force", action="store_true", help="write into DIR even when it holds files this command did not make")
    p.add_argument("--multiplexer", action="store_true",
                   help="allow a sensor port multiplexer (a named third-party part) when the brain reads more "
                        "sensors than the brick has ports")
    p.add_argument("--task", type=options.nonempty, help="task to re-simulate both bodies on (default: the individual's)")
    p.add_argument("--trials", type=int, default=DEFAULT_TRIALS, metavar="N",
                   help=f"re-simulation trials on each body (default {DEFAULT_TRIALS})")
    p.add_argument("--seed", type=options.seed, metavar="S", help="re-simulation seed (default: the individual's, else 0)")
    p.add_argument("--no-resim", action="store_true", help="skip the re-simulation of the built body")
    p.add_argument("--ldraw", metavar="DIR", type=options.nonempty, help="LDraw parts library to design and check the model with "
                                                  "(default: $LDRAWDIR, else the subset beside the project)")
    p.add_argument("--no-pictures", action="store_true",
                   help="do not draw the build steps with LeoCAD (drawn when leocad and xvfb-run are installed)")
    bounds.add_options(p)
    p.set_defaults(func=run_build_sheet)
    register_check(subparsers)


def run_build_sheet(args) -> int:
    """Build the sheet for ``args.file`` on ``args.kit`` and write it into ``args.output``."""
    folder = outputs.OutputFolder(args.output, "build-sheet", force=args.force, option="--output",
                                  known=("sheet.html",))
    folder.check()
    ctl = load_controller(args.file)
    if ctl.individual is None:
        raise CircuitcError(ctl.source, "a build sheet needs an individual file (brain and body), not a bare tree")
    options.positive_int(args.trials, "--trials")
    name = args.task or ctl.individual.task
    resim_task = None
    if not args.no_resim and name:  # (without a task run_resim says so)
        resim_task = load_task(name)
        if args.task:
            notices.other_task(ctl.individual, resim_task.name)
        steps = resim_task.steps
        bounds.check(bounds.estimate(2 * args.trials, steps, sizes=f"2 bodies x {args.trials} trials x {steps} steps"),
                     "build-sheet", args.max_memory, args.max_hours)
    plan = plan_build(ctl.individual, args.kit, source=ctl.source, multiplexer=args.multiplexer, ldraw=args.ldraw)
    for w in plan.warnings:  # on stderr, before any work (an error with --warnings-as-errors)
        notices.warn("build-sheet", w)
    resim = None
    if not args.no_resim:
        resim = run_resim(ctl.individual, plan.built, task=resim_task, trials=args.trials, seed=args.seed,
                          where=ctl.source)
    sheet = make_sheet(ctl.individual, args.kit, source=ctl.source, multiplexer=args.multiplexer, resim=resim,
                       plan=plan, pictures=not args.no_pictures and renderer() is not None)
    with folder:
        paths = write_sheet(sheet, args.output)
    plan = sheet.plan
    base = (f"wheel base {plan.check.wheel_base_mm / 10:.2f} cm (measured)" if plan.check is not None
            else f"{plan.wheel_base_studs}-stud wheel base")
    print(f"{args.output}: {len(paths)} files for {plan.kit.name}: wheel {plan.wheel.lego_size or plan.wheel.id}, "
          f"{base}, {len(plan.sensors)} sensors"
          + (f" ({plan.multiplexers} multiplexer{'s' if plan.multiplexers > 1 else ''})" if plan.multiplexers else ""))
    if plan.model and not sheet.images:
        print(f"  note: build steps not drawn ({'--no-pictures' if args.no_pictures else 'needs leocad and xvfb-run'})")
    if resim is not None:
        print(f"  re-simulation ({resim.trials} trials, {resim.task}): no-bump {resim.evolved_successes} evolved vs "
              f"{resim.built_successes} built; mean penalty {resim.evolved_penalty} vs {resim.built_penalty}")
        if resim.worse:
            print(f"  {resim.worse}")
    return 0


def register_check(subparsers) -> None:
    """Add the ``build-check`` command to *subparsers*."""
    p = subparsers.add_parser(
        "build-check", help="check that an LDraw model is a robot that can be built",
        description="Load every part of MODEL from the LDraw library and report parts not connected to the rest, "
                    "overlapping solids, the ground contact, footprint, wheel base and sensor bearings. Exit status "
                    "0 when the model passes, 1 when it has problems, 2 for bad input.")
    p.add_argument("model", help="LDraw model (.ldr or .mpd)")
    p.add_argument("--ldraw", metavar="DIR", type=options.nonempty, help="LDraw parts library (default: $LDRAWDIR)")
    p.set_defaults(func=run_build_check)


def run_build_check(args) -> int:
    """Check ``args.model`` against the library; print the report; return 0, or 1 on problems."""
    lib = str(resolve_library(args.ldraw))
    parts = read_model(args.model)
    if not parts:
        raise CircuitcError(args.model, "holds no parts")
    for part in parts:  # a part the library lacks is named with the model's line that places it
        try:
            load_file(lib, part.file)
        except CircuitcError as err:
            if err.where != part.file:  # a library file that is there but malformed names itself
                raise
            raise CircuitcError(f"{args.model}:{part.line}", f"{part.file}: {err.what}") from None
    report = check_model(lib, parts, load_catalog().sensor_facings())
    print(f"{args.model}: " + ("passes" if report.ok else f"{len(report.problems)} problems"))
    print(report.summary())
    return 0 if report.ok else 1
