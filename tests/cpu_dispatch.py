"""numpy's SIMD dispatch groups in use on this machine; run as a script, prints them.

numpy picks, when it is imported, a kernel per CPU feature group beyond its build's baseline
(``X86_V3`` for AVX2 and FMA on numpy 2.4, ``AVX2`` etc. on numpy 2.0). ``make test-baseline``
sets ``NPY_DISABLE_CPU_FEATURES`` to what this script prints, so the baseline kernels run, as
on a CPU without those features. The names are read from numpy's runtime information, never
hard-coded, since they differ between numpy versions and CPUs.
"""

from __future__ import annotations


def dispatched() -> list[str]:
    """The dispatch groups beyond numpy's baseline that this CPU has and numpy uses."""
    from numpy._core._multiarray_umath import __cpu_dispatch__, __cpu_features__

    return [name for name in __cpu_dispatch__ if __cpu_features__.get(name)]


if __name__ == "__main__":
    print(" ".join(dispatched()))
