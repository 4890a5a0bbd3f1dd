"""Sphinx configuration of the auvsmc documentation (``make docs``).

Built offline: no intersphinx inventory is fetched; references to third-party types are
ignored by name (``nitpick_ignore_regex``) instead. The scenario-file reference and the CLI
reference are generated at build time from the pydantic models and the typer app.
"""

from __future__ import annotations

import os
import sys
from pathlib import Path

import matplotlib

matplotlib.use("Agg")

HERE = Path(__file__).resolve().parent
sys.path[:0] = [str(HERE.parent / "src"), str(HERE / "_ext")]

import auvsmc  # noqa: E402

project = "auvsmc"
author = "auvsmc developers"
copyright = "2026, auvsmc developers"
release = auvsmc.__version__
version = release

extensions = [
    "sphinx.ext.autodoc",
    "sphinx.ext.autosummary",
    "sphinx.ext.mathjax",
    "numpydoc",
    "myst_parser",
    "sphinx_copybutton",
    "sphinx_gallery.gen_gallery",
    "cli_reference",
    "auvsmc_autodoc",
    "scenario_reference",
    "gallery_links",
]

source_suffix = {".rst": "restructuredtext", ".md": "markdown"}
root_doc = "index"
exclude_patterns = ["_build", "README.md", "tune_fronts.md", "remus_tune_fronts.md", "**/GALLERY_HEADER.rst"]
templates_path = ["_templates"]
nitpicky = True

# --- API reference ----------------------------------------------------------------------------
autosummary_generate = True
autosummary_imported_members = False
autodoc_typehints = "none"  # the numpydoc sections carry the types, with units
autodoc_member_order = "bysource"
autodoc_default_options = {
    "members": True,
    "undoc-members": True,
    "exclude-members": "model_config,model_fields,model_computed_fields,model_post_init,model_copy",
}
autodoc_inherit_docstrings = True  # overrides of a documented method keep its text
# The class-based autodoc (Sphinx 9 still ships it): type aliases documented as data.
autodoc_use_legacy_class_based = True
numpydoc_show_class_members = False
numpydoc_class_members_toctree = False
numpydoc_xref_param_type = False
numpydoc_validation_checks: set[str] = set()

# Third-party and builtin types have no inventory offline: do not try to resolve them.
nitpick_ignore_regex = [
    (
        r"py:.*",
        r"(numpy|np|pandas|pd|pydantic|pydantic_core|scipy|matplotlib|typer|click"
        r"|rich|gymnasium|gym|control|dask|distributed|xarray|zarr|pyarrow|numba|concurrent"
        r"|collections|typing|types|pathlib|enum|os|io|abc|tempfile|optuna|sqlalchemy|filelock|tomlkit|annotated_types)"
        r"(\..*)?",
    ),
    (
        r"py:.*",
        r"(NDArray|ArrayLike|Any|Path|Mapping|Sequence|Iterable|Iterator|Callable"
        r"|Executor|Future|DataFrame|Series|Figure|Axes|Generator|SeedSequence|BaseModel"
        r"|Literal|Self|StrEnum|Enum|TextIO|Exception|ValueError|UserWarning|Warning)",
    ),
    # Private helpers (auvsmc._jit, _Windowed) are not part of the reference.
    (r"py:.*", r"(.*\.)?_[A-Za-z].*"),
    # A scenario part that auvsmc.model.parts does not export (documented in the file reference).
    (r"py:class", r"(auvsmc\.model\.parts\.)?CoefficientVariation"),
    # Not exported by auvsmc.interfaces.pycontrol (its closed loop's input names).
    (r"py:data", r"REFERENCE_INPUTS"),
    (
        r"py:.*",
        r"(int|float|str|bool|bytes|dict|list|tuple|set|None|object|type|callable"
        r"|optional|default|array|sequence|mapping|iterable|function)",
    ),
]

# --- pages and theme --------------------------------------------------------------------------
myst_enable_extensions = ["colon_fence", "dollarmath", "deflist"]
myst_heading_anchors = 3
html_theme = "pydata_sphinx_theme"
html_title = f"auvsmc {release}"
html_static_path: list[str] = []
html_theme_options = {
    "navigation_with_keys": False,
    "show_toc_level": 2,
    "navbar_end": ["theme-switcher"],
    "footer_start": ["copyright"],
    "footer_end": ["sphinx-version"],
}
html_show_sourcelink = False
pygments_style = "sphinx"

# --- gallery ----------------------------------------------------------------------------------
os.environ.setdefault("AUVSMC_DOCS_BUILD", "1")
sphinx_gallery_conf = {
    "examples_dirs": [str(HERE.parent / "examples" / "gallery")],
    "gallery_dirs": ["gallery"],
    "filename_pattern": r"/plot_",
    "download_all_examples": False,
    "remove_config_comments": True,
    "within_subsection_order": "FileNameSortKey",
    "show_memory": False,
    "capture_repr": ("_repr_html_", "__repr__"),
    "matplotlib_animations": False,
    "plot_gallery": "True",
    "abort_on_example_error": True,
    "reference_url": {"auvsmc": None},
    # Names come from the packages (``from auvsmc.sim import summary``): link them to the
    # module that documents them (auvsmc.sim.metrics.summary), not to the package's page.
    "prefer_full_module": {r"auvsmc(\..*)?"},
    "image_scrapers": ("figure_scraper.auvsmc_figures",),
    "write_computation_times": False,  # its page loads scripts from a CDN
}
