"""Running the targets' compilers: compile checks and object sizes.

A check compiles, never links: the core (``circuit.c``) as strict C89 with warnings as
errors, and the glue with warnings as errors against the SDK whose root folder is given (the
vendor's, or a stand-in tree of ``tests/sdk_stubs`` with the same layout): every include
folder comes from that root, as the SDK's own build system derives it. Object sizes come from the
binutils ``size -A`` of the same cross toolchain, section by section.
"""

from __future__ import annotations

import shutil
import subprocess
import tempfile
from dataclasses import dataclass, field
from pathlib import Path
from typing import Mapping, Sequence

from circuitc.codegen.targets import Target


@dataclass(frozen=True)
class ObjectReport:
    """One compiled file: the command, whether it succeeded, its diagnostics and section sizes."""

    source: str
    command: tuple[str, ...]
    ok: bool
    stderr: str
    sections: dict[str, int] = field(default_factory=dict)

    @property
    def text(self) -> int | None:
        """Bytes of code: ``.text`` and its subsections (``.text.startup``); None when not compiled."""
        if not self.ok:
            return None
        return sum(v for k, v in self.sections.items() if k == ".text" or k.startswith(".text."))

    def as_dict(self) -> dict:
        """Return the report for JSON output."""
        return {"source": self.source, "ok": self.ok, "command": " ".join(self.command),
                "sections": self.sections, "stderr": self.stderr.strip()}


def tool_available(name: str) -> bool:
    """True when the executable *name* is on PATH."""
    return shutil.which(name) is not None


def section_sizes(size_tool: str, obj: Path) -> dict[str, int]:
    """Return ``{section: bytes}`` of the object *obj* from ``size -A`` (empty sections omitted)."""
    result = subprocess.run([size_tool, "-A", str(obj)], capture_output=True, text=True)
    if result.returncode != 0:
        raise RuntimeError(f"{size_tool} failed on {obj}: {result.stderr.strip()}")
    sizes = {}
    for line in result.stdout.splitlines():
        parts = line.split()
        if len(parts) >= 2 and parts[0].startswith(".") and parts[1].isdigit():
            if int(parts[1]) and not parts[0].startswith((".comment", ".note", ".debug", ".ARM.attributes")):
                sizes[parts[0]] = int(parts[1])
    return sizes


def compile_object(target: Target, folder: Path, source: str, flags: Sequence[str],
                   include_dirs: Sequence[Path] = ()) -> ObjectReport:
    """Compile ``folder/source`` with the target's compiler to an object; measure it."""
    obj = Path(source).with_suffix(".o").name
    cmd = (target.cc, *flags, *[f"-I{d}" for d in include_dirs], "-c", source, "-o", obj)
    result = subprocess.run(cmd, cwd=folder, capture_output=True, text=True)
    if result.returncode != 0:
        return ObjectReport(source, cmd, False, result.stderr)
    sizes = section_sizes(target.size_tool, folder / obj) if tool_available(target.size_tool) else {}
    return ObjectReport(source, cmd, True, result.stderr, sizes)


@dataclass(frozen=True)
class CheckReport:
    """The outcome of a target's compile check."""

    target: str
    compiler: str
    status: str  # "ok", "failed", "skipped"
    reason: str = ""
    objects: tuple[ObjectReport, ...] = ()

    @property
    def ok(self) -> bool:
        """True when every compiled file compiled."""
        return self.status == "ok"

    def object(self, source: str) -> ObjectReport | None:
        """Return the report of *source* (``circuit.c``, ``main.c``), if compiled."""
        for o in self.objects:
            if o.source == source:
                return o
        return None

    def as_dict(self) -> dict:
        """Return the report for JSON output (sizes per file and section)."""
        return {"target": self.target, "compiler": self.compiler, "status": self.status, "reason": self.reason,
                "objects": {o.source: o.as_dict() for o in self.objects}}


def check_target(target: Target, files: Mapping[str, str], sdk_root: Path | None = None,
                 glue: bool = True) -> CheckReport:
    """Compile the core and (with the SDK unpacked at *sdk_root*) the glue of *files*.

    *sdk_root* is the SDK's root folder as its users unpack it (a brickOS tree, the nxtOSEK
    root, the ev3dev-c root, the built libkhepera root, the KOS folder) or a stand-in with the same layout;
    the include folders come from :meth:`Target.include_dirs`, and the files the SDK's build
    would generate (:attr:`Target.check_files`) are written beside the sources. The core needs
    no SDK; the glue is compiled only when *sdk_root* is given (else the report says so).
    Returns ``status="skipped"`` when the target's compiler is not installed.
    """
    if not tool_available(target.cc):
        return CheckReport(target.name, target.cc, "skipped", f"{target.cc} is not installed")
    with tempfile.TemporaryDirectory(prefix=f"circuitc-{target.name}-") as tmp:
        folder = Path(tmp)
        for name, text in files.items():
            (folder / name).write_text(text)
        reports = [compile_object(target, folder, "circuit.c", target.core_flags)]
        reason = ""
        if glue:
            if sdk_root is None and target.name != "host":
                reason = "glue not compiled: no SDK given (--sdk ROOT)"
            else:
                includes = target.include_dirs(Path(sdk_root).resolve()) if sdk_root else ()
                for name, text in target.check_files.items():
                    (folder / name).write_text(text)
                for source in target.glue_files:
                    reports.append(compile_object(target, folder, source, target.all_glue_flags, includes))
    status = "ok" if all(r.ok for r in reports) else "failed"
    return CheckReport(target.name, target.cc, status, reason, tuple(reports))
