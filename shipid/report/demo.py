"""The demo's one-page report: a title, an intro, a table of contents and one section per stage.

Each stage (identification, capability, DP simulation, mooring, …) is a :class:`DemoSection`: a short
text, a few key numbers, figures already written under the output folder (embedded by relative path,
so the page stays small and the folder can be moved or zipped) and links to the stage's full report
and data files.  A stage that did not run (skipped, failed, or absent from a quick demo) still gets
its section, saying so; a figure or link whose file is missing is listed as missing instead of
becoming a broken image or link.
"""
from __future__ import annotations

import html
import os
from dataclasses import dataclass, field
from pathlib import Path
from urllib.parse import quote

import pandas as pd

from shipid.errors import InputError
from shipid.report.html import HtmlReport

__all__ = ["DemoSection", "write_demo_report", "relative_link", "as_section"]

_STATUS = {"ok": "ran", "skipped": "skipped", "failed": "failed", "missing": "did not run"}
_SENTENCE = {"skipped": "This stage was skipped", "failed": "This stage failed", "missing": "This stage did not run"}


@dataclass
class DemoSection:
    """One stage of the demo.

    title : the section heading.  text : one or two sentences on what the stage did.
    numbers : key results as (label, value, unit) — unit "" for a dimensionless number; value a number or text.
    figures : PNG/SVG files under the output folder, each a path or (path, caption); paths relative to the
        output folder or absolute inside it.
    links : (label, path) of the stage's full report.html and data files, under the output folder.
    status : "ok", "skipped", "failed" or "missing" (the stage left no results); note : why, for the reader.
    warnings : what the stage warned about (texts), listed under a fold so that the numbers stay readable.
    """

    title: str
    text: str = ""
    numbers: list = field(default_factory=list)
    figures: list = field(default_factory=list)
    links: list = field(default_factory=list)
    status: str = "ok"
    note: str = ""
    warnings: list = field(default_factory=list)

    def __post_init__(self):
        if self.status not in _STATUS:
            raise InputError(f"demo section {self.title!r}: unknown status {self.status!r}", column="status",
                             expected=", ".join(_STATUS))


def relative_link(out_dir: Path, path) -> str:
    """``path`` (absolute inside ``out_dir``, or relative to it) as a URL-quoted relative link with forward slashes."""
    out_dir = Path(out_dir).resolve()
    target = Path(path)
    target = (out_dir / target) if not target.is_absolute() else target
    target = Path(os.path.normpath(target))
    try:
        rel = target.relative_to(out_dir)
    except ValueError:
        raise InputError(f"the demo report links {target}, which is outside its folder {out_dir}", file=target,
                         expected=f"a file under {out_dir} (the page links files by relative path)") from None
    return quote(rel.as_posix())


def _exists(out_dir: Path, path) -> bool:
    target = Path(path)
    return (target if target.is_absolute() else Path(out_dir) / target).exists()


def as_section(item) -> DemoSection:
    """A :class:`DemoSection`, or a mapping with its fields (title, text, numbers, figures, links, status, note)."""
    if isinstance(item, DemoSection):
        return item
    if isinstance(item, dict):
        unknown = sorted(set(item) - set(DemoSection.__dataclass_fields__))
        if unknown or "title" not in item:
            raise InputError(f"demo section {item.get('title', '?')!r}: " + (f"unknown key(s) {', '.join(unknown)}"
                             if unknown else "no title"), column=(unknown or ["title"])[0],
                             expected=", ".join(DemoSection.__dataclass_fields__))
        return DemoSection(**item)
    raise InputError(f"demo section {item!r} is neither a DemoSection nor a mapping", expected="DemoSection or dict")


def _numbers_table(numbers) -> pd.DataFrame:
    rows = []
    for item in numbers:
        label, value, unit = (tuple(item) + ("", "", ""))[:3]
        rows.append({"Quantity": str(label), "Value": value, "Unit": unit or "–"})
    return pd.DataFrame(rows, columns=["Quantity", "Value", "Unit"])


def _links_markup(out_dir: Path, links) -> str:
    items = []
    for label, path in links:
        href = relative_link(out_dir, path)          # outside the folder is a mistake even when absent
        if _exists(out_dir, path):
            items.append(f'<li><a href="{html.escape(href, quote=True)}">{html.escape(str(label))}</a></li>')
        else:
            items.append(f"<li>{html.escape(str(label))} (not written)</li>")
    return f'<ul class="links">{"".join(items)}</ul>' if items else ""


def _overview(out_dir: Path, sections, anchors) -> str:
    """A first table: every stage, whether it ran, and a link to its section and to its full report."""
    rows = []
    for section, anchor in zip(sections, anchors):
        full = next((p for label, p in section.links if str(p).endswith(".html") and _exists(out_dir, p)), None)
        report = (f'<a href="{html.escape(relative_link(out_dir, full), quote=True)}">full report</a>' if full is not None
                  else "–")
        rows.append(f'<tr><td><a href="#{anchor}">{html.escape(section.title)}</a></td>'
                    f"<td>{_STATUS[section.status]}</td><td>{report}</td></tr>")
    return ('<figure class="table"><figcaption>Stages</figcaption><div class="table-wrap"><table class="overview"><thead><tr>'
            '<th scope="col">Stage</th><th scope="col">Status</th><th scope="col">Report</th></tr></thead><tbody>'
            + "".join(rows) + "</tbody></table></div></figure>")


def write_demo_report(out_dir: Path, sections: list, title: str = "shipid demo",
                      intro: str | None = None) -> Path:
    """Write ``out_dir/report.html``: title, intro, table of contents, an overview of the stages and one section
    per :class:`DemoSection` (or mapping of its fields; figures by relative path); returns its path.  Sections
    with no results still appear."""
    out_dir = Path(out_dir)
    sections = [as_section(item) for item in sections]
    intro = intro or ("The whole loop on the bundled data: identification of the manoeuvring models from the PMM "
                      "campaigns, the DP capability of the identified ship, its time-domain DP simulation and the "
                      "AHP-K mooring study. Each section gives the key numbers and figures; its links open the "
                      "stage's full report and data files.")
    body = HtmlReport(title, intro=intro)
    overview_at = body.position                          # the overview needs the sections' ids: inserted at the end
    anchors = []
    for section in sections:
        anchors.append(body.heading(section.title, 2))
        if section.status != "ok":
            body.note(_SENTENCE[section.status] + (f": {section.note}" if section.note else "."))
        elif section.note:
            body.note(section.note, kind="ok")
        if section.text:
            body.text(section.text)
        if section.numbers:
            body.table(_numbers_table(section.numbers), float_format="{:.4g}", humanize=False, css_class="keys")
        for item in section.figures:
            path, caption = (item, "") if isinstance(item, (str, os.PathLike)) else (item[0], item[1])
            href = relative_link(out_dir, path)
            if _exists(out_dir, path):
                body.linked_image(href, caption, alt=caption or Path(path).stem.replace("_", " "))
            else:
                body.note(f"Figure {Path(path).name} was not written.")
        if section.warnings:
            n = len(section.warnings)
            items = "".join(f"<li>{html.escape(str(w))}</li>" for w in section.warnings)
            body.raw(f'<details class="warnings"><summary>{n} warning{"s" if n > 1 else ""}</summary>'
                     f"<ul>{items}</ul></details>")
        links = _links_markup(out_dir, section.links)
        if links:
            body.raw(links)
    if not sections:
        body.note("No stage ran.")
    body.insert(overview_at, _overview(out_dir, sections, anchors))
    return body.write(out_dir / "report.html")
