"""Safe output files: atomic writes (temporary file, then rename), no silent overwrite, and
one writer per output directory.

An interrupted command leaves either the old file or the complete new one, never half of one;
a second command that would write into a directory another one is writing is refused.
"""

from __future__ import annotations

import datetime
import json
import os
import socket
import tempfile
from collections.abc import Callable, Iterator
from contextlib import contextmanager
from pathlib import Path

import filelock

__all__ = [
    "WRITER_LOCK",
    "DirectoryLockedError",
    "OutputExistsError",
    "apply_umask",
    "atomic_path",
    "check_new",
    "exclusive_writer",
    "write_atomic",
]

#: Name of the lock file that :func:`exclusive_writer` keeps inside a directory.
WRITER_LOCK = "_writer.lock"
# Who holds the lock (PID, host, start time, command), written once the lock is taken.
_WRITER_INFO = "_writer.json"


class OutputExistsError(FileExistsError):
    """An output file exists and overwriting was not allowed."""


class DirectoryLockedError(RuntimeError):
    """Another process is writing into the directory (see :func:`exclusive_writer`)."""


def check_new(path: str | Path, force: bool = False) -> Path:
    """``path``, after checking that it does not exist (unless ``force``).

    Raises
    ------
    OutputExistsError
        If the file exists and ``force`` is false.
    """
    path = Path(path)
    if path.exists() and not force:
        raise OutputExistsError(f"{path} exists; use --force to overwrite it")
    return path


def _umask() -> int:
    """The process's umask (read by setting it and restoring it at once)."""
    mask = os.umask(0o022)
    os.umask(mask)
    return mask


def apply_umask(path: Path, directory: bool = False) -> None:
    """Give ``path`` the mode a plain ``open`` (or ``mkdir``) would: ``0o666`` (``0o777``)
    less the umask. :mod:`tempfile` creates private (``0600``/``0700``) files, which
    colleagues and web servers could not read once renamed into place."""
    os.chmod(path, (0o777 if directory else 0o666) & ~_umask())


@contextmanager
def atomic_path(path: str | Path) -> Iterator[Path]:
    """A temporary path beside ``path``; on success it is renamed to ``path``.

    Examples
    --------
    >>> import tempfile, pathlib
    >>> target = pathlib.Path(tempfile.mkdtemp()) / "out.txt"
    >>> with atomic_path(target) as tmp:
    ...     _ = tmp.write_text("done")
    >>> target.read_text()
    'done'
    """
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    fd, name = tempfile.mkstemp(dir=path.parent, prefix=f".{path.name}.", suffix=".tmp")
    os.close(fd)
    tmp = Path(name)
    try:
        apply_umask(tmp)
        yield tmp
        os.replace(tmp, path)
    finally:
        tmp.unlink(missing_ok=True)


def write_atomic(path: str | Path, data: str | bytes | Callable[[Path], object]) -> Path:
    """Write ``data`` (text, bytes, or a function that writes a given path) atomically."""
    path = Path(path)
    with atomic_path(path) as tmp:
        if isinstance(data, str):
            tmp.write_text(data, encoding="utf-8")
        elif isinstance(data, bytes):
            tmp.write_bytes(data)
        else:
            data(tmp)
    return path


@contextmanager
def exclusive_writer(directory: str | Path) -> Iterator[Path]:
    """Hold the one-writer lock of ``directory`` (created if needed) for the ``with`` block.

    The lock is an OS file lock (:mod:`filelock`) on ``directory/_writer.lock``: the operating
    system releases it when its holder exits, however it exits (even ``kill -9``), so a lock
    left by a dead process is simply taken over. Its holder (PID, host, start, command line) is
    recorded beside it for the message of the next writer.

    Raises
    ------
    DirectoryLockedError
        If another process holds the lock; the message names its PID and host.

    Examples
    --------
    >>> import tempfile
    >>> with exclusive_writer(tempfile.mkdtemp()) as held:
    ...     held.name
    '_writer.lock'
    """
    directory = Path(directory)
    directory.mkdir(parents=True, exist_ok=True)
    lock_path = directory / WRITER_LOCK
    lock = filelock.FileLock(lock_path, timeout=0)
    try:
        lock.acquire()
    except filelock.Timeout:
        raise DirectoryLockedError(
            f"{directory} is being written by {_holder(directory)}; wait for it to finish "
            "or stop it, then run the command again"
        ) from None
    try:
        info = {
            "pid": os.getpid(),
            "host": socket.gethostname(),
            "since": datetime.datetime.now().isoformat(timespec="seconds"),
        }
        write_atomic(directory / _WRITER_INFO, json.dumps(info))
        yield lock_path
    finally:
        (directory / _WRITER_INFO).unlink(missing_ok=True)
        lock.release()


def _holder(directory: Path) -> str:
    """``PID n on HOST (since T)`` from the holder record, or ``another process``."""
    try:
        info = json.loads((directory / _WRITER_INFO).read_text())
        return f"PID {info['pid']} on {info['host']} (since {info['since']})"
    except (OSError, ValueError, KeyError, TypeError):
        return "another process"
