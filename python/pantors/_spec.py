"""The typed boundary with the Rust core: what each ``to_core()`` hands over and what a run
hands back (``_core.pyi`` uses these). The specs of the core's flat records (params, noise,
actuator, metrics, effort) are generated from the core into ``_schema.py`` and re-exported
here. Arrays may be numpy float64 arrays or sequences of
numbers; SI units as in the dataclasses."""

from __future__ import annotations

from collections.abc import Sequence
from typing import Literal, NotRequired, Required, TypedDict

import numpy as np
from numpy.typing import NDArray

from ._schema import (
    ActuatorSpec,
    EffortSpec,
    FeResultChannels,
    FirmwareTraceChannels,
    IrregularitySpec,
    MetricsSpec,
    NoiseSpec,
    SensorSpec,
    SimResultChannels,
    SteadyArmSpec,
    Vector,
    WireSpec,
)
from ._schema import PantographParamsSpec as ParamsSpec

Matrix = NDArray[np.float64] | Sequence[Sequence[float]]


class FaultSpec(TypedDict):
    """FaultProfile."""

    rho_times: Vector
    rho_values: Vector
    rho_interp: Literal["linear", "hold"]
    bias_constant: float
    bias_sinusoids: Sequence[Vector]
    bias_times: Vector
    bias_values: Vector
    bias_interp: Literal["linear", "hold"]


class PassiveSpec(TypedDict):
    """Passive."""

    kind: Literal["passive"]
    uplift: float


class FixedGainSpec(TypedDict):
    """FixedGain."""

    kind: Literal["fixed_gain"]
    K: Vector
    u0: float


class PISpec(TypedDict):
    """PI."""

    kind: Literal["pi"]
    kp: float
    ki: float
    u0: float


class AdaptiveGainsSpec(TypedDict):
    """AdaptiveGains."""

    Gamma: Matrix
    gamma1: float
    gamma2: float
    eta: float
    rho0: float
    epsilon: float
    beta: float


class AdaptiveFtcSpec(TypedDict):
    """AdaptiveFtc."""

    kind: Literal["adaptive"]
    P: Matrix
    gains: AdaptiveGainsSpec
    k1_hat0: Vector
    k4_hat0: float
    k5_hat0: float


class SpanFeedforwardSpec(TypedDict):
    """SpanFeedforward."""

    kind: Literal["span_feedforward"]
    K: Vector
    u0: float
    omega: float
    phase: float
    harmonics: Vector
    gains: Vector
    lags: Vector
    amplitudes: Vector
    leakage: float
    head_mass: float


class ObserverFeedbackSpec(TypedDict):
    """ObserverFeedback."""

    kind: Literal["observer_feedback"]
    A: Matrix
    B: Vector
    C: Matrix
    L: Matrix
    K: Vector
    k_chi: float
    u0: float
    y0: Vector
    u_op: float
    u_min: float
    u_max: float


ControllerSpec = (PassiveSpec | FixedGainSpec | PISpec | AdaptiveFtcSpec | SpanFeedforwardSpec
                  | ObserverFeedbackSpec)


class ScenarioSpec(TypedDict):
    """Scenario."""

    params: ParamsSpec
    fault: FaultSpec
    noise: NoiseSpec
    controller: ControllerSpec
    actuator: ActuatorSpec | None
    reference: float
    x0: Vector
    t_end: float
    dt: float
    record_every: int
    divergence_bound: float
    max_output_bytes: int
    sampling: SamplingSpec | None


class SensorsSpec(TypedDict):
    """Sensors: one sensor per measured signal."""

    head_position: SensorSpec
    head_velocity: SensorSpec
    frame_position: SensorSpec
    frame_velocity: SensorSpec
    contact_force: SensorSpec


class SamplingSpec(TypedDict):
    """Sampling: the controller as sampled firmware."""

    period: float
    delay: float
    precision: Literal["f64", "f32"]
    seed: int
    sensors: SensorsSpec


class FirmwareRecordSpec(FirmwareTraceChannels):
    """A sampled controller's m samples (the channels of the core's ``FirmwareTrace``)."""


class SimResultSpec(SimResultChannels):
    """What one run hands back: N recorded samples (the channels of the core's ``SimResult``),
    the firmware's samples when the controller is sampled, and when the run diverged."""

    firmware: NotRequired[FirmwareRecordSpec]
    diverged_at: float | None


class FePassageSpec(FeResultChannels):
    """What one FE passage hands back: its (leading) pantograph's channels at N records, the
    catenary's (the uplift at each of S supports, the slack droppers, the energy and work when
    asked for), its counts, and each trailing pantograph's own channels."""

    support_x: NDArray[np.float64]
    support_uplift: NDArray[np.float64]
    slack_droppers: NDArray[np.uint32]
    energy: NDArray[np.float64]
    work: NDArray[np.float64]
    slack_changes: int
    steps: int
    diverged_at: float | None
    trailing: list[FeResultChannels]


class PaperDesignSpec(TypedDict):
    """The paper's default LMI design as the core ships it (``panto_core::paper``)."""

    P: NDArray[np.float64]
    K1: NDArray[np.float64]
    T: NDArray[np.float64]
    gamma: float
    tau: float
    uncertainty_scale: float
    Q_diag: NDArray[np.float64]
    R: float


class PaperAdaptiveLawSpec(TypedDict):
    """Section 4's adaptive law as the core ships it: its gains and initial estimates."""

    gains: AdaptiveGainsSpec
    k1_hat0: NDArray[np.float64]
    k4_hat0: float
    k5_hat0: float


class PlantMatricesSpec(TypedDict):
    """The nominal plant's and the augmented system's matrices."""

    A: NDArray[np.float64]
    B1: NDArray[np.float64]
    B2: NDArray[np.float64]
    C: NDArray[np.float64]
    Abar: NDArray[np.float64]
    Bbar1: NDArray[np.float64]
    Bbar2: NDArray[np.float64]


class WindowMetricsSpec(MetricsSpec, EffortSpec):
    """A window's contact-force metrics and control effort together."""


class _RunMetricsBase(TypedDict):
    diverged_at: float | None
    windows: list[WindowMetricsSpec | None]


class RunMetricsSpec(_RunMetricsBase, total=False):
    """One scenario's streamed metrics: per window, its metrics or None (no samples); and its
    decimated trace when one was asked for."""

    trace: SimResultSpec


class FeDropperSpec(TypedDict, total=False):
    """The droppers: a mass per length [kg/m] and exactly one of axial_stiffness (EA [N]) and
    stiffness [N/m]."""

    mass_per_length: Required[float]
    axial_stiffness: float
    stiffness: float


class FeDampingSpec(TypedDict, total=False):
    """Rayleigh damping: alpha [1/s] and beta [s], or a ratio at f_low and f_high [Hz]."""

    alpha: float
    beta: float
    ratio: float
    f_low: float
    f_high: float


class FeCatenarySpec(TypedDict):
    """The FE catenary (``panto_core::fe::CatenarySpec``); SI units."""

    span_length: float
    n_spans: int
    encumbrance: float
    presag: float
    dropper_positions: Vector
    contact_wire: WireSpec
    messenger: WireSpec
    dropper: FeDropperSpec
    clamp_mass_messenger: float
    clamp_mass_contact: float
    messenger_support_stiffness: float
    steady_arm: SteadyArmSpec
    damping: FeDampingSpec
    element_length: float
    gravity: float
    irregularity: NotRequired[IrregularitySpec]
