"""Checks of the inputs that exist only in Python (LMI options, batch settings, windows).

What the Rust core runs (params, faults, noise, controllers, scenarios) is checked by the core
alone, through the binding; this module holds the few rules the core never sees, each once.
Every refusal is an ``InputError`` naming the field and the value.
"""

from __future__ import annotations

import math
from typing import Any

import numpy as np
from numpy.typing import NDArray

from .errors import InputError


def finite(field: str, value: object) -> float:
    """`value` as a finite float; bools, strings and non-numbers are refused."""
    # bool is an int subclass: True would silently become 1.0; float("1e3") would parse text.
    if isinstance(value, (bool, np.bool_, str, bytes)):
        raise InputError(field, value, f"{field} must be a real number, got {value!r}")
    try:
        v = float(value)  # type: ignore[arg-type]
    except (TypeError, ValueError, OverflowError):
        raise InputError(field, value, f"{field} must be a real number, got {value!r}") from None
    if not math.isfinite(v):
        raise InputError(field, value, f"{field} must be finite, got {value!r}")
    return v


def positive(field: str, value: object) -> float:
    """`value` as a finite float > 0."""
    v = finite(field, value)
    if v <= 0.0:
        raise InputError(field, value, f"{field} must be > 0, got {value!r}")
    return v


def non_negative(field: str, value: object) -> float:
    """`value` as a finite float >= 0."""
    v = finite(field, value)
    if v < 0.0:
        raise InputError(field, value, f"{field} must be >= 0, got {value!r}")
    return v


def optional_finite(field: str, value: object, *, positive_only: bool = False) -> float | None:
    """None, or `value` as a finite float (> 0 with `positive_only`)."""
    if value is None:
        return None
    return positive(field, value) if positive_only else finite(field, value)


def integer(field: str, value: object, minimum: int, maximum: int | None = None) -> int:
    """`value` as an int in [minimum, maximum]; floats (even 1.0) and bools are refused."""
    if isinstance(value, (bool, np.bool_)) or not isinstance(value, (int, np.integer)):
        raise InputError(field, value, f"{field} must be an integer, got {value!r}")
    v = int(value)
    if v < minimum:
        raise InputError(field, value, f"{field} must be >= {minimum}, got {value!r}")
    if maximum is not None and v > maximum:
        raise InputError(field, value, f"{field} must be <= {maximum}, got {value!r}")
    return v


def finite_array(field: str, value: object, shape: tuple[int, ...]) -> NDArray[np.float64]:
    """A new read-only float64 array of exactly `shape` with finite entries."""
    if isinstance(value, (str, bytes)):
        raise InputError(field, value,
                         f"{field} must be a numeric array of shape {shape}, got {value!r}")
    try:
        arr = np.array(value, dtype=np.float64)
    except (TypeError, ValueError, OverflowError):
        raise InputError(field, value, f"{field} must be a numeric array of shape {shape}, "
                         f"got {value!r}") from None
    if arr.shape != shape:
        raise InputError(field, value, f"{field} must have shape {shape}, got shape {arr.shape}")
    if not np.all(np.isfinite(arr)):
        raise InputError(field, value, f"{field} must be finite, got {arr.tolist()!r}")
    return read_only(arr)


def read_only(arr: NDArray[np.float64]) -> NDArray[np.float64]:
    """`arr` with its write flag cleared (arrays held by frozen dataclasses)."""
    arr.flags.writeable = False
    return arr


def spd(field: str, value: object) -> NDArray[np.float64]:
    """A finite, symmetric, positive definite 5x5 matrix, read-only, by the core's own rule
    (symmetric to 1e-9 relative, Cholesky succeeds)."""
    from . import _core

    arr = finite_array(field, value, (5, 5))
    _core.check_spd(field, arr)
    return arr


def window(t_from: object, t_to: object, *, field: str = "", t_end: float | None = None,
           run: str = "the run") -> tuple[float, float]:
    """A metrics window (t_from, t_to) [s] as two floats: finite, t_to >= t_from, and with
    `t_end` (the run's end) not past it, so a window is never labelled with times it has no
    data for. `field` prefixes the fields named (``window['after']`` gives
    ``window['after'].t_to``); `run` says whose t_end it is."""
    name_from, name_to = (f"{field}.t_from", f"{field}.t_to") if field else ("t_from", "t_to")
    a, b = finite(name_from, t_from), finite(name_to, t_to)
    if b < a:
        raise InputError(name_to, t_to, f"{name_to} must be >= {a!r} ({name_from}), got {b!r}")
    # t_end = n dt, whose last sample time may come out an ulp or so past it.
    if t_end is not None and b > t_end + 1e-9 * max(1.0, abs(t_end)):
        raise InputError(name_to, t_to, f"{name_to} = {b!r} is past the end of {run}, t_end = "
                         f"{t_end!r} s: the window {a:g}-{b:g} s would be labelled with times "
                         "that have no data; end it at t_end or simulate longer")
    return a, b


def pair(field: str, value: object, what: str) -> tuple[Any, Any]:
    """`value`, a list or tuple of two, as a tuple; anything else is refused as "`field` must
    be `what`" (``what="a (from, to) pair [m]"``)."""
    if not isinstance(value, (list, tuple)) or len(value) != 2:
        raise InputError(field, value, f"{field} must be {what}, got {value!r}")
    return value[0], value[1]


def window_pair(field: str, value: object, t_end: float | None = None) -> tuple[float, float]:
    """A window given as one value, a (t_from, t_to) pair [s], checked as ``window``."""
    t_from, t_to = pair(field, value, "(t_from, t_to) in s")
    return window(t_from, t_to, field=field, t_end=t_end)
