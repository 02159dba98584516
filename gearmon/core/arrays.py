"""Array type aliases shared by every layer (typing only)."""

from __future__ import annotations

import numpy as np
from numpy.typing import NDArray

#: A float64 array (any shape); the unit is the one the using function's docstring names.
FloatArray = NDArray[np.float64]

__all__ = ["FloatArray"]
