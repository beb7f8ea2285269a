"""Atomic file output: write to a temporary file beside the target, then rename it over the target.

A reader (or a crash) never sees a half-written file. (circuitc has its own helper; the simulator
keeps this one so that it imports nothing from circuitc.)
"""

from __future__ import annotations

import os
import tempfile
from pathlib import Path
from typing import Callable


def write_atomically(path: str | os.PathLike, write: Callable[[Path], object]) -> Path:
    """Call ``write(tmp)`` to fill a temporary file next to *path*, then rename it to *path*.

    Takes the target path and a function that writes the whole file at the path it is given;
    returns the target path. If *write* raises, the temporary file is removed and *path* is left
    as it was; an ``OSError`` about the temporary file is raised as one about *path*.
    """
    target = Path(path)
    try:
        target.parent.mkdir(parents=True, exist_ok=True)
        fd, tmp = tempfile.mkstemp(prefix=f".{target.name}.", suffix=f"{target.suffix}.tmp", dir=target.parent)
    except OSError as err:
        raise OSError(err.errno, err.strerror, str(target)) from None
    os.close(fd)
    try:
        write(Path(tmp))
        os.chmod(tmp, 0o644)
        os.replace(tmp, target)
    except BaseException as err:
        Path(tmp).unlink(missing_ok=True)
        # no file name: written through a file object; no errno: a library's own OSError, kept
        if isinstance(err, OSError) and (err.filename == tmp or err.filename is None and err.errno is not None):
            raise OSError(err.errno, err.strerror, str(target)) from None
        raise
    return target
