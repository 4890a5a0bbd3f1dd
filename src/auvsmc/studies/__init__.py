"""Studies: Monte Carlo and sweeps over a scenario file, their storage and reports.

Owns the study plan (grid points x samples x controllers, seeded from one SeedSequence), the
chunked runner on any executor, the Parquet/Zarr storage that loses nothing, and reports.

May import: :mod:`auvsmc.files`, :mod:`auvsmc.sim`, :mod:`auvsmc.control`,
:mod:`auvsmc.model` and the top-level helpers; not the paper, interfaces or CLI.
"""

# The public names are those of ``__init__.pyi``, which type checkers read; each is imported on
# its first access (lazy_loader, scientific-python SPEC 1), so that importing one module of the
# package loads none of the others.
import lazy_loader

__getattr__, __dir__, __all__ = lazy_loader.attach_stub(__name__, __file__)
