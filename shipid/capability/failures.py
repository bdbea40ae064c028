"""Which failure cases a capability study computes: ``--failures single|groups|power|all`` (or a list).

- ``single``: each thruster alone;
- ``groups``: each redundancy group (thrusters with the same ``group`` key) — DNV's worst-case single
  failure (WCSF) candidates;
- ``power``: each ``[[power]]`` source (DNV-ST-0111 3.12), its thrusters failing together;
- ``all`` (and ``true``, the flag without a value): all three; ``none`` (``false``): intact only.

A failure whose set of failed thrusters equals one listed before (a single thruster that is a group of
its own, a power source feeding exactly one group) is computed once, under the first name; the summary
records the merge.  The WCSF of the notation (C, D) and ``wcsf_min_max_wind`` are taken over the group
and the power-source failures (both are single failures that take a redundancy group down).
"""
from __future__ import annotations

from dataclasses import dataclass

from shipid.capability.sweep import CapabilityStudy
from shipid.errors import InputError
from shipid.thrusters.cases import Case, failure_cases

__all__ = ["FAILURE_KINDS", "parse_failures", "select_cases", "FailureStudy", "wcsf_summary", "WCSF_KINDS"]

FAILURE_KINDS = ("single", "groups", "power")
WCSF_KINDS = ("group", "power")


def parse_failures(value, column="failures", file=None, error=InputError) -> tuple:
    """Normalise a failures setting to a tuple of kinds (subset of FAILURE_KINDS, in that order)."""
    expected = "none, single, groups, power, all, a comma-separated list of them, or true/false"
    if value is None or value is False:
        return ()
    if value is True:
        return FAILURE_KINDS
    items = value.split(",") if isinstance(value, str) else value
    if not isinstance(items, (list, tuple)):
        raise error(f"'{column}' must be a failure kind or a list of kinds, got {value!r}", file=file, column=column,
                    expected=expected)
    kinds = set()
    for item in items:
        name = item.strip().lower() if isinstance(item, str) else item
        if name == "all":
            kinds.update(FAILURE_KINDS)
        elif name == "none":
            continue
        elif name in FAILURE_KINDS or name in ("singles", "group"):
            kinds.add({"singles": "single", "group": "groups"}.get(name, name))
        else:
            raise error(f"unknown failure kind {item!r}", file=file, column=column, expected=expected)
    return tuple(k for k in FAILURE_KINDS if k in kinds)


def select_cases(layout, kinds) -> tuple[list[Case], list[str]]:
    """(cases, notes): intact first, then the requested failures (see the module docstring)."""
    kinds = tuple(kinds)
    notes = []
    if not kinds:
        return [Case("intact")], notes
    cases = failure_cases(layout, singles="single" in kinds, groups="groups" in kinds)
    if "groups" in kinds and not any(c.kind == "group" for c in cases):
        notes.append("no redundancy groups in the thruster file (no 'group' keys, or one group): no group failures")
    if "power" in kinds:
        sources = getattr(layout, "power", ())
        if not sources:
            notes.append("no [[power]] sources in the thruster file: no power-source failures")
        seen = {c.failed: c.name for c in cases}
        for p in sources:
            failed = frozenset(p.thrusters)
            if failed in seen:
                notes.append(f"power source '{p.name}' feeds exactly the thrusters of case '{seen[failed]}': computed once")
                continue
            cases.append(Case(f"fail power {p.name}", failed, "power"))
            seen[failed] = cases[-1].name
    return cases, notes


@dataclass
class FailureStudy(CapabilityStudy):
    """A :class:`CapabilityStudy` whose failure cases are chosen by kind (``failure_kinds``)."""

    failure_kinds: tuple = ()

    def cases(self) -> list[Case]:
        return select_cases(self.layout, self.failure_kinds)[0]


def wcsf_summary(summary: dict, cap, method: str) -> None:
    """Recompute the WCSF entries of ``summary`` over group and power-source failures (in place), and the
    notation of dnv-l1 (C, D NA when there is no such failure case)."""
    from shipid.capability import dnv_l1

    if "kind" not in cap:
        return
    sub = cap[cap["kind"].isin(WCSF_KINDS)]
    if method == "cppp":
        summary.pop("wcsf_min_max_wind", None)
        if len(sub):
            worst = sub.groupby(["current", "direction_deg"])["max_wind"].min()
            summary["wcsf_min_max_wind"] = {str(vc): float(g.min()) for vc, g in worst.groupby(level=0)}
        return
    intact = cap[cap["case"] == "intact"].sort_values("direction_deg")
    wcsf = sub.groupby("direction_deg")["dp_number"].min().sort_index().to_numpy() if len(sub) else None
    if wcsf is not None and len(wcsf) != len(intact):
        wcsf = None
    abcd = dnv_l1.notation(intact["dp_number"].to_numpy(), wcsf, intact["direction_deg"].to_numpy())
    summary["notation"] = dnv_l1.format_notation(abcd)
    summary["notation_abcd"] = [None if v is None else int(v) for v in abcd]
    if wcsf is not None:
        summary.pop("notation_note", None)
    elif "notation_note" not in summary:
        summary["notation_note"] = ("no redundancy-group or power-source failure computed (--failures groups, power or "
                                    "all): C and D are NA")
