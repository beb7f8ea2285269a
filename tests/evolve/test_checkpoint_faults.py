"""Damaged checkpoints: every kind of damage is one line, exit 2, naming the file and what to do,
and nothing in the run folder is changed by the refused resume.

The damage is drawn by hypothesis: random bytes, the file cut short anywhere, and each field
replaced by a value of the wrong type or range, a population cut short, a brain that does not
parse, a body out of bounds.
"""

from __future__ import annotations

import json
import shutil
import tempfile
from pathlib import Path

import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from circuitc.cli.main import main
from circuitc.evolve import checkpoint as ckpt

TINY = ["--generations", "3", "--pop", "4", "--islands", "2", "--trials", "1", "--steps", "10", "--quiet"]
RUNS = {"fixed": "obstacle-avoidance", "coevolved": "coevolve-obstacle-avoidance"}
FAULTS = settings(max_examples=40, deadline=None, suppress_health_check=[HealthCheck.function_scoped_fixture])


@pytest.fixture(scope="module")
def finished_runs(tmp_path_factory):
    """Two small finished runs (a fixed and an evolved body)."""
    folders = {}
    for kind, task in RUNS.items():
        out = tmp_path_factory.mktemp(kind) / "run"
        assert main(["evolve", task, "--out", str(out), *TINY]) == 0
        state = json.loads((out / ckpt.NAME).read_text())
        assert state["generation"] == 3 and (out / ckpt.PREVIOUS).is_file()
        folders[kind] = out
    return folders


def _snapshot(folder: Path) -> dict[str, bytes]:
    return {p.relative_to(folder).as_posix(): p.read_bytes() for p in sorted(folder.rglob("*")) if p.is_file()
            and p.name != ".circuitc.lock"}


def _resume_is_refused(run: Path, kind: str, damaged: bytes, capsys) -> str:
    """Copy *run*, put *damaged* in its checkpoint, resume the copy; return the one error line."""
    with tempfile.TemporaryDirectory() as tmp:
        folder = Path(tmp) / "run"
        shutil.copytree(run, folder)
        (folder / ckpt.NAME).write_bytes(damaged)
        before = _snapshot(folder)
        status = main(["evolve", RUNS[kind], "--out", str(folder), *TINY, "--resume"])
        err = capsys.readouterr().err
        assert status == 2, err
        assert err.count("\n") == 1 and err.startswith("circuitc: error: "), err
        assert f"{folder / ckpt.NAME}: " in err  # the file is named
        assert _snapshot(folder) == before  # nothing written, nothing half written
        return err


def _what_to_do(err: str) -> None:
    assert "checkpoint.prev.json: copy it over" in err and "start the run again in a new folder" in err, err


@FAULTS
@given(data=st.binary(min_size=1, max_size=400))
def test_random_bytes(finished_runs, capsys, data):
    err = _resume_is_refused(finished_runs["fixed"], "fixed", data, capsys)
    assert "damaged checkpoint" in err or "not a circuitc checkpoint" in err


@FAULTS
@given(cut=st.floats(0.0, 0.999))
def test_cut_short(finished_runs, capsys, cut):
    text = (finished_runs["coevolved"] / ckpt.NAME).read_bytes().rstrip()
    err = _resume_is_refused(finished_runs["coevolved"], "coevolved", text[:int(len(text) * cut)], capsys)
    assert "damaged checkpoint" in err or "not a circuitc checkpoint" in err


def _field_damage():
    """(path in the checkpoint, replacement, a phrase the error must contain)."""
    wrong = st.sampled_from(["x", None, 1.5, True, [], {}])
    ints = st.sampled_from(["seed", "generation", "evaluations"])
    return st.one_of(
        st.tuples(ints.map(lambda k: (k,)), st.integers(-10 ** 6, -1), st.just("must be")),
        st.tuples(ints.map(lambda k: (k,)), wrong, st.just("must be")),
        st.tuples(st.just(("generation",)), st.integers(4, 10 ** 9), st.just("generation must be 0 .. 3")),
        st.tuples(st.just(("populations",)), wrong, st.just("populations")),
        st.tuples(st.sampled_from([("populations", 0, 1, "brain"), ("hall", 0, "brain")]),
                  st.sampled_from(["(PROG (>", "", "(AND IR0)", "🙂"]), st.just("brain")),
        st.tuples(st.just(("populations", 1, 0, "body", 2)), st.sampled_from([99.0, -1.0, "big"]), st.just("body")),
        st.tuples(st.just(("hall", 1, "island")), st.integers(2, 99), st.just("island")),
        st.tuples(st.just(("hall", 0, "fitness")), st.sampled_from(["low", None, [1]]), st.just("fitness")),
        st.tuples(st.sampled_from([("log",), ("hall",)]), st.just([]), st.just("generation")),
        st.tuples(st.just(("done",)), st.sampled_from(["yes", 1, None]), st.just("done")),
    )


def _replace(data, path, value):
    node = data
    for key in path[:-1]:
        node = node[key]
    node[path[-1]] = value
    return data


@FAULTS
@given(damage=_field_damage())
def test_each_field_is_checked(finished_runs, capsys, damage):
    path, value, phrase = damage
    data = json.loads((finished_runs["coevolved"] / ckpt.NAME).read_text())
    damaged = json.dumps(_replace(data, path, value)).encode()
    err = _resume_is_refused(finished_runs["coevolved"], "coevolved", damaged, capsys)
    assert "damaged checkpoint" in err and phrase in err, (path, value, err)
    _what_to_do(err)


DEEP = "(PROG " + "(NOT " * 14 + "(> IR0 0.5)" + ")" * 14 + " (> IR1 0.5) (> IR2 0.5))"


@pytest.mark.parametrize("kind, path, value, phrase", [
    ("fixed", ("populations", 0, 1, "brain"), "(PROG (> IR9 0.5) (> IR0 0.5) (> IR0 0.5))", "IR9 does not exist"),
    ("fixed", ("populations", 1, 0, "brain"), "(PROG (> IR1 0.5))", "has 1 outputs, the task 3"),
    ("fixed", ("hall", 0, "brain"), DEEP, "tree depth 16 exceeds the limit of 13"),
    ("coevolved", ("populations", 0, 0, "brain"), "(PROG (> IR0 0.5) (> IR1 0.5) (> IR2 0.5))",
     "names a fixed sensor"),
    ("fixed", ("log", 0, "best"), "x", "log[0].best must be a number"),
    ("fixed", ("log", 1), {"generation": 0}, "log[1].island must be a number"),
], ids=["sensor", "outputs", "depth", "fixed-on-evolved", "log-figure", "log-row"])
def test_what_the_task_could_not_have_bred_is_refused(finished_runs, capsys, kind, path, value, phrase):
    """Damage that parses but that the task rules out: checked against the task on resume, before
    anything is written (the log, for one, was rewritten before the crash)."""
    data = json.loads((finished_runs[kind] / ckpt.NAME).read_text())
    err = _resume_is_refused(finished_runs[kind], kind, json.dumps(_replace(data, path, value)).encode(), capsys)
    assert "damaged checkpoint" in err and phrase in err, err
    _what_to_do(err)


def test_a_population_of_the_wrong_size(finished_runs, capsys):
    data = json.loads((finished_runs["fixed"] / ckpt.NAME).read_text())
    data["populations"][1].pop()
    err = _resume_is_refused(finished_runs["fixed"], "fixed", json.dumps(data).encode(), capsys)
    assert "populations[1] has 3 individuals, but the config has 4" in err
    _what_to_do(err)


def test_the_previous_checkpoint_resumes_to_the_same_result(finished_runs, tmp_path, capsys):
    """The kept previous checkpoint is a sound one: copied over a damaged one, the run finishes as
    an uninterrupted run does."""
    from circuitc.evolve.run import evolve
    from circuitc.tasks import load_task

    whole = finished_runs["fixed"]
    task = load_task(RUNS["fixed"]).with_overrides(evolution__generations=3, evolution__population=4,
                                                   evolution__islands=2, evaluation__trials=1, evaluation__steps=10)

    def stop(state):
        if state.generation == 2:
            raise KeyboardInterrupt

    folder = tmp_path / "run"
    with pytest.raises(KeyboardInterrupt):
        evolve(task, seed=0, out=folder, on_generation=stop)
    (folder / ckpt.NAME).write_bytes(b"\x00garbage")
    assert main(["evolve", RUNS["fixed"], "--out", str(folder), *TINY, "--resume"]) == 2
    _what_to_do(capsys.readouterr().err)
    shutil.copy(folder / ckpt.PREVIOUS, folder / ckpt.NAME)
    assert ckpt.load(folder).generation == 1
    assert main(["evolve", RUNS["fixed"], "--out", str(folder), *TINY, "--resume"]) == 0
    capsys.readouterr()
    assert (folder / "best.json").read_text() == (whole / "best.json").read_text()
    assert (folder / "log.csv").read_text() == (whole / "log.csv").read_text()


def test_a_damaged_checkpoint_before_is_not_offered(finished_runs, capsys):
    with tempfile.TemporaryDirectory() as tmp:
        folder = Path(tmp) / "run"
        shutil.copytree(finished_runs["fixed"], folder)
        (folder / ckpt.NAME).write_bytes(b"{")
        (folder / ckpt.PREVIOUS).write_bytes(b"[")
        assert main(["evolve", RUNS["fixed"], "--out", str(folder), *TINY, "--resume"]) == 2
        err = capsys.readouterr().err
        assert err.count("\n") == 1 and "copy it over" not in err, err
        assert f"the checkpoint of the generation before, {folder / ckpt.PREVIOUS}, is damaged too: start the run " \
               "again in a new folder" in err
