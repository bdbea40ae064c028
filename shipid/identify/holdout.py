"""Which runs to hold out: a small, safe expression language over the run table.

    U>=1.1                          abs(beta_deg) >= 20
    test_type=pure_yaw              test_type=pure_sway,pure_yaw        (a list after = is "any of")
    runs=R01,R02                    run in (R01, R02)                   (``runs`` is ``run``)
    test_type=static_drift and not (U < 1 or abs(beta_deg) <= 4)
    1.0 <= U < 1.3                  (chained comparisons, as in Python)

Names are the columns of the campaign's run table (``run``, ``test_type``, ``U`` in m/s and the optional
descriptors ``beta_deg``, ``phi_deg``, ``delta_deg``, ``amplitude``, ``omega``, ...), plus ``n`` (the run's
mean propeller rate, 1/s) when the samples carry ``n`` and the run table does not.  A word that is not a
column is a text value where it is compared with a text column (``pure_yaw``, ``R01``); quote it
(``'R-01'``) when it holds other characters, and quote a column name in backticks (```carriage speed```).
A comparison with a missing descriptor (NaN) is false, so ``not`` selects the runs that lack it.  A
boolean column (``static``: the run is one row of a static table) is a condition by itself.

The text is read by the tokenizer and recursive-descent parser below, never by ``eval``: the only
operations are comparisons, ``and``/``or``/``not``, ``in (...)``, + - * / and the functions of
:data:`FUNCTIONS`, evaluated column-wise over the run table with pandas.

Grammar (lowest precedence first)::

    expr       := and_expr ('or' and_expr)*
    and_expr   := not_expr ('and' not_expr)*
    not_expr   := 'not' not_expr | comparison
    comparison := sum (CMP sum)* [('=' | '==' | '!=') sum (',' sum)+ | 'in' '(' sum (',' sum)* ')']
                  -- a chain a < b <= c is a < b and b <= c; a list ends the comparison
    sum        := product (('+'|'-') product)*
    product    := unary (('*'|'/') unary)*
    unary      := '-' unary | '+' unary | atom
    atom       := NUMBER | STRING | NAME | NAME '(' expr ')' | '(' expr ')'
"""
from __future__ import annotations

import difflib
import re
from dataclasses import dataclass, field

import numpy as np
import pandas as pd

from shipid.errors import InputError

__all__ = ["Holdout", "parse_holdout", "FUNCTIONS", "run_descriptors", "select_runs"]

OPTION = "--holdout"
#: the functions an expression may call (one argument, vectorised)
FUNCTIONS = {"abs": np.abs}
_ALIASES = {"runs": "run"}
_KEYWORDS = {"and", "or", "not", "in"}
_COMPARISONS = ("==", "!=", "<=", ">=", "<", ">", "=")
_TOKEN = re.compile(r"""
    (?P<space>\s+)
  | (?P<number>(?:\d+\.?\d*|\.\d+)(?:[eE][+-]?\d+)?(?![A-Za-z0-9_.]))
  | (?P<name>[A-Za-z_][A-Za-z0-9_.]*|\d+[A-Za-z_][A-Za-z0-9_.]*)
  | (?P<string>'[^']*'|"[^"]*")
  | (?P<quoted>`[^`]+`)
  | (?P<op>==|!=|<=|>=|<|>|=|\(|\)|,|\+|-|\*|/)
""", re.VERBOSE)

EXPECTED_SYNTAX = ("a condition such as U>=1.1, abs(beta_deg)>=20, test_type=pure_yaw or runs=R01,R02, "
                   "combined with and/or/not and parentheses")


def _fail(text: str, pos: int, message: str, expected: str | None = None):
    where = "at the end" if pos >= len(text) else f"at position {pos + 1}"
    raise InputError(f"hold-out {text!r}, {where}: {message}", column=OPTION, expected=expected)


# ---------------------------------------------------------------------------------------------
# tokens and syntax tree

@dataclass(frozen=True)
class Token:
    kind: str        # number, name, string, op, keyword, end
    text: str
    pos: int         # 0-based offset of the token in the expression


def tokenize(text: str) -> list:
    tokens, pos = [], 0
    while pos < len(text):
        match = _TOKEN.match(text, pos)
        if match is None:
            _fail(text, pos, f"unexpected character {text[pos]!r}",
                  "names, numbers, quoted text, ( ) , and the operators == != < <= > >= = + - * /")
        kind = match.lastgroup
        value = match.group()
        if kind == "name" and value.lower() in _KEYWORDS:
            tokens.append(Token("keyword", value.lower(), pos))
        elif kind == "string":
            tokens.append(Token("string", value[1:-1], pos))
        elif kind == "quoted":
            tokens.append(Token("name", value[1:-1], pos))
        elif kind != "space":
            tokens.append(Token(kind, value, pos))
        pos = match.end()
    tokens.append(Token("end", "", len(text)))
    return tokens


@dataclass(frozen=True)
class Node:
    """One node of the syntax tree: ``op`` is 'or', 'and', 'not', 'cmp', 'in', 'arith', 'neg', 'call',
    'number', 'string' or 'name'; ``args`` its operands (nodes, or the literal for leaves)."""

    op: str
    args: tuple
    pos: int
    text: str = ""          # comparison / arithmetic operator, function name, or a leaf's source text


class _Parser:
    def __init__(self, text: str):
        self.text = text
        self.tokens = tokenize(text)
        self.i = 0

    @property
    def tok(self) -> Token:
        return self.tokens[self.i]

    def take(self) -> Token:
        tok = self.tokens[self.i]
        self.i += 1
        return tok

    def accept(self, kind: str, text: str | None = None) -> Token | None:
        tok = self.tok
        if tok.kind == kind and (text is None or tok.text == text):
            self.i += 1
            return tok
        return None

    def expect(self, kind: str, text: str, expected: str) -> Token:
        tok = self.accept(kind, text)
        if tok is None:
            self.error(expected)
        return tok

    def error(self, expected: str):
        tok = self.tok
        found = "end of the expression" if tok.kind == "end" else repr(tok.text)
        _fail(self.text, tok.pos, f"unexpected {found}", expected)

    def parse(self) -> Node:
        if self.tok.kind == "end":
            _fail(self.text, 0, "the expression is empty", EXPECTED_SYNTAX)
        node = self.or_expr()
        if self.tok.kind != "end":
            self.error("and, or, a comparison operator or the end of the expression")
        return node

    def or_expr(self) -> Node:
        node = self.and_expr()
        while (tok := self.accept("keyword", "or")) is not None:
            node = Node("or", (node, self.and_expr()), tok.pos)
        return node

    def and_expr(self) -> Node:
        node = self.not_expr()
        while (tok := self.accept("keyword", "and")) is not None:
            node = Node("and", (node, self.not_expr()), tok.pos)
        return node

    def not_expr(self) -> Node:
        tok = self.accept("keyword", "not")
        if tok is not None:
            return Node("not", (self.not_expr(),), tok.pos)
        return self.comparison()

    def comparison(self) -> Node:
        left = self.sum()
        links = []
        while True:
            tok = self.tok
            if tok.kind == "op" and tok.text in _COMPARISONS:
                self.take()
                op = "==" if tok.text == "=" else tok.text
                right = self.sum()
                if op in ("==", "!=") and self.tok.kind == "op" and self.tok.text == ",":
                    items = [right]
                    while self.accept("op", ","):
                        items.append(self.sum())
                    links.append(Node("in", (left, tuple(items)), tok.pos, "not in" if op == "!=" else "in"))
                    break
                links.append(Node("cmp", (left, right), tok.pos, op))
                left = right
            elif tok.kind == "keyword" and tok.text == "in":
                self.take()
                self.expect("op", "(", "'(' and a list of values after in")
                items = [self.sum()]
                while self.accept("op", ","):
                    items.append(self.sum())
                self.expect("op", ")", "',' or ')' to close the list after in")
                links.append(Node("in", (left, tuple(items)), tok.pos, "in"))
                break
            else:
                break
        if links and links[-1].op == "in" and (self.tok.kind == "op" and self.tok.text in _COMPARISONS
                                               or self.tok.kind == "keyword" and self.tok.text == "in"):
            self.error("and, or, ')' or the end of the expression after a list of values")
        if not links:
            return left
        node = links[0]
        for link in links[1:]:                  # a < b < c  ==  a < b and b < c
            node = Node("and", (node, link), link.pos)
        return node

    def sum(self) -> Node:
        node = self.product()
        while self.tok.kind == "op" and self.tok.text in "+-":
            tok = self.take()
            node = Node("arith", (node, self.product()), tok.pos, tok.text)
        return node

    def product(self) -> Node:
        node = self.unary()
        while self.tok.kind == "op" and self.tok.text in "*/":
            tok = self.take()
            node = Node("arith", (node, self.unary()), tok.pos, tok.text)
        return node

    def unary(self) -> Node:
        tok = self.tok
        if tok.kind == "op" and tok.text in "+-":
            self.take()
            operand = self.unary()
            return operand if tok.text == "+" else Node("neg", (operand,), tok.pos)
        return self.atom()

    def atom(self) -> Node:
        tok = self.tok
        if tok.kind == "number":
            self.take()
            return Node("number", (float(tok.text),), tok.pos, tok.text)
        if tok.kind == "string":
            self.take()
            return Node("string", (tok.text,), tok.pos, tok.text)
        if tok.kind == "name":
            self.take()
            if self.accept("op", "("):
                if tok.text not in FUNCTIONS:
                    _fail(self.text, tok.pos, f"unknown function {tok.text!r}", "one of: " + ", ".join(sorted(FUNCTIONS)))
                argument = self.or_expr()
                self.expect("op", ")", f"')' to close {tok.text}(")
                return Node("call", (argument,), tok.pos, tok.text)
            return Node("name", (tok.text,), tok.pos, tok.text)
        if self.accept("op", "("):
            node = self.or_expr()
            self.expect("op", ")", "')'")
            return node
        self.error("a number, a column name, a quoted value, a function such as abs( or '('")


def parse_expression(text: str) -> Node:
    """The syntax tree of a hold-out expression (InputError naming the position on a syntax error)."""
    return _Parser(text).parse()


# ---------------------------------------------------------------------------------------------
# evaluation, column-wise over the run table

def _describe(node: Node) -> str:
    if node.op == "call":
        return f"{node.text}(...)"
    if node.op in ("name", "number", "string"):
        return repr(node.text)
    return "this part"


@dataclass
class _Value:
    kind: str            # 'num', 'text', 'bool' or 'word' (a bare name that is not a column)
    data: object         # Series (one entry per run) or scalar
    node: Node


class _Evaluator:
    def __init__(self, text: str, table: pd.DataFrame):
        self.text = text
        self.table = table

    def fail(self, node: Node, message: str, expected: str | None = None):
        _fail(self.text, node.pos, message, expected)

    def available(self) -> str:
        return ", ".join(self.table.columns)

    def condition(self, node: Node) -> pd.Series:
        value = self.value(node)
        if value.kind == "bool":
            return value.data if isinstance(value.data, pd.Series) else pd.Series(bool(value.data), index=self.table.index)
        if value.kind == "word":
            self.unknown_name(node)
        self.fail(node, f"{_describe(node)} is a {'number' if value.kind == 'num' else 'text value'}, not a condition",
                  "a comparison such as U>=1.1 or test_type=pure_yaw")

    def unknown_name(self, node: Node):
        name = node.args[0]
        close = difflib.get_close_matches(name, list(self.table.columns), n=3, cutoff=0.5)
        hint = f"; did you mean {' or '.join(close)}?" if close else ""
        self.fail(node, f"unknown column {name!r}{hint}", "one of the run table's columns: " + self.available())

    def value(self, node: Node) -> _Value:
        op = node.op
        if op in ("or", "and"):
            left, right = (self.condition(a) for a in node.args)
            return _Value("bool", (left | right) if op == "or" else (left & right), node)
        if op == "not":
            return _Value("bool", ~self.condition(node.args[0]), node)
        if op == "number":
            return _Value("num", node.args[0], node)
        if op == "string":
            return _Value("text", node.args[0], node)
        if op == "name":
            name = node.args[0]
            column = name if name in self.table.columns else _ALIASES.get(name)
            if column in self.table.columns:
                series = self.table[column]
                if pd.api.types.is_bool_dtype(series):
                    return _Value("bool", series.astype(bool), node)
                if pd.api.types.is_numeric_dtype(series):
                    return _Value("num", series.astype(float), node)
                return _Value("text", series, node)
            return _Value("word", name, node)
        if op == "neg":
            return _Value("num", -self.number(node.args[0]), node)
        if op == "arith":
            left, right = (self.number(a) for a in node.args)
            with np.errstate(divide="ignore", invalid="ignore"):
                out = {"+": lambda: left + right, "-": lambda: left - right,
                       "*": lambda: left * right, "/": lambda: left / right}[node.text]()
            return _Value("num", out, node)
        if op == "call":
            return _Value("num", FUNCTIONS[node.text](self.number(node.args[0])), node)
        if op == "cmp":
            return _Value("bool", self.compare(node), node)
        if op == "in":
            return _Value("bool", self.member(node), node)
        raise AssertionError(op)  # pragma: no cover - the parser makes no other node

    def number(self, node: Node):
        value = self.value(node)
        if value.kind == "num":
            return value.data
        if value.kind == "word":
            self.unknown_name(node)
        self.fail(node, f"{_describe(node)} is {'text' if value.kind == 'text' else 'a condition'}, not a number",
                  "a numeric column (U, beta_deg, ...) or a number")

    def compare(self, node: Node) -> pd.Series:
        left, right = (self.value(a) for a in node.args)
        if left.kind == "text" or right.kind == "text":
            # the column side is the text Series; the other is a word, quoted text, number or column
            left_is_column = left.kind == "text" and (isinstance(left.data, pd.Series) or right.kind != "text")
            text_side, other = (left, right) if left_is_column else (right, left)
            if node.text not in ("==", "!="):
                self.fail(node, f"{text_side.node.text!r} holds text: it can only be compared with = or !=",
                          "= or != with a text column, < <= > >= with numbers")
            if other.kind == "text" and isinstance(other.data, pd.Series):
                equal = text_side.data.astype(str) == other.data.astype(str)
            else:
                equal = self.text_equal(text_side, [other])
            return equal if node.text == "==" else ~equal
        ops = {"==": np.equal, "!=": np.not_equal, "<": np.less, "<=": np.less_equal, ">": np.greater, ">=": np.greater_equal}
        a, b = self.number(node.args[0]), self.number(node.args[1])
        with np.errstate(invalid="ignore"):
            out = ops[node.text](a, b)
        if not isinstance(out, pd.Series):
            out = pd.Series(bool(out), index=self.table.index)
        if node.text == "!=":
            # NaN != x is true in IEEE terms; a missing descriptor satisfies no comparison
            missing = pd.Series(False, index=self.table.index)
            for side in (a, b):
                if isinstance(side, pd.Series):
                    missing |= side.isna()
            out = out & ~missing
        return out.astype(bool)

    def member(self, node: Node) -> pd.Series:
        subject, items = node.args
        value = self.value(subject)
        if value.kind == "text":
            result = self.text_equal(value, [self.value(item) for item in items])
        else:
            data = self.number(subject)
            numbers = [self.number(item) for item in items]
            if not isinstance(data, pd.Series):
                data = pd.Series(data, index=self.table.index, dtype=float)
            result = data.isin([float(x) for x in numbers if np.ndim(x) == 0])
            for x in numbers:
                if np.ndim(x) != 0:
                    result |= data == x
        if node.text == "not in":
            result = ~result & ~(value.data.isna() if isinstance(value.data, pd.Series) else False)
        return result.astype(bool)

    def text_equal(self, column: _Value, others: list) -> pd.Series:
        """Entries of a text column equal to any of ``others`` (words, quoted text or numbers written
        as typed: run 007 is '007').  A value the column never holds is an error: a typo would
        otherwise hold out nothing, or everything with !=."""
        series = column.data if isinstance(column.data, pd.Series) else pd.Series(column.data, index=self.table.index)
        present = set(series.dropna().astype(str))
        wanted = []
        for other in others:
            if other.kind == "bool" or (other.kind == "num" and other.node.op != "number"):
                self.fail(other.node, f"{column.node.text!r} holds text; compare it with a value such as "
                          f"{sorted(present)[0] if present else 'NAME'}", "a name, a quoted value or a list of them")
            literal = other.node.text if other.node.op == "number" else str(other.data)
            if literal not in present:
                shown = sorted(present)
                listing = ", ".join(shown[:12]) + (", ..." if len(shown) > 12 else "")
                close = difflib.get_close_matches(literal, shown, n=3, cutoff=0.6)
                hint = f"; did you mean {' or '.join(close)}?" if close else ""
                name = _ALIASES.get(column.node.text, column.node.text)
                self.fail(other.node, f"no run has {name} = {literal!r}{hint}", f"one of: {listing}")
            wanted.append(literal)
        return series.astype(str).isin(wanted) & series.notna()


def run_descriptors(campaign) -> pd.DataFrame:
    """The table an expression is evaluated on: the run table with ``run`` as a column, and the run's
    mean propeller rate ``n`` (1/s) when the samples carry it and the run table does not."""
    table = campaign.runs.copy()
    table.insert(0, "run", [str(r) for r in table.index])
    if "n" not in table.columns and "n" in campaign.samples.columns:
        table["n"] = campaign.samples.groupby("run", sort=False)["n"].mean().reindex(table.index)
    return table


def select_runs(text: str, table: pd.DataFrame, tree: Node | None = None) -> pd.Series:
    """Boolean Series (index = run ids) of the runs the expression ``text`` selects in ``table``."""
    tree = parse_expression(text) if tree is None else tree
    return _Evaluator(text, table).condition(tree).reindex(table.index, fill_value=False).astype(bool)


@dataclass(frozen=True)
class Holdout:
    """Runs to hold out, selected by an expression over the run table (see the module docstring).

    ``Holdout("test_type", ("pure_yaw",))`` and ``Holdout("runs", ("R010", "R011"))`` (the old form)
    still work; ``Holdout.parse("abs(beta_deg) >= 20")`` is the general one.
    """

    kind: str
    values: tuple = ()
    tree: Node | None = field(default=None, compare=False, repr=False)

    @classmethod
    def parse(cls, text: str) -> "Holdout":
        text = str(text).strip()
        return cls("expression", (text,), parse_expression(text))

    @property
    def text(self) -> str:
        if self.kind == "expression":
            return self.values[0]
        return f"{self.kind}={','.join(self.values)}"

    def mask(self, campaign) -> pd.Series:
        """Boolean Series over ``campaign.runs.index``: True for the held-out runs."""
        tree = self.tree if self.tree is not None else parse_expression(self.text)
        return select_runs(self.text, run_descriptors(campaign), tree)

    def runs_of(self, campaign) -> list:
        """Held-out run ids in campaign order; InputError when the selection holds out no run or every run."""
        mask = self.mask(campaign)
        held = [r for r, m in zip(campaign.runs.index, mask.to_numpy()) if m]
        if not held:
            raise InputError(f"hold-out {self.text!r} selects no run of the campaign ({len(mask)} runs)",
                             column=OPTION, expected="a condition that some runs meet")
        if len(held) == len(mask):
            raise InputError(f"hold-out {self.text!r} takes all {len(held)} runs: nothing is left to fit",
                             column=OPTION, expected="a condition that leaves runs to fit")
        return held

    def __str__(self):
        return self.text


def parse_holdout(text: str) -> Holdout:
    """A :class:`Holdout` from the text of ``--holdout`` (syntax checked now, names when evaluated)."""
    return Holdout.parse(text)
