"""The physical actuator between the faulty demand rho u + f and the frame (off by default)."""

from __future__ import annotations

import dataclasses
from dataclasses import dataclass
from typing import Any

from . import _core
from ._spec import ActuatorSpec


@dataclass(frozen=True)
class Actuator:
    """Limits on the force the actuator delivers, rho u + f, applied in the core inside the
    same RK4 step as the plant (crates/panto_core/src/actuator.rs).

    Without `rate_max` and `time_constant` the delivered force is rho u + f clamped to
    [u_min, u_max]. With either, the delivered force F is a state:
    dF/dt = clamp((clamp(rho u + f) - F) / tau, -rate_max, rate_max), with tau =
    `time_constant`, or ``RATE_TRACKING_TIME`` (1e-4 s) for a pure rate limiter.

    Attributes:
        u_min: smallest force it can deliver [N].
        u_max: largest force it can deliver [N] (> u_min).
        rate_max: largest |dF/dt| [N/s], or None.
        time_constant: first-order lag [s], or None; at least the step dt.
        anti_windup: while a limit binds, hold chi and the controller's own states (the
            adaptive estimates): conditional integration. Without it the paper's laws keep
            integrating against a force the actuator cannot give.
    """

    u_min: float
    u_max: float
    rate_max: float | None = None
    time_constant: float | None = None
    anti_windup: bool = True

    def __post_init__(self) -> None:
        # dt is not known here; the scenario checks the lag against its step again.
        spec = self.to_core()
        _core.check_actuator(spec)
        for name in ("u_min", "u_max"):
            object.__setattr__(self, name, float(getattr(self, name)))
        for name in ("rate_max", "time_constant"):
            v = getattr(self, name)
            object.__setattr__(self, name, None if v is None else float(v))

    @classmethod
    def realistic(cls) -> Actuator:
        """+/-300 N, 2 kN/s, 10 ms lag: the limit the ``reproduce`` variant uses (README)."""
        return cls(u_min=-300.0, u_max=300.0, rate_max=2000.0, time_constant=0.01)

    @property
    def is_dynamic(self) -> bool:
        """True when the delivered force is a state (rate limit or lag)."""
        return self.rate_max is not None or self.time_constant is not None

    def replace(self, **changes: Any) -> Actuator:
        """A copy with some fields changed (validated again)."""
        return dataclasses.replace(self, **changes)

    def to_core(self) -> ActuatorSpec:
        """The spec handed to the Rust core."""
        return {"u_min": self.u_min, "u_max": self.u_max, "rate_max": self.rate_max,
                "time_constant": self.time_constant, "anti_windup": self.anti_windup}
