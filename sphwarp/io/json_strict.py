"""Strict JSON for result files: a result file never holds NaN or Infinity.

Non-finite floats become ``null``; NumPy scalars and arrays become plain numbers and lists. JSON written here
reads back with any JSON parser (Python's ``json`` writes NaN unless told not to, which other parsers
reject)."""

from __future__ import annotations

import json
import math
import os
from pathlib import Path
from typing import Any

import numpy as np


def to_json_value(value: Any) -> Any:
    """`value` with every non-finite float as None, NumPy scalars as Python ones, arrays and tuples as lists
    and mapping keys that JSON cannot hold as strings."""
    if isinstance(value, dict):
        return {k if isinstance(k, (str, int, float, bool)) or k is None else str(k): to_json_value(v)
                for k, v in value.items()}
    if isinstance(value, (list, tuple, np.ndarray)):
        return [to_json_value(v) for v in value]
    if isinstance(value, (float, np.floating)):
        return float(value) if math.isfinite(float(value)) else None
    if isinstance(value, np.bool_):
        return bool(value)
    if isinstance(value, np.integer):
        return int(value)
    return value


def json_default(value: Any) -> Any:
    """``json.dumps(default=...)`` for NumPy values left inside other objects."""
    if isinstance(value, np.generic):
        return value.item()
    if isinstance(value, np.ndarray):
        return value.tolist()
    raise TypeError(type(value).__name__)


def dumps(data: Any, indent: int | None = 2) -> str:
    """Strict JSON text of `data` (see the module docstring)."""
    return json.dumps(to_json_value(data), indent=indent, default=json_default, allow_nan=False)


def write_json(path: str | os.PathLike, data: Any) -> None:
    """Write `data` as strict JSON, atomically (a reader sees the old file or the new one, never half)."""
    path = Path(path)
    tmp = path.with_name(path.name + ".tmp")
    tmp.write_text(dumps(data) + "\n")
    os.replace(tmp, path)
