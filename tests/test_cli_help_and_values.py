"""Command-line conveniences: every option's default in --help, and value lists that start with a minus sign."""
from __future__ import annotations

import pytest

from shipid.cli.main import _negative_values, build_parser, main


def test_help_states_the_defaults(capsys):
    with pytest.raises(SystemExit):
        main(["compare", "--help"])
    text = " ".join(capsys.readouterr().out.split())
    assert "fold assignment (default: 0)" in text
    assert "the models to fit and compare (default: lagrangian,abkowitz)" in text
    assert text.count("(default") >= 6


def test_a_value_list_starting_with_a_minus_sign_is_a_value():
    argv = _negative_values(["capability", "v.vessel.json", "--current", "-1,0.5", "--step", "5", "-o", "out"])
    assert argv[2] == "--current=-1,0.5"
    args = build_parser().parse_args(argv)
    assert "-1,0.5" in str(args.current)
    # a lone negative number and other options are left to argparse
    assert _negative_values(["--current", "-1"]) == ["--current", "-1"]
    assert _negative_values(["--json", "-o", "x"]) == ["--json", "-o", "x"]
