"""Small input checks shared by the dataclasses: each raises ValueError naming the field and value."""

from __future__ import annotations

import math
from collections.abc import Sequence

import numpy as np


def finite(name: str, value: float) -> float:
    try:
        v = float(value)
    except (TypeError, ValueError):
        raise ValueError(f"{name} must be a real number, got {value!r}") from None
    if not math.isfinite(v):
        raise ValueError(f"{name} must be finite, got {value!r}")
    return v


def positive(name: str, value: float) -> float:
    v = finite(name, value)
    if v <= 0.0:
        raise ValueError(f"{name} must be > 0, got {value!r}")
    return v


def non_negative(name: str, value: float) -> float:
    v = finite(name, value)
    if v < 0.0:
        raise ValueError(f"{name} must be >= 0, got {value!r}")
    return v


def integer(name: str, value: object, minimum: int) -> int:
    if isinstance(value, bool) or not isinstance(value, (int, np.integer)):
        raise ValueError(f"{name} must be an integer, got {value!r}")
    v = int(value)
    if v < minimum:
        raise ValueError(f"{name} must be >= {minimum}, got {value!r}")
    return v


def finite_array(name: str, value: object, shape: tuple[int, ...]) -> np.ndarray:
    """A float64 array of exactly `shape` with finite entries."""
    try:
        arr = np.array(value, dtype=np.float64)
    except (TypeError, ValueError):
        raise ValueError(f"{name} must be a numeric array of shape {shape}, got {value!r}") from None
    if arr.shape != shape:
        raise ValueError(f"{name} must have shape {shape}, got shape {arr.shape}")
    if not np.all(np.isfinite(arr)):
        raise ValueError(f"{name} must be finite, got {arr.tolist()!r}")
    return arr


def breakpoints(name: str, times: Sequence[float], values: Sequence[float]) -> tuple[
    tuple[float, ...], tuple[float, ...]
]:
    """Strictly increasing finite times with one finite value each."""
    t = tuple(finite(f"{name}.times[{i}]", x) for i, x in enumerate(times))
    v = tuple(finite(f"{name}.values[{i}]", x) for i, x in enumerate(values))
    if len(t) == 0:
        raise ValueError(f"{name} needs at least one breakpoint, got none")
    if len(t) != len(v):
        raise ValueError(f"{name}: {len(t)} times but {len(v)} values")
    for i in range(1, len(t)):
        if not t[i] > t[i - 1]:
            raise ValueError(
                f"{name}.times must be strictly increasing (no duplicates), "
                f"got times[{i - 1}]={t[i - 1]!r} and times[{i}]={t[i]!r}"
            )
    return t, v
