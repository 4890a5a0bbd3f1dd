"""What the outputs say about themselves: provenance, formats, styles, LaTeX twins, the
noise-free reading of the claims and the rudder note."""

from __future__ import annotations

import json
import re
from pathlib import Path

import pytest

from auvsmc import __version__
from auvsmc.cli.app import main
from auvsmc.paper.claims import TOLERANCE
from auvsmc.provenance import PROVENANCE_FILE

PROVENANCE_KEYS = {"auvsmc", "git_commit", "python", "numpy", "numba", "platform", "seed"}
PROVENANCE_KEYS |= {"command", "date"}


@pytest.fixture(scope="module")
def no_noise(tmp_path_factory: pytest.TempPathFactory) -> Path:
    out = tmp_path_factory.mktemp("no-noise")
    args = ["reproduce", "--out", str(out), "--no-noise", "--format", "pdf", "--style", "paper"]
    assert main(args) == 0
    return out


def test_reproduce_no_noise_pdf_paper_style(no_noise: Path) -> None:
    pdfs = sorted(p.name for p in no_noise.glob("fig*.pdf"))
    assert pdfs == [f"fig{n:02d}.pdf" for n in range(2, 11)]
    assert not list(no_noise.glob("fig*.png"))  # only the formats asked for
    head = (no_noise / "fig04.pdf").read_bytes()
    assert head.startswith(b"%PDF")
    assert f"auvsmc {__version__}".encode() in head  # the creator in the PDF's metadata
    text = (no_noise / "claims.md").read_text()
    assert "drawn from the noise-free runs" in text


def test_claims_md_summary_and_wording(no_noise: Path) -> None:
    text = (no_noise / "claims.md").read_text()
    table = text.split("\n\n")[2]
    # the summary table carries each claim's text, not only its verdict
    assert "| C3 " in table and "BLC's rudders chatter with high amplitude" in table
    assert "inf" not in re.sub(r"\binform\w*", "", text)  # "never within 0.05" instead
    assert f"never within {TOLERANCE:g}" in text
    assert re.search(r"\[SPEC §6\]\([^)]*docs/SPEC\.md#6-", text)
    assert text.count("normalized and unlimited") == 1  # said once
    # one sentence per claim on what changes without noise
    assert len(re.findall(r"^- without noise: ", text, re.M)) == 7
    assert "Without noise BLC's rudders do not chatter" in text
    record = dict(re.findall(r"^- (\w+): (.*)$", text.split("## Provenance")[1], re.M))
    assert PROVENANCE_KEYS <= set(record) and record["auvsmc"] == __version__


def test_claims_tex_is_a_booktabs_table(no_noise: Path) -> None:
    tex = (no_noise / "claims.tex").read_text()
    assert r"\toprule" in tex and r"\midrule" in tex and r"\bottomrule" in tex
    assert tex.count(r"\\") == 8  # header + 7 claims
    assert f"% auvsmc: {__version__}" in tex


def test_reproduction_provenance_sidecar(no_noise: Path) -> None:
    record = json.loads((no_noise / PROVENANCE_FILE).read_text())
    assert PROVENANCE_KEYS <= set(record)
    assert record["seed"] == 0 and record["auvsmc"] == __version__
    assert {"metrics.csv", "claims.json", "claims.md", "claims.tex", "fig10.pdf"} <= set(
        record["files"]
    )
    claims = json.loads((no_noise / "claims.json").read_text())
    assert all(c["without_noise"] for c in claims)


def test_compare_writes_tex_provenance_and_formats(tmp_path: Path) -> None:
    from PIL import Image

    file = tmp_path / "s.toml"
    file.write_text(
        "duration = 0.4\nseed = 5\n[metrics]\nsteady_start = 0.2\nchattering_start = 0.2\n"
        "[controllers.blc]\n"
    )
    out = tmp_path / "cmp"
    assert main(["compare", str(file), "--out", str(out), "--format", "png,pdf"]) == 0
    assert (out / "outputs.pdf").read_bytes().startswith(b"%PDF")
    assert (out / "run_blc.pdf").is_file()  # the standard run figure, one per controller
    assert not list(out.glob("*.svg"))
    tex = (out / "metrics.tex").read_text()
    assert r"\toprule" in tex and "(rad)" in tex and "RMS e" in tex
    md = (out / "metrics.md").read_text()
    assert "chattering amplitude δb (rad)" in md and "hf_share" not in md  # headline only
    record = json.loads((out / PROVENANCE_FILE).read_text())
    assert PROVENANCE_KEYS <= set(record) and record["seed"] == 5
    assert "metrics.csv" in record["files"]
    with Image.open(out / "outputs.png") as png:
        assert json.loads(png.info["Description"])["seed"] == 5
    assert main(["compare", str(file), "--out", str(out), "--format", "gif,nope"]) == 2


def test_bad_style_is_a_usage_error(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    assert main(["reproduce", "--out", str(tmp_path), "--style", "poster"]) == 2
    assert "--style: must be one of screen, paper" in capsys.readouterr().err
    assert not any(tmp_path.iterdir())


def test_result_plot_has_the_named_panels_and_shades_the_disturbance() -> None:
    from matplotlib.figure import Figure
    from matplotlib.patches import Rectangle

    from auvsmc import controller, paper_scenario, simulate

    res = simulate(paper_scenario(duration=6.0), controller("asmc"), seed=0)
    fig = res.plot()
    assert isinstance(fig, Figure)
    panels = {ax.get_label(): ax for ax in fig.axes}
    assert list(panels) == ["outputs", "errors", "rudders", "sliding", "state"]
    lines = {line.get_label() for line in panels["outputs"].get_lines()}
    assert {"y", "y_d", "psi", "psi_d"} <= lines
    assert {line.get_label() for line in panels["state"].get_lines()} >= {"k_hat_1", "k_hat_2"}
    # the paper's step disturbance acts on 5 <= t < 10: shaded from 5 to the end, 6
    spans = [p for p in panels["errors"].patches if isinstance(p, Rectangle)]
    assert len(spans) == 1
    x0 = spans[0].get_x()
    assert x0 == pytest.approx(5.0) and x0 + spans[0].get_width() == pytest.approx(6.0)
    # a law without state has no state panel
    blc = simulate(paper_scenario(duration=1.0), controller("blc"), seed=0).plot()
    assert [ax.get_label() for ax in blc.axes] == ["outputs", "errors", "rudders", "sliding"]


def test_plot_command_reads_a_result_file(tmp_path: Path) -> None:
    result = tmp_path / "asmc.parquet"
    assert main(["simulate", "--controller", "asmc", "--out", str(result), "--duration", "6"]) == 0
    assert main(["plot", str(result), "--format", "pdf,png"]) == 0
    assert (tmp_path / "asmc.pdf").read_bytes().startswith(b"%PDF")
    assert (tmp_path / "asmc.png").stat().st_size > 10_000
    assert main(["plot", str(result), "--format", "pdf"]) == 2  # no silent overwrite
    csv = tmp_path / "blc.csv"
    assert main(["simulate", "--controller", "blc", "--out", str(csv), "--duration", "1"]) == 0
    assert main(["plot", str(csv), "--out", str(tmp_path / "figs")]) == 0
    assert (tmp_path / "figs" / "blc.png").is_file()
    assert main(["plot", str(tmp_path / "missing.csv")]) == 2
