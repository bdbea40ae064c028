"""A small, dependency-free HTML report builder: headings, text, tables, embedded figures.

Figures are embedded as base64 PNG (with the SVG written beside the report when asked), so the
report is a single file that opens in any browser.  Every h2/h3 gets a unique id and the page a
table of contents; tables show human headers with units (see :mod:`shipid.report.columns`) and
right-aligned numbers; equations and preformatted text wrap on narrow windows.
"""
from __future__ import annotations

import base64
import datetime as _dt
import html
import io
import math
import numbers
import re
import unicodedata
from pathlib import Path

import numpy as np
import pandas as pd

from shipid.atomic import atomic_write_text
from shipid.report.columns import header as _human_header

__all__ = ["HtmlReport", "figure_to_png_bytes", "save_figure", "slug", "is_number"]

_CSS = """
*{box-sizing:border-box}
body{font-family:system-ui,-apple-system,Segoe UI,Roboto,sans-serif;max-width:1200px;margin:2em auto;padding:0 1em;color:#222;line-height:1.45}
h1{border-bottom:2px solid #2a5d8f;padding-bottom:.2em}h2{color:#2a5d8f;margin-top:1.6em}h3{color:#444}
p,li{overflow-wrap:break-word}
nav.toc{background:#f6f8fa;border:1px solid #dde3ea;padding:.5em 1.2em;margin:1em 0;font-size:.92em}
nav.toc ul{margin:.2em 0;padding-left:1.2em}nav.toc li{margin:.1em 0}nav.toc .toc-title{font-weight:bold;margin:.3em 0}
.table-wrap{overflow-x:auto;max-width:100%;margin:.6em 0}
table{border-collapse:collapse;font-size:.88em}th,td{border:1px solid #ccc;padding:.25em .55em;text-align:left;vertical-align:top}
th{background:#eef3f8}td.num,th.num{text-align:right}td.num{font-variant-numeric:tabular-nums;white-space:nowrap}th{vertical-align:bottom}
figure.table{margin:.8em 0}figure.table>figcaption{font-size:.92em;font-weight:bold;color:#333;padding:.2em 0}
.warn{background:#fff4e5;border-left:4px solid #e69500;padding:.5em 1em;margin:.5em 0}
.ok{background:#eaf7ea;border-left:4px solid #2e8b57;padding:.5em 1em;margin:.5em 0}
pre{background:#f6f8fa;padding:.8em;font-size:.85em;white-space:pre-wrap;overflow-wrap:anywhere;max-width:100%}
div.eq{background:#f6f8fa;padding:.6em .8em;font-family:"DejaVu Sans Mono",Menlo,Consolas,monospace;font-size:.85em;line-height:1.6;max-width:100%}
.eq-line{padding-left:2.5em;text-indent:-2.5em;margin:.35em 0}.eq-line .t{white-space:nowrap}div.eq{overflow-x:auto}
figure{margin:1em 0}figcaption{font-size:.85em;color:#555}img{max-width:100%;height:auto}
.meta{color:#666;font-size:.85em}
.keys td:first-child{font-weight:600}
"""

_NUM = ' class="num"'
_NUMBER = re.compile(r"^[+-]?(\d+(\.\d*)?|\.\d+)([eE][+-]?\d+)?\s*%?$")


def slug(text: str) -> str:
    """An ASCII id for ``text`` (letters with accents lose them; Greek and symbols become hyphens)."""
    plain = unicodedata.normalize("NFKD", str(text)).encode("ascii", "ignore").decode("ascii").lower()
    return re.sub(r"[^a-z0-9]+", "-", plain).strip("-") or "section"


def is_number(value) -> bool:
    """True for ints/floats (not bools) and for strings that spell one (``"1.5e3"``, ``"-2"``, ``"12 %"``)."""
    if isinstance(value, (bool, np.bool_)):
        return False
    if isinstance(value, numbers.Number):
        return True
    return isinstance(value, str) and bool(_NUMBER.match(value.strip()))


def figure_to_png_bytes(fig, dpi: int = 110) -> bytes:
    buf = io.BytesIO()
    fig.savefig(buf, format="png", dpi=dpi, bbox_inches="tight")
    return buf.getvalue()


def save_figure(fig, stem: Path, formats=("png", "svg"), dpi: int = 130, tight: bool = True) -> list[Path]:
    """Write ``fig`` as ``stem.png`` / ``stem.svg`` atomically; returns the paths.  ``tight=False`` keeps the
    figure's own margins (half the time: a tight bounding box draws the figure twice)."""
    from shipid.atomic import atomic_path

    paths = []
    for fmt in formats:
        target = Path(f"{stem}.{fmt}")
        with atomic_path(target, suffix="." + fmt) as tmp:
            fig.savefig(tmp, format=fmt, dpi=dpi, bbox_inches="tight" if tight else None)
        paths.append(target)
    return paths


def _cell(value, float_format: str) -> str:
    """The text of one table cell: floats through ``float_format``, NaN/None blank, bools yes/no."""
    if value is None:
        return ""
    if isinstance(value, (bool, np.bool_)):
        return "yes" if value else "no"
    if isinstance(value, numbers.Integral):
        return str(int(value))
    if isinstance(value, numbers.Real):
        v = float(value)
        return "" if math.isnan(v) else float_format.format(v)
    if isinstance(value, (list, tuple)):
        return ", ".join(str(v) for v in value)
    return str(value)


class HtmlReport:
    """Accumulates sections of a report and writes one self-contained HTML file.

    ``toc``: put a table of contents (every h2/h3, linked by id) under the title; ``intro``: a first
    paragraph above it."""

    def __init__(self, title: str, toc: bool = True, intro: str | None = None):
        self.title = title
        self.toc = toc
        self._parts: list[str] = []
        self._headings: list[tuple[int, str, str]] = []   # (level, id, text)
        self._ids: set[str] = {"top"}                      # the h1's id
        self.intro = intro

    @property
    def headings(self) -> list[tuple[int, str, str]]:
        """(level, id, text) of every heading so far, in order."""
        return list(self._headings)

    def heading(self, text: str, level: int = 2) -> str:
        """Add an h``level`` heading; returns its id (unique in the page: repeats get -2, -3, …)."""
        base = slug(text)
        anchor, k = base, 1
        while anchor in self._ids:
            k += 1
            anchor = f"{base}-{k}"
        self._ids.add(anchor)
        self._headings.append((level, anchor, text))
        self._parts.append(f'<h{level} id="{anchor}">{html.escape(text)}</h{level}>')
        return anchor

    def text(self, text: str) -> None:
        self._parts.append(f"<p>{html.escape(text)}</p>")

    def raw(self, markup: str) -> None:
        """Markup added as given (the caller escapes what it interpolates)."""
        self._parts.append(markup)

    @property
    def position(self) -> int:
        """Where the next part goes; :meth:`insert` puts markup back at such a position (e.g. an overview
        that needs the ids of the sections after it)."""
        return len(self._parts)

    def insert(self, position: int, markup: str) -> None:
        """Markup added as given at ``position`` (from :attr:`position`)."""
        self._parts.insert(position, markup)

    def note(self, text: str, kind: str = "warn") -> None:
        self._parts.append(f'<div class="{kind}">{html.escape(text)}</div>')

    def preformatted(self, text: str, equation: bool = False) -> None:
        """Monospaced text that keeps its line breaks and wraps long lines (``equation=True``: an equation block)."""
        cls = ' class="eq"' if equation else ""
        self._parts.append(f"<pre{cls}>{html.escape(text)}</pre>")

    def equations(self, text: str) -> None:
        """Equations as text, one per line.  A long one wraps between its terms (`` + (coefficient)·…``), never
        inside a term, with a hanging indent so that each equation's start stays visible."""
        lines = []
        for line in text.splitlines():
            if not line.strip():
                continue
            # one nowrap span per term: "|" and "/" are line-break opportunities in Unicode, so spaces alone
            # would not keep a term together; copy-paste still gives the plain text
            parts = line.split(" + (")
            terms = [html.escape(t if k == 0 else "(" + t) for k, t in enumerate(parts)]
            spans = " + ".join(f'<span class="t">{t}</span>' for t in terms)
            lines.append(f'<div class="eq-line">{spans}</div>')
        self._parts.append(f'<div class="eq" role="math">{"".join(lines)}</div>')

    def table(self, frame: pd.DataFrame, float_format: str = "{:.4g}", index: bool = False, caption: str | None = None,
              headers: dict | None = None, units: dict | None = None, humanize: bool = True, css_class: str = "") -> None:
        """A table with one header row.

        ``headers``: column -> header text shown as given; ``units``: column -> unit (overrides the vocabulary);
        ``humanize=False`` shows the column names as they are.  Numbers are right-aligned, text left-aligned."""
        headers, units = headers or {}, units or {}
        shown = frame.reset_index() if index else frame
        columns = list(shown.columns)
        rows = [[_cell(v, float_format) for v in record] for record in shown.itertuples(index=False, name=None)]
        numeric = [bool(rows) and all(is_number(r[j]) or r[j] == "" for r in rows) and any(r[j] != "" for r in rows)
                   for j in range(len(columns))]
        names = []
        for col in columns:
            if col in headers:
                names.append(str(headers[col]))
            elif humanize:
                names.append(_human_header(col, units.get(col)))
            else:
                names.append(str(col))
        head = "".join(f'<th scope="col"{_NUM if numeric[j] else ""}>{html.escape(n)}</th>' for j, n in enumerate(names))
        body = "".join("<tr>" + "".join(f'<td class="num">{html.escape(c)}</td>' if is_number(c) else f"<td>{html.escape(c)}</td>"
                                        for c in row) + "</tr>" for row in rows)
        cls = f' class="{html.escape(css_class)}"' if css_class else ""
        markup = f'<div class="table-wrap"><table{cls}><thead><tr>{head}</tr></thead><tbody>{body}</tbody></table></div>'
        if caption:
            # a figcaption outside the scrolling box: it wraps at the page's width, not at the table's
            markup = f'<figure class="table"><figcaption>{html.escape(caption)}</figcaption>{markup}</figure>'
        self._parts.append(markup)

    def figure(self, fig, caption: str = "", dpi: int = 110, alt: str | None = None) -> None:
        """Embed a matplotlib figure as a base64 PNG."""
        data = base64.b64encode(figure_to_png_bytes(fig, dpi=dpi)).decode("ascii")
        self._figure(f"data:image/png;base64,{data}", caption, alt)

    def image(self, png_path, caption: str = "", alt: str | None = None) -> None:
        """Embed a PNG already written next to the report (no second rendering of its figure)."""
        data = base64.b64encode(Path(png_path).read_bytes()).decode("ascii")
        self._figure(f"data:image/png;base64,{data}", caption, alt)

    def linked_image(self, relative_path: str, caption: str = "", alt: str | None = None) -> None:
        """An <img> that points at a file beside the report (relative path, forward slashes)."""
        self._figure(html.escape(str(relative_path), quote=True), caption, alt)

    def _figure(self, src: str, caption: str, alt: str | None) -> None:
        cap = f"<figcaption>{html.escape(caption)}</figcaption>" if caption else ""
        text = html.escape(alt if alt is not None else caption, quote=True)
        self._parts.append(f'<figure><img alt="{text}" src="{src}">{cap}</figure>')

    def toc_markup(self) -> str:
        """The nested list of every h2/h3 with links to their ids ('' when the page has none)."""
        items = [(lvl, anchor, text) for lvl, anchor, text in self._headings if lvl in (2, 3)]
        if not items:
            return ""
        out, open_sub = [], False
        for lvl, anchor, text in items:
            link = f'<a href="#{anchor}">{html.escape(text)}</a>'
            if lvl == 3 and out:
                if not open_sub:
                    out[-1] = out[-1].removesuffix("</li>") + "<ul>"
                    open_sub = True
                out.append(f"<li>{link}</li>")
                continue
            if open_sub:
                out.append("</ul></li>")
                open_sub = False
            out.append(f"<li>{link}</li>")
        if open_sub:
            out.append("</ul></li>")
        return f'<nav class="toc" aria-label="Contents"><p class="toc-title">Contents</p><ul>{"".join(out)}</ul></nav>'

    def render(self) -> str:
        from shipid import __version__

        stamp = _dt.datetime.now(_dt.timezone.utc).strftime("%Y-%m-%d %H:%M UTC")
        body = "\n".join(self._parts)
        toc = self.toc_markup() if self.toc else ""
        intro = f"<p class=\"intro\">{html.escape(self.intro)}</p>\n" if self.intro else ""
        return (
            "<!DOCTYPE html><html lang=\"en\"><head><meta charset=\"utf-8\">"
            "<meta name=\"viewport\" content=\"width=device-width, initial-scale=1\">"
            f"<title>{html.escape(self.title)}</title><style>{_CSS}</style></head><body>"
            f"<h1 id=\"top\">{html.escape(self.title)}</h1><p class=\"meta\">shipid {__version__}, {stamp}</p>\n"
            f"{intro}{toc}\n{body}\n</body></html>\n"
        )

    def write(self, path) -> Path:
        return atomic_write_text(path, self.render())
