"""Atomic output: write to a temporary file beside the target, then rename over it.

A reader (or a crash) never sees a half-written file: the target either keeps its old
contents or has the new ones in full. Only a regular file is ever replaced (a device node or a
symbolic link is refused, see :mod:`circuitc.outputs`); the path ``-`` writes to standard
output; temporary files an earlier, killed write of the same target left are removed first.
"""

from __future__ import annotations

import contextlib
import os
import sys
import tempfile
from pathlib import Path
from typing import IO, Iterator, cast

from circuitc.errors import CircuitcError
from circuitc.outputs import (check_replaceable, clean_temporaries, is_stdout, put_in_place, staging_folder,
                              write_synced)


@contextlib.contextmanager
def atomic_open(path: str | os.PathLike, mode: str = "w", encoding: str | None = "utf-8") -> Iterator[IO]:
    """Open a temporary file next to *path* for writing; on clean exit rename it to *path*.

    Takes the target path and a write mode (``"w"`` or ``"wb"``); yields the open file. If the
    body raises, the temporary file is removed and *path* is left untouched; a file the system
    will not let us write raises :class:`~circuitc.errors.CircuitcError` naming *path*.
    """
    if is_stdout(path):
        try:
            yield cast(IO, _Unclosed(sys.stdout.buffer if "b" in mode else sys.stdout))  # an IO that stays open
            sys.stdout.flush()
        except BrokenPipeError:
            raise
        except OSError as err:
            raise CircuitcError("standard output", f"cannot write: {err.strerror or err}") from None
        return
    target = Path(path)
    check_replaceable(target)
    try:
        target.parent.mkdir(parents=True, exist_ok=True)
        clean_temporaries(target.parent, target.name)
        fd, tmp = tempfile.mkstemp(prefix=f".{target.name}.", suffix=".tmp", dir=target.parent)
    except OSError as err:
        raise CircuitcError(str(target), f"cannot write here: {err.strerror or err}") from None
    binary = "b" in mode
    try:
        with os.fdopen(fd, mode, encoding=None if binary else encoding) as handle:
            yield handle
            handle.flush()
            os.fsync(handle.fileno())
        os.chmod(tmp, 0o644)
        os.replace(tmp, target)
    except BaseException as err:
        with contextlib.suppress(FileNotFoundError):
            os.unlink(tmp)
        if isinstance(err, OSError):
            raise CircuitcError(str(target), f"cannot write here: {err.strerror or err}") from None
        raise


class _Unclosed:
    """Standard output handed out as a target file: writes go through, close does nothing."""

    def __init__(self, stream):
        self._stream = stream

    def __getattr__(self, name):
        return getattr(self._stream, name)

    def close(self) -> None:
        """Leave standard output open."""


def write_text(path: str | os.PathLike, text: str) -> None:
    """Atomically replace *path* with *text* (UTF-8)."""
    with atomic_open(path, "w") as handle:
        handle.write(text)


def write_bytes(path: str | os.PathLike, data: bytes) -> None:
    """Atomically replace *path* with *data*."""
    with atomic_open(path, "wb") as handle:
        handle.write(data)


def write_files(folder: str | os.PathLike, files: dict[str, str]) -> list[Path]:
    """Write a set of text files (name: text, names without folders) into *folder*, whole or
    not at all; return their paths in name order.

    Every target is checked first (none replaced if one cannot be); the files are written to a
    :func:`~circuitc.outputs.staging_folder` (inside an existing *folder*, else beside it), which
    then becomes *folder* (a new one) or gives it each file by a rename; renames need no room on
    the disk, so a full disk leaves *folder* as it was. Raises :class:`CircuitcError` naming the
    folder.
    """
    target = Path(folder)
    if target.exists() and not target.is_dir():
        raise CircuitcError(str(target), "exists and is not a folder")
    for name in files:
        if Path(name).name != name:
            raise ValueError(f"write_files takes plain file names, got {name!r}")
        check_replaceable(target / name)
    with staging_folder(target, "cannot write here") as tmp:
        for name in sorted(files):
            write_synced(tmp / name, files[name])
        for name in files:  # an interrupted atomic write's leftovers of these files
            clean_temporaries(target, name)
        put_in_place(tmp, target, sorted(files))
    return [target / name for name in sorted(files)]
