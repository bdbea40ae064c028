"""Small helpers shared by the commands."""
from __future__ import annotations

import argparse
import difflib
import math
import re
import sys
from dataclasses import dataclass

from shipid.errors import InputError

class HelpFormatter(argparse.RawDescriptionHelpFormatter):
    """The description and epilog as written (examples keep their lines), and every option's default in its
    help when the text does not already state it."""

    def _get_help_string(self, action):
        text = action.help or ""
        default = action.default
        if ("default" in text or default is None or default is False or default == argparse.SUPPRESS or not action.option_strings
                or isinstance(action, argparse._HelpAction)):
            return text
        shown = ",".join(map(str, default)) if isinstance(default, (list, tuple)) else default
        return f"{text} (default: {shown})"


RAW = HelpFormatter
_NAME = re.compile(r"[A-Za-z_][A-Za-z0-9_]*")

#: the names of shipid.identify.estimators.ESTIMATOR_NAMES and its DEFAULT_ESTIMATOR (kept here so that
#: building the parser imports no numerical code; a test checks they agree)
ESTIMATOR_CHOICES = ("auto", "ols", "ridge", "constrained", "nonlinear")
DEFAULT_ESTIMATOR = "auto"

FIX_HELP = ("hold a coefficient at VALUE in the model's own units: lagrangian SI (Yvdot, Xudot kg; Yrdot kg m; "
            "Nrdot kg m^2; the rest as listed by `shipid show`), abkowitz prime (non-dimensional, SNAME: "
            "Yvdot' = Yvdot/(rho L^3/2)). MODEL.NAME=VALUE sets it for one model only, e.g. lagrangian.Yvdot=-2.3e7 "
            "or abkowitz.Yvdot=-0.007; a bare name in `compare` that the models read in different units is an error. "
            "Repeatable")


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
    """NAME=VALUE pairs into a dict of floats (no model qualifier; see :func:`parse_fixes` for ``--fix``)."""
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
    """``A=B`` or ``A=0.5*B`` into name -> (target, factor) (no model qualifier; see :func:`parse_link_items`)."""
    return {name: (target, factor) for _, name, (target, factor), _ in parse_link_items(items)}


@dataclass(frozen=True)
class Assignment:
    """One ``--fix [MODEL.]NAME=VALUE`` or ``--link [MODEL.]NAME=[F*]TARGET`` as typed."""

    model: str | None       # the qualifier, or None for a bare name
    name: str
    value: object           # float for --fix, (target, factor) for --link
    text: str


def _split_qualifier(lhs: str, item: str, option: str):
    from shipid.models import MODELS

    head, dot, tail = lhs.strip().partition(".")
    if not dot:
        return None, head
    if head not in MODELS:
        close = difflib.get_close_matches(head, list(MODELS), n=1)
        raise InputError(f"cannot read {item!r}: unknown model {head!r}" + (f" (did you mean {close[0]}?)" if close else ""),
                         column=option, expected="NAME=VALUE or MODEL.NAME=VALUE with MODEL one of " + ", ".join(MODELS))
    return head, tail.strip()


def parse_fix_items(items, option: str = "--fix") -> list:
    """The ``--fix`` items as :class:`Assignment` (syntax only: names are checked against the models by
    :func:`resolve_assignments` once the campaign is read)."""
    out = []
    for item in items or []:
        lhs, sep, value = item.partition("=")
        try:
            number = float(value) if sep else None
        except ValueError:
            number = None
        if number is None or not math.isfinite(number):
            raise InputError(f"cannot read {item!r}", column=option,
                             expected="NAME=NUMBER or MODEL.NAME=NUMBER, e.g. lagrangian.Yvdot=-2.3e7 or abkowitz.Yvdot=-0.007")
        model, name = _split_qualifier(lhs, item, option)
        if not _NAME.fullmatch(name):
            raise InputError(f"cannot read {item!r}: {name!r} is not a coefficient name", column=option,
                             expected="NAME=NUMBER, NAME as in the model's equations (Yvdot, Nrdot, Yauv ...)")
        out.append(Assignment(model, name, number, item))
    return out


def parse_link_items(items, option: str = "--link") -> list:
    """The ``--link`` items (``[MODEL.]NAME=TARGET`` or ``[MODEL.]NAME=FACTOR*TARGET``) as :class:`Assignment`."""
    out = []
    for item in items or []:
        lhs, sep, rhs = item.partition("=")
        factor, star, target = rhs.partition("*")
        if not star:
            factor, target = "1", rhs
        try:
            value = float(factor)
            if not sep or not _NAME.fullmatch(target.strip()) or not math.isfinite(value):
                raise ValueError
        except ValueError:
            raise InputError(f"cannot read link {item!r}", column=option,
                             expected="NAME=TARGET or NAME=FACTOR*TARGET, optionally MODEL.NAME=...") from None
        model, name = _split_qualifier(lhs, item, option)
        if not _NAME.fullmatch(name):
            raise InputError(f"cannot read link {item!r}: {name!r} is not a coefficient name", column=option,
                             expected="NAME=TARGET or NAME=FACTOR*TARGET")
        out.append(Assignment(model, name, (target.strip(), value), item))
    return out


def _unknown_name(name: str, names, item: str, option: str, where: str):
    close = difflib.get_close_matches(name, list(names), n=4, cutoff=0.6)
    if close:
        hint = "close names: " + ", ".join(close)
    else:
        hint = "one of: " + ", ".join(names)
    raise InputError(f"{item!r}: no coefficient {name!r} in {where}", column=option, expected=hint)


def _unit_text(unit: str) -> str:
    return "prime (non-dimensional)" if "prime" in unit else unit


def conversion_to_prime(model, name: str, particulars) -> float:
    """Factor turning a value of coefficient ``name`` in ``model``'s own units into its prime value at U0
    (1 for a prime model)."""
    return float(model.prime_factor(model.term(name), particulars))


def same_units(models: dict, name: str, particulars) -> bool:
    """Whether one number means the same for ``name`` in every model of ``models`` (its conversion to the
    prime system is the same: e.g. Yvdot is kg in the lagrangian model, prime in abkowitz: not the same)."""
    factors = [conversion_to_prime(m, name, particulars) for m in models.values()]
    return all(math.isclose(f, factors[0], rel_tol=1e-9) for f in factors)


def resolve_assignments(assignments, models: dict, particulars, option: str = "--fix") -> dict:
    """Per model kind: name -> value of the assignments that apply to it.

    A qualified name (``lagrangian.Yvdot``) goes to that model, which must be one of ``models``; a bare
    name goes to every model that has it, and when the models read one number in different units
    (SI for lagrangian, prime for abkowitz; for a link: its factor) it is an InputError asking to
    qualify it.  Unknown names are InputErrors listing close names; one name set twice to different
    values for a model too.
    """
    out = {kind: {} for kind in models}
    for a in assignments:
        names = [a.name] + ([a.value[0]] if option == "--link" else [])
        if a.model is not None:
            if a.model not in models:
                raise InputError(f"{a.text!r}: the {a.model} model is not being fitted here", column=option,
                                 expected="a qualifier among: " + ", ".join(models))
            for name in names:
                if name not in models[a.model].names:
                    _unknown_name(name, models[a.model].names, a.text, option, f"the {a.model} model")
            targets = [a.model]
        else:
            targets = [k for k, m in models.items() if all(n in m.names for n in names)]
            if not targets:
                union = sorted({n for m in models.values() for n in m.names})
                for name in names:
                    if name not in union:
                        _unknown_name(name, union, a.text, option, "the " + " or ".join(models) + " model")
                raise InputError(f"{a.text!r}: no model has both {names[0]} and {names[1]}", column=option,
                                 expected="a coefficient and a target of the same model")
            if len(targets) > 1:
                owners = {k: models[k] for k in targets}
                if option == "--link":
                    # a link's factor is a ratio of two coefficients: the same number wherever that ratio converts alike
                    ratios = [conversion_to_prime(m, a.name, particulars) / conversion_to_prime(m, a.value[0], particulars)
                              for m in owners.values()]
                    clash = [] if all(math.isclose(r, ratios[0], rel_tol=1e-9) for r in ratios) else [a.name]
                else:
                    clash = [] if same_units(owners, a.name, particulars) else [a.name]
                if clash:
                    units = ", ".join(f"{_unit_text(models[k].units()[clash[0]])} in {k}" for k in targets)
                    example = " or ".join(f"{option} {k}.{a.text}" for k in targets)
                    raise InputError(f"{a.text!r}: {clash[0]} is {units}: one number cannot be both", column=option,
                                     expected=f"the model named, e.g. {example}")
        for kind in targets:
            previous = out[kind].get(a.name)
            if previous is not None and previous != a.value:
                raise InputError(f"{a.name} of the {kind} model is set twice ({previous!r} and {a.value!r})",
                                 column=option, expected="one value per coefficient and model")
            out[kind][a.name] = a.value
    return out


def describe_fixed(model, fixed: dict, particulars) -> list:
    """One line per fixed coefficient: value, unit and its equivalent in the other system (to catch a
    prime value given to an SI model or the reverse)."""
    from shipid.models.base import ManoeuvringModel, coefficient_unit

    lines = []
    units = model.units()
    for name, value in fixed.items():
        term = model.term(name)
        unit = units[name]
        factor = conversion_to_prime(model, name, particulars)
        if factor != 1.0:
            other = f"prime {value * factor:.4g} at U0 = {particulars.U0:g} m/s"
        elif term.group == "added mass":
            # added masses convert without reference to a speed: show the SI value of a prime one
            si = ManoeuvringModel.prime_factor(model, term, particulars)
            other = f"{value / si:.4g} {coefficient_unit(term.dofs[0], term.powers)} in SI"
        else:
            other = ""
        if "prime" in unit:
            lines.append(f"{name} = {value:.6g} (prime, non-dimensional{'; = ' + other if other else ''})")
        else:
            lines.append(f"{name} = {value:.6g} {unit} (SI{'; = ' + other if other else ''})")
    return lines


def add_model_options(parser):
    parser.add_argument("--estimator", choices=ESTIMATOR_CHOICES, default=DEFAULT_ESTIMATOR,
                        help="auto (default: least squares, with the physical signs of added masses and damping imposed "
                             "where that costs under 0.5 %% of the residual; the fit says which); ols; ridge (penalty by "
                             "cross-validation over runs); constrained (physical signs always); nonlinear (lagrangian: fits "
                             "the low-speed drag and its decay constant; needs slow runs)")
    parser.add_argument("--solver", metavar="NAME",
                        help="cvxpy conic solver of the sign-constrained fits (auto, constrained): CLARABEL (default) or "
                             "another installed one (SCS, OSQP, ECOS, ...)")
    parser.add_argument("--fix", action="append", metavar="[MODEL.]NAME=VALUE", help=FIX_HELP)
    parser.add_argument("--link", action="append", metavar="[MODEL.]NAME=[F*]TARGET",
                        help="link a coefficient to another: NAME = F·TARGET (F in the model's units, as for --fix). Repeatable")
    parser.add_argument("--no-auto-links", action="store_true",
                        help="lagrangian with thrust: fit the rudder's thrust terms (XTdd, YTd, KTd, NTd) freely even when "
                             "the campaign's rudder runs are all at one propeller loading (by default they are then linked "
                             "to the u² terms by momentum theory, and the fit warns)")
    parser.add_argument("--no-heel", action="store_true", help="lagrangian: leave out the heeled-hull terms (paper terms only)")
    parser.add_argument("--low-speed", choices=["match", "set", "fit"], default="match",
                        help="lagrangian low-speed drag: match it to the fitted drag at 0.1·U0 (default), set it from "
                             "time constants, or fit it (needs slow runs; with --estimator nonlinear also its decay)")
    parser.add_argument("--asymmetry", action="store_true", help="abkowitz: add propeller-asymmetry terms Y0, Y0u, ...")
    parser.add_argument("--propeller", choices=["none", "thrust", "kt"], default=None,
                        help="lagrangian propeller term: thrust (the measured thrust column, X_T·T), kt (T = ρ n|n| D⁴ K_T(J) "
                             "from the rate n, J = u(1−w)/(nD), K_T from hull.KT), none (default: thrust when measured, kt "
                             "when n, hull.propeller_diameter and hull.KT are given, else none; the fit notes which)")
    parser.add_argument("--rudder-inflow", choices=["u", "slipstream"], default=None,
                        help="lagrangian rudder inflow: u (u²), or slipstream (MMG: the propeller's slipstream, needs the "
                             "thrust; default when hull.slipstream_kappa is given, else u)")
    parser.add_argument("--crossflow", choices=["strip", "norrbin"], default=None,
                        help="lagrangian cross-flow drag: strip (one strip integral of |v+xr|(v+xr) for drift and yaw; default "
                             "for L/B ≥ 3) or norrbin (the four terms |v|v, |r|v, |v|r, |r|r; default for L/B < 3)")
    parser.add_argument("--cubic", choices=["over_U", "plain"], default=None,
                        help="lagrangian cubic terms: over_U (v³/U, r³/U, ... as the prime system implies; default) or plain (v³, r³, ...)")
    parser.add_argument("--sway-cubic", action="store_true",
                        help="lagrangian: add the induced-drag term v³/U in sway (off by default: drift runs cannot tell it "
                             "from the cross-flow drag)")


def model_options(kind: str, args) -> dict:
    if kind == "lagrangian":
        # the nonlinear estimator fits the decay of the low-speed drag, so that drag is fitted too
        low_speed = "fit" if getattr(args, "estimator", None) == "nonlinear" else args.low_speed
        out = {"heel": not args.no_heel, "low_speed": low_speed}
        for key in ("propeller", "rudder_inflow", "crossflow", "cubic"):
            if getattr(args, key, None) is not None:
                out[key] = getattr(args, key)
        if getattr(args, "sway_cubic", False):
            out["sway_cubic"] = True
        return out
    return {"asymmetry": args.asymmetry}


def fit_options(args) -> dict:
    """Keyword options of :func:`shipid.identify.fit_model` from the command line."""
    return {"auto_links": not getattr(args, "no_auto_links", False)}


def estimator_factory(args, kind: str):
    """A zero-argument factory of fresh estimators for ``kind`` from ``--estimator`` / ``--solver``."""
    from shipid.identify.estimators import conic_solvers, make_estimator

    name = args.estimator
    if name == "nonlinear" and kind != "lagrangian":
        raise InputError("the nonlinear estimator fits the low-speed decay constant of the lagrangian model",
                         column="--estimator", expected="auto, ols, ridge or constrained for abkowitz")
    solver = getattr(args, "solver", None)
    if solver is not None:
        installed = conic_solvers()
        if solver.upper() not in installed:
            raise InputError(f"solver {solver!r} is not installed or cannot solve the constrained fit", column="--solver",
                             expected="one of " + ", ".join(installed))
        solver = solver.upper()
    make_estimator(name, solver=solver)          # an option the estimator does not take fails now, not per fold
    return lambda: make_estimator(name, solver=solver)


def cli_model(kind: str, campaign, args):
    """The model of ``kind`` for ``campaign`` with the command line's model options; an option the model or
    the campaign cannot take is an :class:`InputError` naming the options (exit 2), not a traceback."""
    from shipid.errors import ShipIdError
    from shipid.models import model_for_campaign

    options = model_options(kind, args)
    try:
        return model_for_campaign(kind, campaign, **options)
    except ShipIdError:
        raise
    except (ValueError, TypeError) as exc:
        given = ", ".join(f"--{k.replace('_', '-')} {v}" for k, v in options.items()
                          if k in ("propeller", "rudder_inflow", "crossflow", "cubic")) or "the model options"
        raise InputError(f"the {kind} model cannot be built with these options: {exc}", column=given,
                         expected="options the campaign supports (see --help)") from None



def add_output_options(parser, required: bool = False, execution: bool = False, default=None):
    """-o/--output and --overwrite (and with ``execution`` --jobs and --scheduler), the same for every command
    that writes a folder."""
    parser.add_argument("-o", "--output", required=required, default=default, metavar="OUT",
                        help="output folder; refused when it holds an earlier run's files (see --overwrite), "
                             "resumed when it holds only an interrupted study's finished cases")
    parser.add_argument("--overwrite", action="store_true",
                        help="replace an output folder that holds an earlier run's files (the old folder is kept "
                             "until the new run succeeds)")
    if execution:
        parser.add_argument("--jobs", type=_positive_int, default=None, metavar="N",
                            help="local worker processes for the sweeps (default: 1, in-process)")
        parser.add_argument("--scheduler", default=None, metavar="ADDRESS",
                            help="Dask scheduler, e.g. tcp://10.0.0.5:8786 (default: env SHIPID_SCHEDULER, else local; "
                                 "needs pip install 'shipid[scale]')")


def _positive_int(text):
    try:
        value = int(text)
        if value < 1:
            raise ValueError
    except ValueError:
        raise argparse.ArgumentTypeError(f"expected a whole number ≥ 1, got {text!r}") from None
    return value


def scheduler_of(args):
    """The scheduler string of ``shipid.execute.run_tasks`` from --scheduler / --jobs (None: in-process,
    or whatever SHIPID_SCHEDULER says)."""
    if getattr(args, "scheduler", None):
        return args.scheduler
    jobs = getattr(args, "jobs", None)
    return f"processes:{jobs}" if jobs and jobs > 1 else None


def execution_of(args) -> dict:
    """The ``jobs`` / ``scheduler`` keywords of a workflow stage, only those the user gave."""
    return {k: getattr(args, k) for k in ("jobs", "scheduler") if getattr(args, k, None) is not None}
