"""The compiled host C as a Python object: build the core with the host compiler, load it
with ctypes, and step it like any other controller.

:class:`HostCircuit` has the controller interface the simulator and the task evaluation use
(``layout``, ``n_delays``, ``step(raw, state) -> (words, state)``), so the very C code that
goes into firmware can be driven side by side with the reference interpreter and the netlist.
"""

from __future__ import annotations

import ctypes
import os
import shutil
import subprocess
import tempfile
from pathlib import Path

import numpy as np

from circuitc import __version__
from circuitc.codegen.cemit import CoreSources
from circuitc.codegen.render import render
from circuitc.errors import CircuitcError, ToolFailed, first_error_line

#: flags of the host build (the core is C89, the host glue C99)
HOST_CFLAGS = ("-std=c99", "-O2", "-Wall", "-Wextra", "-Werror", "-fPIC", "-shared")


def host_glue(n_sensors: int) -> str:
    """Return ``circuit_host.c``, the ctypes entry points around a core with *n_sensors* inputs."""
    return render("targets/host/circuit_host.c.j2", version=__version__,
                  stride="CIRCUIT_NUM_SENSORS" if n_sensors > 0 else "1")


def host_compiler() -> str:
    """Return the host C compiler to use (``$CC`` or ``gcc``); raise when none is installed."""
    cc = os.environ.get("CC") or "gcc"
    path = shutil.which(cc)
    if not path:
        raise CircuitcError("host compiler", f"{cc} is not installed; the host build of the circuit needs a C compiler")
    return path


class HostCircuit:
    """The circuit core compiled for this machine and loaded with ctypes.

    Build with :meth:`build` from the emitted sources. ``layout`` is whatever the caller
    passes (the sensor layout of the controller); ``n_sensors``, ``n_outputs`` and
    ``n_delays`` come from the compiled library itself.
    """

    def __init__(self, library: Path, workdir: tempfile.TemporaryDirectory | None = None, layout=None,
                 suffix: str = "", lib: ctypes.CDLL | None = None):
        self._workdir = workdir  # keeps the temporary build folder alive with the object
        self.path = Path(library)
        self.lib = lib or ctypes.CDLL(str(self.path))

        def fn(name, restype, argtypes):
            f = getattr(self.lib, name + suffix)
            f.restype, f.argtypes = restype, argtypes
            return f

        self._run = fn("circuit_host_run", None, [ctypes.c_ulong, ctypes.c_void_p, ctypes.c_void_p, ctypes.c_void_p])
        self._run_sequence = fn("circuit_host_run_sequence", None,
                                [ctypes.c_ulong, ctypes.c_ulong, ctypes.c_void_p, ctypes.c_void_p])
        self._bench = fn("circuit_host_bench", ctypes.c_ulong, [ctypes.c_ulong, ctypes.c_ulong, ctypes.c_void_p])
        self.n_sensors = int(fn("circuit_host_num_sensors", ctypes.c_uint, [])())
        self.n_outputs = int(fn("circuit_host_num_outputs", ctypes.c_uint, [])())
        self.n_delays = int(fn("circuit_host_num_state_bits", ctypes.c_uint, [])())
        self.layout = layout

    @classmethod
    def build(cls, core: CoreSources, *, layout=None, cc: str | None = None,
              extra_flags: tuple[str, ...] = ()) -> "HostCircuit":
        """Compile *core* with the host compiler into a temporary shared library and load it."""
        compiler = cc or host_compiler()
        work = tempfile.TemporaryDirectory(prefix="circuitc-host-")
        folder = Path(work.name)
        (folder / "circuit.h").write_text(core.header)
        (folder / "circuit.c").write_text(core.source)
        n = _count_sensors(core.header)
        (folder / "circuit_host.c").write_text(host_glue(n))
        out = folder / "libcircuit.so"
        cmd = [compiler, *HOST_CFLAGS, *extra_flags, "circuit.c", "circuit_host.c", "-o", out.name]
        result = subprocess.run(cmd, cwd=folder, capture_output=True, text=True)
        if result.returncode != 0:
            work.cleanup()
            raise _build_failed(cmd, result.stderr)
        return cls(out, work, layout)

    @classmethod
    def build_many(cls, cores: list[CoreSources], *, layouts=None, cc: str | None = None) -> list["HostCircuit"]:
        """Compile several cores into one shared library (one compiler run) and load each.

        Each core's symbols get a suffix (``circuit_step_3``) through the preprocessor, so the
        cores themselves are the unchanged emitted files. Used where many circuits are checked.
        """
        compiler = cc or host_compiler()
        work = tempfile.TemporaryDirectory(prefix="circuitc-host-")
        folder = Path(work.name)
        unity = []
        names = ("circuit_state", "circuit_init", "circuit_step", *_HOST_SYMBOLS)
        for k, core in enumerate(cores):
            sub = folder / f"c{k}"
            sub.mkdir()
            (sub / "circuit.h").write_text(core.header)
            (sub / "circuit.c").write_text(core.source)
            (sub / "circuit_host.c").write_text(host_glue(_count_sensors(core.header)))
            unity += [f"#define {n} {n}_{k}" for n in names]
            unity += [f'#include "c{k}/circuit.c"', f'#include "c{k}/circuit_host.c"']
            unity += [f"#undef {n}" for n in names]
            unity += [f"#undef {m}" for m in ("CIRCUIT_H", "CIRCUIT_NUM_SENSORS", "CIRCUIT_NUM_OUTPUTS",
                                              "CIRCUIT_NUM_STATE_BITS")]
        (folder / "unity.c").write_text("\n".join(unity) + "\n")
        out = folder / "libcircuits.so"
        cmd = [compiler, *HOST_CFLAGS, "unity.c", "-o", out.name]
        result = subprocess.run(cmd, cwd=folder, capture_output=True, text=True)
        if result.returncode != 0:
            work.cleanup()
            raise _build_failed(cmd, result.stderr)
        lib = ctypes.CDLL(str(out))
        layouts = layouts or [None] * len(cores)
        return [cls(out, work, layouts[k], suffix=f"_{k}", lib=lib) for k in range(len(cores))]

    def step(self, raw, state=None) -> tuple[np.ndarray, np.ndarray]:
        """Run one step for n robots: ``raw[n, m]`` integers 0..1023, ``state[n, d]``.

        Returns ``(words[n] int64, next_state[n, d] bool)``, like
        :meth:`circuitc.tree.interpret.BatchInterpreter.step` with ``raw=True``.
        """
        x = np.ascontiguousarray(np.asarray(raw), dtype=np.uint16)
        if x.ndim != 2 or x.shape[1] != self.n_sensors:
            raise ValueError(f"expected raw readings of shape [n, {self.n_sensors}], got {list(x.shape)}")
        n = x.shape[0]
        if state is None:
            bits = np.zeros((n, self.n_delays), dtype=np.uint8)
        else:
            bits = np.ascontiguousarray(np.asarray(state), dtype=np.uint8).copy()
            if bits.shape != (n, self.n_delays):
                raise ValueError(f"expected a state of shape [{n}, {self.n_delays}], got {list(bits.shape)}")
        if self.n_sensors == 0:
            x = np.zeros((n, 1), dtype=np.uint16)
        words = np.zeros(n, dtype=np.uintc)
        self._run(n, x.ctypes.data, bits.ctypes.data, words.ctypes.data)
        return words.astype(np.int64), bits.astype(bool)

    def run(self, sequence) -> np.ndarray:
        """Run ``sequence[T, n, m]`` from the zero state; return the words ``[T, n]``."""
        x = np.ascontiguousarray(np.asarray(sequence), dtype=np.uint16)
        steps, n = x.shape[:2]
        if self.n_sensors == 0:
            x = np.zeros((steps, n, 1), dtype=np.uint16)
        words = np.zeros((steps, n), dtype=np.uintc)
        self._run_sequence(steps, n, x.ctypes.data, words.ctypes.data)
        return words.astype(np.int64)

    def bench(self, iterations: int, raw) -> int:
        """Call ``circuit_step`` *iterations* times in C on the vectors of ``raw[n, m]``; return a checksum."""
        x = np.ascontiguousarray(np.asarray(raw), dtype=np.uint16)
        if self.n_sensors == 0:
            x = np.zeros((x.shape[0], 1), dtype=np.uint16)
        return int(self._bench(iterations, x.shape[0], x.ctypes.data))


_HOST_SYMBOLS = ("circuit_host_num_sensors", "circuit_host_num_outputs", "circuit_host_num_state_bits",
                 "circuit_host_run", "circuit_host_run_sequence", "circuit_host_bench")


def _count_sensors(header: str) -> int:
    for line in header.splitlines():
        if line.startswith("#define CIRCUIT_NUM_SENSORS "):
            return int(line.split()[2])
    raise ValueError("circuit.h has no CIRCUIT_NUM_SENSORS")


def _build_failed(cmd: list[str], stderr: str) -> ToolFailed:
    """The error of a host build that failed: the compiler's first error line (CC picks the compiler)."""
    said = first_error_line(stderr) or "no message"
    return ToolFailed(f"host compiler {cmd[0]}", f"could not build the host test library: {said} "
                                                 f"(the compiler is $CC, else gcc)", details=stderr)
