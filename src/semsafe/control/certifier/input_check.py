"""Checking a vector handed to the filter: n finite real numbers, or a clear error."""

from __future__ import annotations

import math

import numpy as np

from semsafe.exceptions import InvalidInputError


def checked_vector(x: object, n: int, name: str) -> np.ndarray:
    """``x`` as a float array (n,) (a copy); anything but n finite real numbers is refused with
    ``InvalidInputError``: complex, boolean, string, datetime or object values, masked arrays,
    integers beyond float, other shapes."""
    if type(x) is np.ndarray and x.dtype == np.float64 and x.shape == (n,):  # the loop's case
        values = x.tolist()
        # A finite sum has finite terms (cheaper than np.isfinite on n values); a sum that
        # overflowed or met a NaN or infinity is settled term by term.
        if not math.isfinite(sum(values)) and not all(map(math.isfinite, values)):
            raise InvalidInputError(f"{name} must be finite, got {values}")
        return x.copy()
    if isinstance(x, np.ma.MaskedArray):
        raise InvalidInputError(f"{name} must be a plain array of numbers, got a masked array")
    try:
        raw = np.asarray(x)
    except (TypeError, ValueError, OverflowError) as exc:
        raise InvalidInputError(f"{name} must be an array of numbers: {exc}") from exc
    if raw.dtype.kind not in "iuf":
        raise InvalidInputError(f"{name} must hold real numbers, got dtype {raw.dtype}")
    arr = raw.astype(float)
    if arr.shape != (n,):
        raise InvalidInputError(f"{name} must have shape ({n},), got {arr.shape}")
    if not np.all(np.isfinite(arr)):
        raise InvalidInputError(f"{name} must be finite, got {arr.tolist()}")
    return arr
