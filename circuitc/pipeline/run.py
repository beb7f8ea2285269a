"""``circuitc run``: evolution to firmware in one go, stage by stage, resumable.

Stages, in order (each writes into its own folder of the run folder):

    evolve      evolve/       best.json, log.csv, checkpoint.json, fitness.png
    circuit     circuit/      simplified circuit, proof, BLIF, AIGER, Verilog, pictures
    trajectory  trajectory/   the best robot on test trials, its trajectory picture
    verify      verify/       tree, netlist and compiled host C driven in the same trials
    firmware    firmware/     C for every target, cross-compiled where the compiler is installed
    build       build/        the LEGO build sheet (robots with an evolved body)
    report      report.html   everything above on one self-contained page

A finished stage records its summary as ``<folder>/stage.json``, with the SHA-256 of every
file it wrote and of the summary itself. A stage that fails stops the run with the one-line
error; what earlier stages wrote stays, and ``--resume`` carries on from the first unfinished
stage (evolution itself resumes from its checkpoint). A finished stage is kept only when its summary and each of its
recorded files are still there, unchanged and readable; otherwise it runs again, and so does
every stage after it. Each stage.json also records the options it depends on
(:data:`STAGE_OPTIONS`): with another ``--kit`` or ``--verify-trials``, ``--resume`` runs again
from the first stage they change; a folder evolved with another task or seed is refused.
"""

from __future__ import annotations

import hashlib
import json
import re
from pathlib import Path
from typing import Callable

from circuitc import atomic
from circuitc.errors import CircuitcError
from circuitc.evolve.run import first_difference
from circuitc.pipeline import stages
from circuitc.pipeline.stages import RunContext
from circuitc.pipeline.tools import check_tools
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


#: a stage's files outside its own folder
EXTRA_FILES = {"report": ("report.html",)}
#: the key of stage.json that records the stage's files and their digests
FILES_KEY = "stage_files"
#: the key of stage.json that records the digest of the rest of it (the report reads it all)
SUMMARY_KEY = "summary_sha256"
#: the key of stage.json that records the run's options the stage depends on
OPTIONS_KEY = "run_options"
#: the options of :meth:`RunContext.options` each stage depends on: every stage, the task and
#: seed the robot was evolved from; the test trials and the LEGO kit only the stages they change
_EVOLVED = ("task", "seed")
STAGE_OPTIONS: dict[str, tuple[str, ...]] = {
    "evolve": _EVOLVED, "circuit": _EVOLVED, "trajectory": _EVOLVED + ("verify_trials",),
    "verify": _EVOLVED + ("verify_trials",), "transfer": _EVOLVED + ("verify_trials",), "firmware": _EVOLVED,
    "build": _EVOLVED + ("kit", "verify_trials"), "report": _EVOLVED + ("kit", "verify_trials"),
}


def summary_digest(summary: dict) -> str:
    """Return the SHA-256 of a stage summary as its stage.json holds it (keys sorted, without
    :data:`SUMMARY_KEY`)."""
    plain = json.loads(json.dumps({k: v for k, v in summary.items() if k != SUMMARY_KEY}, default=str))
    return hashlib.sha256(json.dumps(plain, sort_keys=True).encode()).hexdigest()


def _digest(path: Path) -> str:
    return hashlib.sha256(path.read_bytes()).hexdigest()


def stage_files(out: Path, name: str, folder: str) -> dict[str, str]:
    """Return ``{relative path: sha256}`` of every file stage *name* left in the run folder *out*.

    Its own folder's files (stage.json and hidden files left out) and its :data:`EXTRA_FILES`.
    """
    found: dict[str, str] = {}
    root = out / folder
    paths = sorted(p for p in root.rglob("*") if p.is_file()) if root.is_dir() else []
    paths += [out / extra for extra in EXTRA_FILES.get(name, ()) if (out / extra).is_file()]
    for path in paths:
        rel = path.relative_to(out).as_posix()
        if path.name == "stage.json" and path.parent == root or any(part.startswith(".") for part in Path(rel).parts):
            continue
        found[rel] = _digest(path)
    return found


def damaged_file(out: Path, summary: dict) -> str | None:
    """Return why a finished stage's files cannot be kept (``"PATH: missing"``), or None when all are sound.

    The summary must hash as recorded, and each file recorded in it be present, hash as recorded
    and, for JSON, parse.
    """
    files = summary.get(FILES_KEY) if isinstance(summary, dict) else None
    if not isinstance(files, dict):
        return "stage.json records no files"
    if summary.get(SUMMARY_KEY) != summary_digest(summary):
        return "stage.json: changed since the stage wrote it"
    for rel, digest in files.items():
        path = out / rel
        if not path.is_file():
            return f"{rel}: missing"
        try:
            if _digest(path) != digest:
                return f"{rel}: changed since the stage wrote it"
            if path.suffix == ".json":
                json.loads(path.read_text(encoding="utf-8"))
        except (OSError, ValueError) as err:
            return f"{rel}: unreadable ({getattr(err, 'strerror', None) or err})"
    return None


def _without_stage_prefix(text: str, name: str) -> str:
    """Drop a ``run: STAGE:`` or ``NAME:`` a stage put in front of its own error (the run adds its own)."""
    return re.sub(rf"^(?:run: [a-z-]+|{re.escape(name)}): ", "", text)


def stage_options(ctx: RunContext, name: str) -> dict:
    """Return the options stage *name* depends on (:data:`STAGE_OPTIONS`), JSON-ready."""
    return {k: v for k, v in ctx.options().items() if k in STAGE_OPTIONS[name]}


def _kept_stages(ctx: RunContext) -> tuple[dict[str, dict], dict[str, str]]:
    """Return (the summaries of the stages a resumed run keeps, why the first unsound one reruns).

    Stages are kept from the first on while their recorded files are sound and their options
    (:data:`STAGE_OPTIONS`) the same; from the first one that is not, every stage runs again. A
    run folder evolved with another task or seed is refused (CircuitcError, nothing run): its
    robot is not this run's.
    """
    kept: dict[str, dict] = {}
    if not ctx.resume:
        return kept, {}
    for name, folder, _ in STAGES:
        earlier = stages.load_summary(ctx.out / folder / "stage.json")
        if earlier is None:
            return kept, {}
        then = earlier.get(OPTIONS_KEY) if isinstance(earlier, dict) else None
        now = stage_options(ctx, name)
        if isinstance(then, dict) and then != now:
            _refuse_another_evolution(ctx, then, now)
            return kept, {name: f"its options changed ({first_difference(then, now)})"}
        problem = damaged_file(ctx.out, earlier) or _no_options(earlier)
        if problem is not None:
            return kept, {name: problem}
        kept[name] = earlier
    return kept, {}


def _refuse_another_evolution(ctx: RunContext, then: dict, now: dict) -> None:
    """Refuse to resume a run folder whose stage was made from another task or seed."""
    old = {k: then.get(k) for k in ("task", "seed")}
    new = {k: now.get(k) for k in ("task", "seed")}
    if old == new:
        return
    was = old["task"].get("name") if isinstance(old["task"], dict) else None
    name = now["task"].get("name")  # (every stage depends on the task)
    key = f"task {was}, not {name}" if was != name else first_difference(old, new)
    raise CircuitcError("--resume", f"the run in {ctx.out} was evolved with another task or seed ({key}); resume "
                                    "with the same task, options and seed, or choose another --out")


def _no_options(summary: dict) -> str | None:
    """Why a stage that recorded no options is run again (it cannot be told to be this run's)."""
    return None if isinstance(summary.get(OPTIONS_KEY), dict) else "stage.json records no options"


def run_pipeline(ctx: RunContext, resume_hint: str = "") -> dict[str, dict]:
    """Run every stage for *ctx* (skipping those finished earlier when ``ctx.resume``).

    Returns the summaries by stage name. A :class:`CircuitcError` in a stage is raised again
    as ``run: STAGE: ...`` with *resume_hint* (the command that resumes) appended.
    """
    check_worlds(ctx.evolution_task)  # a world that cannot be run is refused before the folder is made
    kept, rerun = _kept_stages(ctx)
    tools = check_tools({name for name, _, _ in STAGES if name not in kept})
    if tools.fatal:
        raise CircuitcError("run", "; ".join(tools.fatal) + "; nothing was run")
    for note in tools.notes:
        ctx.warn(f"run: {note}")
    ctx.out.mkdir(parents=True, exist_ok=True)
    total = len(STAGES)
    for k, (name, folder, fn) in enumerate(STAGES, start=1):
        marker = ctx.out / folder / "stage.json"
        if name in kept:
            ctx.summaries[name] = kept[name]
            ctx.log(f"[{k}/{total}] {name}: finished earlier, kept")
            continue
        if name in rerun:
            ctx.log(f"[{k}/{total}] {name}: finished earlier, but {rerun[name]}: running it again")
        ctx.log(f"[{k}/{total}] {name} ...")
        try:
            summary = fn(ctx)
        except CircuitcError as err:
            hint = f"; earlier stages are kept in {ctx.out}" + (f"; resume with: {resume_hint}" if resume_hint else "")
            raise CircuitcError(f"run: {name}", _without_stage_prefix(err.one_line(), name) + hint) from None
        (ctx.out / folder).mkdir(parents=True, exist_ok=True)
        summary = {**summary, OPTIONS_KEY: stage_options(ctx, name), FILES_KEY: stage_files(ctx.out, name, folder)}
        summary[SUMMARY_KEY] = summary_digest(summary)
        ctx.summaries[name] = summary
        atomic.write_text(marker, json.dumps(summary, indent=2, default=str) + "\n")
        line = summary.get("line") if isinstance(summary, dict) else None
        ctx.log(f"[{k}/{total}] {name}: {line}" if line else f"[{k}/{total}] {name}: done")
    return ctx.summaries
