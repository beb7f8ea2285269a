"""The external tools the stages of ``circuitc run`` use, checked before stage 1.

A missing tool either fails a stage (the verify stage needs a C compiler to build the circuit
for this machine) or makes a stage do less (without Graphviz the circuit pictures are not drawn;
without a target's cross compiler its firmware is emitted but not compiled; without g++ and
libenki-dev the Enki transfer stage is skipped). :func:`check_tools`
finds both before any work is done, so a run that would fail at stage 4 is refused at once.
"""

from __future__ import annotations

import os
import shutil
from dataclasses import dataclass

from circuitc.codegen.targets import TARGETS
from circuitc.transfer.enki import missing_packages

#: the Debian package that installs each tool
DEBIAN_PACKAGE = {
    "gcc": "gcc",
    "dot": "graphviz",
    "m68k-linux-gnu-gcc": "gcc-m68k-linux-gnu",
    "arm-linux-gnueabi-gcc": "gcc-arm-linux-gnueabi",
    "arm-none-eabi-gcc": "gcc-arm-none-eabi",
    "h8300-hms-gcc": "gcc-h8300-hms",
}


@dataclass(frozen=True)
class ToolCheck:
    """What the missing tools mean for a run: ``fatal`` stops it before stage 1, ``notes`` warn."""

    fatal: list[str]
    notes: list[str]


def _install(tools: list[str]) -> str:
    packages = sorted({DEBIAN_PACKAGE.get(t, t) for t in tools})
    return "apt-get install " + " ".join(packages)


def check_tools(stages: set[str]) -> ToolCheck:
    """Check the tools of the stages named in *stages* (those that will run); return a :class:`ToolCheck`.

    Each line names the stage, what it will not do, the missing tool and how to install it.
    """
    fatal, notes = [], []
    if "verify" in stages:
        cc = os.environ.get("CC") or "gcc"
        if shutil.which(cc) is None:
            fatal.append(f"verify: needs a C compiler to build the circuit for this machine, and {cc} is not "
                         f"installed ({_install([cc])})")
    if "circuit" in stages and shutil.which("dot") is None:
        notes.append(f"circuit: the pictures will not be drawn: Graphviz (dot) is not installed ({_install(['dot'])})")
    if "firmware" in stages:
        missing = {name: t.cc for name, t in TARGETS.items() if shutil.which(t.cc) is None}
        if missing:
            notes.append(f"firmware: {', '.join(missing)} will be emitted but not compiled: "
                         f"{', '.join(sorted(set(missing.values())))} not installed ({_install(list(missing.values()))})")
    if "transfer" in stages:
        packages = missing_packages()
        if packages:
            notes.append(f"transfer: the Enki comparison will be skipped: {', '.join(packages)} not installed "
                         f"(apt-get install {' '.join(packages)})")
    return ToolCheck(fatal, notes)
