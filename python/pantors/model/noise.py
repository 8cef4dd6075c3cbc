"""Aerodynamic forces as band-limited white noise (Simulink convention)."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from numpy.typing import NDArray

from .. import _core
from .._schema import NoiseFields
from .._spec import NoiseSpec

#: Most pairs ``Noise.samples`` returns: 2 GiB of float64 pairs (16 bytes each), the core's.
MAX_NOISE_SAMPLES: int = _core.MAX_NOISE_SAMPLES


@dataclass(frozen=True)
class Noise(NoiseFields):
    """The aerodynamic forces as band-limited white noise; the fields, units and defaults are
    the core's (``panto_core::noise``)."""

    def __post_init__(self) -> None:
        _core.check_noise(self.to_core())
        self._store_as_read()

    @classmethod
    def off(cls) -> Noise:
        """No aerodynamic noise."""
        return cls(power=0.0)

    @property
    def sample_std(self) -> float:
        """Standard deviation of each held sample [N]."""
        return float(np.sqrt(self.power / self.sample_time))

    def samples(self, n: int) -> NDArray[np.float64]:
        """The first n held pairs (omega_1, omega_2) [N] as the simulator draws them, (n, 2)."""
        return _core.noise_samples(self.to_core(), n)

    def to_core(self) -> NoiseSpec:
        """The spec handed to the Rust core (``_core.pyi``: NoiseSpec)."""
        return self._core_fields()  # type: ignore[return-value]
