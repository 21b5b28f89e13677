"""Checks of the environments' constructor arguments and reset options.

Every check raises ``ValueError`` naming the parameter and its valid range or choices, and returns
the value in the type the environment stores (float, int, tuple of floats, bool).
"""

from __future__ import annotations

import dataclasses
import math
from collections.abc import Callable

import numpy as np

from ..elastica.clamp_fast import MAX_LOAD_RATIO

__all__ = [
    "check_number",
    "check_int",
    "check_range",
    "check_choice",
    "check_bool",
    "check_load_ratio_value",
    "check_elements",
    "check_options",
    "Param",
]


def check_number(name, value, low=None, high=None, *, low_open=False, high_open=False):
    """A finite real number in the given range, as float."""
    if isinstance(value, bool) or not isinstance(value, (int, float, np.integer, np.floating)):
        raise ValueError(f"{name} must be a real number, got {value!r}")
    v = float(value)
    lo = "-inf" if low is None else repr(low)
    hi = "inf" if high is None else repr(high)
    rng = f"{'(' if low_open or low is None else '['}{lo}, {hi}{')' if high_open or high is None else ']'}"
    bad = not math.isfinite(v)
    bad |= low is not None and (v < low or (low_open and v == low))
    bad |= high is not None and (v > high or (high_open and v == high))
    if bad:
        raise ValueError(f"{name} must be a finite number in {rng}, got {value!r}")
    return v


def check_int(name, value, low=None, high=None):
    if isinstance(value, bool) or not isinstance(value, (int, np.integer)):
        raise ValueError(f"{name} must be an integer, got {value!r}")
    if (low is not None and value < low) or (high is not None and value > high):
        raise ValueError(f"{name} must be an integer in [{low}, {high if high is not None else 'inf'}], got {value!r}")
    return int(value)


def check_range(name, value, low=None, high=None, *, allow_equal=True):
    """A (lo, hi) pair of finite numbers with low <= lo <= hi <= high, as a tuple of floats."""
    try:
        lo, hi = value
    except (TypeError, ValueError):
        raise ValueError(f"{name} must be a pair (low, high), got {value!r}") from None
    lo = check_number(f"{name}[0]", lo, low, high)
    hi = check_number(f"{name}[1]", hi, low, high)
    if hi < lo or (not allow_equal and hi == lo):
        raise ValueError(f"{name} must satisfy low {'<=' if allow_equal else '<'} high, got {value!r}")
    return (lo, hi)


def check_choice(name, value, choices):
    if value not in choices:
        raise ValueError(f"{name} must be one of {tuple(choices)}, got {value!r}")
    return value


def check_bool(name, value):
    if not isinstance(value, (bool, np.bool_)):
        raise ValueError(f"{name} must be True or False, got {value!r}")
    return bool(value)


def check_load_ratio_value(name, value):
    """A load ratio P/Pcr in (0, 25], the range of the elastica tables."""
    return check_number(name, value, 0.0, MAX_LOAD_RATIO, low_open=True)


def check_elements(name, value):
    """None (the rod backend's default resolution) or an integer number of elements in [2, 400]."""
    return None if value is None else check_int(name, value, 2, 400)


def check_options(options, allowed):
    """The ``options`` dict of ``reset``: None or a dict whose keys are all in ``allowed``."""
    if options is None:
        return {}
    if not isinstance(options, dict):
        raise ValueError(f"options must be a dict or None, got {options!r}")
    unknown = sorted(set(options) - set(allowed), key=str)
    if unknown:
        raise ValueError(f"options has unknown keys {unknown}; the keys of this environment are {sorted(allowed)}")
    return options


@dataclasses.dataclass(frozen=True)
class Param:
    """One constructor argument: its documentation row and its check, from one place.

    ``kind`` picks the check: "int" and "float" (``check_int`` / ``check_number`` on [low, high],
    ``low_open`` excluding low), "bool", "choice" (one of ``choices``), or "custom" (``check``, a
    function (name, value) -> value, or no check where the value is checked against the model).
    The range of an int or float, and the choices, are appended to the documentation.
    """

    name: str
    type: str
    default: object
    unit: str
    doc: str
    kind: str = "custom"
    low: float | None = None
    high: float | None = None
    low_open: bool = False
    choices: tuple = ()
    check: Callable | None = None

    def validate(self, value):
        """The checked value (ValueError naming the argument)."""
        if self.kind == "int":
            return check_int(self.name, value, self.low, self.high)
        if self.kind == "float":
            return check_number(self.name, value, self.low, self.high, low_open=self.low_open)
        if self.kind == "bool":
            return check_bool(self.name, value)
        if self.kind == "choice":
            return check_choice(self.name, value, self.choices)
        return value if self.check is None else self.check(self.name, value)

    def row(self):
        """The Arguments-table row: | `name` | type | `default` | unit | description |."""
        doc = self.doc
        if self.kind in ("int", "float") and self.low is not None and self.high is not None:
            lo, hi = (int(self.low), int(self.high)) if self.kind == "int" else (f"{self.low:g}", f"{self.high:g}")
            doc += f", in {'(' if self.low_open else '['}{lo}, {hi}]"
        default = f'"{self.default}"' if isinstance(self.default, str) else repr(self.default)
        return f"| `{self.name}` | {self.type} | `{default}` | {self.unit} | {doc} |"
