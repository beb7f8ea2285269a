"""The generated Makefiles, run with ``make -n`` against the stand-in SDK roots.

Each target's Makefile must call its cross compiler (GNU make's own ``CC=cc`` must not win),
go through the SDK's own make fragments where the SDK has them (brickOS's Makefile.common and
Makefile.user, nxtOSEK's ecrobot.mak and tool_gcc.mak), and name the real outputs.
"""

from __future__ import annotations

import os
import re
import subprocess
from pathlib import Path

import pytest

from circuitc.codegen.firmware import build_firmware, write_firmware
from circuitc.codegen.netlist import compile_for_firmware
from circuitc.codegen.targets import TARGETS
from circuitc.tree import parse
from tests.toolchain import require_tool

STUBS = Path(__file__).resolve().parent.parent / "sdk_stubs"
TREE = "(PROG (> IR 0.1 0.5) (NOT (> IR 0.5 0.2)))"

#: the compiler each Makefile must call when nothing is set on the command line
DEFAULT_CC = {"rcx": "h8300-hms-gcc", "nxt": "arm-none-eabi-gcc", "ev3": "arm-linux-gnueabi-gcc",
              "khepera4": "arm-angstrom-linux-gnueabi-gcc", "khepera": "m68k-elf-gcc", "host": "gcc"}


def firmware_folder(tmp_path: Path, name: str) -> Path:
    """Write the firmware of TREE for target *name* into a fresh folder; return it."""
    out = tmp_path / name
    write_firmware(build_firmware(compile_for_firmware(parse(TREE)).ir, TARGETS[name]), out)
    return out


def make_n(folder: Path, *args: str) -> str:
    """Return what ``make -n ARGS`` would run in *folder*, with CC and friends unset in the
    environment (so only make's built-in defaults and the Makefile decide)."""
    require_tool("make")
    env = {k: v for k, v in os.environ.items() if k not in ("CC", "OBJCOPY", "CFLAGS", "MAKEFLAGS")}
    r = subprocess.run(["make", "-n", *args], cwd=folder, capture_output=True, text=True, env=env)
    assert r.returncode == 0, r.stdout + r.stderr
    return r.stdout


def compile_lines(text: str) -> list[str]:
    """The command lines of *text* that compile a C file of the firmware."""
    return [line for line in text.splitlines()
            if re.search(r"(^|\s)(main|circuit)\.c(\s|$)", line) and re.search(r"\s-[co]\s", line)]


def compiler_of(line: str) -> str:
    """The program a command line runs (quotes dropped, a leading path kept)."""
    return line.split()[0].strip('"')


def sdk_args(name: str) -> list[str]:
    """The Makefile variable pointing at the stand-in SDK root of *name*."""
    target = TARGETS[name]
    return [f"{target.sdk_var}={STUBS / name}"] if target.sdk_var else []


@pytest.mark.parametrize("name", list(TARGETS))
@pytest.mark.parametrize("goal", ["", "check"])
def test_make_n_calls_the_cross_compiler_not_the_host_cc(tmp_path, name, goal):
    folder = firmware_folder(tmp_path, name)
    text = make_n(folder, *([goal] if goal else []), *sdk_args(name))
    lines = compile_lines(text)
    assert lines, text
    for line in lines:
        assert Path(compiler_of(line)).name == DEFAULT_CC[name], line


@pytest.mark.parametrize("name", ["ev3", "khepera4", "khepera"])
def test_cc_on_the_command_line_still_wins(tmp_path, name):
    folder = firmware_folder(tmp_path, name)
    cc = TARGETS[name].cc
    for line in compile_lines(make_n(folder, "check", f"CC={cc}", *sdk_args(name))):
        assert compiler_of(line) == cc


def test_khepera4_program_is_built_with_the_cpu_flags_from_the_libkhepera_build(tmp_path):
    """libkhepera builds into build-<target system>/include and /lib (K-Team's template
    Makefile); the Makefile finds that folder under LIBKHEPERA_ROOT."""
    folder = firmware_folder(tmp_path, "khepera4")
    build = STUBS / "khepera4" / "build-khepera-3.18.18-custom"
    link = next(line for line in compile_lines(make_n(folder, *sdk_args("khepera4"))) if "-lkhepera" in line)
    assert " ".join(TARGETS["khepera4"].cpu_flags) in link
    assert f"-I{build}/include" in link and f"-L{build}/lib" in link
    assert TARGETS["khepera4"].include_dirs(STUBS / "khepera4") == (build / "include",)


def test_khepera_objcopy_follows_the_compiler(tmp_path):
    folder = firmware_folder(tmp_path, "khepera")
    assert "m68k-elf-objcopy -O srec circuit.elf circuit.s37" in make_n(folder)
    assert "m68k-linux-gnu-objcopy -O srec" in make_n(folder, "CC=m68k-linux-gnu-gcc")


def makefile_list(folder: Path, *args: str) -> list[str]:
    """The makefiles make read (its MAKEFILE_LIST), from ``make -n -p``."""
    text = make_n(folder, "-p", *args)
    for line in text.splitlines():
        if line.startswith("MAKEFILE_LIST :="):
            return line.split(":=", 1)[1].split()
    raise AssertionError("no MAKEFILE_LIST in make -p")


def test_rcx_builds_through_brickos_makefile_common_and_user(tmp_path):
    folder = firmware_folder(tmp_path, "rcx")
    root = STUBS / "rcx"
    read = [Path(p).resolve() for p in makefile_list(folder, *sdk_args("rcx"))]
    assert read[1:] == [root / "Makefile.common", root / "Makefile.user"]
    text = make_n(folder, *sdk_args("rcx"))
    assert f"-I{root}/boot" in text  # CINC += from Makefile.user: config.h
    assert f"{root}/util/makelx circuit.ds1 circuit.ds2 circuit.lx" in text
    assert f"-T {root}/boot/brickOS.lds" in text
    assert "circuit.o main.o -lc -lmint -lfloat -lc++" in text


def test_nxt_builds_circuit_rxe_through_ecrobot_mak(tmp_path):
    folder = firmware_folder(tmp_path, "nxt")
    root = STUBS / "nxt"
    read = [Path(p).resolve() for p in makefile_list(folder, *sdk_args("nxt"))]
    assert read[1:] == [root / "ecrobot" / "ecrobot.mak", root / "ecrobot" / "tool_gcc.mak"]
    text = make_n(folder, *sdk_args("nxt"))
    assert "sg.exe ./circuit.oil" in text  # kernel_cfg.c and kernel_id.h from the OIL
    assert "-O binary circuit_rxe.elf circuit.rxe" in text and "circuit_rxe.rxe" not in text
    main_line = next(line for line in compile_lines(text) if "main.c" in line)
    main_line = main_line.replace("//", "/")
    dirs = TARGETS["nxt"].include_dirs(root)
    assert len(dirs) == 13 and all(re.search(rf"(\s|-I){re.escape(str(d))}\s", main_line) for d in dirs), main_line


def test_nxt_root_is_read_from_nxtosek_not_nxtosek_root(tmp_path):
    folder = firmware_folder(tmp_path, "nxt")
    text = (folder / "Makefile").read_text()
    assert "include $(NXTOSEK)/ecrobot/ecrobot.mak" in text and "NXTOSEK_ROOT" not in text
    assert "ROOT = $(NXTOSEK)" in text


def test_ev3_flags_select_ev3dev_c_local_access():
    """ev3dev-c uses the brick's sysfs only when __ARM_ARCH_4T__ is defined; the target's
    CPU flags define it (plain -mcpu=arm926ej-s does not)."""
    cc = require_tool(TARGETS["ev3"].cc)

    def defines(flags):
        r = subprocess.run([cc, *flags, "-dM", "-E", "-x", "c", "/dev/null"], capture_output=True, text=True)
        return r.stdout

    assert "__ARM_ARCH_4T__" in defines(TARGETS["ev3"].cpu_flags)
    assert "__ARM_ARCH_4T__" not in defines(["-mcpu=arm926ej-s"])


def test_ev3_program_links_statically_so_that_the_bricks_older_glibc_runs_it(tmp_path):
    # ev3dev (Debian 9) has glibc 2.24: a dynamic link by a newer cross compiler asks for symbol versions it lacks
    cc = "arm-linux-gnueabi-gcc"
    require_tool(cc)
    require_tool("arm-linux-gnueabi-readelf")
    require_tool("arm-linux-gnueabi-ar")
    target = TARGETS["ev3"]
    root = tmp_path / "ev3dev-c"
    (root / "lib").mkdir(parents=True)
    fake = Path(__file__).resolve().parent / "fakes"
    subprocess.run([cc, *target.cpu_flags, "-std=gnu99", "-I", str(fake), "-I", str(STUBS / "ev3" / "source" / "ev3"),
                    "-c", str(fake / "ev3.c"), "-o", str(tmp_path / "fake.o")], check=True)
    subprocess.run(["arm-linux-gnueabi-ar", "rcs", str(root / "lib" / "libev3dev-c.a"), str(tmp_path / "fake.o")],
                   check=True)
    (root / "source").symlink_to(STUBS / "ev3" / "source")
    folder = firmware_folder(tmp_path, "ev3")
    env = {k: v for k, v in os.environ.items() if k not in ("CC", "CFLAGS", "LDFLAGS", "MAKEFLAGS")}
    done = subprocess.run(["make", f"EV3DEV_C={root}"], cwd=folder, env=env, capture_output=True, text=True)
    assert done.returncode == 0, done.stderr
    elf = subprocess.run(["arm-linux-gnueabi-readelf", "-h", "-d", "-l", str(folder / "circuit")],
                         capture_output=True, text=True, check=True).stdout
    assert "There is no dynamic section" in elf and "INTERP" not in elf
    assert "Machine:                           ARM" in elf
