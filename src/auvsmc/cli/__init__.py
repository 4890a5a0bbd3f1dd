"""The ``auvsmc`` command line: a thin typer layer over the library. The top layer: it may
import every other."""

from auvsmc.cli.app import app, main

__all__ = ["app", "main"]
