"""Argument types shared by the commands: seeds, output files and folders, input folders.

Each is an ``argparse`` type: it returns the checked value or raises
``argparse.ArgumentTypeError``, which the parser turns into the one-line error (exit 2) before
the command has written anything.
"""

from __future__ import annotations

import argparse
from pathlib import Path

#: seeds are numpy SeedSequence entropy: non-negative integers
MAX_SEED = 2 ** 63 - 1


def seed(text: str) -> int:
    """A run or trial seed: an integer 0 ... 2**63 - 1."""
    try:
        value = int(text, 10)
    except ValueError:
        raise argparse.ArgumentTypeError(f"a seed must be a whole number, got {text!r}") from None
    if not 0 <= value <= MAX_SEED:
        raise argparse.ArgumentTypeError(f"a seed must be between 0 and 2**63 - 1, got {text}")
    return value


def _parent_folder(path: Path, text: str) -> None:
    parent = path.parent
    if not parent.exists():
        raise argparse.ArgumentTypeError(f"{text!r}: the folder {str(parent)!r} does not exist")
    if not parent.is_dir():
        raise argparse.ArgumentTypeError(f"{text!r}: {str(parent)!r} is not a folder")


def output_file(text: str) -> str:
    """A file to write: not empty, not a folder, in a folder that exists."""
    if not text.strip():
        raise argparse.ArgumentTypeError("the output file name is empty")
    path = Path(text)
    if path.is_dir():
        raise argparse.ArgumentTypeError(f"{text!r} is a folder, not a file")
    _parent_folder(path, text)
    return text


def output_folder(text: str) -> str:
    """A folder to write into: not empty, a folder if it exists, else inside one that exists."""
    if not text.strip():
        raise argparse.ArgumentTypeError("the output folder name is empty")
    path = Path(text)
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


def input_folder(text: str) -> str:
    """A folder that exists."""
    if not Path(text).is_dir():
        raise argparse.ArgumentTypeError(f"{text!r} is not an existing folder")
    return text
