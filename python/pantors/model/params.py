"""Pantograph and catenary parameters (Table 1 of the paper), SI units."""

from __future__ import annotations

import dataclasses
from dataclasses import InitVar, dataclass
from typing import Any

from .. import _core
from .._schema import PantographParamsFields
from .._spec import ParamsSpec
from ..errors import InputError, warn_implausible


class _DefaultSpeed(float):
    """The default of `speed`, told apart by identity from a speed the caller gives (even an
    equal 100.0), so that `speed` and `speed_kmh` given together are refused."""


#: The default train speed [m/s] (360 km/h).
_DEFAULT_SPEED = _DefaultSpeed(100.0)


@dataclass(frozen=True)
class PantographParams(PantographParamsFields):
    """Two-mass pantograph on a catenary with periodic stiffness and damping, eqs. (1)-(4).

    Defaults are Table 1 of the paper with Section 4's uncertainty values. The fields, their
    units and defaults are the core's (``panto_core::params``).

    Attributes:
        speed_kmh: the train speed in km/h instead (constructor only; sets `speed`); read it
            back as the property ``speed_kmh``.
    """

    speed: float = _DEFAULT_SPEED
    speed_kmh: InitVar[float | None] = None

    def __post_init__(self, speed_kmh: float | None) -> None:
        if speed_kmh is not None:
            if self.speed is not _DEFAULT_SPEED:
                raise InputError("speed_kmh", speed_kmh, "give speed [m/s] or speed_kmh, not "
                                 f"both (speed={self.speed!r}, speed_kmh={speed_kmh!r})")
            if isinstance(speed_kmh, bool) or not isinstance(speed_kmh, (int, float)):
                raise InputError("speed_kmh", speed_kmh,
                                 f"speed_kmh must be a number, got {speed_kmh!r}")
            object.__setattr__(self, "speed", speed_kmh / 3.6)
        # The core checks (types and values); then the fields are stored as the core read them.
        # What is possible but implausible (a slip of unit) is warned about.
        warn_implausible(_core.check_params(self.to_core()))
        self._store_as_read()

    @classmethod
    def paper(cls) -> PantographParams:
        """Table 1 with Section 4's values (kc1 = kc0, bc1 = bc0, all deltas 1, 360 km/h)."""
        return cls()

    def replace(self, **changes: Any) -> PantographParams:
        """A copy with some fields changed (validated again); `speed_kmh` may be one of them."""
        if changes.get("speed_kmh") is not None:
            changes.setdefault("speed", _DEFAULT_SPEED)  # the new km/h sets the speed
        # dataclasses.replace would read the InitVar back through the property, as if given.
        changes.setdefault("speed_kmh", None)
        return dataclasses.replace(self, **changes)

    def to_core(self) -> ParamsSpec:
        """The spec handed to the Rust core (``_core.pyi``: ParamsSpec)."""
        return self._core_fields()  # type: ignore[return-value]


def _speed_kmh(self: PantographParams) -> float:
    """Train speed [km/h]."""
    return self.speed * 3.6


# The constructor's `speed_kmh` is an InitVar; reading it back goes through this property.
setattr(PantographParams, "speed_kmh", property(_speed_kmh))  # noqa: B010
