"""write_demo_report: one page, a TOC of every stage, figures and links by relative path, missing stages said."""
from __future__ import annotations

from pathlib import Path

import pytest

from html_checks import broken_relative_links, facts
from shipid.errors import InputError
from shipid.report.demo import DemoSection, relative_link, write_demo_report
from shipid.report.figures import subplots
from shipid.report.html import save_figure


def _stage_folder(out: Path, name: str) -> Path:
    """A stage folder like the demo's: a figure (PNG + SVG), a report.html and a CSV."""
    folder = out / name
    folder.mkdir(parents=True)
    fig, ax = subplots(figsize=(3, 2))
    ax.plot([0, 1, 2], [0, 1, 4])
    save_figure(fig, folder / "polar", dpi=60)
    (folder / "report.html").write_text("<!DOCTYPE html><title>stage</title><h1>stage</h1>")
    (folder / "capability.csv").write_text("a,b\n1,2\n")
    return folder


def _sections(out: Path):
    cap = _stage_folder(out, "capability")
    _stage_folder(out, "dp sim")                      # a space in the folder name: the link must be quoted
    return [
        DemoSection("Identification", "Both models fitted to the container ship's PMM campaign.",
                    numbers=[("R² held out, Y", 0.98765, ""), ("runs", 48, ""), ("model", "lagrangian", "")],
                    status="failed", note="the campaign folder was not found"),
        DemoSection("DP capability", "DNV-ST-0111 level 1 of the identified ship.",
                    numbers=[("Max wind, head-on", 21.2345, "m/s"), ("DP capability number", "L1(6, 4, 3, 2)", "")],
                    figures=[(cap / "polar.png", "Limiting wind per heading"), "capability/polar.svg",
                             "capability/not_there.png"],
                    links=[("full report", "capability/report.html"), ("capability table (CSV)", cap / "capability.csv"),
                           ("allocation (CSV)", "capability/allocation.csv")]),
        DemoSection("DP simulation", "3 h of station keeping.", figures=["dp sim/polar.png"],
                    links=[("full report", out / "dp sim" / "report.html")]),
        {"title": "AHP-K mooring", "status": "skipped", "note": "quick demo"},      # a mapping works too
    ]


def test_demo_page_has_a_toc_of_every_stage_and_working_relative_links(tmp_path):
    out = tmp_path / "demo"
    path = write_demo_report(out, _sections(out))
    assert path == out / "report.html"
    page = facts(path)
    titles = [t for _, _, t in page.headings]
    assert titles == ["Identification", "DP capability", "DP simulation", "AHP-K mooring"]
    assert page.toc_links == [f"#{a}" for _, a, _ in page.headings]
    assert len(set(page.ids)) == len(page.ids)
    assert broken_relative_links(path, page) == []
    # figures embedded by relative path (small page, movable folder), the missing one not as a broken image
    assert page.images == ["capability/polar.png", "capability/polar.svg", "dp%20sim/polar.png"]
    assert "capability/report.html" in page.hrefs and "dp%20sim/report.html" in page.hrefs
    html = path.read_text()
    assert "Figure not_there.png was not written." in html
    assert "allocation (CSV) (not written)" in html and 'href="capability/allocation.csv"' not in html
    # failed and skipped stages keep their sections and say why
    assert "This stage failed: the campaign folder was not found" in html and "This stage was skipped: quick demo" in html
    # the key numbers, formatted, with their units; the overview links each stage's section and full report
    assert "<td>Max wind, head-on</td><td class=\"num\">21.23</td><td>m/s</td>" in html
    assert "<td>R² held out, Y</td><td class=\"num\">0.9877</td><td>–</td>" in html
    assert html.index("<figcaption>Stages</figcaption>") < html.index('<h2 id="identification">')
    assert '<td><a href="#dp-capability">DP capability</a></td><td>ran</td><td><a href="capability/report.html">' in html
    assert html.index('<nav class="toc"') < html.index("<figcaption>Stages</figcaption>")


def test_demo_page_without_stages_and_bad_input(tmp_path):
    page = facts(write_demo_report(tmp_path, []))
    assert page.headings == [] and "No stage ran." in (tmp_path / "report.html").read_text()
    with pytest.raises(InputError, match="outside its folder"):
        write_demo_report(tmp_path / "x", [DemoSection("A", figures=[tmp_path / "elsewhere.png"])])
    with pytest.raises(InputError, match="status"):
        DemoSection("A", status="done")
    with pytest.raises(InputError, match="unknown key"):
        write_demo_report(tmp_path, [{"title": "A", "figure": "a.png"}])
    assert relative_link(tmp_path, tmp_path / "a b" / "c.png") == "a%20b/c.png"
    assert relative_link(tmp_path, "sub/../d.html") == "d.html"
