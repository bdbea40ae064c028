"""A small, dependency-free HTML report builder: headings, text, tables, embedded figures.

Figures are embedded as base64 PNG (with the SVG written beside the report when asked), so the
report is a single file that opens in any browser.
"""
from __future__ import annotations

import base64
import datetime as _dt
import html
import io
from pathlib import Path

import pandas as pd

from shipid.atomic import atomic_write_text

__all__ = ["HtmlReport", "figure_to_png_bytes", "save_figure"]

_CSS = """
body{font-family:system-ui,-apple-system,Segoe UI,Roboto,sans-serif;max-width:1200px;margin:2em auto;padding:0 1em;color:#222}
h1{border-bottom:2px solid #2a5d8f;padding-bottom:.2em}h2{color:#2a5d8f;margin-top:1.6em}h3{color:#444}
table{border-collapse:collapse;margin:.6em 0;font-size:.88em}th,td{border:1px solid #ccc;padding:.25em .55em;text-align:right}
th{background:#eef3f8}td:first-child,th:first-child{text-align:left}
.warn{background:#fff4e5;border-left:4px solid #e69500;padding:.5em 1em;margin:.5em 0}
.ok{background:#eaf7ea;border-left:4px solid #2e8b57;padding:.5em 1em;margin:.5em 0}
pre{background:#f6f8fa;padding:.8em;overflow-x:auto;font-size:.85em}
figure{margin:1em 0}figcaption{font-size:.85em;color:#555}img{max-width:100%}
.meta{color:#666;font-size:.85em}
"""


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


class HtmlReport:
    """Accumulates sections of a report and writes one self-contained HTML file."""

    def __init__(self, title: str):
        self.title = title
        self._parts: list[str] = []

    def heading(self, text: str, level: int = 2) -> None:
        anchor = "".join(c if c.isalnum() else "-" for c in text.lower()).strip("-")
        self._parts.append(f'<h{level} id="{anchor}">{html.escape(text)}</h{level}>')

    def text(self, text: str) -> None:
        self._parts.append(f"<p>{html.escape(text)}</p>")

    def raw(self, markup: str) -> None:
        self._parts.append(markup)

    def note(self, text: str, kind: str = "warn") -> None:
        self._parts.append(f'<div class="{kind}">{html.escape(text)}</div>')

    def preformatted(self, text: str) -> None:
        self._parts.append(f"<pre>{html.escape(text)}</pre>")

    def table(self, frame: pd.DataFrame, float_format: str = "{:.4g}", index: bool = False, caption: str | None = None) -> None:
        def fmt(value):
            if isinstance(value, float):
                return "" if value != value else float_format.format(value)
            return value

        shown = frame.copy()
        for column in shown.columns:
            if shown[column].dtype.kind == "f":
                shown[column] = shown[column].map(fmt)
        markup = shown.to_html(index=index, border=0, escape=True, na_rep="")
        if caption:
            markup = f"<p><b>{html.escape(caption)}</b></p>" + markup
        self._parts.append(markup)

    def figure(self, fig, caption: str = "", dpi: int = 110) -> None:
        data = base64.b64encode(figure_to_png_bytes(fig, dpi=dpi)).decode("ascii")
        cap = f"<figcaption>{html.escape(caption)}</figcaption>" if caption else ""
        self._parts.append(f'<figure><img alt="{html.escape(caption)}" src="data:image/png;base64,{data}">{cap}</figure>')

    def image(self, png_path, caption: str = "") -> None:
        """Embed a PNG already written next to the report (no second rendering of its figure)."""
        data = base64.b64encode(Path(png_path).read_bytes()).decode("ascii")
        cap = f"<figcaption>{html.escape(caption)}</figcaption>" if caption else ""
        self._parts.append(f'<figure><img alt="{html.escape(caption)}" src="data:image/png;base64,{data}">{cap}</figure>')

    def render(self) -> str:
        from shipid import __version__

        stamp = _dt.datetime.now(_dt.timezone.utc).strftime("%Y-%m-%d %H:%M UTC")
        body = "\n".join(self._parts)
        return (
            "<!DOCTYPE html><html lang=\"en\"><head><meta charset=\"utf-8\">"
            f"<title>{html.escape(self.title)}</title><style>{_CSS}</style></head><body>"
            f"<h1>{html.escape(self.title)}</h1><p class=\"meta\">shipid {__version__}, {stamp}</p>\n{body}\n</body></html>\n"
        )

    def write(self, path) -> Path:
        return atomic_write_text(path, self.render())
