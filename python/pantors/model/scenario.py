"""A scenario: plant, faults, noise, controller and the run settings, as plain data."""

from __future__ import annotations

import dataclasses
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np

from .. import _core
from .._spec import ScenarioSpec
from ..errors import InputError, warn_implausible
from .actuator import Actuator
from .controllers import PI, AdaptiveFtc, Controller, FixedGain, Passive
from .faults import FaultProfile
from .noise import Noise
from .params import PantographParams
from .sampling import FIRMWARE_BYTES_PER_SAMPLE, Sampling

#: Recorded float64 values per sample: time, xbar (5), F_c, C x, u, the delivered force, rho, f,
#: omega (2), controller states (7). The core's constant.
VALUES_PER_SAMPLE: int = _core.RECORDED_VALUES_PER_SAMPLE
#: Bytes per recorded sample: those values and the actuator-limited flag. The core's constant.
BYTES_PER_SAMPLE: int = _core.RECORDED_BYTES_PER_SAMPLE
#: Most RK4 steps one run may take (a day of simulated time at 1 us). The core's constant.
MAX_STEPS: float = _core.MAX_STEPS
#: Default budget for one run's recording [bytes]. The core's constant.
DEFAULT_MAX_OUTPUT_BYTES: int = _core.DEFAULT_MAX_OUTPUT_BYTES


def _paper_x0() -> tuple[float, ...]:
    return (0.0, 0.0, 0.0, 0.0, 1.0)


@dataclass(frozen=True, eq=False)
class Scenario:
    """Everything one simulation needs.

    Attributes:
        params: plant parameters.
        fault: actuator faults rho(t), f(t).
        noise: aerodynamic noise.
        controller: Passive, FixedGain, PI or AdaptiveFtc.
        actuator: the actuator's limits on the delivered force (``Actuator``), or None for the
            paper's ideal actuator.
        reference: reference contact force y_r [N].
        x0: initial augmented state [chi (N s), x1' (m/s), x2' (m/s), x1 (m), x2 (m)]; the paper's
            x(0) = [0, 0, 0, 0, 1].
        t_end: end time [s], a whole number of steps.
        dt: fixed RK4 step [s].
        record_every: record every this many steps (10 at dt = 1e-4 s records at 1 kHz).
        divergence_bound: the run stops as diverged when |x1| or |x2| exceeds this [m] or any
            state is not finite.
        max_output_bytes: refuse runs whose recording would exceed this [bytes].
        sampling: the controller as sampled firmware (``Sampling``: period, delay, precision,
            sensors), or None to run it continuously inside the plant's RK4 step, as the paper
            does.
    """

    params: PantographParams = field(default_factory=PantographParams)
    fault: FaultProfile = field(default_factory=FaultProfile.none)
    noise: Noise = field(default_factory=Noise.off)
    controller: Controller = field(default_factory=Passive)
    actuator: Actuator | None = None
    reference: float = 100.0
    x0: tuple[float, ...] = field(default_factory=_paper_x0)
    t_end: float = 20.0
    dt: float = 1e-4
    record_every: int = 10
    divergence_bound: float = 10.0
    max_output_bytes: int = DEFAULT_MAX_OUTPUT_BYTES
    sampling: Sampling | None = None

    def __post_init__(self) -> None:
        for name, kind in (("params", PantographParams), ("fault", FaultProfile),
                           ("noise", Noise)):
            value = getattr(self, name)
            if not isinstance(value, kind):
                raise InputError(name, value, f"{name} must be a {kind.__name__}, got "
                                 f"{type(value).__name__}")
        if self.actuator is not None and not isinstance(self.actuator, Actuator):
            raise InputError("actuator", self.actuator, "actuator must be an Actuator or None, "
                             f"got {type(self.actuator).__name__}")
        if self.sampling is not None and not isinstance(self.sampling, Sampling):
            raise InputError("sampling", self.sampling, "sampling must be a Sampling or None, "
                             f"got {type(self.sampling).__name__}")
        if not isinstance(self.controller, (Passive, FixedGain, PI, AdaptiveFtc)):
            raise InputError("controller", self.controller, "controller must be Passive, "
                             f"FixedGain, PI or AdaptiveFtc, got {type(self.controller).__name__}")
        # The core checks every field and their relations (steps, noise hold, recording budget).
        warn_implausible(_core.check_scenario(self.to_core()))
        object.__setattr__(self, "reference", float(self.reference))
        object.__setattr__(self, "x0", tuple(float(v) for v in self.x0))
        object.__setattr__(self, "t_end", float(self.t_end))
        object.__setattr__(self, "dt", float(self.dt))

    @classmethod
    def paper(cls, controller: Controller | None = None, **changes: Any) -> Scenario:
        """Section 4: 360 km/h, noise power 100 (Ts = 0.01 s, seed 0), the paper's rho(t) and
        f(t) = 20 sin(3 t), y_r = 100 N, x0 = [0, 0, 0, 0, 1], 20 s, and the adaptive controller
        with Section 4's gains and P from the cached default LMI design of the paper plant
        (``pantors.model.paper.paper_design``: uncertainty scale 0.3, Q = I, R = 1e-4, chosen by
        ``pantors study faults``; the paper gives no weights and its full uncertainty is
        infeasible).
        dt = 5e-5 s, recorded every 20 steps (1 kHz): the paper's x0 makes the adaptive laws
        too stiff for RK4 from 8.3e-5 s on in the first milliseconds. Any field can be
        overridden through ``changes``."""
        from .paper import PAPER_DT, PAPER_RECORD_EVERY, paper_design

        if controller is None:
            controller = AdaptiveFtc(paper_design())
        sc = cls(params=PantographParams.paper(), fault=FaultProfile.paper(),
                 noise=Noise(power=100.0, sample_time=0.01, seed=0), controller=controller,
                 dt=PAPER_DT, record_every=PAPER_RECORD_EVERY)
        return sc.replace(**changes) if changes else sc

    @property
    def n_steps(self) -> int:
        """Number of RK4 steps."""
        return int(round(self.t_end / self.dt))

    @property
    def n_records(self) -> int:
        """Number of recorded samples (steps 0, r, 2r, ... <= n_steps)."""
        return self.n_steps // self.record_every + 1

    @property
    def n_firmware_samples(self) -> int:
        """Number of samples a sampled controller takes (steps 0, p, 2p, ... <= n_steps);
        0 without sampling."""
        if self.sampling is None:
            return 0
        return self.n_steps // int(round(self.sampling.period / self.dt)) + 1

    @property
    def output_bytes(self) -> int:
        """Size of the recording [bytes]: the plant's samples and the firmware's."""
        return (self.n_records * BYTES_PER_SAMPLE
                + self.n_firmware_samples * FIRMWARE_BYTES_PER_SAMPLE)

    def replace(self, **changes: Any) -> Scenario:
        """A copy with some fields changed (validated again)."""
        return dataclasses.replace(self, **changes)

    def to_core(self) -> ScenarioSpec:
        """The spec handed to the Rust core (``_core.pyi``: ScenarioSpec)."""
        return {
            "params": self.params.to_core(), "fault": self.fault.to_core(),
            "noise": self.noise.to_core(), "controller": self.controller.to_core(),
            "actuator": None if self.actuator is None else self.actuator.to_core(),
            "reference": self.reference, "x0": self.x0, "t_end": self.t_end,
            "dt": self.dt, "record_every": self.record_every,
            "divergence_bound": self.divergence_bound,
            "max_output_bytes": self.max_output_bytes,
            "sampling": None if self.sampling is None else self.sampling.to_core(),
        }

    def to_toml(self) -> str:
        """The scenario as TOML text (``pantors.model.files``); ``Scenario.from_toml`` reads it back
        to an equal scenario."""
        from .files import scenario_to_toml

        return scenario_to_toml(self)

    @classmethod
    def from_toml(cls, text_or_path: str | Path) -> Scenario:
        """A scenario from TOML text or a .toml file; unknown keys are refused, naming the
        key, and values are checked as for the constructors."""
        from .files import scenario_from_toml

        return scenario_from_toml(text_or_path)

    def time_grid(self) -> np.ndarray:
        """The recorded sample times [s]."""
        return np.arange(self.n_records) * self.record_every * self.dt
