"""Every command in README.md and docs/*.md runs as written, in order, on a fresh checkout.

Commands are read from the Markdown itself, so the docs cannot drift from the code:

- in a ```sh (or ```bash) block every line is a command (a ``$ `` prompt is dropped), unless
  the block shows output: then only its ``$ `` lines are commands;
- in a block without a language (or ```console) only ``$ `` lines are commands;
- ```text blocks are synopses (``[--json]``, ``A|B``) and are not run.

A command whose documented output is a ``circuitc: error:`` line must fail with exit status 2
and print exactly that line; one whose output shows ``(exit status N)`` must exit N (a check
that finds a problem); every other command must exit 0. They run in a folder holding a
fresh copy of the checkout's examples and docs, with ``circuitc`` and ``.venv/bin/circuitc`` the
circuitc under test (run through its ``main()`` in the test's process, sparing each command an
interpreter start-up; the venv's command is also run once as a program). Long jobs get small
sizes appended (:data:`SHRINK`: the option given last wins, so the documented command is
otherwise run as written); a few commands cannot run here and are skipped for the reason in
:data:`SKIP`, and no other.
"""

from __future__ import annotations

import os
import re
import shlex
import shutil
import stat
import subprocess
import sys
from dataclasses import dataclass
from pathlib import Path

import pytest

from tests.toolchain import require_tool

ROOT = Path(__file__).resolve().parents[1]
PAGES = [ROOT / "README.md", *sorted((ROOT / "docs").glob("*.md"))]

#: options appended to a long job (only sizes; each command keeps everything it says)
SHRINK = {
    "evolve": ["--generations", "2", "--pop", "6", "--trials", "1", "--steps", "40"],
    "experiment": ["--runs", "2", "--generations", "2", "--pop", "6", "--trials", "1", "--steps", "40"],
    "run": ["--generations", "2", "--pop", "6", "--trials", "1", "--steps", "40", "--verify-trials", "2"],
    "sim": ["--trials", "10"],
    "verify": ["--trials", "2"],
    "coupling": ["--trials", "5"],
    "build-sheet": ["--trials", "5"],
}

#: (pattern in the command, why it is not run here)
SKIP = [
    (r"\bpip install\b", "installs circuitc: the test runs the checkout's own circuitc as .venv/bin/circuitc"),
    (r"python3? -m venv\b", "makes the venv: the test provides .venv/bin/circuitc"),
    (r"-m pytest\b", "the test suite itself"),
    (r"^dask (scheduler|worker)\b", "starts a Dask cluster; the executor is tested on a LocalCluster in tests/evolve"),
    (r"--scheduler tcp://HOST", "HOST stands for the user's scheduler"),
]

#: tools some documented commands need (skip the whole test locally when missing)
TOOLS = ("gcc", "m68k-linux-gnu-gcc", "dot")


@dataclass(frozen=True)
class DocCommand:
    """One documented command: where it is, the shell text, and the error line it documents (or None)."""

    page: str
    line: int
    text: str
    error: str | None
    status: int = 0

    def __str__(self) -> str:
        return f"{self.page}:{self.line}: {self.text}"


def _blocks(text: str):
    """Yield (language, first line number, lines) of every fenced block of a Markdown text."""
    lines = text.splitlines()
    i = 0
    while i < len(lines):
        m = re.match(r"^```\s*([\w-]*)", lines[i])
        if m:
            lang, start, body = m.group(1).lower(), i + 2, []
            i += 1
            while i < len(lines) and not lines[i].startswith("```"):
                body.append(lines[i])
                i += 1
            yield lang, start, body
        i += 1


def extract(page: Path) -> list[DocCommand]:
    """Return the commands of *page* in order (see the module docstring)."""
    out: list[DocCommand] = []
    name = page.relative_to(ROOT).as_posix()
    for lang, start, body in _blocks(page.read_text(encoding="utf-8")):
        if lang not in ("sh", "bash", "shell", "console", ""):
            continue
        prompted = any(line.startswith("$ ") for line in body)
        if lang in ("console", "") and not prompted:
            continue
        k = 0
        while k < len(body):
            line = body[k].rstrip()
            if prompted and not line.startswith("$ "):
                k += 1
                continue
            command = line[2:] if line.startswith("$ ") else line
            at = start + k
            k += 1
            shown = []
            while prompted and k < len(body) and not body[k].startswith("$ "):
                shown.append(body[k])
                k += 1
            if not command.strip() or command.lstrip().startswith("#"):
                continue
            error = shown[0].strip() if shown and shown[0].startswith("circuitc: error:") else None
            stated = [m for m in (re.fullmatch(r"\(exit status (\d+)\)", x.strip()) for x in shown) if m]
            out.append(DocCommand(name, at, command, error, int(stated[0].group(1)) if stated else 0))
    return out


def _skip_reason(part: str) -> str | None:
    for pattern, why in SKIP:
        if re.search(pattern, part.strip()):
            return why
    return None


def runnable_parts(command: str) -> tuple[list[list[str]], list[str]]:
    """Return (the commands to run, each as its words, sizes appended; the skipped parts with reasons)."""
    kept, skipped = [], []
    for part in re.split(r"\s*&&\s*", command):
        why = _skip_reason(part)
        if why is not None:
            skipped.append(f"{part.strip()} ({why})")
            continue
        words = shlex.split(part, comments=True)
        if len(words) >= 2 and Path(words[0]).name == "circuitc" and words[1] in SHRINK:
            words += SHRINK[words[1]]
        kept.append(words)
    return kept, skipped


def runnable(command: str) -> tuple[str | None, list[str]]:
    """Return (the shell text to run, or None when nothing is left; the skipped parts with reasons)."""
    kept, skipped = runnable_parts(command)
    return (" && ".join(shlex.join(w) for w in kept) if kept else None), skipped


_SHELL = re.compile(r"[|<>;`$*?]")


def all_commands() -> list[DocCommand]:
    """Every documented command of README.md, then docs/*.md by name."""
    return [c for page in PAGES for c in extract(page)]


def _fresh_checkout(tmp: Path) -> Path:
    work = tmp / "checkout"
    work.mkdir()
    for name in ("examples", "docs"):
        shutil.copytree(ROOT / name, work / name)
    shutil.copy(ROOT / "README.md", work / "README.md")
    bin_dir = work / ".venv" / "bin"
    bin_dir.mkdir(parents=True)
    shim = bin_dir / "circuitc"
    shim.write_text(f"#!/bin/sh\nPYTHONPATH={shlex.quote(str(ROOT))} exec {shlex.quote(sys.executable)} -m circuitc \"$@\"\n")
    shim.chmod(shim.stat().st_mode | stat.S_IXUSR)
    (bin_dir / "python").symlink_to(sys.executable)
    return work


def test_the_extractor_reads_prompts_blocks_and_documented_errors(tmp_path):
    page = tmp_path / "p.md"
    page.write_text("```sh\ncircuitc parse a.txt   # canonical\n# a comment\n```\n\n```text\ncircuitc x [--y]\n```\n\n"
                    "```\n$ circuitc check bad.txt\ncircuitc: error: bad.txt:1:2: no\n$ circuitc parse b.txt\n(PROG)\n"
                    "$ circuitc build-check m.ldr\nm.ldr: 1 problems\n(exit status 1)\n```\n")
    global ROOT
    saved, ROOT = ROOT, tmp_path
    try:
        found = extract(page)
    finally:
        ROOT = saved
    assert [(c.line, c.text, c.error, c.status) for c in found] == [
        (2, "circuitc parse a.txt   # canonical", None, 0),
        (11, "circuitc check bad.txt", "circuitc: error: bad.txt:1:2: no", 0),
        (13, "circuitc parse b.txt", None, 0),
        (15, "circuitc build-check m.ldr", None, 1)]
    assert runnable("python3 -m venv .venv && .venv/bin/pip install . && .venv/bin/circuitc run T --out run")[0] == \
        ".venv/bin/circuitc run T --out run " + " ".join(SHRINK["run"])
    assert runnable("pip install '.[dask]'")[0] is None


def _run(words: list[str], work: Path, env: dict, capsys) -> tuple[int, str, str]:
    """Run one command in *work*: a plain ``circuitc`` one through its main() in this process (the
    same code, without a second interpreter's start-up), anything else with bash."""
    from circuitc.cli.main import main

    if Path(words[0]).name == "circuitc" and words[0] in ("circuitc", ".venv/bin/circuitc") \
            and not any(_SHELL.search(w) for w in words):
        capsys.readouterr()
        status = main(words[1:])
        out, err = capsys.readouterr()
        return status, out, err
    done = subprocess.run(["bash", "-c", shlex.join(words)], cwd=work, env=env, capture_output=True, text=True,
                          timeout=300)
    return done.returncode, done.stdout, done.stderr


@pytest.mark.slow  # about a minute: every command of the README and docs/ on a fresh checkout
def test_every_documented_command_runs_as_written(tmp_path, capsys, monkeypatch):
    for tool in TOOLS:
        require_tool(tool)
    commands = all_commands()
    assert len(commands) >= 25 and {c.page for c in commands} >= {"README.md", "docs/firmware.md"}
    work = _fresh_checkout(tmp_path)
    monkeypatch.chdir(work)
    env = {**os.environ, "PATH": f"{work / '.venv' / 'bin'}{os.pathsep}{os.environ['PATH']}", "PYTHONPATH": str(ROOT)}
    ran = 0
    for c in commands:
        for words in runnable_parts(c.text)[0]:
            status, out, err = _run(words, work, env, capsys)
            ran += 1
            if c.error is not None:
                assert status == 2, f"{c}: exit {status}, documented error {c.error!r}\n{err[-2000:]}"
                assert err.strip() == c.error, f"{c}: the error is no longer the documented one:\n{err}"
            else:
                assert status == c.status, f"{c}: exit {status}, documented {c.status}\n{out[-1000:]}\n{err[-2000:]}"
    assert ran >= 20


def test_the_venv_command_runs_as_a_program(tmp_path):
    """The README's .venv/bin/circuitc, as a separate program: its --help and a documented error."""
    work = _fresh_checkout(tmp_path)
    env = {**os.environ, "PYTHONPATH": str(ROOT)}
    done = subprocess.run([".venv/bin/circuitc", "check", "examples/bad.txt"], cwd=work, env=env,
                          capture_output=True, text=True, timeout=120)
    assert done.returncode == 2
    assert done.stderr == "circuitc: error: examples/bad.txt:1:22: IR9 does not exist: a Khepera has IR0..IR7\n"


def test_docs_cite_only_files_that_ship():
    """Every relative link resolves, and no page cites a file outside the project."""
    for page in PAGES:
        text = page.read_text(encoding="utf-8")
        for target in re.findall(r"\]\(([^)\s]+)\)", text):
            if re.match(r"[a-z]+:", target) or target.startswith("#"):
                continue
            path = (page.parent / target.split("#", 1)[0]).resolve()
            assert path.exists(), f"{page.name}: link to {target} which is not in the project"
        assert not re.search(r"\b(SPEC|DESIGN)(\.md)?\b", text), f"{page.name} cites SPEC/DESIGN, not in the project"
