"""``circuitc bench [NAME] [--json] [--quick]``: run benchmarks, print ratios against baselines."""

from __future__ import annotations

import json
import os
import platform
import sys

from circuitc import bench
from circuitc.cli import options
from circuitc.errors import CircuitcError


def register(subparsers) -> None:
    """Add the ``bench`` command to *subparsers*."""
    p = subparsers.add_parser("bench", help="measure speed against baselines run side by side")
    p.add_argument("name", nargs="?", type=options.nonempty, help=f"one of: {', '.join(bench.BENCHMARKS)} (default: all)")
    p.add_argument("--json", action="store_true", help="print the rows as JSON")
    p.add_argument("--quick", action="store_true", help="small problem sizes (a smoke run)")
    p.set_defaults(func=run)


def machine_description() -> str:
    """Return a one-line description of this machine for benchmark reports."""
    cpu = platform.processor() or platform.machine()
    try:
        with open("/proc/cpuinfo", encoding="utf-8") as info:
            for line in info:
                if line.startswith("model name"):
                    cpu = f"{line.split(':', 1)[1].strip()} ({platform.machine()})"
                    break
    except OSError:
        pass
    return f"{cpu}, {os.cpu_count()} CPUs, Python {platform.python_version()}"


def run(args) -> int:
    """Run the chosen benchmark (or all present) and print a table or JSON; return 0."""
    names = _chosen(args.name) if args.name else bench.available()
    skipped = {name: why for name in names if (why := bench.missing_requirement(name)) is not None}
    rows = []
    left_out: list[tuple[str, str, str]] = []  # (benchmark, case, why): rows a benchmark that runs leaves out here
    for name in names:
        if name not in skipped:
            rows.extend(bench.run_benchmark(name, quick=args.quick))
            left_out.extend((name, case, why) for case, why in bench.missing_rows(name).items())
    if args.json:
        json.dump({"machine": machine_description(), "rows": [r.as_dict() for r in rows],
                   "skipped": [{"benchmark": n, "reason": why} for n, why in skipped.items()]
                   + [{"benchmark": n, "case": case, "reason": why} for n, case, why in left_out]},
                  sys.stdout, indent=2)
        sys.stdout.write("\n")
        return 0
    _print_table(rows, left_out, skipped)
    return 0


def _chosen(name: str) -> list[str]:
    """The one benchmark *name* as a list; raises CircuitcError when it is unknown or cannot run here."""
    if name not in bench.BENCHMARKS:
        raise CircuitcError("bench", f"unknown benchmark {name!r}; choose from {', '.join(bench.BENCHMARKS)}")
    if name not in bench.available():
        raise CircuitcError("bench", f"benchmark {name!r} is not available in this installation")
    why = bench.missing_requirement(name)
    if why is not None:
        raise CircuitcError(f"bench {name}", why)
    return [name]


def _print_table(rows: list, left_out: list[tuple[str, str, str]], skipped: dict[str, str]) -> None:
    """Print the machine, one line per row (value, baseline, ratio), then what was skipped."""
    print(f"machine: {machine_description()}")
    header = ("benchmark", "case", "circuitc", "baseline", "ratio")
    table = [header]
    for r in rows:
        base = f"{r.baseline:.4g} {r.unit} ({r.baseline_name})" if r.baseline is not None else "-"
        ratio = f"{r.ratio:.2f}x" if r.ratio is not None else "-"
        table.append((r.benchmark, r.case, f"{r.value:.4g} {r.unit}", base, ratio + (f"  {r.note}" if r.note else "")))
    widths = [max(len(row[i]) for row in table) for i in range(len(header))]
    for row in table:
        print("  ".join(cell.ljust(w) for cell, w in zip(row, widths)).rstrip())
    for name, case, why in left_out:
        print(f"{name}: row {case!r} skipped: {why}")
    for name, why in skipped.items():
        print(f"{name}: skipped: {why}")
