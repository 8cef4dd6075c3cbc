"""Input checks shared by the dataclasses: each raises ValueError naming the field and value."""

from __future__ import annotations

import math
from collections.abc import Iterable, Sequence

import numpy as np


def finite(name: str, value: object) -> float:
    """`value` as a finite float; bools, strings and non-numbers are refused."""
    # bool is an int subclass: True would silently become 1.0; float("1e3") would parse text.
    if isinstance(value, (bool, np.bool_, str, bytes)):
        raise ValueError(f"{name} must be a real number, got {value!r}")
    try:
        v = float(value)  # type: ignore[arg-type]
    except (TypeError, ValueError, OverflowError):
        raise ValueError(f"{name} must be a real number, got {value!r}") from None
    if not math.isfinite(v):
        raise ValueError(f"{name} must be finite, got {value!r}")
    return v


def positive(name: str, value: object) -> float:
    """`value` as a finite float > 0."""
    v = finite(name, value)
    if v <= 0.0:
        raise ValueError(f"{name} must be > 0, got {value!r}")
    return v


def non_negative(name: str, value: object) -> float:
    """`value` as a finite float >= 0."""
    v = finite(name, value)
    if v < 0.0:
        raise ValueError(f"{name} must be >= 0, got {value!r}")
    return v


def integer(name: str, value: object, minimum: int, maximum: int | None = None) -> int:
    """`value` as an int in [minimum, maximum]; floats (even 1.0) and bools are refused."""
    if isinstance(value, (bool, np.bool_)) or not isinstance(value, (int, np.integer)):
        raise ValueError(f"{name} must be an integer, got {value!r}")
    v = int(value)
    if v < minimum:
        raise ValueError(f"{name} must be >= {minimum}, got {value!r}")
    if maximum is not None and v > maximum:
        raise ValueError(f"{name} must be <= {maximum}, got {value!r}")
    return v


def sequence(name: str, value: object) -> tuple[object, ...]:
    """`value` as a tuple; strings, dicts and non-iterables are refused."""
    if isinstance(value, (str, bytes, dict)):
        raise ValueError(f"{name} must be a sequence of numbers, got {value!r}")
    if not isinstance(value, Iterable):
        raise ValueError(f"{name} must be a sequence, got {value!r}")
    return tuple(value)


def finite_array(name: str, value: object, shape: tuple[int, ...]) -> np.ndarray:
    """A float64 array of exactly `shape` with finite entries."""
    if isinstance(value, (str, bytes)):
        raise ValueError(f"{name} must be a numeric array of shape {shape}, got {value!r}")
    try:
        arr = np.array(value, dtype=np.float64)
    except (TypeError, ValueError, OverflowError):
        raise ValueError(
            f"{name} must be a numeric array of shape {shape}, got {value!r}") from None
    if arr.shape != shape:
        raise ValueError(f"{name} must have shape {shape}, got shape {arr.shape}")
    if not np.all(np.isfinite(arr)):
        raise ValueError(f"{name} must be finite, got {arr.tolist()!r}")
    return arr


def breakpoints(name: str, times: Sequence[float], values: Sequence[float]) -> tuple[
    tuple[float, ...], tuple[float, ...]
]:
    """Strictly increasing finite times [s] with one finite value each."""
    t = tuple(finite(f"{name}.times[{i}]", x)
              for i, x in enumerate(sequence(f"{name}.times", times)))
    v = tuple(finite(f"{name}.values[{i}]", x)
              for i, x in enumerate(sequence(f"{name}.values", values)))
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
