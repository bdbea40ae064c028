"""Entry point and error handling of the command line."""
from __future__ import annotations

import argparse
import os
import sys
import warnings

from shipid.errors import FitError, InputError, ModelSpecError

EXIT_USAGE = 2

_COMMANDS = ("shipid.cli.fit", "shipid.cli.predict", "shipid.cli.compare", "shipid.cli.run", "shipid.cli.demo",
             "shipid.cli.vessel", "shipid.cli.show", "shipid.cli.check")
_OPTIONAL_COMMANDS = ("shipid.capability.cli", "shipid.cli.manoeuvre", "shipid.dp.cli", "shipid.mooring.cli")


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


def main(argv=None) -> int:
    parser = build_parser()
    args = parser.parse_args(argv)
    if not getattr(args, "func", None):
        parser.print_help()
        return EXIT_USAGE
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


if __name__ == "__main__":  # pragma: no cover
    sys.exit(main())
