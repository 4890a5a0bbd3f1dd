"""The ``auvsmc`` command line: a thin typer layer over the library. The top layer: it may
import every other.

:mod:`~auvsmc.cli.app` is the entry point; :mod:`~auvsmc.cli.common` holds the typer app and
the consoles (results to stdout, diagnostics to stderr), :mod:`~auvsmc.cli.options` the
options several commands share; the commands live in :mod:`~auvsmc.cli.paper`,
:mod:`~auvsmc.cli.run`, :mod:`~auvsmc.cli.study`, :mod:`~auvsmc.cli.export` and
:mod:`~auvsmc.cli.tune`.
"""

from auvsmc.cli.app import app, main

__all__ = ["app", "main"]
