"""Reading the user's TOML files (scenario, study and tune files) within bounds.

A path on the command line may name anything: a device that never ends (``/dev/zero``), a
named pipe (opening it waits for a writer), a file of gigabytes, or TOML nested so deep that
the parser's recursion overflows. :func:`read_text` and :func:`parse` refuse each of them
before it costs memory or shows a traceback, with a :class:`UnreadableFileError` that says
which. :func:`auvsmc.files.scenario_file.load` reports it as a :class:`ConfigError`.
"""

from __future__ import annotations

import os
import stat
import tomllib
from collections.abc import Mapping
from pathlib import Path
from typing import Any

from auvsmc.errors import UnreadableFileError

__all__ = ["MAX_DEPTH", "MAX_FILE_BYTES", "UnreadableFileError", "parse", "read_text"]

#: Largest file read (bytes): the longest example file is a few kB.
MAX_FILE_BYTES = 10 * 1024 * 1024
#: Deepest nesting of tables and arrays read (a scenario file needs about 6 levels).
MAX_DEPTH = 32

_KINDS = (
    (stat.S_ISDIR, "a directory"),
    (stat.S_ISCHR, "a character device"),
    (stat.S_ISBLK, "a block device"),
    (stat.S_ISFIFO, "a named pipe"),
    (stat.S_ISSOCK, "a socket"),
)


def read_text(path: str | Path) -> str:
    """The text of a regular UTF-8 file of at most :data:`MAX_FILE_BYTES`.

    Raises
    ------
    UnreadableFileError
        For a missing or unreadable path, anything but a regular file (checked before it is
        opened: opening a named pipe blocks), a larger file, or bytes that are not UTF-8.
    """
    too_large = UnreadableFileError(
        f"cannot read the file: larger than {MAX_FILE_BYTES // 2**20} MB, the most a "
        "scenario, study or tune file may hold"
    )
    try:
        info = os.stat(path)
        if not stat.S_ISREG(info.st_mode):
            kind = next((name for test, name in _KINDS if test(info.st_mode)), "a special file")
            raise UnreadableFileError(f"cannot read the file: not a regular file ({kind})")
        if info.st_size > MAX_FILE_BYTES:
            raise too_large
        with open(path, "rb") as stream:
            data = stream.read(MAX_FILE_BYTES + 1)  # +1: a file that grew since stat() shows
    except OSError as exc:
        raise UnreadableFileError(f"cannot read the file: {exc}") from None
    if len(data) > MAX_FILE_BYTES:
        raise too_large
    try:
        return data.decode("utf-8")
    except UnicodeDecodeError as exc:
        raise UnreadableFileError(f"cannot read the file: not UTF-8 text ({exc})") from None


def depth(value: Any) -> int:
    """Levels of nested tables and arrays in ``value`` (0 for a scalar), without recursion.

    Examples
    --------
    >>> depth({"a": {"b": [1, 2]}, "c": 3})
    3
    """
    deepest, stack = 0, [(value, 0)]
    while stack:
        node, level = stack.pop()
        if isinstance(node, Mapping):
            node = list(node.values())
        if isinstance(node, list):
            deepest = max(deepest, level + 1)
            stack += [(child, level + 1) for child in node]
    return deepest


def parse(text: str) -> dict[str, Any]:
    """The TOML document of ``text``, at most :data:`MAX_DEPTH` levels deep.

    Raises
    ------
    UnreadableFileError
        For text that is not TOML, or nested deeper.
    """
    too_deep = UnreadableFileError(f"nested deeper than {MAX_DEPTH} levels (tables or arrays)")
    try:
        document = tomllib.loads(text)
    except tomllib.TOMLDecodeError as exc:
        raise UnreadableFileError(f"not valid TOML: {exc}") from None
    except RecursionError:
        # tomllib recurses once per level of inline tables and arrays: its limit is far
        # beyond MAX_DEPTH, so the document is deeper.
        raise too_deep from None
    if depth(document) > MAX_DEPTH:
        raise too_deep
    return document
