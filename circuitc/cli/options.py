"""Argument types shared by the commands: seeds, output files and folders, input folders; and
the check of a count (:func:`positive_int`).

Each is an ``argparse`` type: it returns the checked value or raises
``argparse.ArgumentTypeError``, which the parser turns into the one-line error (exit 2) before
the command has written anything.
"""

from __future__ import annotations

import argparse
from pathlib import Path
from typing import overload

from circuitc.errors import CircuitcError
from circuitc.individual import MAX_SEED
from circuitc.outputs import check_replaceable, is_stdout


def seed(text: str) -> int:
    """A run or trial seed: an integer 0 ... 2**63 - 1."""
    try:
        value = int(text, 10)
    except ValueError:
        raise argparse.ArgumentTypeError(f"a seed must be a whole number, got {text!r}") from None
    if not 0 <= value <= MAX_SEED:
        raise argparse.ArgumentTypeError(f"a seed must be between 0 and 2**63 - 1, got {text}")
    return value


@overload
def positive_int(value: int, option: str) -> int: ...
@overload
def positive_int(value: None, option: str) -> None: ...
def positive_int(value: int | None, option: str) -> int | None:
    """Return the count *value* of *option* (trials, steps, runs, workers) when it is at least 1,
    or None when the option was not given; raise the one-line error naming *option* otherwise.

    A check after parsing rather than an argparse type, so that the error's place is the option
    itself (``--trials: must be a whole number >= 1, got 0``), as for the checks of the task.
    """
    if value is not None and value < 1:
        raise CircuitcError(option, f"must be a whole number >= 1, got {value}")
    return value


def _parent_folder(path: Path, text: str) -> None:
    """Refuse a path whose nearest existing ancestor is not a folder (missing ones are created)."""
    for parent in path.parents:
        if parent.exists():
            if not parent.is_dir():
                raise argparse.ArgumentTypeError(f"{text!r}: {str(parent)!r} is not a folder")
            return


def output_file(text: str) -> str:
    """A file to write: not empty, not a folder, not a device or link; missing folders are made."""
    if not text.strip():
        raise argparse.ArgumentTypeError("the output file name is empty")
    path = Path(text)
    if path.is_dir() and not path.is_symlink():
        raise argparse.ArgumentTypeError(f"{text!r} is a folder, not a file")
    _parent_folder(path, text)
    try:
        check_replaceable(path)
    except CircuitcError as err:
        raise argparse.ArgumentTypeError(err.one_line()) from None
    return text


def output_file_or_stdout(text: str) -> str:
    """Like :func:`output_file`, and ``-`` for standard output."""
    return text if is_stdout(text) else output_file(text)


def output_folder(text: str) -> str:
    """A folder to write into: not empty, a folder (not a link) if it exists; missing folders are made.

    Whether an existing folder may be written (made by this command, or ``--force``) is checked
    by the command (:class:`circuitc.outputs.OutputFolder`), which knows its name.
    """
    if not text.strip():
        raise argparse.ArgumentTypeError("the output folder name is empty")
    if text == "-":
        raise argparse.ArgumentTypeError("'-' (standard output) cannot take a folder of files: give a folder "
                                         "(./- for one named '-')")
    path = Path(text)
    if path.is_symlink():
        raise argparse.ArgumentTypeError(f"{text!r} is a symbolic link: give the folder itself")
    if path.exists() and not path.is_dir():
        raise argparse.ArgumentTypeError(f"{text!r} exists and is not a folder")
    if not path.exists():
        _parent_folder(path, text)
    return text


def picture_file(text: str) -> str:
    """An output file ending in .png or .svg."""
    if Path(text).suffix.lower() not in (".png", ".svg"):
        raise argparse.ArgumentTypeError(f"{text!r}: a picture must end in .png or .svg")
    return output_file(text)


def replay_file(text: str) -> str:
    """An output file ending in .gif, .mp4 or .html (a replay)."""
    if Path(text).suffix.lower() not in (".gif", ".mp4", ".html"):
        raise argparse.ArgumentTypeError(f"{text!r}: a replay must end in .gif, .mp4 or .html")
    return output_file(text)


def nonempty(text: str) -> str:
    """An option's value that may not be empty (``--task ''`` would otherwise read as no --task)."""
    if not text.strip():
        raise argparse.ArgumentTypeError("is empty")
    return text


def input_folder(text: str) -> str:
    """A folder that exists."""
    if not text.strip() or not Path(text).is_dir():
        raise argparse.ArgumentTypeError(f"{text!r} is not an existing folder")
    return text
