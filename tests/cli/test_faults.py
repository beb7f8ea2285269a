"""Fault injection: interrupts and kills at random points, damaged run files, unwritable outputs
and oversized requests.

Every case ends in one line on stderr with exit status 2 (130 for Ctrl-C), nothing half written;
an interrupted or killed run, resumed, ends with the very files of an uninterrupted one.
"""

from __future__ import annotations

import json
import os
import random
import shutil
import signal
import subprocess
import sys
import time
from pathlib import Path

import pytest

from circuitc.cli.main import main
from tests.cli.signals import default_sigint
from tests.toolchain import require_tool

ROOT = Path(__file__).resolve().parents[2]
EXAMPLES = ROOT / "examples"
GENERATIONS = 60  # long enough that a kill at generation 20 at the latest, plus 0.3 s, lands mid-run
EVOLVE = ["--generations", str(GENERATIONS), "--pop", "6", "--islands", "2", "--trials", "1", "--steps", "20", "--seed", "5",
          "--quiet"]
RUN = ["--generations", "3", "--pop", "6", "--trials", "1", "--steps", "40", "--verify-trials", "2", "--seed", "2",
       "--quiet"]
STAGES = ("evolve", "circuit", "trajectory", "verify", "firmware")


@pytest.fixture
def points(request) -> random.Random:
    """The random points of a test's kills: seeded by the test's own id, so a failure can be replayed
    whatever else runs, in whatever order."""
    return random.Random(f"2026 {request.node.nodeid}")


def _env() -> dict:
    return {**os.environ, "PYTHONPATH": str(ROOT)}


def _generation(folder: Path) -> int:
    try:
        return json.loads((folder / "checkpoint.json").read_text())["generation"]
    except (OSError, ValueError, KeyError):
        return 0


def _interrupt(argv: list[str], cwd: Path, ready, sig: int, points: random.Random) -> subprocess.CompletedProcess:
    """Start ``circuitc ARGV``, send *sig* once ``ready()`` holds (plus a random instant drawn from
    *points*), and wait."""
    proc = subprocess.Popen([sys.executable, "-m", "circuitc", *argv], cwd=cwd, env=_env(), text=True,
                            stdout=subprocess.PIPE, stderr=subprocess.PIPE, preexec_fn=default_sigint)
    deadline = time.monotonic() + 240
    while not ready() and proc.poll() is None:
        assert time.monotonic() < deadline, "the run never reached the point to interrupt"
        time.sleep(0.01)
    time.sleep(points.uniform(0.0, 0.3))
    if proc.poll() is None:
        proc.send_signal(sig)
    out, err = proc.communicate(timeout=240)
    return subprocess.CompletedProcess(proc.args, proc.returncode, out, err)


def _circuitc(argv: list[str], cwd: Path) -> subprocess.CompletedProcess:
    return subprocess.run([sys.executable, "-m", "circuitc", *argv], cwd=cwd, env=_env(), text=True,
                          capture_output=True, timeout=600)


def _no_temporaries(folder: Path) -> None:
    assert [p for p in folder.rglob("*.tmp")] == []


@pytest.fixture(scope="module")
def whole_evolution(tmp_path_factory) -> Path:
    """The uninterrupted run the interrupted ones must end equal to."""
    cwd = tmp_path_factory.mktemp("whole")
    done = _circuitc(["evolve", "obstacle-avoidance", "--out", "oa", *EVOLVE], cwd)
    assert done.returncode == 0, done.stderr
    return cwd / "oa"


@pytest.mark.parametrize("sig", [signal.SIGINT, signal.SIGKILL], ids=["SIGINT", "SIGKILL"])
def test_evolve_interrupted_at_a_random_point_resumes_to_the_same_run(whole_evolution, tmp_path, sig, points):
    out = tmp_path / "oa"
    stop_after = points.randint(1, 20)
    done = _interrupt(["evolve", "obstacle-avoidance", "--out", "oa", *EVOLVE], tmp_path,
                      lambda: _generation(out) >= stop_after, sig, points)
    # it stopped mid-run: what follows tests a resume, not a rerun of a finished run
    assert done.returncode == (130 if sig == signal.SIGINT else -signal.SIGKILL), done.stderr[-2000:]
    assert 1 <= _generation(out) < GENERATIONS and not (out / "best.json").exists()
    if sig == signal.SIGINT:
        lines = done.stderr.strip().splitlines()
        assert len(lines) == 1 and lines[0].startswith("circuitc: error: interrupted; resume with: circuitc evolve")
        resume = lines[0].split("resume with: circuitc ", 1)[1].split()
    else:
        resume = ["evolve", "obstacle-avoidance", "--out", "oa", *EVOLVE, "--resume"]
    again = _circuitc(resume, tmp_path)
    assert again.returncode == 0, again.stderr
    for name in ("best.json", "log.csv", "config.toml"):
        assert (out / name).read_text() == (whole_evolution / name).read_text(), name
    _no_temporaries(out)


@pytest.fixture(scope="module")
def whole_run(tmp_path_factory) -> Path:
    """The uninterrupted ``circuitc run`` the killed ones must end equal to."""
    require_tool("gcc")
    whole = tmp_path_factory.mktemp("whole-run")
    done = _circuitc(["run", "coevolve-obstacle-avoidance", "--out", "run", *RUN], whole)
    assert done.returncode == 0, done.stderr
    return whole / "run"


@pytest.mark.slow
@pytest.mark.parametrize("stage", STAGES)
def test_run_killed_in_each_stage_resumes_to_the_same_files(whole_run, tmp_path, stage, points):
    folder = tmp_path / "run"
    if stage == "evolve":
        ready = lambda: _generation(folder / "evolve") >= 1  # noqa: E731
    else:
        ready = lambda: (folder / stage).is_dir()  # noqa: E731
    _interrupt(["run", "coevolve-obstacle-avoidance", "--out", "run", *RUN], tmp_path, ready, signal.SIGKILL, points)
    again = _circuitc(["run", "coevolve-obstacle-avoidance", "--out", "run", *RUN, "--resume"], tmp_path)
    assert again.returncode == 0, (stage, again.stderr)
    for name in ("evolve/best.json", "evolve/log.csv", "circuit/circuit.v", "circuit/circuit.blif",
                 "firmware/host/circuit.c", "build/bom.csv", "build/model.ldr"):
        assert (folder / name).read_bytes() == (whole_run / name).read_bytes(), (stage, name)
    verify = json.loads((folder / "verify" / "verify.json").read_text())
    assert verify == json.loads((whole_run / "verify" / "verify.json").read_text())
    _no_temporaries(folder)


# ---------------------------------------------------------------- damaged run files

def _one_line(capsys, status: int, *parts: str) -> str:
    err = capsys.readouterr().err
    assert status == 2, err
    assert err.count("\n") == 1 and err.startswith("circuitc: error: "), err
    for part in parts:
        assert part in err, err
    return err


def test_a_run_whose_checkpoint_is_damaged_names_it_once(tmp_path, capsys):
    require_tool("gcc")
    out = tmp_path / "run"
    tiny = ["--generations", "1", "--pop", "4", "--islands", "1", "--trials", "1", "--steps", "10", "--quiet"]
    assert main(["run", "obstacle-avoidance", "--out", str(out), *tiny]) == 0
    (out / "evolve" / "stage.json").unlink()
    (out / "evolve" / "checkpoint.json").write_bytes(os.urandom(64))
    before = {p: p.read_bytes() for p in out.rglob("*") if p.is_file() and p.name != ".circuitc.lock"}
    err = _one_line(capsys, main(["run", "obstacle-avoidance", "--out", str(out), *tiny, "--resume"]),
                    "run: evolve: ", "checkpoint.json: damaged checkpoint", "resume with:")
    assert err.count("evolve:") == 1
    assert {p: p.read_bytes() for p in out.rglob("*") if p.is_file() and p.name != ".circuitc.lock"} == before


@pytest.mark.parametrize("content", [b"", b"{", b"\xff\xfe\x00", b'{"format": "circuitc.individual/1"}', b"[1, 2]"])
def test_a_damaged_best_json_is_one_line(tmp_path, capsys, content):
    best = tmp_path / "best.json"
    best.write_bytes(content)
    for argv in (["sim", str(best), "--trials", "1", "--steps", "5"], ["verify", str(best), "--trials", "1"],
                 ["compile", str(best), "-t", "host", "-o", str(tmp_path / "fw")],
                 ["build-sheet", str(best), "--kit", "nxt", "-o", str(tmp_path / "sheet")]):
        _one_line(capsys, main(argv), "best.json")
    assert sorted(p.name for p in tmp_path.iterdir()) == ["best.json"]


# ---------------------------------------------------------------- unwritable outputs, oversized requests

@pytest.mark.parametrize("argv", [
    ["evolve", "obstacle-avoidance", "--out", "/proc/circuitc-run", "--generations", "1", "--pop", "4"],
    ["compile", str(EXAMPLES / "paper-robot.json"), "-t", "host", "-o", "/proc/circuitc-fw"],
    ["export", str(EXAMPLES / "paper-robot.json"), "--format", "blif", "-o", "/proc/x.blif"],
    ["export", str(EXAMPLES / "paper-robot.json"), "--format", "blif", "-o", "/dev/full"],
    ["build-sheet", str(EXAMPLES / "paper-robot.json"), "--kit", "nxt", "--multiplexer", "--no-resim",
     "--no-pictures", "-o", "/proc/circuitc-sheet"],
], ids=["evolve", "compile", "export", "export-full", "build-sheet"])
def test_unwritable_outputs_are_one_line(capsys, argv):
    status = main(argv)
    # (the build sheet warns of its body's deviations first, as it does before any sheet it writes)
    lines = [line for line in capsys.readouterr().err.splitlines() if not line.startswith("circuitc: warning: ")]
    assert status == 2 and len(lines) == 1 and lines[0].startswith("circuitc: error: ") and "/" in lines[0], lines


def test_an_unwritable_animation_is_one_line_and_warns_nothing(capsys, recwarn):
    import gc

    status = main(["sim", str(EXAMPLES / "paper-robot.json"), "--trials", "1", "--steps", "5", "--animate",
                   "/proc/circuitc.gif"])
    gc.collect()  # (an animation made and never saved warns when it is dropped)
    _one_line(capsys, status, "/proc/circuitc.gif")
    assert [str(w.message) for w in recwarn if "Animation" in str(w.message)] == []


def test_a_full_standard_output_leaves_no_folder(tmp_path):
    with open("/dev/full", "w") as full:
        done = subprocess.run([sys.executable, "-m", "circuitc", "compile", str(EXAMPLES / "paper-robot.json"),
                               "-t", "host", "-o", "fw", "--json"], cwd=tmp_path, env=_env(), stdout=full,
                              stderr=subprocess.PIPE, text=True, timeout=120)
    assert done.returncode == 2
    assert done.stderr == "circuitc: error: standard output: cannot write: No space left on device\n"
    assert list(tmp_path.iterdir()) == []


@pytest.mark.parametrize("argv,what", [
    (["sim", str(EXAMPLES / "evolved-obstacle-avoidance.json"), "--trials", "100000000"], "memory limit"),
    (["sim", str(EXAMPLES / "evolved-obstacle-avoidance.json"), "--steps", "1000000000"], "time limit"),
    (["verify", str(EXAMPLES / "evolved-obstacle-avoidance.json"), "--trials", "10000000"], "memory limit"),
    (["coupling", str(EXAMPLES / "evolved-coevolve-obstacle-avoidance.json"), "--trials", "10000000"], "memory limit"),
    (["evolve", "obstacle-avoidance", "--out", "{tmp}/run", "--pop", "100000", "--trials", "1000"], "memory limit"),
    (["experiment", "obstacle-avoidance", "--runs", "100000", "--out", "{tmp}/exp"], "time limit"),
    (["run", "obstacle-avoidance", "--out", "{tmp}/run", "--generations", "100000", "--steps", "100000"], "time limit"),
    (["sim", str(EXAMPLES / "evolved-obstacle-avoidance.json"), "--trials", "1000", "--max-memory", "0.1"],
     "memory limit of 102 MiB"),
    (["transfer", str(EXAMPLES / "evolved-coevolve-obstacle-avoidance.json"), "--trials", "100000000", "--steps", "5"],
     "memory limit"),
    (["build-sheet", str(EXAMPLES / "evolved-coevolve-obstacle-avoidance.json"), "--kit", "nxt", "--no-pictures",
      "-o", "{tmp}/sheet", "--trials", "100000000"], "memory limit"),
], ids=["sim-trials", "sim-steps", "verify", "coupling", "evolve", "experiment", "run", "max-memory", "transfer",
        "build-sheet"])
def test_oversized_requests_are_refused_with_the_estimate(tmp_path, capsys, argv, what):
    argv = [a.replace("{tmp}", str(tmp_path)) for a in argv]
    err = _one_line(capsys, main(argv), "this run needs about ", what, "ask for fewer")
    assert "GiB" in err or "MiB" in err
    assert list(tmp_path.iterdir()) == []


@pytest.mark.parametrize("command", ["coupling", "build-sheet", "transfer"])
def test_a_robot_run_on_another_task_is_warned_of(tmp_path, capsys, command):
    if command == "transfer":
        from tests.toolchain import require_enki

        require_enki()
    robot = str(EXAMPLES / "evolved-coevolve-obstacle-avoidance.json")
    rest = {"coupling": ["--trials", "1", "--out", str(tmp_path / "cp")],
            "build-sheet": ["--kit", "nxt", "--no-pictures", "-o", str(tmp_path / "sheet"), "--trials", "1"],
            "transfer": ["--trials", "1"]}[command]
    argv = ["--warnings-as-errors", command, robot, "--task", "coevolve-obstacle-avoidance-paper", *rest]
    _one_line(capsys, main(argv), "--task: the robot was evolved for coevolve-obstacle-avoidance, not "
                                  "coevolve-obstacle-avoidance-paper (a warning")
    assert list(tmp_path.iterdir()) == []


def test_warnings_and_warnings_as_errors(tmp_path, capsys):
    light = tmp_path / "light.txt"
    light.write_text("(PROG (> LIGHT0 0.5) (> IR2 0.3))\n")
    argv = ["sim", str(light), "--task", "obstacle-avoidance", "--trials", "1", "--steps", "5"]
    assert main(argv) == 0
    err = capsys.readouterr().err
    assert err == (f"circuitc: warning: {light}: the brain reads 1 LIGHT sensor, but the world "
                   "'obstacle-avoidance' has no light: it will read darkness throughout\n")
    _one_line(capsys, main(["--warnings-as-errors", *argv]), "LIGHT sensor", "--warnings-as-errors")
    box = str(EXAMPLES / "evolved-box-pushing.json")
    assert main(["verify", box, "--task", "obstacle-avoidance", "--trials", "1", "--steps", "5"]) == 0
    assert "circuitc: warning: --task: the robot was evolved for box-pushing, not obstacle-avoidance\n" in \
        capsys.readouterr().err
    _one_line(capsys, main(["verify", box, "--task", "obstacle-avoidance", "--trials", "1", "--warnings-as-errors"]),
              "evolved for box-pushing")


def test_run_refuses_at_once_without_a_c_compiler(tmp_path, capsys, monkeypatch):
    real = shutil.which
    monkeypatch.setattr(shutil, "which", lambda name, *a, **k: None if name in ("gcc", "dot") else real(name, *a, **k))
    monkeypatch.delenv("CC", raising=False)
    err = _one_line(capsys, main(["run", "obstacle-avoidance", "--out", str(tmp_path / "run"), "--generations", "1"]),
                    "run: verify: needs a C compiler", "gcc is not installed (apt-get install gcc)", "nothing was run")
    assert "run: verify: run:" not in err
    assert not (tmp_path / "run").exists()


def test_run_warns_of_stages_that_will_do_less(tmp_path, capsys, monkeypatch):
    from circuitc.pipeline.tools import check_tools

    real = shutil.which
    monkeypatch.setattr(shutil, "which", lambda name, *a, **k: None if name in ("dot", "h8300-hms-gcc") else
                        real(name, *a, **k))
    notes = check_tools({"circuit", "verify", "firmware"}).notes
    assert notes[0] == "circuit: the pictures will not be drawn: Graphviz (dot) is not installed (apt-get install graphviz)"
    assert notes[1].startswith("firmware: rcx will be emitted but not compiled: h8300-hms-gcc not installed "
                               "(apt-get install gcc-h8300-hms)")


def test_run_warns_before_stage_1_that_the_enki_stage_will_be_skipped(tmp_path, capsys, monkeypatch):
    from circuitc.pipeline.tools import check_tools
    from circuitc.transfer import enki

    real = shutil.which
    monkeypatch.setattr(shutil, "which", lambda name, *a, **k: None if name == "g++" else real(name, *a, **k))
    monkeypatch.setattr(enki, "ENKI_HEADER", tmp_path / "no-such" / "PhysicalEngine.h")
    notes = check_tools({"transfer"}).notes
    assert notes == ["transfer: the Enki comparison will be skipped: libenki-dev, g++ not installed "
                     "(apt-get install libenki-dev g++)"]
    assert not enki.enki_available()
    monkeypatch.setattr(enki, "ENKI_LIBRARIES", (tmp_path / "libenki.so",))  # the header alone is not enough
    monkeypatch.setattr(enki, "ENKI_HEADER", tmp_path / "PhysicalEngine.h")
    (tmp_path / "PhysicalEngine.h").write_text("")
    assert check_tools({"transfer"}).notes[0].startswith("transfer: the Enki comparison will be skipped: libenki-dev, g++")
    assert check_tools({"verify"}).notes == []  # a run that keeps the transfer stage is not warned


def test_a_long_run_is_announced_and_shows_progress_with_the_time_left(tmp_path, capsys, monkeypatch):
    from circuitc import bounds

    monkeypatch.setattr(bounds, "ANNOUNCE_SECONDS", 0.0)  # every run counts as long here
    argv = ["evolve", "obstacle-avoidance", "--out", str(tmp_path / "run"), "--generations", "3", "--pop", "4",
            "--islands", "1", "--trials", "1", "--steps", "10"]
    assert main(argv) == 0
    err = capsys.readouterr().err.splitlines()
    assert err[0].startswith("circuitc: evolve: estimated about ") and "3 generations x 1 islands x 4" in err[0]
    assert [line.split(",")[0] for line in err[1:]] == [f"circuitc: evolve: generation {g}/3" for g in (1, 2, 3)]
    assert all(line.endswith(" left") and "best penalty" in line for line in err[1:])
    assert main([*argv[:3], str(tmp_path / "quiet"), *argv[4:], "--quiet"]) == 0
    assert "generation 1/3" not in capsys.readouterr().err  # --quiet: no progress lines


@pytest.mark.parametrize("command, total", [("sim", 20), ("verify", 3 * 20)])
def test_a_long_sim_or_verify_shows_progress_with_the_time_left(capsys, monkeypatch, command, total):
    from circuitc import bounds

    if command == "verify":
        require_tool("gcc")
    argv = [command, str(EXAMPLES / "evolved-obstacle-avoidance.json"), "--trials", "2", "--steps", "20"]
    assert main(argv) == 0
    short = capsys.readouterr()
    assert short.err == ""  # a short run: no estimate, no progress
    monkeypatch.setattr(bounds, "ANNOUNCE_SECONDS", 0.0)  # every run counts as long here
    assert main(argv) == 0
    long = capsys.readouterr()
    assert long.out == short.out  # the progress lines change nothing of the result
    err = long.err.splitlines()
    assert err[0].startswith(f"circuitc: {command}: estimated about ") and "2 trials x 20 steps" in err[0]
    every = total // 10
    assert [line.split(" (")[0] for line in err[1:]] == [f"circuitc: {command}: step {k}/{total}"
                                                        for k in range(every, total + 1, every)]
    assert all(line.endswith(" left") for line in err[1:]) and err[-1].startswith(f"circuitc: {command}: step "
                                                                                    f"{total}/{total} (100%)")


def test_run_interrupted_says_how_to_resume(tmp_path, points):
    folder = tmp_path / "run"
    argv = ["run", "obstacle-avoidance", "--out", "run", "--generations", "30", "--pop", "6", "--islands", "1",
            "--trials", "1", "--steps", "20", "--quiet"]
    done = _interrupt(argv, tmp_path, lambda: _generation(folder / "evolve") >= 1, signal.SIGINT, points)
    assert done.returncode == 130, done.stderr[-2000:]
    assert done.stderr.splitlines() == ["circuitc: error: interrupted; resume with: " + " ".join(["circuitc", *argv])
                                        + " --resume"]
    _no_temporaries(folder)


def _limited_to(size: int):
    """A child-process set-up: files may grow to *size* bytes, as on a nearly full disk (EFBIG, not a signal)."""
    def limit():
        import resource

        signal.signal(signal.SIGXFSZ, signal.SIG_IGN)
        resource.setrlimit(resource.RLIMIT_FSIZE, (size, size))
    return limit


@pytest.mark.parametrize("argv,name", [
    (["export", str(EXAMPLES / "paper-robot.json"), "--format", "json", "-o", "out/circuit.json"], "out/circuit.json"),
    (["evolve", "obstacle-avoidance", "--out", "out", "--generations", "2", "--pop", "4", "--islands", "1",
      "--trials", "1", "--steps", "10", "--quiet"], "out/checkpoint.json"),
], ids=["export", "evolve"])
def test_a_full_disk_is_one_line_and_leaves_no_partial_file(tmp_path, argv, name):
    done = subprocess.run([sys.executable, "-m", "circuitc", *argv], cwd=tmp_path, env=_env(), capture_output=True,
                          text=True, timeout=300, preexec_fn=_limited_to(1500))
    assert done.returncode == 2, done.stderr[-2000:]
    assert done.stderr.count("\n") == 1 and done.stderr.startswith("circuitc: error: "), done.stderr
    assert "File too large" in done.stderr and name.split("/")[-1] in done.stderr
    assert not (tmp_path / name).exists() or json.loads((tmp_path / name).read_text())  # absent, or whole
    _no_temporaries(tmp_path)
