"""The physical actuator between the faulty demand rho u + f and the frame (off by default)."""

from __future__ import annotations

from dataclasses import dataclass

from .. import _core
from .._schema import ActuatorFields
from .._spec import ActuatorSpec


@dataclass(frozen=True)
class Actuator(ActuatorFields):
    """Limits on the force the actuator delivers, rho u + f, applied in the core inside the
    same RK4 step as the plant (crates/panto_core/src/actuator.rs).

    Without `rate_max` and `time_constant` the delivered force is rho u + f clamped to
    [u_min, u_max]. With either, the delivered force F is a state:
    dF/dt = clamp((clamp(rho u + f) - F) / tau, -rate_max, rate_max), with tau =
    `time_constant`, or ``RATE_TRACKING_TIME`` (1e-4 s) for a pure rate limiter.

    The fields, units and defaults are the core's (``panto_core::actuator``).
    """

    def __post_init__(self) -> None:
        # dt is not known here; the scenario checks the lag against its step again.
        _core.check_actuator(self.to_core())
        self._store_as_read()

    @classmethod
    def realistic(cls) -> Actuator:
        """+/-300 N, 2 kN/s, 10 ms lag: the limit the ``reproduce`` variant uses (README)."""
        return cls(u_min=-300.0, u_max=300.0, rate_max=2000.0, time_constant=0.01)

    @property
    def is_dynamic(self) -> bool:
        """True when the delivered force is a state (rate limit or lag)."""
        return self.rate_max is not None or self.time_constant is not None

    def to_core(self) -> ActuatorSpec:
        """The spec handed to the Rust core."""
        return self._core_fields()  # type: ignore[return-value]
