"""The --holdout expression language: tokenizer, parser, column-wise evaluation, errors, no eval."""
from __future__ import annotations

import ast
import builtins
from pathlib import Path
from types import SimpleNamespace

import numpy as np
import pandas as pd
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from shipid.errors import InputError
from shipid.identify.holdout import Holdout, parse_expression, parse_holdout, run_descriptors, tokenize


def _campaign():
    runs = pd.DataFrame({
        "run": ["R01", "R02", "R03", "R04", "R05", "R06", "007", "R-08"],
        "test_type": ["resistance", "static_drift", "static_drift", "static_drift", "pure_yaw", "pure_yaw", "static_rudder",
                      "pure_sway"],
        "U": [1.0, 1.0, 1.2, 1.2, 1.0, 1.3, 1.1, 1.2],
        "beta_deg": [np.nan, -20.0, 10.0, 24.0, np.nan, np.nan, np.nan, np.nan],
        "delta_deg": [np.nan, np.nan, np.nan, np.nan, np.nan, np.nan, -35.0, np.nan],
        "amplitude": [np.nan, np.nan, np.nan, np.nan, 0.3, 0.2, np.nan, 0.5],
        "static": [True, True, True, True, False, False, True, False],
    }).set_index("run")
    samples = pd.DataFrame({"run": np.repeat(runs.index.to_numpy(), 3), "t": np.tile([0.0, 0.1, 0.2], len(runs)),
                            "n": np.repeat(np.arange(len(runs), dtype=float) + 1.0, 3)})
    return SimpleNamespace(runs=runs, samples=samples)


CAMPAIGN = _campaign()


def held(text):
    return parse_holdout(text).runs_of(CAMPAIGN)


@pytest.mark.parametrize("text, expected", [
    ("U>=1.2", ["R03", "R04", "R06", "R-08"]),
    ("U >= 1.2", ["R03", "R04", "R06", "R-08"]),
    ("abs(beta_deg)>=20", ["R02", "R04"]),
    ("beta_deg < -5", ["R02"]),
    ("-beta_deg > 5", ["R02"]),
    ("test_type=pure_yaw", ["R05", "R06"]),
    ("test_type == 'pure_yaw'", ["R05", "R06"]),
    ("'pure_yaw' = test_type", ["R05", "R06"]),
    ("test_type=pure_yaw,pure_sway", ["R05", "R06", "R-08"]),
    ("test_type != static_drift,resistance", ["R05", "R06", "007", "R-08"]),
    ("runs=R01,R02", ["R01", "R02"]),
    ("run in (R01, 'R-08', 007)", ["R01", "007", "R-08"]),      # a number as typed is a run id: 007, not 7
    ("test_type=static_drift and U>1.1", ["R03", "R04"]),
    ("test_type=static_drift and not U>1.1", ["R02"]),
    ("U<1.1 or abs(beta_deg)>20", ["R01", "R02", "R04", "R05"]),
    ("not (U<1.1 or abs(beta_deg)>20)", ["R03", "R06", "007", "R-08"]),
    ("not abs(beta_deg) < 20", ["R01", "R02", "R04", "R05", "R06", "007", "R-08"]),  # missing descriptor: no comparison holds
    ("beta_deg != 10", ["R02", "R04"]),                         # nor does != (NaN is not "different from 10")
    ("1.0 < U <= 1.2", ["R03", "R04", "007", "R-08"]),
    ("U*2 > 2.3", ["R03", "R04", "R06", "R-08"]),
    ("(U - 1) * 10 >= 1.5", ["R03", "R04", "R06", "R-08"]),
    ("abs(delta_deg) >= 30 or amplitude > 0.4", ["007", "R-08"]),
    ("U in (1.3, 1.1)", ["R06", "007"]),
    ("static", ["R01", "R02", "R03", "R04", "007"]),
    ("not static and U > 1", ["R06", "R-08"]),
    ("n >= 7", ["007", "R-08"]),                                # the run's mean propeller rate
    ("test_type = pure_yaw AND U > 1", ["R06"]),
    ("`U` > 1.25", ["R06"]),
])
def test_valid_expressions(text, expected):
    assert held(text) == expected


def test_old_form_still_works_and_is_the_same():
    assert Holdout("test_type", ("pure_yaw",)).runs_of(CAMPAIGN) == held("test_type=pure_yaw")
    assert Holdout("runs", ("R02", "R01")).runs_of(CAMPAIGN) == ["R01", "R02"]   # campaign order
    assert str(parse_holdout("  U>=1.2 ")) == "U>=1.2"


def _error(text) -> str:
    with pytest.raises(InputError) as info:
        held(text)
    assert info.value.column == "--holdout"
    return str(info.value)


@pytest.mark.parametrize("text, words", [
    ("", ["empty"]),
    ("U>=", ["at the end", "a number"]),
    ("U >> 1", ["position 4", "'>'"]),
    ("(U > 1", ["at the end", "')'"]),
    ("U > 1)", ["position 6", "')'"]),
    ("U > 1 U", ["position 7", "'U'"]),
    ("U > 1 and", ["at the end"]),
    ("U ! 1", ["position 3", "'!'"]),
    ("U > 1e", ["unknown column '1e'"]),
    ("20deg > U", ["unknown column '20deg'"]),
    ("speed > 1", ["position 1", "unknown column 'speed'", "run, test_type, U, beta_deg"]),
    ("test_typ = pure_yaw", ["did you mean test_type"]),
    ("U", ["not a condition"]),
    ("abs(U)", ["abs(...) is a number, not a condition"]),
    ("test_type", ["not a condition"]),
    ("test_type < 3", ["holds text", "= or !="]),
    ("abs(test_type) > 1", ["is text, not a number"]),
    ("U = fast", ["unknown column 'fast'"]),
    ("test_type = U", ["holds text"]),
    ("test_type = zigzag", ["no run has test_type = 'zigzag'", "pure_yaw"]),
    ("test_type = pure_yawn", ["did you mean pure_yaw"]),
    ("test_type != zigzag", ["zigzag"]),                         # a typo with != would hold out everything
    ("runs=R01,R99", ["no run has run = 'R99'", "position 10"]),
    ("run in (R01 R02)", ["',' or ')'"]),
    ("run in R01", ["'('"]),
    ("run in (R01) = R01", ["position 14", "after a list of values"]),
    ("U > 1000", ["selects no run"]),
    ("U > 0", ["takes all 8 runs", "nothing is left"]),
    ("sqrt(U) > 1", ["unknown function 'sqrt'", "abs"]),
])
def test_invalid_expressions_name_the_position_and_what_was_expected(text, words):
    message = _error(text)
    for word in words:
        assert word in message, message


@pytest.mark.parametrize("text", [
    "__import__('os').system('touch /tmp/shipid_pwned')",
    "open('/etc/passwd')",
    "eval('1')",
    "U.__class__ > 1",
    "().__class__.__bases__",
    "U > 1; import os",
    "lambda: 1",
    "[x for x in ()]",
    "U if 1 else 2",
    "getattr(U, 'real') > 1",
])
def test_code_is_rejected(text, monkeypatch):
    def forbidden(*args, **kwargs):  # pragma: no cover - reached only if the parser evaluated code
        raise AssertionError("eval/exec/compile called")

    for name in ("eval", "exec", "compile"):
        monkeypatch.setattr(builtins, name, forbidden)
    with pytest.raises(InputError):
        held(text)
    assert not Path("/tmp/shipid_pwned").exists()


def test_the_module_calls_no_eval():
    source = Path(__import__("shipid.identify.holdout", fromlist=["x"]).__file__).read_text()
    calls = {node.func.id for node in ast.walk(ast.parse(source))
             if isinstance(node, ast.Call) and isinstance(node.func, ast.Name)}
    assert not calls & {"eval", "exec", "compile", "__import__", "getattr"}
    assert "pandas.eval" not in source and ".query(" not in source


def test_tokens_and_tree():
    assert [t.kind for t in tokenize("abs(beta_deg)>=20 and not x")] == [
        "name", "op", "name", "op", "op", "number", "keyword", "keyword", "name", "end"]
    tree = parse_expression("a or b and c")          # and binds tighter than or
    assert tree.op == "or" and tree.args[1].op == "and"
    tree = parse_expression("not a = 1 and b = 2")   # not binds tighter than and
    assert tree.op == "and" and tree.args[0].op == "not"
    tree = parse_expression("1 + 2 * 3 > 0")
    assert tree.args[0].text == "+" and tree.args[0].args[1].text == "*"


def test_descriptor_table_has_run_and_mean_n():
    table = run_descriptors(CAMPAIGN)
    assert list(table["run"]) == list(CAMPAIGN.runs.index)
    assert table.loc["R03", "n"] == 3.0


@settings(max_examples=60, deadline=None)
@given(a=st.floats(0.9, 1.4), b=st.floats(-30, 30), op=st.sampled_from(["<", "<=", ">", ">=", "==", "!="]))
def test_evaluation_matches_pandas_column_logic(a, b, op):
    """Each expression against the same selection written directly with pandas."""
    from shipid.identify.holdout import select_runs

    table = run_descriptors(CAMPAIGN)
    ops = {"<": np.less, "<=": np.less_equal, ">": np.greater, ">=": np.greater_equal, "==": np.equal, "!=": np.not_equal}
    U, beta = table["U"], table["beta_deg"]
    cases = {
        f"U {op} {a!r}": ops[op](U, a),
        f"abs(beta_deg) {op} {abs(b)!r}": ops[op](beta.abs(), abs(b)) & beta.notna(),
        f"U {op} {a!r} and beta_deg > {b!r}": ops[op](U, a) & (beta > b),
        f"not (U {op} {a!r} or beta_deg <= {b!r})": ~(ops[op](U, a) | (beta <= b)),
    }
    for text, expected in cases.items():
        got = select_runs(text, table)
        assert got.tolist() == expected.astype(bool).tolist(), text
    # complements: a selection and its negation cover the runs exactly once
    inside = select_runs(f"U {op} {a!r}", table)
    outside = select_runs(f"not U {op} {a!r}", table)
    assert (inside ^ outside).all()
