"""Turning result tables and numbers into JSON-ready Python values (one place)."""

from __future__ import annotations

import math
from typing import Any

import numpy as np
import pandas as pd


def clean(value: Any) -> Any:
    """A JSON-safe scalar: numpy numbers become Python numbers, NaN and ±inf become None.

    Dicts and lists are cleaned recursively.

    Examples
    --------
    >>> clean({"a": np.float64(1.5), "b": [float("nan"), np.int64(3)]})
    {'a': 1.5, 'b': [None, 3]}
    """
    if isinstance(value, dict):
        return {k: clean(v) for k, v in value.items()}
    if isinstance(value, (list, tuple)):
        return [clean(v) for v in value]
    if isinstance(value, (bool, np.bool_)):
        return bool(value)
    if isinstance(value, (float, np.floating)):
        return float(value) if math.isfinite(value) else None
    if isinstance(value, np.integer):
        return int(value)
    return value


def records(frame: pd.DataFrame) -> list[dict]:
    """Rows of a table as JSON-ready dicts."""
    return [clean(row) for row in frame.to_dict(orient="records")]


def jsonable_meta(meta: Any) -> Any:
    """A record's metadata as JSON values: keys as text, numpy scalars as Python numbers, any
    other object as its text.

    Examples
    --------
    >>> jsonable_meta({1: (np.int64(2), object)})
    {'1': [2, "<class 'object'>"]}
    """
    if isinstance(meta, dict):
        return {str(k): jsonable_meta(v) for k, v in meta.items()}
    if isinstance(meta, (list, tuple)):
        return [jsonable_meta(v) for v in meta]
    if isinstance(meta, (str, int, float, bool)) or meta is None:
        return meta
    if isinstance(meta, np.generic):
        return meta.item()
    return str(meta)
