"""``circuitc run``: evolution to firmware in one go, stage by stage, resumable.

Stages, in order (each writes into its own folder of the run folder):

    evolve      evolve/       best.json, log.csv, checkpoint.json, fitness.png
    circuit     circuit/      simplified circuit, proof, BLIF, AIGER, Verilog, pictures
    trajectory  trajectory/   the best robot on test trials, its trajectory picture
    verify      verify/       tree, netlist and compiled host C driven in the same trials
    firmware    firmware/     C for every target, cross-compiled where the compiler is installed
    build       build/        the LEGO build sheet (robots with an evolved body)
    report      report.html   everything above on one self-contained page

A finished stage records its summary as ``<folder>/stage.json``. A stage that fails stops the
run with the one-line error; what earlier stages wrote stays, and ``--resume`` carries on from
the first unfinished stage (evolution itself resumes from its checkpoint).
"""

from __future__ import annotations

import json
from typing import Callable

from circuitc import atomic
from circuitc.errors import CircuitcError
from circuitc.pipeline import stages
from circuitc.pipeline.stages import RunContext
from circuitc.tasks.worlds import check_worlds

#: (stage name, folder, function)
STAGES: list[tuple[str, str, Callable[[RunContext], dict]]] = [
    ("evolve", "evolve", stages.stage_evolve),
    ("circuit", "circuit", stages.stage_simplify),
    ("trajectory", "trajectory", stages.stage_trajectory),
    ("verify", "verify", stages.stage_verify),
    ("transfer", "transfer", stages.stage_transfer),
    ("firmware", "firmware", stages.stage_firmware),
    ("build", "build", stages.stage_build),
    ("report", "report", stages.stage_report),
]


def run_pipeline(ctx: RunContext, resume_hint: str = "") -> dict[str, dict]:
    """Run every stage for *ctx* (skipping those finished earlier when ``ctx.resume``).

    Returns the summaries by stage name. A :class:`CircuitcError` in a stage is raised again
    as ``run: STAGE: ...`` with *resume_hint* (the command that resumes) appended.
    """
    check_worlds(ctx.evolution_task)  # a world that cannot be run is refused before the folder is made
    ctx.out.mkdir(parents=True, exist_ok=True)
    total = len(STAGES)
    for k, (name, folder, fn) in enumerate(STAGES, start=1):
        marker = ctx.out / folder / "stage.json"
        if ctx.resume:
            earlier = stages.load_summary(marker)
            if earlier is not None:
                ctx.summaries[name] = earlier
                ctx.log(f"[{k}/{total}] {name}: finished earlier, kept")
                continue
        ctx.log(f"[{k}/{total}] {name} ...")
        try:
            summary = fn(ctx)
        except CircuitcError as err:
            hint = f"; earlier stages are kept in {ctx.out}" + (f"; resume with: {resume_hint}" if resume_hint else "")
            raise CircuitcError(f"run: {name}", err.one_line() + hint) from None
        ctx.summaries[name] = summary
        (ctx.out / folder).mkdir(parents=True, exist_ok=True)
        atomic.write_text(marker, json.dumps(summary, indent=2, default=str) + "\n")
        note = summary.get("line") if isinstance(summary, dict) else None
        ctx.log(f"[{k}/{total}] {name}: {note}" if note else f"[{k}/{total}] {name}: done")
    return ctx.summaries
