"""The documentation: every scenario-file field is described, and the built site has no broken
local link or image.

The site is built by ``make docs`` (which runs this file after the build); without a build
(``docs/_build/html`` absent) the link check is skipped, the description check is not.
"""

from __future__ import annotations

import sys
from html.parser import HTMLParser
from pathlib import Path
from urllib.parse import unquote, urlsplit

import pytest

ROOT = Path(__file__).resolve().parents[1]
HTML = ROOT / "docs" / "_build" / "html"
sys.path.insert(0, str(ROOT / "docs" / "_ext"))

import scenario_schema  # noqa: E402  (docs/_ext: the schema the reference is rendered from)


class _Links(HTMLParser):
    """The ``href`` of links and stylesheets and the ``src`` of images and scripts of a page."""

    def __init__(self) -> None:
        super().__init__()
        self.targets: list[tuple[str, str]] = []
        self.ids: set[str] = set()

    def handle_starttag(self, tag: str, attrs: list[tuple[str, str | None]]) -> None:
        values = dict(attrs)
        if values.get("id"):
            self.ids.add(str(values["id"]))
        for attr in ("href", "src"):
            if values.get(attr) and tag in ("a", "link", "img", "script", "source", "image"):
                self.targets.append((tag, str(values[attr])))


def _parse(path: Path) -> _Links:
    parser = _Links()
    parser.feed(path.read_text(encoding="utf-8"))
    return parser


def pages_of(html_root: Path) -> list[Path]:
    """The site's pages (not the theme's templates copied into ``_static``)."""
    return sorted(
        p
        for p in html_root.rglob("*.html")
        if not p.relative_to(html_root).parts[0].startswith("_")
    )


def broken_links(html_root: Path) -> list[str]:
    """``page: target`` for every local link, image or anchor that does not exist, and every
    script, stylesheet or image loaded from the network (the site must work offline)."""
    pages = pages_of(html_root)
    ids: dict[Path, set[str]] = {}
    problems = []
    for page in pages:
        parsed = _parse(page)
        ids.setdefault(page.resolve(), parsed.ids)
        for tag, target in parsed.targets:
            parts = urlsplit(target)
            if parts.scheme or parts.netloc or target.startswith(("mailto:", "javascript:")):
                if tag != "a" and parts.scheme in ("http", "https", ""):
                    problems.append(f"{page.relative_to(html_root)}: <{tag}> {target} (network)")
                continue  # a link out: there is no network to check it against
            dest = (page.parent / unquote(parts.path)).resolve() if parts.path else page.resolve()
            if dest.is_dir():
                dest = dest / "index.html"
            if not dest.exists():
                problems.append(f"{page.relative_to(html_root)}: <{tag}> {target}")
                continue
            if parts.fragment and dest.suffix == ".html":
                if dest not in ids:
                    ids[dest] = _parse(dest).ids
                if unquote(parts.fragment) not in ids[dest]:
                    problems.append(f"{page.relative_to(html_root)}: <{tag}> {target} (no anchor)")
    return problems


def test_broken_links_are_found(tmp_path: Path) -> None:
    """The checker itself: a missing page, image and anchor are reported; good ones are not."""
    (tmp_path / "img.png").write_bytes(b"")
    (tmp_path / "other.html").write_text('<h1 id="here">x</h1>')
    (tmp_path / "index.html").write_text(
        '<a href="other.html#here">ok</a><img src="img.png"><a href="https://x.org/y">ext</a>'
        '<a href="missing.html">no</a><img src="gone.png"><a href="other.html#nowhere">no</a>'
        '<script src="https://cdn.example.org/x.js"></script>'
    )
    (tmp_path / "_static").mkdir()
    (tmp_path / "_static" / "macros.html").write_text('<link href="{{ pathto(x) }}">')
    assert broken_links(tmp_path) == [
        "index.html: <a> missing.html",
        "index.html: <img> gone.png",
        "index.html: <a> other.html#nowhere (no anchor)",
        "index.html: <script> https://cdn.example.org/x.js (network)",
    ]


@pytest.mark.built_site
def test_built_site_has_no_broken_local_link_or_image() -> None:
    assert (HTML / "index.html").exists(), f"{HTML} has no index.html: run `make docs` first"
    pages = pages_of(HTML)
    assert len(pages) > 20, f"only {len(pages)} pages in {HTML}: is the build complete?"
    for name in ("getting_started", "paper", "reference/scenario_file", "reference/cli"):
        assert (HTML / f"{name}.html").exists(), name
    gallery = sorted((HTML / "gallery").glob("plot_*.html"))
    assert len(gallery) >= 10, f"{len(gallery)} gallery examples built, want at least 10"
    problems = broken_links(HTML)
    assert not problems, f"{len(problems)} broken local links or images:\n" + "\n".join(problems)


def test_every_scenario_file_field_has_a_description() -> None:
    """The scenario-file reference is rendered from the models: a field without a description
    would show an empty cell there."""
    sections = scenario_schema.sections()
    titles = [section.title for section in sections]
    for expected in (
        "[noise]",
        "[metrics]",
        "[controllers.asmc]",
        "[study]",
        "[rudders]",
        "[drag]",
        "[tune]",
    ):
        assert expected in titles
    rudders = next(s for s in sections if s.title == "[rudders]")
    assert {"time_constant", "delay", "dead_band", "quantum"} <= {row.name for row in rudders.rows}
    missing = scenario_schema.undocumented()
    assert not missing, (
        f"{len(missing)} scenario-file fields have no description; add "
        "Field(..., description='what it is (unit; range)') to each:\n  " + "\n  ".join(missing)
    )


def test_pending_descriptions_are_only_for_fields_without_one() -> None:
    """docs/_ext fills in a description only while the model has none: once the field has its
    own, the entry must go, so that the reference shows the code's text."""
    stale = [
        f"{model.__name__}.{name}"
        for model, fields in scenario_schema.PENDING_DESCRIPTIONS.items()
        for name in fields
        if name not in model.model_fields or model.model_fields[name].description
    ]
    assert not stale, f"remove from docs/_ext/scenario_schema.PENDING_DESCRIPTIONS: {stale}"
