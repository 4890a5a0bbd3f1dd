"""The ``auvsmc`` command line: a thin typer layer over the library. The top layer: it may
import every other.

:mod:`~auvsmc.cli.app` is the entry point; :mod:`~auvsmc.cli.common` holds the typer app, the
consoles (results to stdout, diagnostics to stderr) and the shared options; the commands live
in :mod:`~auvsmc.cli.paper`, :mod:`~auvsmc.cli.run` and :mod:`~auvsmc.cli.study`.
"""

from auvsmc.cli.app import app, main

__all__ = ["app", "main"]
