"""circuitc.atomic.write_files: a set of files written whole or not at all."""

from __future__ import annotations

import errno
import os

import pytest

from circuitc import atomic, outputs
from circuitc.errors import CircuitcError

FILES = {"Makefile": "all:\n", "main.c": "int main(void) { return 0; }\n", "circuit.h": "/* h */\n"}


def _disk_full_after(monkeypatch, calls: int) -> None:
    """fsync fails with ENOSPC from its *calls*-th call on."""
    real, count = os.fsync, [0]

    def fsync(fd):
        count[0] += 1
        if count[0] >= calls:
            raise OSError(errno.ENOSPC, os.strerror(errno.ENOSPC))
        return real(fd)

    monkeypatch.setattr(atomic.os, "fsync", fsync)


def test_a_new_folder_gets_every_file(tmp_path):
    out = tmp_path / "deep" / "fw"
    paths = atomic.write_files(out, FILES)
    assert [p.name for p in paths] == sorted(FILES) and {p.name: p.read_text() for p in paths} == FILES
    assert sorted(p.name for p in tmp_path.joinpath("deep").iterdir()) == ["fw"]  # no temporary folder left


@pytest.mark.parametrize("calls", [1, 2, 3])
def test_a_full_disk_leaves_a_folder_as_it_was(tmp_path, monkeypatch, calls):
    out = tmp_path / "fw"
    out.mkdir()
    (out / "main.c").write_text("old\n")
    _disk_full_after(monkeypatch, calls)
    with pytest.raises(CircuitcError, match="No space left on device"):
        atomic.write_files(out, FILES)
    assert sorted(p.name for p in tmp_path.iterdir()) == ["fw"]
    assert sorted(p.name for p in out.iterdir()) == ["main.c"] and (out / "main.c").read_text() == "old\n"


def test_a_full_disk_makes_no_new_folder(tmp_path, monkeypatch):
    _disk_full_after(monkeypatch, 3)
    with pytest.raises(CircuitcError):
        atomic.write_files(tmp_path / "fw", FILES)
    assert list(tmp_path.iterdir()) == []


def test_a_target_that_cannot_be_replaced_stops_all(tmp_path):
    out = tmp_path / "fw"
    (out / "main.c").mkdir(parents=True)
    with pytest.raises(CircuitcError):
        atomic.write_files(out, FILES)
    assert sorted(p.name for p in out.iterdir()) == ["main.c"]


def test_an_existing_folder_is_staged_inside_itself(tmp_path, monkeypatch):
    """Into a folder that exists (a mount point, say), the files are written in a hidden folder
    inside it, so that the renames never cross file systems; beside it nothing appears."""
    out = tmp_path / "fw"
    out.mkdir()
    seen: list[tuple[list[str], list[str]]] = []
    real = os.fsync

    def fsync(fd):
        seen.append((sorted(p.name for p in tmp_path.iterdir()), sorted(p.name for p in out.iterdir())))
        return real(fd)

    monkeypatch.setattr(atomic.os, "fsync", fsync)
    atomic.write_files(out, FILES)
    assert seen and all(beside == ["fw"] for beside, _ in seen)
    first = seen[0][1]  # while the first file is written: only the staging folder is inside
    assert len(first) == 1 and first[0].startswith(".fw.") and first[0].endswith(outputs.TEMP_FOLDER_SUFFIX)
    assert sorted(p.name for p in out.iterdir()) == sorted(FILES)
