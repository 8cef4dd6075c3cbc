"""Checks of the inputs that exist only in Python (LMI options, batch settings, windows).

What the Rust core runs (params, faults, noise, controllers, scenarios) is checked by the core
alone, through the binding; this module holds the few rules the core never sees, each once.
Every refusal is an ``InputError`` naming the field and the value.
"""

from __future__ import annotations

import math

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
