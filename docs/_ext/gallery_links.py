"""Links to the gallery that work both in a clone and on the site.

The gallery's pages exist only once the site is built (sphinx-gallery writes
``docs/gallery/*.rst`` from ``examples/gallery/*.py``), so the markdown pages link to the
examples' sources, which a reader of the clone can open. On the site, this extension points
the same links at the rendered pages: ``../examples/gallery/plot_01_x.py`` becomes
``gallery/plot_01_x.rst`` and ``../examples/gallery/`` the gallery's index.
"""

from __future__ import annotations

import re
from typing import TYPE_CHECKING, Any

if TYPE_CHECKING:  # the tests import site_links without Sphinx
    from sphinx.application import Sphinx

_EXAMPLE = re.compile(r"\]\(((?:\.\./)+)examples/gallery/(plot_\w+)\.py\)")
_GALLERY = re.compile(r"\]\(((?:\.\./)+)examples/gallery/?\)")


def site_links(docname: str, text: str) -> str:
    """``text`` of the page ``docname`` with its links to the gallery's sources pointing at
    the gallery's pages (relative to the page, as in the source)."""
    up = "../" * docname.count("/")
    text = _EXAMPLE.sub(lambda m: f"]({up}gallery/{m.group(2)}.rst)", text)
    return _GALLERY.sub(lambda m: f"]({up}gallery/index.rst)", text)


def _rewrite(app: Sphinx, docname: str, source: list[str]) -> None:
    if app.env.doc2path(docname).suffix == ".md":
        source[0] = site_links(docname, source[0])


def setup(app: Sphinx) -> dict[str, Any]:
    app.connect("source-read", _rewrite)
    return {"parallel_read_safe": True, "version": "1"}
