"""Argument validation shared by the public analytical API: one rule and one message format.

A number is an int or a float (NumPy's included) and nothing else: bools, strings, complex numbers
and objects are rejected as NumPy-style APIs reject them, rather than converted, so that a
``"3.0"`` or a ``True`` never silently becomes a load. Every error is a ValueError that names the
parameter and states its valid range.
"""

from __future__ import annotations

import math

import numpy as np

_REAL_KINDS = "iuf"  # signed and unsigned integers, floating point (bool is kind "b")


def _interval(low, high, low_open, high_open) -> str:
    lo = "(-inf" if low == -math.inf else f"{'(' if low_open else '['}{float(low)!r}"
    hi = "inf)" if high == math.inf else f"{float(high)!r}{')' if high_open else ']'}"
    return f"{lo}, {hi}"


def _in_interval(v, low, high, low_open, high_open):
    """Elementwise, False for NaN and +-inf (a finite range is all this package accepts)."""
    above = v > low if low_open else v >= low
    below = v < high if high_open else v <= high
    return np.isfinite(v) & above & below


def real(name, value, low=-math.inf, high=math.inf, *, low_open=False, high_open=False) -> float:
    """``value`` as a float, if it is a finite real scalar in the interval; else ValueError naming ``name``."""
    if type(value) is float:  # the common case, without the cost of an array
        v = value
    else:
        a = np.asarray(value) if not isinstance(value, (str, bytes)) else None
        if a is None or a.dtype.kind not in _REAL_KINDS or a.ndim != 0:
            raise ValueError(f"{name} must be a real number (int or float), got {value!r}")
        v = float(a)
    if not _in_interval(v, low, high, low_open, high_open):
        raise ValueError(f"{name} must be finite and in {_interval(low, high, low_open, high_open)}, got {value!r}")
    return v


def reals(name, value, low=-math.inf, high=math.inf, *, low_open=False, high_open=False) -> np.ndarray:
    """``value`` as a float array (any shape), if every entry is a finite real in the interval."""
    try:
        a = np.asarray(value) if not isinstance(value, (str, bytes)) else None
    except (TypeError, ValueError):  # ragged nesting
        a = None
    if a is None or a.dtype.kind not in _REAL_KINDS:
        raise ValueError(f"{name} must be real numbers (int or float), got {value!r}")
    a = a.astype(float, copy=False)
    bad = ~_in_interval(a, low, high, low_open, high_open)
    if bad.any():
        first = a.ravel()[np.flatnonzero(bad.ravel())[0]]
        raise ValueError(
            f"{name} must be finite and in {_interval(low, high, low_open, high_open)}, got {first!r} in it"
        )
    return a


def integer(name, value, low, high=None) -> int:
    """``value`` as an int, if it is an integer (Python's or NumPy's, not a bool) in [low, high]."""
    if isinstance(value, (bool, np.bool_)) or not isinstance(value, (int, np.integer)):
        raise ValueError(f"{name} must be an integer, got {value!r}")
    n = int(value)
    if n < low or (high is not None and n > high):
        raise ValueError(f"{name} must be an integer in [{low}, {'inf' if high is None else high}], got {n}")
    return n


def flag(name, value) -> bool:
    """``value`` if it is a bool (Python's or NumPy's); 0, 1 and strings are not."""
    if not isinstance(value, (bool, np.bool_)):
        raise ValueError(f"{name} must be True or False, got {value!r}")
    return bool(value)
