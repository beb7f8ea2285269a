"""``circuitc simplify``, ``circuitc export`` and ``circuitc show``: the logic compiler."""

from __future__ import annotations

import json
import sys
from pathlib import Path

from circuitc.atomic import write_bytes, write_text
from circuitc.cli.inputs import load_controller
from circuitc.errors import CircuitcError
from circuitc.tree.printer import to_text
from circuitc.cli import options
from circuitc.logic import compile_tree
from circuitc.logic.export import aiger, blif, dot, verilog

FORMATS = ("blif", "aiger", "verilog", "dot", "svg", "png", "json")


def register(subparsers) -> None:
    """Add the ``simplify``, ``export`` and ``show`` commands to *subparsers*."""
    p = subparsers.add_parser(
        "simplify", help="minimize a tree's logic and prove the result equal to the tree",
        description="Minimize the logic of a tree (or an individual's brain) over its comparator atoms, "
                    "print the expression of each output, the figures before and after, the sensors the "
                    "circuit no longer reads and the equivalence proof. Exit status 1 if the proof fails.")
    p.add_argument("file", help="tree file, individual .json, or - for standard input")
    p.add_argument("--json", action="store_true", help="print the result as JSON")
    p.add_argument("--latex", action="store_true", help="also print each output in LaTeX")
    p.set_defaults(func=run_simplify)

    p = subparsers.add_parser(
        "export", help="write the compiled circuit as BLIF, AIGER, Verilog, DOT, SVG, PNG or JSON",
        description="Compile a tree and write the simplified circuit (the unsimplified one with "
                    "--no-simplify). blif and aiger are at the Boolean level, inputs named after their "
                    "atoms; verilog has 10-bit sensor inputs with the comparators inside, written bit by "
                    "bit (--comparators operators: as Verilog's >); dot/svg/png "
                    "draw the netlist (or the tree with --graph tree); svg and png need Graphviz.")
    p.add_argument("file", help="tree file, individual .json, or - for standard input")
    p.add_argument("--format", required=True, choices=FORMATS, help="output format")
    p.add_argument("-o", "--output", required=True, metavar="OUT", type=options.output_file_or_stdout,
                   help="file to write (- for standard output)")
    p.add_argument("--no-simplify", action="store_true", help="export the tree's own, unsimplified netlist")
    p.add_argument("--graph", choices=("netlist", "tree"), default="netlist",
                   help="for dot/svg/png: draw the netlist (default) or the tree")
    p.add_argument("--comparators", choices=("bits", "operators"), default="bits",
                   help="for verilog: comparators as gates over the reading bits (default) or as "
                        "Verilog's > operator")
    p.set_defaults(func=run_export)

    p = subparsers.add_parser(
        "show", help="draw the tree and its simplified netlist side by side (SVG or PNG)",
        description="Draw the tree and the simplified netlist side by side with Graphviz. The format "
                    "follows the extension of OUT (.svg or .png) unless --format is given.")
    p.add_argument("file", help="tree file, individual .json, or - for standard input")
    p.add_argument("-o", "--output", required=True, metavar="OUT", type=options.output_file_or_stdout,
                   help="picture to write (.svg or .png; - for standard output, with --format)")
    p.add_argument("--format", choices=("svg", "png", "dot"), help="picture format (default: from OUT)")
    p.add_argument("--title", help="caption of the picture (default: the file name)")
    p.set_defaults(func=run_show)


def _compile(ctl, simplify: bool = True):
    return compile_tree(ctl.tree, simplify=simplify)


def _require_proof(compiled, source: str) -> None:
    if not compiled.proof.equivalent:
        cx = compiled.proof.counterexample
        raise CircuitcError(source, "the simplified circuit could not be proven equal to the tree "
                                    f"(counterexample: {cx.describe(compiled.layout)}); use --no-simplify")


def _metric_line(m: dict) -> str:
    return (f"{m['gates']} gates, {m['aig_ands']} AIG ANDs, depth {m['depth']}, "
            f"{m['atoms']} atoms, {m['sensors']} sensors")


def run_simplify(args) -> int:
    """Print the minimized expressions, metrics, dropped sensors and the proof; 1 if unproven."""
    ctl = load_controller(args.file)
    c = _compile(ctl)
    status = 0 if c.proof.equivalent else 1
    if args.json:
        data = c.as_dict()
        if args.latex:
            data["latex"] = c.latex_outputs()
        json.dump(data, sys.stdout)
        sys.stdout.write("\n")
        return status
    print(f"{ctl.source}: {len(c.outputs)} outputs over {len(c.layout)} inputs ({', '.join(c.layout.names)})")
    for i, text in enumerate(c.outputs):
        print(f"  y{i} = {text}")
    if args.latex:
        for i, text in enumerate(c.latex_outputs()):
            print(f"  y{i} (LaTeX): {text}")
    if c.state_bits:
        for b in c.state_bits:
            print(f"  state q{b.slot}: {b.delay}")
    print(f"  before: {_metric_line(c.metrics_before)}")
    print(f"  after:  {_metric_line(c.metrics_after)}")
    print(f"  sensors dropped: {', '.join(s.name for s in c.sensors_dropped) or 'none'}")
    if c.proof.equivalent:
        print(f"  proof: equivalent over every raw reading and state ({c.proof.method}, {c.proof.seconds:.3f} s)")
    else:
        print(f"  proof: NOT EQUIVALENT; counterexample {c.proof.counterexample.describe(c.layout)}")
    return status


def run_export(args) -> int:
    """Write the compiled circuit in the chosen format."""
    ctl = load_controller(args.file)
    c = _compile(ctl, simplify=not args.no_simplify)
    _require_proof(c, ctl.source)
    net = c.netlist
    fmt = args.format
    if fmt in ("dot", "svg", "png"):
        graph = dot.tree_dot(c.tree) if args.graph == "tree" else dot.netlist_dot(net)
        if fmt == "dot":
            write_text(args.output, graph)
        else:
            write_bytes(args.output, dot.render(graph, fmt, where="export"))
        return 0
    if fmt == "blif":
        text = blif.netlist_blif(net)
    elif fmt == "aiger":
        text = aiger.netlist_aiger(net)
    elif fmt == "verilog":
        text = verilog.netlist_verilog(net, header=f"circuitc: {to_text(c.tree)}"[:2000],
                                       comparators=args.comparators)
    else:
        data = net.to_json()
        data["tree"] = to_text(c.tree)
        data["expressions"] = c.outputs
        data["simplified"] = not args.no_simplify
        data["sensors_dropped"] = [s.name for s in c.sensors_dropped]
        data["state_bits"] = [{"slot": b.slot, "delay": b.delay} for b in c.state_bits]
        data["equivalent"] = c.proof.equivalent
        text = json.dumps(data, indent=1) + "\n"
    write_text(args.output, text)
    return 0


def run_show(args) -> int:
    """Draw the tree and the netlist side by side."""
    fmt = args.format or Path(args.output).suffix.lstrip(".").lower()
    if fmt not in ("svg", "png", "dot"):
        raise CircuitcError("show", f"cannot tell the picture format from {args.output!r}; use .svg or .png, "
                                    "or --format")
    ctl = load_controller(args.file)
    c = _compile(ctl)
    _require_proof(c, ctl.source)
    graph = dot.side_by_side(c.tree, c.netlist, title=ctl.source if args.title is None else args.title)
    if fmt == "dot":
        write_text(args.output, graph)
    else:
        write_bytes(args.output, dot.render(graph, fmt, where="show"))
    return 0
