"""Pantograph and catenary parameters (Table 1 of the paper), SI units."""

from __future__ import annotations

import dataclasses
from dataclasses import InitVar, dataclass, field
from typing import Any

from . import _core
from ._spec import ParamsSpec
from .errors import InputError, warn_implausible


class _DefaultSpeed(float):
    """The default of `speed`, told apart by identity from a speed the caller gives (even an
    equal 100.0), so that `speed` and `speed_kmh` given together are refused."""


#: The default train speed [m/s] (360 km/h).
_DEFAULT_SPEED = _DefaultSpeed(100.0)


def _paper_deltas() -> tuple[float, ...]:
    return (1.0,) * 8


@dataclass(frozen=True)
class PantographParams:
    """Two-mass pantograph on a catenary with periodic stiffness and damping, eqs. (1)-(4).

    Defaults are Table 1 of the paper with Section 4's uncertainty values.

    Attributes:
        m1: head mass [kg].
        b1: head suspension damping [N s/m].
        k1: head suspension stiffness [N/m].
        m2: frame mass [kg].
        b2: frame-to-vehicle damping [N s/m].
        kc0: mean catenary stiffness [N/m].
        kc1: amplitude of the catenary stiffness variation over a span [N/m].
        bc0: mean catenary damping [N s/m].
        bc1: amplitude of the catenary damping variation over a span [N s/m].
        deltas: delta_1..delta_8 of Delta A1 (row of x1'') and Delta A2 (row of x2''),
            [1/s for delta_1,2,5,6; 1/s^2 for delta_3,4,7,8].
        speed: train speed v [m/s] (100 m/s = 360 km/h).
        speed_kmh: the train speed in km/h instead (constructor only; sets `speed`); read it
            back as the property ``speed_kmh``.
        span_length: span length L [m]; the paper gives none, 65 m is a usual span.
        nominal: if True the plant drops Delta A1(t) and Delta A2 (constant catenary kc0, bc0,
            no deltas): the nominal plant (4) the LMI is designed on.
    """

    m1: float = 12.0
    b1: float = 70.0
    k1: float = 4740.0
    m2: float = 13.0
    b2: float = 70.0
    kc0: float = 7000.0
    kc1: float = 7000.0
    bc0: float = 240.0
    bc1: float = 240.0
    deltas: tuple[float, ...] = field(default_factory=_paper_deltas)
    speed: float = _DEFAULT_SPEED
    span_length: float = 65.0
    nominal: bool = False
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
        for name in ("m1", "b1", "k1", "m2", "b2", "kc0", "kc1", "bc0", "bc1", "speed",
                     "span_length"):
            object.__setattr__(self, name, float(getattr(self, name)))
        object.__setattr__(self, "deltas", tuple(float(d) for d in self.deltas))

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
        return {
            "m1": self.m1, "b1": self.b1, "k1": self.k1, "m2": self.m2, "b2": self.b2,
            "kc0": self.kc0, "kc1": self.kc1, "bc0": self.bc0, "bc1": self.bc1,
            "deltas": self.deltas, "speed": self.speed,
            "span_length": self.span_length, "nominal": self.nominal,
        }


def _speed_kmh(self: PantographParams) -> float:
    """Train speed [km/h]."""
    return self.speed * 3.6


# The constructor's `speed_kmh` is an InitVar; reading it back goes through this property.
setattr(PantographParams, "speed_kmh", property(_speed_kmh))  # noqa: B010
