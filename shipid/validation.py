"""Typed checks of option values (pipeline TOML keys and command-line flags), shared by the pipelines.

Each check returns the normalised value or raises :class:`~shipid.errors.PipelineError` naming the key,
what was given and what would have been accepted (``file``: the pipeline file, when there is one).
"""
from __future__ import annotations

import math

from shipid.errors import PipelineError

__all__ = ["fail", "number", "numbers", "choice", "boolean", "text", "integer", "load_toml"]


def load_toml(path) -> dict:
    """A pipeline or scenario TOML file as a dict; a missing or malformed file is a PipelineError."""
    import tomllib
    from pathlib import Path

    path = Path(path)
    if not path.is_file():
        raise PipelineError("no such file", file=path, expected="a pipeline TOML file")
    try:
        return tomllib.loads(path.read_text(encoding="utf-8"))
    except (tomllib.TOMLDecodeError, UnicodeDecodeError) as exc:
        raise PipelineError(f"not valid TOML: {exc}", file=path, expected="a TOML pipeline definition") from None


def fail(key, message, expected, file=None):
    raise PipelineError(message, file=file, column=key, expected=expected)


def number(key, value, expected, low=None, low_open=False, high=None, file=None):
    if isinstance(value, str):
        try:
            value = float(value)
        except ValueError:
            fail(key, f"'{key}' must be a number, got {value!r}", expected, file)
    if isinstance(value, bool) or not isinstance(value, (int, float)) or not math.isfinite(value):
        fail(key, f"'{key}' must be a finite number, got {value!r}", expected, file)
    value = float(value)
    if low is not None and (value < low or (low_open and value == low)):
        fail(key, f"'{key}' = {value:g} is out of range", expected, file)
    if high is not None and value > high:
        fail(key, f"'{key}' = {value:g} is out of range", expected, file)
    return value


def integer(key, value, expected, low=None, high=None, file=None):
    if isinstance(value, bool) or not isinstance(value, int):
        if isinstance(value, str) and value.strip().lstrip("-").isdigit():
            value = int(value)
        else:
            fail(key, f"'{key}' must be a whole number, got {value!r}", expected, file)
    if (low is not None and value < low) or (high is not None and value > high):
        fail(key, f"'{key}' = {value} is out of range", expected, file)
    return int(value)


def numbers(key, value, expected, file=None, low=0.0):
    if isinstance(value, (int, float)) and not isinstance(value, bool):
        value = [value]                                   # a scalar: one value
    if not isinstance(value, (list, tuple)) or not value:
        fail(key, f"'{key}' must be a non-empty list of numbers, got {value!r}", expected, file)
    return tuple(number(key, v, expected, low=low, file=file) for v in value)


def choice(key, value, allowed, file=None):
    if not isinstance(value, str) or value not in allowed:
        fail(key, f"unknown {key} {value!r}", " | ".join(allowed), file)
    return value


def boolean(key, value, file=None):
    if not isinstance(value, bool):
        fail(key, f"'{key}' must be true or false, got {value!r}", "true | false", file)
    return value


def text(key, value, file=None, required=False):
    if value is None or (value == "" and not required):
        return None
    if not isinstance(value, str) or not value:
        fail(key, f"'{key}' must be a text, got {value!r}", "a string", file)
    return value
