"""Small helpers shared by the commands."""
from __future__ import annotations

import argparse
import sys

from shipid.errors import InputError

RAW = argparse.RawDescriptionHelpFormatter


def import_optional(module_name: str):
    """The module ``module_name``, or None when that module (or a package above it) is not installed.

    Only the absence of the optional module itself counts as "not installed": any other ImportError
    (a typo inside it, a missing third-party dependency it needs) propagates, so that a broken import
    is reported as what it is instead of as an unknown command or pipeline section.
    """
    import importlib

    try:
        return importlib.import_module(module_name)
    except ModuleNotFoundError as exc:
        missing = exc.name or ""
        if missing.startswith("shipid.") and (module_name == missing or module_name.startswith(missing + ".")):
            return None
        raise


def progress(total: int, desc: str):
    """A tqdm bar on stderr, silent when stderr is not a terminal."""
    from tqdm import tqdm

    return tqdm(total=total, desc=desc, disable=not sys.stderr.isatty(), leave=False)


def parse_assignments(items, what: str) -> dict:
    """NAME=VALUE pairs (``--fix Xudot=-1.2e6``) into a dict of floats."""
    out = {}
    for item in items or []:
        name, sep, value = item.partition("=")
        try:
            if not sep:
                raise ValueError
            out[name.strip()] = float(value)
        except ValueError:
            raise InputError(f"cannot read {item!r}", column=what, expected="NAME=NUMBER") from None
    return out


def parse_links(items) -> dict:
    """``A=B`` or ``A=0.5*B`` into name -> (target, factor)."""
    out = {}
    for item in items or []:
        name, sep, rhs = item.partition("=")
        factor, star, target = rhs.partition("*")
        if not star:
            factor, target = "1", rhs
        try:
            if not sep or not target.strip():
                raise ValueError
            out[name.strip()] = (target.strip(), float(factor))
        except ValueError:
            raise InputError(f"cannot read link {item!r}", column="--link", expected="NAME=TARGET or NAME=FACTOR*TARGET") from None
    return out


def add_model_options(parser):
    parser.add_argument("--estimator", choices=["ols", "ridge", "constrained", "nonlinear"], default="ols",
                        help="ols (default); ridge (penalty by cross-validation over runs); constrained (physical signs, "
                             "cvxpy); nonlinear (lagrangian: fits the low-speed drag and its decay constant; needs slow runs)")
    parser.add_argument("--fix", action="append", metavar="NAME=VALUE", help="hold a coefficient at a value (SI, or prime for abkowitz)")
    parser.add_argument("--link", action="append", metavar="NAME=[F*]TARGET", help="link a coefficient to another")
    parser.add_argument("--no-auto-links", action="store_true",
                        help="lagrangian with thrust: fit the rudder's thrust terms (XTdd, YTd, KTd, NTd) freely even when "
                             "the campaign's rudder runs are all at one propeller loading (by default they are then linked "
                             "to the u² terms by momentum theory, and the fit warns)")
    parser.add_argument("--no-heel", action="store_true", help="lagrangian: leave out the heeled-hull terms (paper terms only)")
    parser.add_argument("--low-speed", choices=["match", "set", "fit"], default="match",
                        help="lagrangian low-speed drag: match it to the fitted drag at 0.1·U0 (default), set it from "
                             "time constants, or fit it (needs slow runs; with --estimator nonlinear also its decay)")
    parser.add_argument("--asymmetry", action="store_true", help="abkowitz: add propeller-asymmetry terms Y0, Y0u, ...")


def model_options(kind: str, args) -> dict:
    if kind == "lagrangian":
        # the nonlinear estimator fits the decay of the low-speed drag, so that drag is fitted too
        low_speed = "fit" if getattr(args, "estimator", None) == "nonlinear" else args.low_speed
        return {"heel": not args.no_heel, "low_speed": low_speed}
    return {"asymmetry": args.asymmetry}


def fit_options(args) -> dict:
    """Keyword options of :func:`shipid.identify.fit_model` from the command line."""
    return {"auto_links": not getattr(args, "no_auto_links", False)}


def estimator_factory(args, kind: str):
    from shipid.identify import ConstrainedLS, NonlinearLS, OLS, Ridge

    name = args.estimator
    if name == "nonlinear":
        if kind != "lagrangian":
            raise InputError("the nonlinear estimator fits the low-speed decay constant of the lagrangian model",
                             column="--estimator", expected="ols, ridge or constrained for abkowitz")
        return lambda: NonlinearLS()
    return {"ols": OLS, "ridge": Ridge, "constrained": ConstrainedLS}[name]
