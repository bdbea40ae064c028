"""What the report tests read out of an HTML page (standard-library parser, no browser)."""
from __future__ import annotations

import re
from html.parser import HTMLParser
from pathlib import Path
from urllib.parse import unquote, urlsplit


class PageFacts(HTMLParser):
    """ids, headings (h2/h3 with their ids), TOC links, every href, img srcs and table headers of a page."""

    def __init__(self, markup: str):
        super().__init__(convert_charrefs=True)
        self.ids: list[str] = []
        self.headings: list[tuple[str, str, str]] = []      # (tag, id, text)
        self.toc_links: list[str] = []
        self.hrefs: list[str] = []
        self.images: list[str] = []
        self.headers: list[str] = []
        self._stack: list[str] = []
        self._text: dict[str, list[str]] = {}
        self._current_heading = None
        self._in_toc = 0
        self._in_th = False
        self.feed(markup)

    def handle_starttag(self, tag, attrs):
        a = dict(attrs)
        if "id" in a:
            self.ids.append(a["id"])
        if tag == "nav" and "toc" in (a.get("class") or ""):
            self._in_toc += 1
        elif tag == "nav" and self._in_toc:
            self._in_toc += 1
        if tag == "a" and "href" in a:
            self.hrefs.append(a["href"])
            if self._in_toc:
                self.toc_links.append(a["href"])
        if tag == "img":
            self.images.append(a.get("src", ""))
        if tag in ("h2", "h3"):
            self._current_heading = [tag, a.get("id", ""), ""]
        if tag == "th":
            self._in_th = True
            self.headers.append("")

    def handle_endtag(self, tag):
        if tag == "nav" and self._in_toc:
            self._in_toc -= 1
        if tag in ("h2", "h3") and self._current_heading is not None:
            self.headings.append(tuple(self._current_heading))
            self._current_heading = None
        if tag == "th":
            self._in_th = False

    def handle_data(self, data):
        if self._current_heading is not None:
            self._current_heading[2] += data
        if self._in_th:
            self.headers[-1] += data


def facts(path_or_markup) -> PageFacts:
    text = Path(path_or_markup).read_text(encoding="utf-8") if isinstance(path_or_markup, Path) else path_or_markup
    return PageFacts(text)


def broken_relative_links(page: Path, page_facts: PageFacts | None = None) -> list[str]:
    """Relative hrefs and img srcs of ``page`` whose file does not exist (fragments checked against the ids)."""
    page_facts = page_facts or facts(page)
    broken = []
    for ref in page_facts.hrefs + page_facts.images:
        parts = urlsplit(ref)
        if parts.scheme in ("http", "https", "data", "mailto"):
            continue
        if not parts.path:
            if parts.fragment and parts.fragment not in page_facts.ids:
                broken.append(ref)
            continue
        if not (page.parent / unquote(parts.path)).is_file():
            broken.append(ref)
    return broken


SNAKE = re.compile(r"[a-z0-9]_[a-z0-9]", re.I)
