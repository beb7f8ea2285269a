"""Build and run the Enki program: the robot's ``circuit.c`` driving a robot in Enki.

:func:`build_program` renders ``templates/enki/transfer.cpp.j2`` around the circuit's emitted
core, with the Khepera firmware's own reading conversion (the target's scale function, the C
that goes into its ``main.c``) and its motor table in BIOS units, and compiles it with the
system's ``g++`` against Debian's ``libenki-dev``. :class:`EnkiProgram` feeds it a scenario
(:mod:`circuitc.transfer.scenario`) and parses what it prints.
"""

from __future__ import annotations

import shutil
import subprocess
import tempfile
from dataclasses import dataclass
from fractions import Fraction
from pathlib import Path

import numpy as np

from circuitc import __version__
from circuitc.codegen.cemit import emit_core
from circuitc.codegen.ir import CircuitIR
from circuitc.codegen.motors import scale_table
from circuitc.codegen.render import render
from circuitc.codegen.targets import get_target
from circuitc.errors import CircuitcError, ToolFailed, first_error_line

#: the Debian package holding Enki's headers and library
ENKI_PACKAGE = "libenki-dev"
#: where libenki-dev puts the headers (checked before building)
ENKI_HEADER = Path("/usr/include/enki/PhysicalEngine.h")
#: where the linker finds ``-lenki`` (Debian puts it in /usr/lib)
ENKI_LIBRARIES = (Path("/usr/lib/libenki.so"), Path("/usr/lib/x86_64-linux-gnu/libenki.so"),
                  Path("/usr/local/lib/libenki.so"))
#: the firmware whose reading and motor conversion the program uses
CONVERSION_TARGET = "khepera"
CXXFLAGS = ("-std=c++11", "-O2", "-Wall", "-Wno-unused-function")


def enki_available() -> bool:
    """True when g++, gcc and libenki-dev's headers and library are installed."""
    return not missing_packages()


def missing_packages() -> list[str]:
    """Return the Debian packages the Enki program needs that are not installed, [] when none.

    ``libenki-dev`` when its header or library is absent, ``g++`` / ``gcc`` when the compiler is.
    """
    missing = []
    if not ENKI_HEADER.is_file() or not any(p.is_file() for p in ENKI_LIBRARIES):
        missing.append(ENKI_PACKAGE)
    missing += [tool for tool in ("g++", "gcc") if shutil.which(tool) is None]
    return missing


def enki_missing() -> str | None:
    """Return why the Enki program cannot be built here (one line naming the package), or None."""
    return _missing()


def _missing() -> str | None:
    missing = missing_packages()
    if ENKI_PACKAGE in missing:
        return f"Enki is not installed: install the Debian package {ENKI_PACKAGE} (apt-get install {ENKI_PACKAGE})"
    for tool in missing:
        return f"{tool} is not installed; the Enki program is built with the system's g++ and gcc"
    return None


def require_enki() -> None:
    """Raise :class:`CircuitcError` (one line naming the package) when Enki cannot be built against."""
    why = _missing()
    if why:
        raise CircuitcError("--sim enki", why)


@dataclass(frozen=True)
class Wiring:
    """Circuit input ``index`` reads Enki sensor ``sensor`` of the robot's list."""

    index: int
    sensor: int


def program_source(ir: CircuitIR, wiring: list[Wiring], table, title: str = "",
                   top_speed_cm_s: float = 7.5) -> str:
    """Return the C++ source of the Enki program for *ir* (the text of ``enki_transfer.cpp``).

    *wiring* says which Enki sensor feeds each circuit input the circuit reads; *table* is the
    normalized motor table, scaled to the Khepera firmware's BIOS units exactly as its
    ``main.c`` holds them; one unit is ``top_speed_cm_s / full_scale`` cm/s on the robot.
    """
    target = get_target(CONVERSION_TARGET)
    mode = target.modes[target.default_modes["IR"]]
    name = "scale_" + mode.name.replace("-", "_")  # the name the firmware's main.c gives it
    rows = scale_table([(Fraction(l), Fraction(r)) for l, r in table], target.motors)
    unit = float(Fraction(top_speed_cm_s).limit_denominator(10**9) / target.motors.full_scale)
    return render("enki/transfer.cpp.j2", version=__version__, title=title or ir.source,
                  conversion_target=target.name, motor_units=target.motors.unit,
                  rows=[{"left": r.left, "right": r.right} for r in rows], motor_unit_cm_s=repr(unit),
                  scale_functions=[mode.scale.c_function(name)], scale_notes=[f"{name}: {mode.scale.describe()}"],
                  wires=[{"index": w.index, "sensor": w.sensor, "scale": name} for w in wiring],
                  raw_len=max(ir.n_sensors, 1))


class EnkiProgram:
    """The compiled Enki program in a temporary folder; :meth:`run` feeds it a scenario."""

    def __init__(self, folder: tempfile.TemporaryDirectory, exe: Path):
        self._folder = folder  # keeps the build alive with the object
        self.exe = exe

    def run(self, scenario: str, timeout: float = 600.0) -> str:
        """Run the program on *scenario* (text); return what it printed."""
        res = subprocess.run([str(self.exe)], input=scenario, capture_output=True, text=True, timeout=timeout)
        if res.returncode != 0:
            raise RuntimeError(f"the Enki program failed (status {res.returncode}): {res.stderr.strip()}")
        return res.stdout


def build_program(ir: CircuitIR, wiring: list[Wiring], table, *, title: str = "",
                  top_speed_cm_s: float = 7.5) -> EnkiProgram:
    """Compile the Enki program for *ir* (see :func:`program_source`); return it ready to run."""
    require_enki()
    work = tempfile.TemporaryDirectory(prefix="circuitc-enki-")
    folder = Path(work.name)
    core = emit_core(ir, title=title)
    (folder / "circuit.h").write_text(core.header)
    (folder / "circuit.c").write_text(core.source)
    (folder / "enki_transfer.cpp").write_text(program_source(ir, wiring, table, title, top_speed_cm_s))
    steps = [["gcc", "-std=c89", "-O2", "-c", "circuit.c", "-o", "circuit.o"],
             ["g++", *CXXFLAGS, "-I/usr/include/enki", "enki_transfer.cpp", "circuit.o", "-lenki", "-o",
              "enki_transfer"]]
    for cmd in steps:
        res = subprocess.run(cmd, cwd=folder, capture_output=True, text=True)
        if res.returncode != 0:
            work.cleanup()
            raise ToolFailed(cmd[0], f"building the Enki program failed: {first_error_line(res.stderr) or 'no message'}",
                             details=res.stderr)
    return EnkiProgram(work, folder / "enki_transfer")


@dataclass(frozen=True)
class EnkiTrials:
    """What the program reported, per trial: bump steps, path length (m), coverage, box moved (m),
    steps pushing the box, commands issued, poses ``[trials, T+1, 3]`` (m, rad) when asked, and its
    own timing (robot-steps simulated, seconds)."""

    bump_steps: np.ndarray
    distance: np.ndarray
    coverage: np.ndarray
    box_distance: np.ndarray
    box_steps: np.ndarray
    commands: list[list[int]]
    poses: np.ndarray | None
    robot_steps: int
    seconds: float


def parse_trials(text: str, trials: int, steps: int, poses: bool) -> EnkiTrials:
    """Parse the program's output of a ``trials`` scenario (lengths back to metres)."""
    rows = {}
    commands = {}
    pose = np.zeros((trials, steps + 1, 3)) if poses else None
    timing = (0, 0.0)
    for line in text.splitlines():
        parts = line.split()
        if not parts:
            continue
        if parts[0] == "trial":
            rows[int(parts[1])] = [float(v) for v in parts[2:]]
        elif parts[0] == "commands":
            commands[int(parts[1])] = [int(v) for v in parts[2:]]
        elif parts[0] == "pose" and pose is not None:
            t, k = int(parts[1]), int(parts[2])
            pose[t, k] = (float(parts[3]) / 100.0, float(parts[4]) / 100.0, float(parts[5]))
        elif parts[0] == "timing":
            timing = (int(parts[1]), float(parts[2]))
    if sorted(rows) != list(range(trials)):
        raise RuntimeError(f"the Enki program reported {len(rows)} of {trials} trials")
    data = np.array([rows[t] for t in range(trials)])
    return EnkiTrials(bump_steps=data[:, 0].astype(np.int64), distance=data[:, 1] / 100.0, coverage=data[:, 2],
                      box_distance=data[:, 3] / 100.0, box_steps=data[:, 4].astype(np.int64),
                      commands=[commands.get(t, []) for t in range(trials)], poses=pose,
                      robot_steps=timing[0], seconds=timing[1])


def parse_probes(text: str) -> np.ndarray:
    """Parse a ``probe`` scenario's output: the sensors' values ``[probes, sensors]`` (Enki units)."""
    out = [[float(v) for v in line.split()[2:]] for line in text.splitlines() if line.startswith("probe ")]
    return np.array(out)
