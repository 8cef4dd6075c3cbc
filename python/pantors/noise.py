"""Aerodynamic forces as band-limited white noise (Simulink convention)."""

from __future__ import annotations

import dataclasses
from dataclasses import dataclass
from typing import Any

import numpy as np
from numpy.typing import NDArray

from . import _core
from ._spec import NoiseSpec

#: Most pairs ``Noise.samples`` returns: 2 GiB of float64 pairs (16 bytes each), the core's.
MAX_NOISE_SAMPLES: int = _core.MAX_NOISE_SAMPLES


@dataclass(frozen=True)
class Noise:
    """Two independent streams, omega_1 on the frame (beside the uplift) and omega_2 on the head.

    Each held sample ~ N(0, power / sample_time), held for sample_time, as Simulink's and
    Modelica's band-limited white noise blocks do.

    Attributes:
        power: noise power [N^2 s]; the paper's "power 100". 0 turns the noise off.
        sample_time: hold time Ts [s]; must be a whole number of integration steps.
        seed: seed of both streams (same seed, same numbers, bit for bit).
    """

    power: float = 100.0
    sample_time: float = 0.01
    seed: int = 0

    def __post_init__(self) -> None:
        _core.check_noise(self.to_core())
        object.__setattr__(self, "power", float(self.power))
        object.__setattr__(self, "sample_time", float(self.sample_time))
        object.__setattr__(self, "seed", int(self.seed))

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

    def replace(self, **changes: Any) -> Noise:
        """A copy with some fields changed (validated again)."""
        return dataclasses.replace(self, **changes)

    def to_core(self) -> NoiseSpec:
        """The spec handed to the Rust core (``_core.pyi``: NoiseSpec)."""
        return {"power": self.power, "sample_time": self.sample_time, "seed": self.seed}
