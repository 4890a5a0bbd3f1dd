"""Lazy re-exports for the package ``__init__`` modules (PEP 562).

A package lists its public names with the module that defines each; the name is imported on
first access. ``import auvsmc`` thus loads no compiler, scipy, pandas or matplotlib: numba
alone takes most of a second to import, scipy.signal another second (measured with
``python -X importtime``), and a command that only prints its help needs neither.
"""

from __future__ import annotations

import importlib
import sys
from collections.abc import Callable, Mapping
from typing import Any

__all__ = ["lazy_exports"]


def lazy_exports(
    package: str, exports: Mapping[str, str]
) -> tuple[Callable[[str], Any], Callable[[], list[str]]]:
    """The module ``__getattr__`` and ``__dir__`` of a package that re-exports names lazily.

    Parameters
    ----------
    package : str
        The package's ``__name__``.
    exports : mapping of str to str
        Public name -> the module that defines it (``"auvsmc.sim.engine"``), or
        ``"module:attribute"`` where the public name differs from the module's.

    Returns
    -------
    (__getattr__, __dir__)
        Assign both at the package's top level. ``__getattr__`` imports the module on the
        first access of a name and stores the value in the package, so that later accesses
        are plain attribute lookups.
    """

    def __getattr__(name: str) -> Any:  # noqa: N807 (the module hook PEP 562 names)
        target = exports.get(name)
        if target is None:
            raise AttributeError(f"module {package!r} has no attribute {name!r}")
        module_name, _, attribute = target.partition(":")
        value = getattr(importlib.import_module(module_name), attribute or name)
        setattr(sys.modules[package], name, value)
        return value

    def __dir__() -> list[str]:  # noqa: N807
        return sorted(set(vars(sys.modules[package])) | set(exports))

    return __getattr__, __dir__
