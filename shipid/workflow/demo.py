"""The demo's closing stage: one index page linking every report that the loop wrote."""
from __future__ import annotations

from pathlib import Path

__all__ = ["write_index"]


def write_index(out: Path, reports: list) -> Path:
    """out/index.html: one page linking every report of the demo (``reports``: paths of report.html under ``out``)."""
    from shipid.report.html import HtmlReport

    page = HtmlReport("shipid demo — reports")
    page.text("The whole loop on the bundled campaigns: identification (the ships: both models; the semi-submersible "
              "rig: its low-speed lagrangian model against the default low-speed drag; compared on held-out runs), "
              "the DP capability of the identified container ship, and its time-domain DP simulation "
              "(3 h of station keeping, decay tests, a heading sweep), and the AHP-K mooring study of the identified rig.")
    items = "".join(f'<li><a href="{p.relative_to(out).as_posix()}">{p.parent.relative_to(out).as_posix()}</a></li>' for p in reports)
    page.raw(f"<ul>{items}</ul>")
    return page.write(out / "index.html")
