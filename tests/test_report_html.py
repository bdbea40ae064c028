"""HtmlReport: table of contents, unique ids, human headers with units, right-aligned numbers, wrapping
equations; the header vocabulary; and real reports (capability, manoeuvre) checked for snake_case headers."""
from __future__ import annotations

import math
from pathlib import Path

import numpy as np
import pandas as pd
import pytest

from html_checks import SNAKE, broken_relative_links, facts
from shipid.cli import main
from shipid.report.columns import header, quantity
from shipid.report.html import HtmlReport, is_number, slug

ROOT = Path(__file__).resolve().parents[1]
CONTAINER = ROOT / "models" / "container_son_nomoto_lagrangian.vessel.json"
THRUSTERS = ROOT / "pipelines" / "container_thrusters.toml"


def _page():
    rep = HtmlReport("A report")
    rep.heading("Summary")
    rep.heading("Coefficients", 3)
    rep.heading("Identifiability", 3)
    rep.heading("abkowitz model")
    rep.heading("Coefficients", 3)          # the same title twice: the second id must differ
    rep.heading("ζ and σ(ψ) [deg]")         # nothing ASCII but the unit: still a usable id
    rep.heading("Deep detail", 4)           # h4: not in the TOC
    return rep


def test_toc_lists_every_h2_and_h3_with_links_that_resolve():
    page = facts(_page().render())
    in_page = [(tag, anchor) for tag, anchor, _ in page.headings]
    assert [t for t, _ in in_page] == ["h2", "h3", "h3", "h2", "h3", "h2"]
    ids = [a for _, a in in_page]
    assert len(set(page.ids)) == len(page.ids), page.ids                     # ids unique in the page
    assert page.toc_links == [f"#{a}" for a in ids]                          # every h2/h3, in order, nothing else
    assert "coefficients" in ids and "coefficients-2" in ids
    assert slug("ζ and σ(ψ) [deg]") == "and-deg"


def test_toc_nests_h3_under_their_h2_and_can_be_left_out():
    markup = _page().toc_markup()
    assert markup.count("<ul>") == 3 and markup.startswith('<nav class="toc"')
    # h3 items sit inside the h2's <li>: the list closes after the two subsections of "Summary"
    assert markup.index('href="#summary"') < markup.index('href="#coefficients"') < markup.index("</ul></li>")
    rep = HtmlReport("No TOC", toc=False)
    rep.heading("Only")
    assert "<nav" not in rep.render()
    assert HtmlReport("Empty").toc_markup() == ""


def test_table_has_human_headers_with_units_and_right_aligned_numbers():
    rep = HtmlReport("t")
    frame = pd.DataFrame({"direction_deg": [0.0, 30.0], "max_wind": [21.234567, np.nan], "case": ["intact", "fail BT1"],
                          "capped": [True, False], "n": [3, 4], "value": ["1.5e3", "n/a"]})
    rep.table(frame, float_format="{:.3g}", caption="Limiting wind", headers={"n": "Count"}, units={"capped": ""})
    page = facts(rep.render())
    assert page.headers == ["Direction (from) [deg]", "Max wind [m/s]", "Case", "Capped", "Count", "Value"]
    html = rep.render()
    assert '<th scope="col" class="num">Max wind [m/s]</th>' in html and '<th scope="col">Case</th>' in html
    assert '<td class="num">21.2</td><td>intact</td><td>yes</td><td class="num">3</td><td class="num">1.5e3</td>' in html
    assert '<td></td><td>fail BT1</td><td>no</td>' in html                 # NaN blank, bools as words
    assert '<figure class="table"><figcaption>Limiting wind</figcaption><div class="table-wrap">' in html
    rep = HtmlReport("raw")
    rep.table(pd.DataFrame({"max_wind": [1.0]}), humanize=False)
    assert facts(rep.render()).headers == ["max_wind"]


def test_text_is_escaped_and_equations_wrap():
    rep = HtmlReport("<b>x</b>")
    rep.text("a < b & <script>")
    rep.equations("Y = " + " + ".join(f"Yv{i}·v" for i in range(80)))
    html = rep.render()
    assert "<script>" not in html and "a &lt; b &amp; &lt;script&gt;" in html and "<title>&lt;b&gt;" in html
    # one block per equation; spaces inside a term do not break, the " + " between terms do
    assert '<div class="eq" role="math"><div class="eq-line"><span class="t">Y = Yv0·v + Yv1·v' in html
    rep = HtmlReport("eq")
    rep.equations("X = (-1.5)·u v + (2)·|v + x r|(v + x r)\n\nN = (3)·r")
    html = rep.render()
    assert ('<div class="eq-line"><span class="t">X = (-1.5)·u v</span> + <span class="t">(2)·|v + x r|(v + x r)</span></div>'
            '<div class="eq-line"><span class="t">N = (3)·r</span></div>') in html
    assert "white-space:pre-wrap" in html and 'name="viewport"' in html    # long lines wrap on a narrow window


@pytest.mark.parametrize("name, expected", [
    ("max_wind", "Max wind [m/s]"), ("direction_deg", "Direction (from) [deg]"), ("hs", "Hs [m]"),
    ("rms_u_error_m_s", "RMS u error [m/s]"), ("rms_r_error_deg_s", "RMS r error [deg/s]"),
    ("mean_rms_position_error_m", "Mean RMS position error [m]"), ("U (m/s)", "U [m/s]"),
    ("coefficients (free)", "Free coefficients"), ("lagrangian (harmonic)", "Lagrangian (harmonic)"),
    ("X_wind", "X wind [N]"), ("N_total", "N total [N·m]"), ("u_BF3", "Utilisation at Beaufort 3"),
    ("cost_usd", "Fuel cost [USD]"), ("holds_until_wind_mps", "Holds until wind [m/s]"), ("duration_s", "Duration [s]"),
    ("AIC", "AIC"), ("wind X (kN)", "Wind X [kN]"),
])
def test_header_vocabulary_and_rules(name, expected):
    assert header(name) == expected


def test_quantity_rows_and_unit_override():
    assert quantity("v_prime") == ("Sway velocity v′ = v/U", "")
    assert quantity("rudder_area", "") == ("Rudder area", "m²")           # a blank unit is filled in
    assert quantity("L", "ft") == ("Length L", "ft")
    assert header("max_wind", unit="kn") == "Max wind [kn]"
    assert is_number("-1.5e-3") and is_number(3) and not is_number(True) and not is_number("R031")
    assert math.isnan(float("nan")) and not is_number("nan")


def _check_real_report(path: Path):
    page = facts(path)
    assert page.toc_links, "no table of contents"
    assert page.toc_links == [f"#{a}" for tag, a, _ in page.headings]
    assert len(set(page.ids)) == len(page.ids)
    snake = [h for h in page.headers if SNAKE.search(h)]
    assert not snake, f"snake_case headers in {path.name}: {snake}"
    assert broken_relative_links(path, page) == []
    assert page.images and all(src.startswith("data:image/png;base64,") for src in page.images)
    return page


def test_capability_report_is_polished(tmp_path, capsys):
    out = tmp_path / "cap"
    assert main(["capability", str(CONTAINER), "--thrusters", str(THRUSTERS), "--method", "dnv-l1", "--step", "30",
                 "--failures", "-o", str(out)]) == 0
    page = _check_real_report(out / "report.html")
    assert {"Direction (from) [deg]", "Max wind [m/s]", "DP number", "Hs [m]"} <= set(page.headers)
    assert [t for _, _, t in page.headings][:2] == ["DP capability", "Capability plots"]
    # the CSV keeps its machine names
    assert any(c.startswith("direction_deg") for c in pd.read_csv(out / "capability.csv").columns)


def test_manoeuvre_report_is_polished(tmp_path, capsys):
    out = tmp_path / "zz"
    assert main(["manoeuvre", str(CONTAINER), "--zigzag", "10/10", "-o", str(out)]) == 0
    page = _check_real_report(out / "report.html")
    assert page.headers[:3] == ["Quantity", "Value", "Unit"]
    html = (out / "report.html").read_text()
    assert "<td>Overshoot 1</td>" in html and "overshoot_1_deg" not in html
