"""JSON-ready values: the one place where results' ``to_dict()`` views are cleaned for ``json.dumps``.

NaN and infinities become None (JSON has neither), numpy scalars plain Python numbers, tuples lists;
:func:`unclean` reads such a None back as NaN.
"""

from __future__ import annotations

import math
from typing import Any

import numpy as np


def clean(value: Any) -> Any:
    """``value`` with NaN and infinities as None and numpy scalars as plain Python, recursively. [-]"""
    if isinstance(value, dict):
        return {k: clean(v) for k, v in value.items()}
    if isinstance(value, (list, tuple)):
        return [clean(v) for v in value]
    if isinstance(value, (np.floating, float)):
        return float(value) if math.isfinite(value) else None
    if isinstance(value, np.integer):
        return int(value)
    if isinstance(value, np.bool_):
        return bool(value)
    return value


def unclean(value: Any) -> float:
    """The inverse of :func:`clean` for one number: a stored or JSON None back to NaN. [-]"""
    return math.nan if value is None else float(value)


__all__ = ["clean", "unclean"]
