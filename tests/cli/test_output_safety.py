"""Output safety: what commands refuse to replace, run-folder locks, foreign folders, temporary
files after a kill, and Ctrl-C.

Each refusal is one line on stderr, exit status 2, with the refused path left as it was.
"""

from __future__ import annotations

import json
import os
import signal
import stat
import subprocess
import sys
import time
from pathlib import Path

import pytest

from circuitc import outputs
from circuitc.cli.main import main
from tests.cli.signals import default_sigint

ROOT = Path(__file__).resolve().parents[2]
PAPER = str(ROOT / "examples" / "paper-robot.json")
TINY = ["--generations", "1", "--pop", "4", "--islands", "1", "--trials", "1", "--steps", "10", "--quiet"]
#: a run long enough to be interrupted part-way (each generation is checkpointed)
LONG = ["--generations", "400", "--pop", "6", "--islands", "1", "--trials", "1", "--steps", "20", "--quiet"]


def _one_line_error(capsys, *parts: str) -> str:
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and err.startswith("circuitc: error: "), err
    for part in parts:
        assert part in err, err
    return err


def _circuitc(*argv: str, cwd: Path, **kw) -> subprocess.Popen:
    env = {**os.environ, "PYTHONPATH": str(ROOT)}
    return subprocess.Popen([sys.executable, "-m", "circuitc", *argv], cwd=cwd, env=env, text=True,
                            stdout=subprocess.PIPE, stderr=subprocess.PIPE, preexec_fn=default_sigint, **kw)


def _checkpointed_generation(folder: Path) -> int:
    try:
        return json.loads((folder / "checkpoint.json").read_text())["generation"]
    except (OSError, ValueError, KeyError):
        return 0


def _wait_for_generation(folder: Path, generation: int = 1, seconds: float = 120.0) -> None:
    deadline = time.monotonic() + seconds
    while _checkpointed_generation(folder) < generation:
        assert time.monotonic() < deadline, f"{folder} never reached generation {generation}"
        time.sleep(0.02)


def _temporaries(folder: Path) -> list[Path]:
    return [p for p in folder.rglob("*.tmp")]


# ---------------------------------------------------------------- files: devices, links, stdout

def test_a_device_node_is_never_replaced(capsys):
    before = os.stat("/dev/null")
    assert main(["export", PAPER, "--format", "blif", "-o", "/dev/null"]) == 2
    _one_line_error(capsys, "/dev/null", "character device", "not a regular file")
    after = os.stat("/dev/null")
    assert stat.S_ISCHR(after.st_mode) and after.st_rdev == before.st_rdev and after.st_ino == before.st_ino


def test_a_fifo_is_never_replaced(tmp_path, capsys):
    fifo = tmp_path / "pipe"
    os.mkfifo(fifo)
    assert main(["show", PAPER, "-o", str(fifo), "--format", "dot"]) == 2
    _one_line_error(capsys, "a pipe")
    assert stat.S_ISFIFO(os.lstat(fifo).st_mode)


@pytest.mark.parametrize("points_at", ["file", "/proc/self/fd/1"])
def test_a_symlink_is_never_replaced(tmp_path, capsys, points_at):
    real = tmp_path / "real.v"
    real.write_text("keep me\n")
    link = tmp_path / "brain.v"
    link.symlink_to(real if points_at == "file" else points_at)
    assert main(["export", PAPER, "--format", "verilog", "-o", str(link)]) == 2
    _one_line_error(capsys, "symbolic link")
    assert link.is_symlink() and real.read_text() == "keep me\n"


def test_an_output_folder_that_is_a_symlink_or_a_device_is_refused(tmp_path, capsys):
    (tmp_path / "real").mkdir()
    (tmp_path / "link").symlink_to(tmp_path / "real")
    assert main(["compile", PAPER, "-t", "host", "-o", str(tmp_path / "link")]) == 2
    _one_line_error(capsys, "symbolic link")
    assert main(["evolve", "obstacle-avoidance", "--out", "/dev/null", *TINY]) == 2
    _one_line_error(capsys, "/dev/null", "not a folder")
    assert list((tmp_path / "real").iterdir()) == []


def test_dash_writes_to_standard_output(tmp_path, capsys, monkeypatch):
    monkeypatch.chdir(tmp_path)
    assert main(["export", PAPER, "--format", "blif", "-o", "-"]) == 0
    out = capsys.readouterr().out
    assert out.lstrip().startswith("#") and ".model circuit" in out and out.rstrip().endswith(".end")
    assert list(tmp_path.iterdir()) == []  # no file called '-'


def test_missing_parent_folders_are_created(tmp_path, capsys):
    target = tmp_path / "a" / "b" / "brain.blif"
    assert main(["export", PAPER, "--format", "blif", "-o", str(target)]) == 0
    assert target.read_text().startswith("#")


# ---------------------------------------------------------------- folders: foreign, locks

@pytest.mark.parametrize("argv", [
    ["evolve", "obstacle-avoidance", "--out", "{dir}", *TINY],
    ["experiment", "obstacle-avoidance", "--runs", "1", "--out", "{dir}", *TINY],
    ["run", "obstacle-avoidance", "--out", "{dir}", *TINY],
    ["compile", PAPER, "-t", "host", "-o", "{dir}"],
    ["build-sheet", PAPER, "--kit", "nxt", "--multiplexer", "--no-resim", "-o", "{dir}"],
    ["coupling", str(ROOT / "examples" / "evolved-coevolve-obstacle-avoidance.json"), "--trials", "1",
     "--steps", "5", "--sizes", "10", "--bases", "8", "--radii", "1", "--out", "{dir}"],
], ids=lambda a: a[0])
def test_a_foreign_folder_is_refused_unless_forced(tmp_path, capsys, argv):
    foreign = tmp_path / "photos"
    foreign.mkdir()
    (foreign / "holiday.jpg").write_bytes(b"\xff\xd8 not ours")
    argv = [a.replace("{dir}", str(foreign)) for a in argv]
    assert main(argv) == 2
    _one_line_error(capsys, "photos", "not empty", "--force")
    assert [p.name for p in foreign.iterdir()] == ["holiday.jpg"]


def test_force_writes_into_a_foreign_folder_and_a_folder_of_the_same_command_is_reused(tmp_path, capsys):
    foreign = tmp_path / "fw"
    foreign.mkdir()
    (foreign / "notes.txt").write_text("mine\n")
    assert main(["compile", PAPER, "-t", "host", "-o", str(foreign), "--force"]) == 0
    assert (foreign / "notes.txt").read_text() == "mine\n" and (foreign / "circuit.c").exists()
    assert outputs.folder_command(foreign) == "compile"
    assert main(["compile", PAPER, "-t", "host", "-o", str(foreign)]) == 0  # ours now: rewritten freely
    # a folder another command made is foreign too
    assert main(["evolve", "obstacle-avoidance", "--out", str(foreign), *TINY]) == 2
    _one_line_error(capsys, "circuitc compile")


@pytest.mark.parametrize("argv, blocked", [
    (["compile", PAPER, "-t", "host"], "main.c"),
    (["build-sheet", str(ROOT / "examples" / "evolved-coevolve-obstacle-avoidance.json"), "--kit", "nxt",
      "--no-pictures", "--no-resim"], "sheet.md"),
], ids=["compile", "build-sheet"])
def test_a_set_of_files_is_written_whole_or_not_at_all(tmp_path, capsys, argv, blocked):
    out = tmp_path / "out"
    assert main([*argv, "-o", str(out)]) == 0
    made = sorted(p.name for p in out.iterdir() if not p.name.startswith(".circuitc."))  # (its own marks)
    (out / blocked).unlink()
    (out / blocked).mkdir()  # one file of the set cannot be replaced
    for name in made:
        if name != blocked:
            (out / name).write_text("the last output\n")
    capsys.readouterr()
    assert main([*argv, "-o", str(out), "--force"]) == 2
    # (the build sheet warns of its body's deviations before it writes, on lines of their own)
    errors = [line for line in capsys.readouterr().err.splitlines() if not line.startswith("circuitc: warning: ")]
    assert len(errors) == 1 and f"{blocked}: is a folder, not a regular file" in errors[0], errors
    assert sorted(p.name for p in out.iterdir() if not p.name.startswith(".circuitc.")) == made
    assert [n for n in made if n != blocked and (out / n).read_text() != "the last output\n"] == []


def test_a_second_writer_is_refused(tmp_path, capsys):
    """A separate process holds the folder's lock; a command writing the same folder is refused."""
    folder = tmp_path / "run"
    holder = subprocess.Popen(
        [sys.executable, "-c", "import sys, time; from circuitc.outputs import OutputFolder\n"
                               "with OutputFolder(sys.argv[1], 'evolve'):\n"
                               "    print('held', flush=True); time.sleep(60)", str(folder)],
        env={**os.environ, "PYTHONPATH": str(ROOT)}, stdout=subprocess.PIPE, text=True)
    try:
        assert holder.stdout.readline().strip() == "held"
        assert main(["evolve", "obstacle-avoidance", "--out", str(folder), *TINY]) == 2
        _one_line_error(capsys, "being written by another circuitc", f"pid {holder.pid}")
        assert not (folder / "checkpoint.json").exists()
    finally:
        holder.kill()
        holder.wait()
    # the holder died without unlocking: its lock file is stale and the next writer takes over
    assert (folder / outputs.LOCK).read_text().strip() == str(holder.pid)
    assert main(["evolve", "obstacle-avoidance", "--out", str(folder), *TINY]) == 0
    assert (folder / "best.json").exists()


def test_a_failed_command_leaves_no_folder_behind(tmp_path, capsys):
    out = tmp_path / "new" / "deeper" / "run"
    assert main(["evolve", "obstacle-avoidance", "--out", str(out), *TINY, "--islands", "3"]) == 2
    _one_line_error(capsys, "--islands")
    assert main(["evolve", "obstacle-avoidance", "--out", str(out), *TINY, "--resume"]) == 2
    _one_line_error(capsys, "no checkpoint to resume from")
    assert list(tmp_path.iterdir()) == []  # not even the parent folders


def test_a_full_disk_when_the_folder_is_claimed_names_it_and_leaves_nothing(tmp_path, capsys, monkeypatch):
    """No room to write the folder's lock (a full disk): one line naming the folder, and the
    folder this command made is gone again."""
    import errno

    def full(fd, data, offset):
        raise OSError(errno.ENOSPC, os.strerror(errno.ENOSPC))  # as the system raises it: no file name

    monkeypatch.setattr(outputs.os, "pwrite", full)
    out = tmp_path / "new" / "run"
    assert main(["evolve", "obstacle-avoidance", "--out", str(out), *TINY]) == 2
    _one_line_error(capsys, f"{out}: cannot write here: No space left on device")
    assert list(tmp_path.iterdir()) == []


def test_a_picture_that_cannot_be_written_names_its_file(tmp_path):
    """An error from writing through a file object carries no file name; it is raised as one
    about the target, and no temporary file stays."""
    import errno

    from sim.files import write_atomically

    def fail(tmp):
        tmp.write_bytes(b"half")
        raise OSError(errno.ENOSPC, os.strerror(errno.ENOSPC))

    target = tmp_path / "p.png"
    with pytest.raises(OSError) as caught:
        write_atomically(target, fail)
    assert caught.value.filename == str(target) and caught.value.errno == errno.ENOSPC
    assert list(tmp_path.iterdir()) == []


def test_a_writers_own_oserror_keeps_its_message(tmp_path):
    """An OSError with a message only (as Pillow raises them) is passed on as it is."""
    from sim.files import write_atomically

    def fail(tmp):
        raise OSError("cannot write mode RGBA as JPEG")

    with pytest.raises(OSError, match="cannot write mode RGBA as JPEG"):
        write_atomically(tmp_path / "p.jpg", fail)
    assert list(tmp_path.iterdir()) == []


# ---------------------------------------------------------------- kills and interrupts

def _evolve_until_checkpointed(tmp_path: Path, sig: int) -> tuple[Path, subprocess.CompletedProcess]:
    out = tmp_path / "oa"
    proc = _circuitc("evolve", "obstacle-avoidance", "--out", "oa", "--seed", "3", *LONG, cwd=tmp_path)
    _wait_for_generation(out)  # a generation is done and checkpointed
    proc.send_signal(sig)
    stdout, stderr = proc.communicate(timeout=120)
    return out, subprocess.CompletedProcess(proc.args, proc.returncode, stdout, stderr)


def test_sigkill_leaves_no_temporary_files_after_the_next_start(tmp_path):
    out, done = _evolve_until_checkpointed(tmp_path, signal.SIGKILL)
    assert done.returncode == -signal.SIGKILL
    # what a kill part-way through an atomic write leaves behind (the kill above may or may not have hit one)
    (out / ".log.csv.k1ll3d.tmp").write_text("half a log")
    (out / ".checkpoint.json.x7y8z9.tmp").write_text('{"format": "circuitc.checkpoint/1", "gen')
    resumed = subprocess.run([sys.executable, "-m", "circuitc", "evolve", "obstacle-avoidance", "--out", "oa",
                              "--seed", "3", *LONG[:-1], "--generations", "3", "--resume", "--quiet"],
                             cwd=tmp_path, env={**os.environ, "PYTHONPATH": str(ROOT)}, capture_output=True, text=True)
    # the config differs (--generations): refused in one line, and the temporary files are gone all the same
    assert resumed.returncode == 2 and resumed.stderr.count("\n") == 1, resumed.stderr
    assert _temporaries(out) == []
    assert json.loads((out / "checkpoint.json").read_text())["generation"] >= 1


def test_sigint_exits_130_with_the_resume_command(tmp_path):
    out, done = _evolve_until_checkpointed(tmp_path, signal.SIGINT)
    assert done.returncode == 130, (done.returncode, done.stderr[-2000:])
    lines = done.stderr.strip().splitlines()
    assert len(lines) == 1 and lines[0].startswith("circuitc: error: interrupted; resume with: circuitc evolve "), lines
    assert lines[0].endswith(" --resume") and "--out oa" in lines[0]
    assert _temporaries(out) == []


def test_sigterm_exits_143_with_the_resume_command_and_no_temporary_files(tmp_path):
    out, done = _evolve_until_checkpointed(tmp_path, signal.SIGTERM)
    assert done.returncode == 143, (done.returncode, done.stderr[-2000:])
    lines = done.stderr.strip().splitlines()
    assert len(lines) == 1 and lines[0].startswith("circuitc: error: terminated; resume with: circuitc evolve "), lines
    assert _temporaries(out) == []
    assert json.loads((out / "checkpoint.json").read_text())["generation"] >= 1


def test_a_reader_that_stops_early_is_not_taken_for_success(tmp_path):
    # the pipe's reading end is closed before circuitc writes: its first line meets EPIPE, as under `| head`
    read, write = os.pipe()
    os.close(read)
    env = dict(os.environ, PYTHONPATH=str(ROOT))
    done = subprocess.run([sys.executable, "-m", "circuitc", "parse", str(ROOT / "examples" / "paper-brain.txt")], env=env,
                          cwd=tmp_path, stdout=write, stderr=subprocess.PIPE, text=True, timeout=120)
    os.close(write)
    assert done.returncode == 141 and done.stderr == ""
