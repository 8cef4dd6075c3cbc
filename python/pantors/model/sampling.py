"""The controller as sampled firmware: its period, delay, precision and sensors
(``Scenario(sampling=Sampling(...))``), run in the core (crates/panto_core/src/sampled.rs)
with the firmware step that ships (crates/panto_core/src/control/firmware.rs).

Without ``sampling`` the controller runs continuously inside the plant's RK4 step, as the
paper's Simulink model does. With it, the plant still integrates at ``dt``, and once per
``period`` the firmware reads its sensors, computes its command and advances its own state
(chi as the rectangle sum of the sampled error, the adaptive estimates by one RK4 step with
the readings held); the command is held (zero-order hold) and reaches the actuator ``delay``
seconds later. The drive holds 0 N until the first command arrives.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Any, Literal

import numpy as np

from .. import _core
from .._schema import SensorFields
from .._spec import SamplingSpec, SensorSpec, SensorsSpec
from ..errors import InputError

#: The measured signals, in the order the firmware reads them (the core's names): head
#: position [m], head velocity [m/s], frame position [m], frame velocity [m/s], and the
#: head-suspension force C x a load cell reads as the contact force [N].
MEASURED_SIGNALS: tuple[str, ...] = tuple(_core.MEASURED_SIGNALS)

#: Bytes one firmware sample takes in a sampled run's recording. The core's constant.
FIRMWARE_BYTES_PER_SAMPLE: int = _core.FIRMWARE_BYTES_PER_SAMPLE

#: The span each signal's ADC covers in ``Sensors.adc`` [m, m/s, m, m/s, N]. Chosen: positions
#: +/-0.2 m and speeds +/-2 m/s hold the paper run's excursions after its first 0.1 s
#: (docs/paper.md); the force 0-500 N holds five times the 100 N reference.
ADC_SPANS: dict[str, float] = {
    "head_position": 0.4, "head_velocity": 4.0, "frame_position": 0.4,
    "frame_velocity": 4.0, "contact_force": 500.0,
}


@dataclass(frozen=True)
class Sensor(SensorFields):
    """One measured signal's sensor (the core's ``panto_core::sampled::Sensor``)."""

    def __post_init__(self) -> None:
        self._store_as_read()

    def to_core(self) -> SensorSpec:
        """The spec handed to the Rust core."""
        return self._core_fields()  # type: ignore[return-value]


def _sensor() -> Sensor:
    return Sensor()


@dataclass(frozen=True)
class Sensors:
    """The firmware's sensors, one per measured signal (perfect by default).

    Attributes:
        head_position: head position x1 [m].
        head_velocity: head velocity x1' [m/s].
        frame_position: frame position x2 [m].
        frame_velocity: frame velocity x2' [m/s].
        contact_force: the head-suspension force C x a load cell reads as the contact force [N].
    """

    head_position: Sensor = field(default_factory=_sensor)
    head_velocity: Sensor = field(default_factory=_sensor)
    frame_position: Sensor = field(default_factory=_sensor)
    frame_velocity: Sensor = field(default_factory=_sensor)
    contact_force: Sensor = field(default_factory=_sensor)

    def __post_init__(self) -> None:
        for name in MEASURED_SIGNALS:
            value = getattr(self, name)
            if not isinstance(value, Sensor):
                raise InputError(f"sensors.{name}", value, f"sensors.{name} must be a Sensor, "
                                 f"got {type(value).__name__}")

    @classmethod
    def adc(cls, bits: int = 12, **changes: Any) -> Sensors:
        """Every signal through an ADC of ``bits`` bits over its span in ``ADC_SPANS``
        (quantisation step span / 2**bits); ``changes`` replace whole sensors by name."""
        if not (isinstance(bits, int) and 1 <= bits <= 32):
            raise InputError("bits", bits, f"bits must be an int in 1..32, got {bits!r}")
        steps = {name: Sensor(quantisation=span / 2**bits) for name, span in ADC_SPANS.items()}
        return cls(**{**steps, **changes})

    def replace(self, **changes: Any) -> Sensors:
        """A copy with some sensors changed."""
        import dataclasses

        return dataclasses.replace(self, **changes)

    def to_core(self) -> SensorsSpec:
        """The specs handed to the Rust core, by signal."""
        return {name: getattr(self, name).to_core()  # type: ignore[return-value]
                for name in MEASURED_SIGNALS}


def _sensors() -> Sensors:
    return Sensors()


@dataclass(frozen=True)
class Sampling:
    """A sampled controller.

    Attributes:
        period: control period [s], a whole number of the scenario's steps dt.
        delay: computation and transport delay from a sample to its command acting [s], a
            whole number of steps (>= 0).
        precision: what the firmware computes in, ``"f64"`` or ``"f32"``.
        sensors: what the firmware reads (``Sensors``).
        seed: seed of the sensors' noise streams (one per signal, apart from the aerodynamic
            noise's).
    """

    period: float
    delay: float = field(default=0.0, kw_only=True)
    precision: Literal["f64", "f32"] = field(default="f64", kw_only=True)
    sensors: Sensors = field(default_factory=_sensors, kw_only=True)
    seed: int = field(default=0, kw_only=True)

    def __post_init__(self) -> None:
        if not isinstance(self.sensors, Sensors):
            raise InputError("sampling.sensors", self.sensors, "sampling.sensors must be a "
                             f"Sensors, got {type(self.sensors).__name__}")
        _core.check_sampling(self.to_core())
        object.__setattr__(self, "period", float(self.period))
        object.__setattr__(self, "delay", float(self.delay))

    @property
    def rate_hz(self) -> float:
        """The sample rate 1 / period [Hz]."""
        return 1.0 / self.period

    def replace(self, **changes: Any) -> Sampling:
        """A copy with some fields changed (validated again)."""
        import dataclasses

        return dataclasses.replace(self, **changes)

    def to_core(self) -> SamplingSpec:
        """The spec handed to the Rust core."""
        return {"period": self.period, "delay": self.delay, "precision": self.precision,
                "seed": self.seed, "sensors": self.sensors.to_core()}


@dataclass(frozen=True, eq=False)
class FirmwareRecord:
    """Every sample a sampled controller took in a run.

    Attributes:
        time: sample times [s], shape (m,).
        readings: what it read, shape (m, 5), columns in ``MEASURED_SIGNALS``' order [SI],
            exact in its precision.
        hold: whether it held chi and its state at the sample (a limit bound, anti-windup on).
        chi: its chi when it read the sample, the sum of the sampled error [N s].
        command: the command it computed [N] (it acts ``delay`` later).
    """

    time: np.ndarray
    readings: np.ndarray
    hold: np.ndarray
    chi: np.ndarray
    command: np.ndarray

    def __len__(self) -> int:
        return len(self.time)


def firmware_stepper(scenario: Any) -> _core.FirmwareStepper:
    """A fresh firmware step of a sampled scenario's controller (``_core.FirmwareStepper``):
    the code the sampled run calls. Feeding it ``SimResult.firmware.readings`` (and ``hold``)
    row by row gives ``SimResult.firmware.command`` bit for bit."""
    s = scenario.sampling
    if s is None:
        raise InputError("sampling", None, "the scenario has no sampled controller "
                         "(sampling=None)")
    return _core.FirmwareStepper(scenario.controller.to_core(), scenario.params.to_core(),
                                 scenario.reference, s.period, s.precision)

