"""Aerodynamic forces as band-limited white noise (Simulink convention)."""

from __future__ import annotations

import dataclasses
import math
from dataclasses import dataclass
from typing import Any

import numpy as np
from numpy.typing import NDArray

from . import _validate as check

#: Most pairs ``Noise.samples`` returns: 2 GiB of float64 pairs (16 bytes each).
MAX_NOISE_SAMPLES = 2 * 2**30 // 16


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
        object.__setattr__(self, "power", check.non_negative("noise.power", self.power))
        object.__setattr__(self, "sample_time",
                           check.positive("noise.sample_time", self.sample_time))
        object.__setattr__(self, "seed", check.integer("noise.seed", self.seed, 0, 2**64 - 1))
        # power / sample_time overflows for a huge power over a tiny sample time (1e300 / 1e-10).
        if not math.isfinite(self.power / self.sample_time):
            raise ValueError(f"noise.power / noise.sample_time (the sample variance) must be "
                             f"finite, got power={self.power!r}, sample_time={self.sample_time!r}")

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
        from . import _core

        count = check.integer("n", n, 0, MAX_NOISE_SAMPLES)
        return np.asarray(_core.noise_samples(self.to_core(), count))

    def replace(self, **changes: Any) -> Noise:
        """A copy with some fields changed (validated again)."""
        return dataclasses.replace(self, **changes)

    def to_core(self) -> dict[str, Any]:
        """Plain dict handed to the Rust core."""
        return {"power": self.power, "sample_time": self.sample_time, "seed": self.seed}
