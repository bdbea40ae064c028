"""Results as files without pickle: the structure of a JSON-able value as JSON text, every numpy array and
every long list of one type (numbers, strings, booleans) as an array beside it.

:func:`split` / :func:`join` do the walk once; :func:`encode_result` / :func:`decode_result` put it in an
``.npz`` file, :mod:`shipid.execute.store` in HDF5.  Decoding is exact: the decoded value equals the result
(floats bit for bit, ints stay ints, ``None`` in a float list stays ``None``).  Writing arrays instead of the
JSON of long lists is about 15× faster for a capability case.
"""
from __future__ import annotations

import io
import json

import numpy as np

__all__ = ["split", "join", "encode_result", "decode_result", "ARRAY_MIN"]

ARRAY_MIN = 16      # shorter lists stay in the JSON text


def _list_kind(items: list):
    """The array kind of a list that holds one type only ("f", "fz": floats with None, "i", "b", "s"), else None."""
    kinds = {type(x) for x in items}
    if kinds == {float}:
        return "f"
    if kinds == {int}:
        return "i"
    if kinds == {bool}:
        return "b"
    if kinds == {str}:
        return "s"
    if kinds == {float, type(None)} and not any(x != x for x in items if x is not None):
        return "fz"                           # None ↔ NaN, so there must be no NaN of its own
    return None


_LIST_DTYPES = {"f": np.float64, "i": np.int64, "b": np.bool_, "s": np.str_}


def split(value) -> tuple[str, dict]:
    """(JSON text of the structure, {name: numpy array}) of a JSON-able value; numpy arrays of numbers,
    booleans or text are kept as arrays ("nd"), other arrays become lists."""
    arrays: dict = {}

    def walk(obj):
        if isinstance(obj, dict):
            return {k: walk(v) for k, v in obj.items()}
        if isinstance(obj, np.ndarray):
            if obj.dtype.kind in "fiubU":
                name = f"a{len(arrays)}"
                arrays[name] = obj
                return {"__array__": name, "kind": "nd"}
            obj = obj.tolist()
        if isinstance(obj, (list, tuple)):
            kind = _list_kind(obj) if len(obj) >= ARRAY_MIN else None
            if kind is None:
                return [walk(v) for v in obj]
            name = f"a{len(arrays)}"
            if kind == "fz":
                arrays[name] = np.array([np.nan if x is None else x for x in obj], dtype=np.float64)
            else:
                arrays[name] = np.array(obj, dtype=_LIST_DTYPES[kind])
            return {"__array__": name, "kind": kind}
        if isinstance(obj, np.generic):          # numpy scalars: their Python value
            return obj.item()
        return obj

    return json.dumps(walk(value), allow_nan=True), arrays


def join(meta: str, arrays: dict):
    """The inverse of :func:`split`."""
    def walk(obj):
        if isinstance(obj, dict):
            if set(obj) == {"__array__", "kind"} and obj["__array__"] in arrays:
                a = arrays[obj["__array__"]]
                if obj["kind"] == "nd":
                    return a
                if obj["kind"] == "fz":
                    return [None if x != x else x for x in a.tolist()]
                return a.tolist()
            return {k: walk(v) for k, v in obj.items()}
        if isinstance(obj, list):
            return [walk(v) for v in obj]
        return obj

    return walk(json.loads(meta))


def encode_result(value) -> bytes:
    """A JSON-able value (numpy arrays allowed: they come back as arrays) as the bytes of an ``.npz`` file."""
    meta, arrays = split(value)
    buf = io.BytesIO()
    np.savez(buf, __meta__=np.frombuffer(meta.encode("utf-8"), dtype=np.uint8), **arrays)
    return buf.getvalue()


def decode_result(data) -> object:
    """The inverse of :func:`encode_result` (``data``: bytes or a path); never unpickles (an object array
    raises ValueError)."""
    with np.load(io.BytesIO(data) if isinstance(data, bytes) else data, allow_pickle=False) as npz:
        meta = npz["__meta__"].tobytes().decode("utf-8")
        arrays = {k: npz[k] for k in npz.files if k != "__meta__"}
    return join(meta, arrays)
