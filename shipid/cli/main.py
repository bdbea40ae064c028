"""Entry point and error handling of the command line."""
from __future__ import annotations

import argparse
import logging
import os
import sys
import warnings

from shipid.errors import FitError, InputError, ModelSpecError

EXIT_USAGE = 2

_COMMANDS = ("shipid.cli.fit", "shipid.cli.predict", "shipid.cli.compare", "shipid.cli.run", "shipid.cli.demo",
             "shipid.cli.vessel", "shipid.cli.show", "shipid.cli.check", "shipid.cli.convert")
_OPTIONAL_COMMANDS = ("shipid.cli.capability", "shipid.cli.manoeuvre", "shipid.cli.dp", "shipid.cli.mooring")


class _Parser(argparse.ArgumentParser):
    def error(self, message):  # argparse's own usage errors: status 2 as well
        self.print_usage(sys.stderr)
        self.exit(EXIT_USAGE, f"{self.prog}: error: {message}\n")


def _message(exc) -> str:
    """The error's text; a mistake in an option names the option as such (not as a column)."""
    text = str(exc)
    column = getattr(exc, "column", None)
    if isinstance(exc, InputError) and isinstance(column, str) and column.startswith("-"):
        text = text.replace(f"column '{column}'", f"option '{column}'", 1)
    return text


def _warning_printer(command: str, default):
    """shipid's own warnings (a unit slip in a campaign, a fit caveat) as one plain line on stderr;
    anything else (numpy, a dependency) the usual way, with its file and line."""
    package = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
    seen = set()

    def show(message, category, filename, lineno, file=None, line=None):
        if category.__module__.startswith("shipid") or os.path.abspath(filename).startswith(package + os.sep):
            key = (category, str(message))     # said once, however many fits raise it
            if key not in seen:
                seen.add(key)
                print(f"shipid {command}: warning: {message}", file=sys.stderr if file is None else file)
        else:
            default(message, category, filename, lineno, file, line)
    return show


def build_parser() -> argparse.ArgumentParser:
    import importlib

    from shipid import __version__
    from shipid.cli.common import import_optional

    parser = _Parser(
        prog="shipid",
        description="Identify manoeuvring models from PMM campaigns and put them to work.",
        epilog="examples:\n  shipid fit datasets/container_son_nomoto --model lagrangian -o models/container.vessel.json\n"
               "  shipid compare datasets/container_son_nomoto --models lagrangian abkowitz -o out/compare\n"
               "  shipid demo",
        formatter_class=argparse.RawDescriptionHelpFormatter,
    )
    parser.add_argument("--version", action="version", version=f"shipid {__version__}")
    sub = parser.add_subparsers(dest="command", metavar="COMMAND", parser_class=_Parser)
    for module_name in _COMMANDS:
        importlib.import_module(module_name).register(sub)
    for module_name in _OPTIONAL_COMMANDS:
        module = import_optional(module_name)     # absent: no command; broken: the ImportError is raised
        if module is not None:
            module.register(sub)
    return parser


class _CommandFormatter(logging.Formatter):
    """``shipid capability: message`` from a record of the logger ``shipid.capability``."""

    def format(self, record):
        part = record.name.split(".")[1] if record.name.count(".") else "shipid"
        return f"shipid {part}: {record.getMessage()}"


def _log_to_stderr():
    """Route the library's log messages (logger ``shipid``, INFO and above) to stderr for this command;
    returns a function that undoes it.  The stream is looked up now, so a redirected stderr is honoured."""
    logger = logging.getLogger("shipid")
    handler = logging.StreamHandler(sys.stderr)
    handler.setFormatter(_CommandFormatter())
    before = (logger.level, logger.propagate)
    logger.addHandler(handler)
    logger.setLevel(logging.INFO)
    logger.propagate = False

    def undo():
        logger.removeHandler(handler)
        logger.setLevel(before[0])
        logger.propagate = before[1]

    return undo


def _negative_values(argv: list) -> list:
    """``--current -1,0.5`` as ``--current=-1,0.5``: argparse takes a value list that starts with a minus sign for
    an option (a lone ``-1`` it does accept); such a value after a long option is joined to it."""
    out = []
    for token in argv:
        if (out and out[-1].startswith("--") and "=" not in out[-1] and len(token) > 1 and token[0] == "-"
                and (token[1].isdigit() or token[1] == ".") and "," in token):
            out[-1] = f"{out[-1]}={token}"
        else:
            out.append(token)
    return out


def main(argv=None) -> int:
    parser = build_parser()
    args = parser.parse_args(_negative_values(list(sys.argv[1:] if argv is None else argv)))
    if not getattr(args, "func", None):
        parser.print_help()
        return EXIT_USAGE
    undo_logging = _log_to_stderr()
    try:
        with warnings.catch_warnings():
            warnings.showwarning = _warning_printer(args.command, warnings.showwarning)
            return int(args.func(args) or 0)
    except (InputError, ModelSpecError, FitError) as exc:
        print(f"shipid {args.command}: error: {_message(exc)}", file=sys.stderr)
        return EXIT_USAGE
    except (IsADirectoryError, NotADirectoryError, PermissionError, FileNotFoundError) as exc:
        # an output (or input) path the system refuses: the user's to correct, nothing was written
        print(f"shipid {args.command}: error: cannot use {exc.filename!r}: {exc.strerror}", file=sys.stderr)
        return EXIT_USAGE
    except KeyboardInterrupt:
        print("interrupted", file=sys.stderr)
        return 130
    finally:
        undo_logging()


if __name__ == "__main__":  # pragma: no cover
    sys.exit(main())
