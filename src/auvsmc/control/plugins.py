"""Laws from outside auvsmc: installed plug-ins, and Python paths a scenario file names.

**Plug-ins.** An installed package registers a law under a name of the registry with an entry
point of the group ``auvsmc.laws`` (in its ``pyproject.toml``)::

    [project.entry-points."auvsmc.laws"]
    adaptive-blc = "my_laws:AdaptiveBLC"

The class must subclass :class:`~auvsmc.control.base.SlidingModeController`. Once the package
is installed, ``adaptive-blc`` is a registry name like ``blc``: in :func:`controller`, in
scenario files (``[controllers.adaptive-blc]``), ``compare``, ``montecarlo`` and ``sweep``.
A plug-in that fails to load is left out of the registry, and :data:`PLUGIN_ERRORS` says why
(``auvsmc controllers`` lists it).

**Python paths.** A scenario file may name ``law = "module:Class"`` outside the registry. A
scenario file is data: such code is imported only inside :func:`allowing_imports` (the
``--allow-import`` flag of the command line); otherwise :func:`import_law` refuses, naming the
code it would import.
"""

from __future__ import annotations

import importlib
import re
from collections.abc import Iterator, MutableMapping
from contextlib import contextmanager
from contextvars import ContextVar
from importlib.metadata import entry_points
from typing import Any

from auvsmc.control.base import SlidingModeController
from auvsmc.errors import ImportNotAllowedError, InputError, InputTypeError

__all__ = [
    "PLUGIN_ERRORS",
    "PLUGIN_GROUP",
    "ImportNotAllowedError",
    "allowing_imports",
    "failure",
    "import_law",
    "is_import_path",
    "load_plugins",
    "plugin_sources",
]

#: Entry-point group of plug-in laws.
PLUGIN_GROUP = "auvsmc.laws"
#: Plug-in name -> why it is not in the registry (failed import, not a controller, name taken).
PLUGIN_ERRORS: dict[str, str] = {}
#: Plug-in name -> its ``module:Class`` (for ``validate`` and ``controllers``).
_SOURCES: dict[str, str] = {}

_ALLOW_IMPORT: ContextVar[bool] = ContextVar("allow_import", default=False)
_PATH = re.compile(r"^[A-Za-z_][\w.]*:[A-Za-z_][\w.]*$")

Registry = MutableMapping[str, tuple[type[SlidingModeController], dict[str, Any]]]


def failure(exc: BaseException) -> str:
    """An exception as one line: its type and the first line of its message.

    Examples
    --------
    >>> failure(RuntimeError("no licence server\\nretry later"))
    'RuntimeError: no licence server'
    """
    lines = str(exc).strip().splitlines()
    return f"{type(exc).__name__}: {lines[0]}" if lines else type(exc).__name__


def _controller_class(obj: Any, source: str) -> type[SlidingModeController]:
    if not (isinstance(obj, type) and issubclass(obj, SlidingModeController)):
        raise InputTypeError(f"{source} is not a SlidingModeController subclass (got {obj!r})")
    return obj


def load_plugins(registry: Registry) -> list[str]:
    """Add the laws of the installed ``auvsmc.laws`` entry points to ``registry``.

    Returns the names added; a plug-in already registered (by this function, with the same
    class) is skipped; a built-in name cannot be taken.
    """
    added = []
    for point in entry_points(group=PLUGIN_GROUP):
        name, source = point.name, point.value
        if name in registry and _SOURCES.get(name) == source:
            continue
        if name in registry:
            PLUGIN_ERRORS[name] = f"{source}: the name {name!r} is taken by a built-in law"
            continue
        try:
            cls = _controller_class(point.load(), source)
        except Exception as exc:  # a broken plug-in must not break auvsmc
            PLUGIN_ERRORS[name] = f"{source}: {failure(exc)}"
            continue
        PLUGIN_ERRORS.pop(name, None)
        _SOURCES[name] = source
        # The plug-in's registry name labels its runs unless the class names itself.
        registry[name] = (cls, {} if cls.name == name else {"label": name})
        added.append(name)
    return added


def plugin_sources() -> dict[str, str]:
    """Registered plug-in name -> the ``module:Class`` it comes from."""
    return dict(_SOURCES)


def is_import_path(law: str) -> bool:
    """``True`` for a ``module:Class`` path (``my_pkg.laws:AdaptiveBLC``)."""
    return bool(_PATH.match(law))


@contextmanager
def allowing_imports(allowed: bool = True) -> Iterator[None]:
    """Within the block, :func:`import_law` may import the code a scenario file names."""
    token = _ALLOW_IMPORT.set(allowed)
    try:
        yield
    finally:
        _ALLOW_IMPORT.reset(token)


def import_law(path: str) -> type[SlidingModeController]:
    """The controller class at ``module:Class``, imported only if imports are allowed.

    Raises
    ------
    ImportNotAllowedError
        Outside :func:`allowing_imports`.
    ValueError
        If the path cannot be imported (whatever its module raises at import: a
        ``SyntaxError``, a ``RuntimeError`` ...) or is not a controller class; the message names
        the path and the first line of the error.
    """
    if not _ALLOW_IMPORT.get():
        raise ImportNotAllowedError(
            f"{path!r} is Python code outside the registry; a scenario file is data, so auvsmc "
            "imports it only with --allow-import (or install it as an auvsmc.laws plug-in)"
        )
    module, _, qualname = path.partition(":")
    try:
        obj: Any = importlib.import_module(module)
        for part in qualname.split("."):
            obj = getattr(obj, part)
        return _controller_class(obj, path)
    except Exception as exc:  # the module's own code runs at import: any error can come
        raise InputError(f"cannot import {path!r}: {failure(exc)}") from None
