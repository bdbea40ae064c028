"""The reports open in a real browser (headless Chromium): every image loads, the table of contents
links resolve, no relative link is broken, preformatted equations wrap on a narrow window, and a
screenshot is not blank.

How, without extra packages: a copy of the page beside it gets a <script> that, on load, writes its
checks as JSON into the DOM; ``chromium --dump-dom`` prints that DOM.  ``--screenshot`` gives the PNG.
Without Chromium the tests skip, unless SHIPID_REQUIRE_BROWSER=1 (CI) makes that a failure.
"""
from __future__ import annotations

import html
import json
import os
import re
import shutil
import subprocess
from pathlib import Path

import numpy as np
import pandas as pd
import pytest

from html_checks import broken_relative_links, facts
from shipid.cli import main
from shipid.report.demo import DemoSection, write_demo_report
from shipid.report.html import HtmlReport

ROOT = Path(__file__).resolve().parents[1]
CONTAINER = ROOT / "models" / "container_son_nomoto_lagrangian.vessel.json"
THRUSTERS = ROOT / "pipelines" / "container_thrusters.toml"

FLAGS = ["--headless", "--no-sandbox", "--disable-gpu", "--disable-quic", "--no-first-run",
         "--disable-background-networking", "--disable-component-update", "--disable-sync",
         "--disable-dev-shm-usage", "--hide-scrollbars", "--virtual-time-budget=10000"]

_CHECK = """<script>
window.addEventListener('load', function () {
  var r = {images: [], toc: [], anchors: [], overflowing_pre: [], headings: document.querySelectorAll('h2, h3').length};
  document.querySelectorAll('img').forEach(function (img) {
    r.images.push({src: (img.getAttribute('src') || '').slice(0, 48), loaded: img.complete && img.naturalWidth > 0,
                   width: img.naturalWidth, shown: img.getBoundingClientRect().width});
  });
  function target(a) { return document.getElementById(decodeURIComponent(a.getAttribute('href').slice(1))); }
  document.querySelectorAll('nav.toc a').forEach(function (a) { r.toc.push({href: a.getAttribute('href'), ok: !!target(a)}); });
  document.querySelectorAll('a[href^="#"]').forEach(function (a) { r.anchors.push({href: a.getAttribute('href'), ok: !!target(a)}); });
  document.querySelectorAll('pre, div.eq, .eq-line').forEach(function (p) {
    if (p.scrollWidth > p.clientWidth + 1) { r.overflowing_pre.push(p.textContent.slice(0, 40)); }
  });
  r.page_width = document.documentElement.scrollWidth;
  r.viewport_width = window.innerWidth;
  var out = document.createElement('pre');
  out.id = 'shipid-check';
  out.textContent = JSON.stringify(r);
  document.body.appendChild(out);
});
</script>"""


def _chromium() -> str:
    candidates = [os.environ.get("SHIPID_CHROMIUM"), "/usr/bin/chromium", shutil.which("chromium"),
                  shutil.which("chromium-browser"), shutil.which("google-chrome")]
    for candidate in candidates:
        if candidate and Path(candidate).is_file() and os.access(candidate, os.X_OK):
            return candidate
    reason = ("headless Chromium not found (looked for $SHIPID_CHROMIUM, /usr/bin/chromium, chromium, chromium-browser, "
              "google-chrome); install Debian's `chromium` package (apt-get install -y chromium) to run the browser checks")
    if os.environ.get("SHIPID_REQUIRE_BROWSER") == "1":
        pytest.fail("SHIPID_REQUIRE_BROWSER=1 but " + reason)
    pytest.skip(reason)


@pytest.fixture(scope="module")
def chromium():
    return _chromium()


def _run(browser: str, profile: Path, *args: str) -> subprocess.CompletedProcess:
    cmd = [browser, *FLAGS, f"--user-data-dir={profile}", *args]
    proc = subprocess.run(cmd, capture_output=True, text=True, timeout=120)
    assert proc.returncode == 0, f"{' '.join(cmd)} exited {proc.returncode}:\n{proc.stderr[-2000:]}"
    return proc


def browser_checks(browser: str, page: Path, profile: Path, width: int = 1200) -> dict:
    """Open a copy of ``page`` (beside it, so relative links resolve) with the check script; return its JSON."""
    probe = page.with_name(f"_browser_check_{page.stem}.html")
    markup = page.read_text(encoding="utf-8")
    assert "</body>" in markup, f"{page} has no </body>"
    probe.write_text(markup.replace("</body>", _CHECK + "</body>", 1), encoding="utf-8")
    try:
        dom = _run(browser, profile, f"--window-size={width},900", "--dump-dom", probe.as_uri()).stdout
    finally:
        probe.unlink()
    match = re.search(r'<pre id="shipid-check">(.*?)</pre>', dom, re.S)
    assert match, f"the check script did not run in {page} (the DOM Chromium printed has no result):\n{dom[-1500:]}"
    return json.loads(html.unescape(match.group(1)))


def screenshot_is_not_blank(browser: str, page: Path, profile: Path, png: Path) -> dict:
    from matplotlib.image import imread

    _run(browser, profile, "--window-size=1200,1800", f"--screenshot={png}", page.as_uri())
    assert png.is_file() and png.stat().st_size > 0, "Chromium wrote no screenshot"
    pixels = imread(png)[..., :3]
    ink = float(np.mean(pixels.min(axis=2) < 0.9))                    # share of pixels that are not near-white
    colour = float(np.mean(pixels.max(axis=2) - pixels.min(axis=2) > 0.25))   # curves, headings: not only grey text
    return {"ink": ink, "colour": colour, "std": float(pixels.std()), "shape": pixels.shape}


def _assert_renders(result: dict, n_images: int):
    assert len(result["images"]) == n_images, result["images"]
    assert all(i["loaded"] and i["width"] > 0 and i["shown"] > 0 for i in result["images"]), result["images"]
    assert result["toc"] and all(t["ok"] for t in result["toc"]), result["toc"]
    assert len(result["toc"]) == result["headings"]
    assert all(a["ok"] for a in result["anchors"]), [a for a in result["anchors"] if not a["ok"]]


@pytest.fixture(scope="module")
def capability_report(tmp_path_factory):
    """A real report: DNV level 1 capability of the bundled container ship (about 2 s)."""
    out = tmp_path_factory.mktemp("browser") / "demo" / "capability"
    assert main(["capability", str(CONTAINER), "--thrusters", str(THRUSTERS), "--method", "dnv-l1", "--step", "30",
                 "--failures", "-o", str(out)]) == 0
    return out / "report.html"


def test_a_real_report_renders_with_its_figures(chromium, capability_report, tmp_path):
    page = capability_report
    n_images = len(facts(page).images)
    assert n_images >= 2 and broken_relative_links(page) == []
    result = browser_checks(chromium, page, tmp_path / "profile")
    _assert_renders(result, n_images)
    assert result["page_width"] <= result["viewport_width"], result
    narrow = browser_checks(chromium, page, tmp_path / "profile", width=420)
    assert narrow["overflowing_pre"] == [] and narrow["page_width"] <= narrow["viewport_width"] + 1, narrow
    shot = screenshot_is_not_blank(chromium, page, tmp_path / "profile", tmp_path / "report.png")
    assert shot["ink"] > 0.02 and shot["colour"] > 0.002 and shot["std"] > 0.05, shot


def test_equations_and_wide_tables_stay_inside_a_narrow_window(chromium, tmp_path):
    """At 500 px (Chromium's narrowest headless window) a long fitted equation wraps between its terms and a wide
    table scrolls inside its box: the page itself never gets wider than the window."""
    rep = HtmlReport("Narrow window")
    rep.heading("Fitted equations")
    terms = " + ".join(f"({-1.5e4 * k:.4g})·|u| v sin²δ cosδ" for k in range(1, 40))
    rep.equations(f"Y = {terms}\nN = (3.1)·J0 = ∫(x/L)^0 |v + x r|(v + x r) dx/L + (2)·r")
    rep.heading("A wide table", 3)
    rep.table(pd.DataFrame({f"column_{k}_deg": [1.0 * k] for k in range(40)}), caption="forty columns " * 8)
    page = rep.write(tmp_path / "narrow.html")
    narrow = browser_checks(chromium, page, tmp_path / "profile", width=420)
    assert narrow["overflowing_pre"] == [], narrow["overflowing_pre"]
    assert narrow["page_width"] <= narrow["viewport_width"] + 1, narrow
    assert all(t["ok"] for t in narrow["toc"]) and len(narrow["toc"]) == 2


def test_the_demo_page_renders_its_linked_figures(chromium, capability_report, tmp_path):
    demo = capability_report.parent.parent
    sections = [
        DemoSection("DP capability", "DNV-ST-0111 level 1 of the identified container ship.",
                    numbers=[("Directions", 12, ""), ("Step", 30.0, "deg")],
                    figures=[(capability_report.parent / "dp_numbers.png", "DP capability numbers per heading"),
                             "capability/polar.svg"],
                    links=[("full report", "capability/report.html"), ("capability table", "capability/capability.csv")]),
        DemoSection("AHP-K mooring", status="skipped", note="not part of this test"),
    ]
    page = write_demo_report(demo, sections, intro="A demo page built from a real capability run.")
    page_facts = facts(page)
    assert page_facts.images == ["capability/dp_numbers.png", "capability/polar.svg"]
    assert broken_relative_links(page, page_facts) == []
    result = browser_checks(chromium, page, tmp_path / "profile")
    _assert_renders(result, 2)
    shot = screenshot_is_not_blank(chromium, page, tmp_path / "profile", tmp_path / "demo.png")
    assert shot["ink"] > 0.02 and shot["colour"] > 0.002, shot
