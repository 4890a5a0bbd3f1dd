"""Studies: Monte Carlo and sweeps over a scenario file, their storage and reports.

Owns the study plan (grid points x samples x controllers, seeded from one SeedSequence), the
chunked runner on any executor, the Parquet/Zarr storage that loses nothing, and reports.

May import: :mod:`auvsmc.files`, :mod:`auvsmc.sim`, :mod:`auvsmc.control`,
:mod:`auvsmc.model` and the top-level helpers; not the paper, interfaces or CLI.
"""
