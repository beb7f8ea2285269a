"""Output safety: what a command may replace, and the folders it writes into.

Every command that writes goes through here (files through :mod:`circuitc.atomic`, which
calls :func:`check_replaceable`; folders through :class:`OutputFolder`). The rules:

- only a regular file is ever replaced; a device node (``-o /dev/null``), a symbolic link, a
  pipe or a socket is refused, because the atomic rename would put a file in its place;
- ``-`` means standard output where the format allows it (:func:`is_stdout`);
- a folder is written only when it is new, empty, or was made by the same command (it holds
  :data:`MARKER` naming the command), unless the user says ``--force``;
- one writer at a time: :data:`LOCK` is held with ``flock`` while a command writes the folder,
  so a second writer is refused, and a lock file left by a killed process (the kernel drops
  its ``flock``) is recognised as stale and taken over;
- temporary files a killed writer left (``.NAME.*.tmp``) are removed when the folder is opened,
  and so are temporary folders (``.NAME.PID.*.tmpdir``, a folder written whole and then renamed)
  whose writer PID is no longer running; a live writer's folder is never touched.

Refusals are :class:`~circuitc.errors.CircuitcError`: one line, exit status 2.
"""

from __future__ import annotations

import contextlib
import fcntl
import glob
import json
import os
import shutil
import stat
import tempfile
from pathlib import Path
from typing import Iterator
import shlex

from circuitc.errors import CircuitcError

#: the file naming the command that made a folder
MARKER = ".circuitc.json"
#: the lock file of a folder being written
LOCK = ".circuitc.lock"
#: how atomic writes name their temporary files: ``.TARGET.RANDOM.tmp``
TEMP_GLOB = ".*.tmp"
#: how a folder written whole and then renamed is named meanwhile: ``.TARGET.PID.RANDOM.tmpdir``
TEMP_FOLDER_SUFFIX = ".tmpdir"

_KINDS = [(stat.S_ISCHR, "a character device"), (stat.S_ISBLK, "a block device"), (stat.S_ISFIFO, "a pipe"),
          (stat.S_ISSOCK, "a socket"), (stat.S_ISLNK, "a symbolic link"), (stat.S_ISDIR, "a folder")]

#: the command that resumes the job in progress, printed when it is interrupted (set by commands)
resume_hint: str = ""
#: the arguments of the running ``circuitc`` command (set by the command line's main)
command_line: list[str] = []


def resume_command(flag: str | None = "--resume") -> str:
    """Return the running command line as a shell command, with *flag* added once (None: as it is)."""
    argv = [a for a in command_line if a != flag]
    return shlex.join(["circuitc", *argv, *([flag] if flag else [])])


def is_stdout(path: str | os.PathLike) -> bool:
    """Return True when *path* is ``-``: write to standard output instead of a file."""
    return str(path) == "-"


def _kind(mode: int) -> str:
    for test, name in _KINDS:
        if test(mode):
            return name
    return "not a regular file"


def check_replaceable(path: str | os.PathLike) -> None:
    """Refuse (CircuitcError) to write *path* when it exists and is not a regular file.

    Takes the target path; returns None when it is absent or a regular file. A symbolic link
    is refused even when it points at a regular file: replacing it would cut the link.
    """
    try:
        mode = os.lstat(path).st_mode
    except FileNotFoundError:
        return
    except OSError as err:
        raise CircuitcError(str(path), f"cannot write here: {err.strerror or err}") from None
    if not stat.S_ISREG(mode):
        raise CircuitcError(str(path), f"is {_kind(mode)}, not a regular file: circuitc replaces only regular "
                                       "files (name a new file, or - for standard output where the format allows)")


def clean_temporaries(folder: str | os.PathLike, name: str | None = None) -> int:
    """Remove the temporary files an interrupted atomic write left in *folder* (recursively).

    With *name*, only those of that one target (``.NAME.*.tmp``, not recursive). Returns the
    number removed.
    """
    root = Path(folder)
    if not root.is_dir():
        return 0
    found = root.glob(f".{glob.escape(name)}.*.tmp") if name is not None else root.rglob(TEMP_GLOB)
    removed = 0
    for path in found:
        if path.is_file() and not path.is_symlink():
            try:
                path.unlink()
                removed += 1
            except OSError:
                pass
    return removed


def temp_folder(target: str | os.PathLike, where: str | os.PathLike | None = None) -> Path:
    """Create and return a fresh temporary folder beside *target* (or in *where*), to be renamed
    into its place.

    Its name, ``.NAME.PID.RANDOM.tmpdir``, carries this process's id, so that
    :func:`clean_stale_folders` can tell one a killed writer left from one still being written.
    Raises OSError when the folder it goes in cannot be written.
    """
    target = Path(target)
    parent = Path(where) if where is not None else (target.parent if str(target.parent) else Path("."))
    return Path(tempfile.mkdtemp(prefix=f".{target.name}.{os.getpid()}.", suffix=TEMP_FOLDER_SUFFIX, dir=parent))


@contextlib.contextmanager
def staging_folder(target: str | os.PathLike, failure: str) -> Iterator[Path]:
    """Yield a fresh :func:`temp_folder` to write a set of files into, which the caller renames
    into place: inside *target* when it is a folder already (so that the renames stay on its
    file system, a mount point's too), else beside it. On any error the folder and what it
    holds are removed, and an ``OSError`` is raised as :class:`CircuitcError` naming *target*:
    ``FAILURE: why``. The temporary folders of killed writers, beside or inside, are removed
    first."""
    target = Path(target)
    parent = target.parent if str(target.parent) else Path(".")
    where = target if target.is_dir() else parent
    try:
        where.mkdir(parents=True, exist_ok=True)
        for folder in {parent, where}:  # a killed writer's, staged beside or inside
            clean_stale_folders(folder)
        tmp = temp_folder(target, where)
    except OSError as err:
        raise CircuitcError(str(target), f"cannot create the output folder: {err.strerror or err}") from None
    try:
        yield tmp
    except OSError as err:
        shutil.rmtree(tmp, ignore_errors=True)
        raise CircuitcError(str(target), f"{failure}: {err.strerror or err}") from None
    except BaseException:
        shutil.rmtree(tmp, ignore_errors=True)
        raise


def write_synced(path: Path, data: str | bytes) -> None:
    """Write *data* (text as UTF-8, newlines as given) to the new file *path* in a staging
    folder, flushed to the disk, mode 0644."""
    with open(path, "wb") as handle:
        handle.write(data.encode("utf-8") if isinstance(data, str) else data)
        handle.flush()
        os.fsync(handle.fileno())
    os.chmod(path, 0o644)


def put_in_place(tmp: Path, target: Path, names) -> None:
    """Move a :func:`staging_folder`'s files into *target*: a new *target* is the staging folder
    renamed, in one step; an existing one gets each of *names* (in order) by a rename, a folder
    among them replacing the old one of its name, and the emptied staging folder goes."""
    if not target.exists():
        os.chmod(tmp, 0o755)
        os.replace(tmp, target)
        return
    for name in names:
        if (tmp / name).is_dir() and (target / name).is_dir():
            shutil.rmtree(target / name)
        os.replace(tmp / name, target / name)
    tmp.rmdir()


def _writer_pid(name: str) -> int | None:
    """Return the PID in a :func:`temp_folder` name, or None when *name* is not one."""
    if not (name.startswith(".") and name.endswith(TEMP_FOLDER_SUFFIX)):
        return None
    parts = name[:-len(TEMP_FOLDER_SUFFIX)].rsplit(".", 2)
    if len(parts) != 3 or not parts[1].isdigit() or int(parts[1]) <= 0:
        return None
    return int(parts[1])


def _running(pid: int) -> bool:
    if pid == os.getpid():
        return True
    try:
        os.kill(pid, 0)
    except ProcessLookupError:
        return False
    except OSError:  # EPERM: another user's live process
        return True
    return True


def clean_stale_folders(folder: str | os.PathLike) -> int:
    """Remove the :func:`temp_folder` folders in *folder* whose writer is no longer running.

    A folder whose PID is a live process (the writer, or one that reused its id) is kept, so a
    writer is never robbed of its folder. Not recursive. Returns the number removed.
    """
    root = Path(folder)
    if not root.is_dir():
        return 0
    removed = 0
    for path in root.glob(".*" + TEMP_FOLDER_SUFFIX):
        pid = _writer_pid(path.name)
        if pid is None or path.is_symlink() or not path.is_dir() or _running(pid):
            continue
        shutil.rmtree(path, ignore_errors=True)
        removed += not path.exists()
    return removed


def _check_folder_path(path: Path, option: str) -> None:
    try:
        mode = os.lstat(path).st_mode
    except FileNotFoundError:
        for parent in path.parents:
            if parent.exists() or parent.is_symlink():
                if not parent.is_dir():
                    raise CircuitcError(option, f"{str(parent)!r} is not a folder") from None
                break
        return
    if stat.S_ISLNK(mode):
        raise CircuitcError(option, f"{str(path)!r} is a symbolic link: give the folder itself")
    if not stat.S_ISDIR(mode):
        raise CircuitcError(option, f"{str(path)!r} exists and is {_kind(mode)}, not a folder")


def folder_command(path: str | os.PathLike) -> str | None:
    """Return the command recorded in *path*'s :data:`MARKER`, or None when there is none."""
    try:
        data = json.loads((Path(path) / MARKER).read_text(encoding="utf-8"))
    except (OSError, ValueError):
        return None
    return data.get("command") if isinstance(data, dict) else None


class OutputFolder:
    """A folder one command writes, held for the time it writes (a context manager).

    ``OutputFolder(path, command, force=False, option="--out", known=())``: on entry the folder
    is checked (see the module docstring), created with its parents, marked as *command*'s,
    locked and cleaned of stale temporary files; on exit the lock is released, and a folder this
    entry created is removed again when the command failed before writing anything into it.
    *known*: relative paths whose presence also marks a folder as *command*'s (one written before
    folders were marked). Raises CircuitcError when the folder is a symlink or not a folder,
    holds files of something else (without *force*) or is being written by another circuitc.
    """

    def __init__(self, path: str | os.PathLike, command: str, force: bool = False, option: str = "--out",
                 known: tuple[str, ...] = ()):
        self.path = Path(path)
        self.command = command
        self.force = force
        self.option = option
        self.known = known
        self._fd: int | None = None
        self._created = False
        self._made: list[Path] = []

    def check(self) -> None:
        """Refuse a path that is not a folder, or a foreign non-empty folder; write nothing."""
        _check_folder_path(self.path, self.option)
        if not self.path.is_dir() or self.force:
            return
        owner = folder_command(self.path)
        if owner == self.command or (owner is None and any((self.path / k).exists() for k in self.known)):
            return
        entries = [p.name for p in self.path.iterdir() if p.name != LOCK]
        if entries:
            made_by = f"circuitc {owner}" if owner else "something other than circuitc " + self.command
            count = f"{len(entries)} entr{'y' if len(entries) == 1 else 'ies'}"
            raise CircuitcError(self.option, f"{str(self.path)!r} is not empty and was made by {made_by} "
                                             f"({count}, e.g. {sorted(entries)[0]!r}); choose a new folder, or "
                                             "add --force to write into it")

    def __enter__(self) -> "OutputFolder":
        self.check()
        self._created = not self.path.exists()
        # the folders this entry makes, the output folder first, to remove again on an early failure
        self._made = [self.path] + [p for p in self.path.parents if not p.exists()] if self._created else []
        try:
            self.path.mkdir(parents=True, exist_ok=True)
            fd = os.open(self.path / LOCK, os.O_RDWR | os.O_CREAT | os.O_NOFOLLOW, 0o644)
        except OSError as err:
            raise CircuitcError(str(self.path), f"cannot write here: {err.strerror or err}") from None
        try:
            fcntl.flock(fd, fcntl.LOCK_EX | fcntl.LOCK_NB)
        except OSError:
            holder = os.pread(fd, 64, 0).decode("ascii", "replace").strip() or "unknown"
            os.close(fd)
            raise CircuitcError(self.option, f"{str(self.path)!r} is being written by another circuitc (pid "
                                             f"{holder}); wait for it to finish or choose another folder") from None
        self._fd = fd
        try:
            os.ftruncate(fd, 0)
            os.pwrite(fd, f"{os.getpid()}\n".encode(), 0)
            clean_temporaries(self.path)
            clean_stale_folders(self.path)
            if folder_command(self.path) != self.command:
                from circuitc.atomic import write_text  # atomic imports this module

                write_text(self.path / MARKER, json.dumps({"command": self.command}) + "\n")
        except BaseException as err:
            # a full disk, say: undo what this entry made, as a failed command would
            self.__exit__(type(err), err, None)
            if isinstance(err, OSError):
                raise CircuitcError(str(self.path), f"cannot write here: {err.strerror or err}") from None
            raise
        return self

    def __exit__(self, kind, value, traceback) -> None:
        if self._fd is None:
            return
        if kind is not None and self._created and {p.name for p in self.path.iterdir()} <= {MARKER, LOCK}:
            for name in (MARKER, LOCK):
                (self.path / name).unlink(missing_ok=True)
            os.close(self._fd)
            self._fd = None
            for folder in self._made:
                try:
                    folder.rmdir()
                except OSError:
                    break
            return
        # the lock file stays (unlinking it would let a waiting writer lock a file no one else sees)
        os.ftruncate(self._fd, 0)
        os.close(self._fd)
        self._fd = None
