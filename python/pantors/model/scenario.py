"""A scenario: the model (pantograph, catenary, faults, noise, actuator, controller) and the run
settings (step, duration, recording), as plain data. The catenary is the paper's lumped one (its
stiffness in ``params``) or an FE catenary (``catenary=pantors.fe.catenary(...)``)."""

from __future__ import annotations

import dataclasses
import functools
import typing
from dataclasses import dataclass, field
from pathlib import Path
from typing import TYPE_CHECKING, Any

import numpy as np

from .. import _core
from .._schema import FeRunSpec
from .._spec import ScenarioSpec
from ..errors import InputError, warn_implausible
from .actuator import Actuator
from .controllers import AdaptiveFtc, Controller, Passive
from .faults import FaultProfile
from .noise import Noise
from .params import PantographParams
from .sampling import FIRMWARE_BYTES_PER_SAMPLE, Sampling

if TYPE_CHECKING:
    from ..fe import FeCatenary, FePantograph
    from .train import Trailing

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


@functools.cache
def _default_contact_stiffness() -> float:
    # The bundled EN 50318 run settings' penalty stiffness, where its source is stated.
    from ..fe.data import run_settings

    return float(run_settings("en50318").values["contact_stiffness"])


#: The FE run's fields (``_core.fe_simulate``'s run, the core's FeRun) and the scenario's field
#: each comes from, for errors.
_FE_RUN_FIELDS = {"run.speed": "params.speed", "run.dt": "dt", "run.distance": "t_end",
                  "run.start": "start", "run.contact_stiffness": "contact_stiffness",
                  "run.record_every": "record_every"}


@dataclass(frozen=True, eq=False)
class Scenario:
    """Everything one simulation needs.

    Attributes:
        params: plant parameters.
        fault: actuator faults rho(t), f(t).
        noise: aerodynamic noise.
        controller: Passive, FixedGain, PI, AdaptiveFtc, SpanFeedforward or ObserverFeedback.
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
        catenary: None for the paper's lumped catenary (its stiffness and speed in
            ``params``), or an FE catenary (``pantors.fe.FeCatenary``): then the pantograph runs
            at ``params.speed`` from ``start`` for ``t_end`` seconds (distance speed * t_end),
            starting at rest in the static state under its reference force (x0 and
            divergence_bound do not apply; the lumped catenary's kc0, alpha and deltas are not
            used), and the result keeps the passage's own channels (``SimResult.passage``). In a
            file: a bundled name (``catenary = "simple_55m"``), a data file, or a
            ``[catenary]`` table of ``base`` (a name or file) and the values it changes.
        pantograph: on an FE catenary, a passive pantograph of its own
            (``pantors.fe.ChainPantograph``, two or three masses, or ``MovingForce``) in place
            of the paper's pantograph of ``params`` driven by ``controller``; None: the paper's.
            A passive one takes no controller, fault, noise, actuator or sampling. In a file: as
            ``catenary`` (``pantograph = "en50318_2002"``).
        start: on an FE catenary, the pantograph's position at t = 0 [m from the first
            support]; 0 on the lumped one.
        contact_stiffness: on an FE catenary, the contact's penalty stiffness [N/m] (default:
            the bundled EN 50318 run settings', ``fe.run_settings("en50318")``, which states its
            source); unused on the lumped one, whose contact is C x.
        trailing: on an FE catenary, pantographs behind this one (``pantors.Trailing``: a
            spacing [m] and a pantograph, nearest first), each with its own contact, and an
            active one with its own controller, fault, noise and actuator; ``start`` is at
            least the largest spacing. Their records are ``SimResult.trailing``, their batch
            figures the ``trailing1.``, ``trailing2.`` ... columns. Empty: one pantograph.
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
    catenary: FeCatenary | None = None
    pantograph: FePantograph | None = None
    start: float = 0.0
    contact_stiffness: float = field(default_factory=_default_contact_stiffness)
    trailing: tuple[Trailing, ...] = ()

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
        kinds = typing.get_args(Controller)
        if not isinstance(self.controller, kinds):
            names = [k.__name__ for k in kinds]
            raise InputError("controller", self.controller, "controller must be "
                             f"{', '.join(names[:-1])} or {names[-1]}, got "
                             f"{type(self.controller).__name__}")
        # The core checks every field and their relations (steps, noise hold, recording budget).
        warn_implausible(_core.check_scenario(self.to_core()))
        object.__setattr__(self, "reference", float(self.reference))
        object.__setattr__(self, "x0", tuple(float(v) for v in self.x0))
        object.__setattr__(self, "t_end", float(self.t_end))
        object.__setattr__(self, "dt", float(self.dt))
        object.__setattr__(self, "start", float(self.start))
        object.__setattr__(self, "contact_stiffness", float(self.contact_stiffness))
        self._check_trailing()
        if self.catenary is None:
            self._check_lumped()
        else:
            self._check_fe()

    def _check_trailing(self) -> None:
        from .train import Trailing

        if isinstance(self.trailing, (str, bytes)) or not hasattr(self.trailing, "__iter__"):
            raise InputError("trailing", self.trailing, "trailing must be a sequence of "
                             f"Trailing, got {type(self.trailing).__name__}")
        object.__setattr__(self, "trailing", tuple(self.trailing))
        for i, t in enumerate(self.trailing):
            if not isinstance(t, Trailing):
                raise InputError(f"trailing[{i}]", t, f"trailing[{i}] must be a Trailing "
                                 f"(spacing, pantograph), got {type(t).__name__}")
            p = t.pantograph
            if isinstance(p, Scenario) and p.params.speed != self.params.speed:
                raise InputError(f"trailing[{i}].pantograph.params.speed", p.params.speed, (
                    f"trailing[{i}].pantograph.params.speed = {p.params.speed:g} m/s: a train "
                    f"runs at one speed, this scenario's {self.params.speed:g} m/s"))
        if self.trailing and self.catenary is None:
            raise InputError("trailing", len(self.trailing), "trailing: pantographs behind "
                             "this one run on an FE catenary only (catenary=...); the lumped "
                             "catenary has no position")

    def _check_lumped(self) -> None:
        if self.pantograph is not None:
            raise InputError("pantograph", self.pantograph, "pantograph: a passive FE "
                             "pantograph runs on an FE catenary only (catenary=...); on the "
                             "lumped catenary the pantograph is params with its controller")
        if self.start != 0.0:
            raise InputError("start", self.start, "start applies to an FE catenary only; the "
                             f"lumped catenary has no position, got {self.start!r}")

    def _check_fe(self) -> None:
        from ..fe import FeCatenary

        if not isinstance(self.catenary, FeCatenary):
            raise InputError("catenary", self.catenary, "catenary must be an FeCatenary "
                             "(pantors.fe.catenary(...)) or None for the lumped one, got "
                             f"{type(self.catenary).__name__}")
        if self.pantograph is not None:
            self._check_passive()
        try:
            _core.check_fe_passage(self.catenary.to_core(), self.fe_pantograph_spec(),
                                   self.fe_run_spec())
        except InputError as err:
            raise self._scenario_error(err) from None

    def _check_passive(self) -> None:
        from ..fe import ChainPantograph, MovingForce

        if not isinstance(self.pantograph, (ChainPantograph, MovingForce)):
            raise InputError("pantograph", self.pantograph, "pantograph must be a "
                             "ChainPantograph, a MovingForce or None (the paper's), got "
                             f"{type(self.pantograph).__name__}")
        active = {"controller": not isinstance(self.controller, Passive)
                  or self.controller != Passive(),
                  "fault": self.fault != FaultProfile.none(), "noise": self.noise.power != 0.0,
                  "actuator": self.actuator is not None, "sampling": self.sampling is not None}
        for name, given in active.items():
            if given:
                raise InputError(name, getattr(self, name), f"{name}: a passive FE pantograph "
                                 f"({self.pantograph.kind}) takes no {name}; it belongs to the "
                                 "paper's pantograph (pantograph=None)")

    def _scenario_error(self, err: InputError) -> InputError:
        """The FE run's error in the scenario's fields (run.distance -> t_end, ...)."""
        name = _FE_RUN_FIELDS.get(err.field)
        if name is None:
            return err
        if name == "t_end":
            assert self.catenary is not None
            length = self.catenary.span_length * self.catenary.n_spans
            speed = self.params.speed
            return InputError("t_end", self.t_end, (
                f"t_end: the pantograph runs speed * t_end = {speed:g} m/s * {self.t_end:g} s "
                f"= {speed * self.t_end:g} m from start = {self.start:g} m, past the "
                f"catenary's end at {length:g} m: t_end must be at most "
                f"{(length - self.start) / speed:g} s at this speed"))
        return InputError(name, err.value, str(err).replace(err.field, name))

    def fe_pantograph_spec(self) -> dict[str, Any]:
        """The pantograph an FE catenary runs (``_core.fe_simulate``'s pantograph): the passive
        one given, else the paper's pantograph of ``params`` (m1, b1, k1, m2, b2) with its
        controller, fault, noise, reference, actuator and sampling (kind "paper"); with the
        ``trailing`` pantographs' entries (spacing [m], pantograph) when there are any."""
        if self.pantograph is not None:
            out = dict(self.pantograph.to_core())
        else:
            spec = self.to_core()
            out = {"kind": "paper", **{k: spec[k] for k in (
                "params", "controller", "fault", "noise", "reference", "actuator", "sampling")}}
        if self.trailing:
            out["trailing"] = [t.to_core() for t in self.trailing]
        return out

    def fe_run_spec(self) -> FeRunSpec:
        """The FE run (``_core.fe_simulate``'s run): params.speed [m/s], dt [s],
        contact_stiffness [N/m], start [m], distance = speed * t_end [m], record_every."""
        return {"speed": self.params.speed, "dt": self.dt,
                "contact_stiffness": self.contact_stiffness, "start": self.start,
                "distance": self.params.speed * self.t_end, "record_every": self.record_every,
                "energy": False}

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
