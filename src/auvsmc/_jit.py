"""One decorator for every compiled function, and the way back to plain Python.

Every numerical kernel of auvsmc is written once, as plain Python that numba can compile.
``jit`` compiles it (cached on disk, so a second process loads machine code instead of
compiling); :func:`interpreted` returns the *same source* executed by the Python interpreter,
with every compiled callee replaced by its own interpreted version. The plain-Python engine
path is built with :func:`interpreted`, so there is no second copy of the math.
"""

from __future__ import annotations

import types
from collections.abc import Callable
from typing import Any

import numba

__all__ = ["interpreted", "jit", "jit_inline"]

#: Decorator for every kernel: nopython mode, no GIL, cached on disk.
jit = numba.njit(cache=True, nogil=True, error_model="numpy")

#: Decorator for the small plant functions evaluated at every RK4 stage: inlined by numba into
#: their caller (measured: a separately compiled call costs about 0.15 us here, five times the
#: work it does).
jit_inline = numba.njit(cache=True, nogil=True, error_model="numpy", inline="always")

_INTERPRETED: dict[int, Callable[..., Any]] = {}


def _is_dispatcher(obj: object) -> bool:
    return isinstance(obj, numba.core.registry.CPUDispatcher)


def _is_kernel(obj: object) -> bool:
    # With NUMBA_DISABLE_JIT=1, ``numba.njit`` returns the plain function: auvsmc's own
    # functions are then the kernels to recurse into, or the overrides would not reach them.
    if _is_dispatcher(obj):
        return True
    disabled = bool(getattr(numba.config, "DISABLE_JIT", False))  # set from the environment
    return disabled and isinstance(obj, types.FunctionType) and obj.__module__.startswith("auvsmc.")


def interpreted(fn: Any, **overrides: Callable[..., Any]) -> Callable[..., Any]:
    """Return the plain-Python version of a jitted function.

    The returned function runs the bytecode of ``fn`` in the interpreter; every global it
    calls that is itself a jitted function is replaced (recursively) by its interpreted
    version, and any global named in ``overrides`` is replaced by the given callable.

    Parameters
    ----------
    fn
        A function decorated with :data:`jit` (or a plain function).
    **overrides
        Global names to rebind, in ``fn`` and in every jitted function it calls, e.g. the
        dispatcher of the reaching laws, to run a user-written law.

    Returns
    -------
    callable
        The same source, executed by Python.
    """
    py = fn.py_func if _is_dispatcher(fn) else fn
    if not overrides and id(py) in _INTERPRETED:
        return _INTERPRETED[id(py)]
    scope = dict(py.__globals__)
    for name in py.__code__.co_names:
        if name in overrides:
            scope[name] = overrides[name]
        elif _is_kernel(scope.get(name)):
            # Overrides reach callees too: a law called deep in the loop is rebound there.
            scope[name] = interpreted(scope[name], **overrides)
    clone = types.FunctionType(py.__code__, scope, py.__name__, py.__defaults__, py.__closure__)
    clone.__doc__ = py.__doc__
    if not overrides:
        _INTERPRETED[id(py)] = clone
    return clone
