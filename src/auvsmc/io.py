"""Safe output files: atomic writes (temporary file, then rename), no silent overwrite, one
writer per output directory, and a marker naming the command that owns an output directory.

An interrupted command leaves either the old file or the complete new one, never half of one;
a second command that would write into a directory another one is writing is refused. A
command writes its outputs only into a new or empty directory or one that its own marker
(:data:`OUTPUT_MARKER`) names, so that ``--force`` never replaces a user's or another
command's files (:func:`check_output_dir`, :func:`mark_output_dir`).
"""

from __future__ import annotations

import datetime
import itertools
import json
import os
import socket
import tempfile
from collections.abc import Callable, Iterable, Iterator
from contextlib import contextmanager, suppress
from pathlib import Path

import filelock

from auvsmc.errors import DirectoryLockedError, ForeignDirectoryError, OutputExistsError

__all__ = [
    "OUTPUT_MARKER",
    "STUDY_MANIFEST",
    "WRITER_LOCK",
    "DirectoryLockedError",
    "ForeignDirectoryError",
    "OutputExistsError",
    "Provisional",
    "apply_umask",
    "atomic_path",
    "check_new",
    "check_output_dir",
    "exclusive_writer",
    "mark_output_dir",
    "output_owner",
    "provisional_writer",
    "write_atomic",
]

#: Name of the lock file that :func:`exclusive_writer` keeps inside a directory.
WRITER_LOCK = "_writer.lock"
# Who holds the lock (PID, host, start time, command), written once the lock is taken.
_WRITER_INFO = "_writer.json"
#: The marker of an output directory: a small JSON file naming the command that owns it.
OUTPUT_MARKER = "_auvsmc_output.json"
#: The manifest of a study's results directory (``auvsmc.studies.storage.MANIFEST``): a
#: directory holding one is a study's, never the output directory of another command.
STUDY_MANIFEST = "_study.json"
_MARKER_FORMAT = "auvsmc-output/1"
# A file that only a tuning run (of a version before markers) leaves in its directory.
_WORKING_FILES = ("study.db",)
# The lock files of exclusive_writer: they make no directory non-empty (a writer's lock says
# who writes, not whose the directory is).
_LOCK_FILES = (WRITER_LOCK, _WRITER_INFO)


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
    recorded beside it for the message of the next writer. The block's end removes the lock
    file, while still holding it: a command leaves no lock file behind. A writer that locked
    the file just before its removal sees that the path no longer names the file it locked,
    and takes the lock again on the new one (so two writers never hold "the" lock).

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
    lock = _take_lock(directory, lock_path)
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
        with suppress(OSError):  # Windows: filelock removes it on release
            lock_path.unlink()
        lock.release()


def _take_lock(directory: Path, lock_path: Path) -> filelock.BaseFileLock:
    """The held lock on ``lock_path``: the file the path names once the lock is taken (a
    file unlinked by its previous holder meanwhile is locked in vain, and let go)."""
    for _ in range(100):  # each retry needs another writer to finish in between
        lock = filelock.FileLock(lock_path, timeout=0)
        try:
            lock.acquire()
        except filelock.Timeout:
            raise DirectoryLockedError(
                f"{directory} is being written by {_holder(directory)}; wait for it to "
                "finish or stop it, then run the command again"
            ) from None
        if _locks_path(lock, lock_path):
            return lock
        lock.release()
    raise DirectoryLockedError(f"{directory}: its lock changed hands 100 times; try again")


def _locks_path(lock: filelock.BaseFileLock, lock_path: Path) -> bool:
    # The descriptor's file is the path's (same device and inode); no descriptor to compare
    # (another platform's lock): trust the lock.
    fd = getattr(getattr(lock, "_context", None), "lock_file_fd", None)
    if not isinstance(fd, int):
        return True
    try:
        held, named = os.fstat(fd), os.stat(lock_path)
    except OSError:
        return False
    return (held.st_dev, held.st_ino) == (named.st_dev, named.st_ino)


class Provisional:
    """What the block of :func:`provisional_writer` added to its directory: removed if the
    block fails before :meth:`keep` is called."""

    def __init__(self, directory: Path, before: set[str]) -> None:
        self.directory = directory
        self._before = before
        self.kept = False

    def keep(self) -> None:
        """Keep what the block wrote, even if it fails later (it holds the user's data)."""
        self.kept = True

    def protect(self, *names: str) -> None:
        """Never remove the files ``names`` (e.g. a database's journal, made when it is
        opened: removing it could lose what it holds)."""
        self._before.update(names)

    def discard(self, name: str) -> None:
        """Remove the file ``name`` now: a file of that name is then one the block made."""
        (self.directory / name).unlink(missing_ok=True)
        self._before.discard(name)

    def undo(self) -> None:
        """Remove the files (never directories) that were not there before the block, but
        the lock's (:func:`exclusive_writer` removes it at the block's end, still holding it)."""
        for entry in os.scandir(self.directory):
            if entry.name in (WRITER_LOCK, _WRITER_INFO) or entry.name in self._before:
                continue
            if not entry.is_dir(follow_symlinks=False):
                Path(entry.path).unlink(missing_ok=True)


@contextmanager
def provisional_writer(directory: str | Path) -> Iterator[Provisional]:
    """:func:`exclusive_writer` for a command that leaves nothing behind if it fails early.

    If the block raises before :meth:`Provisional.keep`, the files it added are removed (the
    lock file as always, by :func:`exclusive_writer`) and so is ``directory`` if it was created
    here and is empty.
    Files that were there before are never touched (unless :meth:`Provisional.discard`
    removed them in the block).

    Examples
    --------
    >>> import tempfile, pathlib
    >>> out = pathlib.Path(tempfile.mkdtemp()) / "new"
    >>> try:
    ...     with provisional_writer(out):
    ...         _ = (out / "study.db").write_text("x")
    ...         raise RuntimeError("failed at start")
    ... except RuntimeError:
    ...     pass
    >>> out.exists()
    False
    """
    directory = Path(directory)
    existed = directory.exists()
    state: Provisional | None = None
    try:
        with exclusive_writer(directory):
            before = set(os.listdir(directory)) - {WRITER_LOCK, _WRITER_INFO}
            state = Provisional(directory, before)
            try:
                yield state
            except BaseException:
                if not state.kept:
                    state.undo()
                raise
    except BaseException:
        if not existed and (state is None or not state.kept):
            with suppress(OSError):  # not empty: another process wrote into it meanwhile
                directory.rmdir()
        raise


def _holder(directory: Path) -> str:
    """``PID n on HOST (since T)`` from the holder record, or ``another process``."""
    try:
        info = json.loads((directory / _WRITER_INFO).read_text())
        return f"PID {info['pid']} on {info['host']} (since {info['since']})"
    except (OSError, ValueError, KeyError, TypeError):
        return "another process"


def _provenance_owner(directory: Path) -> str | None:
    """The command of an output directory written before markers existed (auvsmc 0.2.0), or
    ``None``: its ``provenance.json`` names the command that wrote it and lists every file in
    it, so no file of the user's can be among them.

    >>> import tempfile, pathlib
    >>> out = pathlib.Path(tempfile.mkdtemp())
    >>> _ = (out / "provenance.json").write_text(
    ...     '{"command": ".venv/bin/auvsmc reproduce --out results", "files": ["claims.md"]}')
    >>> _ = (out / "claims.md").write_text("# Claims")
    >>> _provenance_owner(out)
    'reproduce'
    >>> _ = (out / "notes.txt").write_text("mine")
    >>> _provenance_owner(out) is None
    True
    """
    try:
        data = json.loads((directory / "provenance.json").read_text(encoding="utf-8"))
        listed = set(data["files"]) | {"provenance.json", *_LOCK_FILES}
        words = str(data["command"]).split()
        present = {p.name for p in directory.iterdir()}
    except (OSError, ValueError, KeyError, TypeError):
        return None
    if not present <= listed:
        return None
    # The word after the console script (0.2.0 wrote sys.argv: ".venv/bin/auvsmc reproduce").
    after = [word for prev, word in itertools.pairwise(words) if Path(prev).name == "auvsmc"]
    return after[0] if after else None


def output_owner(directory: str | Path) -> str | None:
    """The command that the marker of ``directory`` names, or ``None`` (no valid marker).

    A directory that an auvsmc older than the markers wrote has none; its ``provenance.json``
    then names its command, if it lists every file in the directory.
    """
    marker = Path(directory) / OUTPUT_MARKER
    if not marker.exists() and Path(directory).is_dir():
        return _provenance_owner(Path(directory))
    try:
        data = json.loads(marker.read_text(encoding="utf-8"))
    except (OSError, ValueError):
        return None
    if not isinstance(data, dict) or data.get("format") != _MARKER_FORMAT:
        return None
    command = data.get("command")
    return command if isinstance(command, str) else None


def check_output_dir(
    directory: str | Path, command: str, outputs: Iterable[str] = (), force: bool = False
) -> Path:
    """``directory`` as a :class:`~pathlib.Path`, after checking that ``auvsmc command`` may
    write its ``outputs`` (file names) into it; nothing is written.

    A new or empty directory, or one whose marker names ``command``, may receive the outputs
    (replacing earlier ones only with ``force``). A directory holding a study's results, or
    another command's marker, never may; nor may a directory without a marker that holds files
    named like the outputs (they are the user's) or a tuning run's ``study.db``, or any
    non-empty one with ``force``. The lock files of :func:`exclusive_writer` do not count.

    Raises
    ------
    ForeignDirectoryError
        The directory is not the command's (the message names it and why).
    OutputExistsError
        An output of an earlier run of the command exists and ``force`` is false.

    Examples
    --------
    >>> import tempfile, pathlib
    >>> out = pathlib.Path(tempfile.mkdtemp())
    >>> _ = check_output_dir(out, "report", ["summary.md"])
    >>> _ = mark_output_dir(out, "report")
    >>> check_output_dir(out, "compare")  # doctest: +ELLIPSIS
    Traceback (most recent call last):
    ...
    auvsmc.errors.ForeignDirectoryError: ... holds the outputs of `auvsmc report`; ...
    """
    if not str(directory).strip():
        raise ForeignDirectoryError("--out: an empty path; give the output directory")
    path = Path(directory)
    if not path.exists():
        return path
    if not path.is_dir():
        raise ForeignDirectoryError(f"--out {path}: exists and is not a directory")
    if (path / STUDY_MANIFEST).exists():
        raise ForeignDirectoryError(
            f"--out {path}: holds a study's results ({STUDY_MANIFEST}); give another directory"
        )
    owner = output_owner(path)
    present = [name for name in outputs if (path / name).exists()]
    if owner is None and (path / OUTPUT_MARKER).exists():
        raise ForeignDirectoryError(f"--out {path}: {OUTPUT_MARKER} is not valid; nothing written")
    if owner is not None and owner != command:
        raise ForeignDirectoryError(
            f"--out {path}: holds the outputs of `auvsmc {owner}`; give another directory"
        )
    if owner is None and any(p.name not in _LOCK_FILES for p in path.iterdir()):
        ours = [name for name in _WORKING_FILES if (path / name).exists()]
        if ours or present or force:
            reason = (
                f"holds {ours[0]} of a tuning run"
                if ours
                else f"holds {present[0]}"
                if present
                else "is not empty"
            )
            raise ForeignDirectoryError(
                f"--out {path}: {reason} and is not an output directory of `auvsmc {command}` "
                f"(no {OUTPUT_MARKER}); nothing was written: give a new or empty directory"
            )
    if present and not force:
        raise OutputExistsError(f"{path / present[0]} exists; use --force to overwrite it")
    return path


def mark_output_dir(directory: str | Path, command: str) -> Path:
    """Create ``directory`` if needed and write its marker naming ``command`` (atomically,
    once); returns the marker's path."""
    marker = Path(directory) / OUTPUT_MARKER
    if not marker.exists() or output_owner(directory) != command:
        Path(directory).mkdir(parents=True, exist_ok=True)
        write_atomic(marker, json.dumps({"format": _MARKER_FORMAT, "command": command}) + "\n")
    return marker
