"""Type stubs of the Rust extension module (crates/pantors_py), checked against the module by
``mypy.stubtest`` in CI. Specs are the TypedDicts of ``pantors._spec`` (what the dataclasses'
``to_core()`` return); every refusal raises ``pantors.errors.InputError`` naming the field."""

from typing import Any, final

import numpy as np
from numpy.typing import NDArray

from pantors._schema import FeRunSpec
from pantors._spec import (
    ActuatorSpec,
    AdaptiveFtcSpec,
    AdaptiveGainsSpec,
    ControllerSpec,
    EffortSpec,
    FaultSpec,
    FeCatenarySpec,
    Matrix,
    MetricsSpec,
    NoiseSpec,
    PaperDesignSpec,
    ParamsSpec,
    PlantMatricesSpec,
    RunMetricsSpec,
    SamplingSpec,
    ScenarioSpec,
    SimResultSpec,
    Vector,
)

__all__ = [
    "AdaptiveStepper", "FirmwareStepper", "check_actuator", "check_sampling", "check_params",
    "check_fault", "check_noise", "check_controller", "check_gains", "check_scenario", "check_spd",
    "fault_at", "fault_onsets", "simulate",
    "simulate_batch", "batch_metrics", "plant_matrices", "metrics", "effort", "low_pass",
    "paper_design", "schemas",
    "noise_samples", "CONTACT_FORCE_CUTOFF_HZ", "check_fe_catenary",
    "check_fe_passage", "check_fe_pantograph", "fe_static", "fe_elasticity",
    "fe_simulate",
    "fe_simulate_pack",
    "fe_pack_width",
    "fe_pack_statistics",
    "fe_groups_statistics",
    "fe_groups_simulate",
    "__version__",
    "RECORDED_VALUES_PER_SAMPLE", "RECORDED_BYTES_PER_SAMPLE", "FIRMWARE_BYTES_PER_SAMPLE",
    "MEASURED_SIGNALS", "RATE_TRACKING_TIME",
    "CONTROLLER_STATES", "HARMONIC_SLOTS", "MAX_HARMONIC", "OBSERVER_STATES",
    "OBSERVER_MEASUREMENTS", "MAX_STEPS", "DEFAULT_MAX_OUTPUT_BYTES",
    "MAX_WORKERS",
    "MAX_NOISE_SAMPLES", "PAPER_DT", "PAPER_RECORD_EVERY", "LANES",
]

__version__: str
RECORDED_VALUES_PER_SAMPLE: int
RECORDED_BYTES_PER_SAMPLE: int
FIRMWARE_BYTES_PER_SAMPLE: int
MEASURED_SIGNALS: list[str]
RATE_TRACKING_TIME: float
CONTROLLER_STATES: int
HARMONIC_SLOTS: int
MAX_HARMONIC: float
OBSERVER_STATES: int
OBSERVER_MEASUREMENTS: int
MAX_STEPS: float
DEFAULT_MAX_OUTPUT_BYTES: int
MAX_WORKERS: int
MAX_NOISE_SAMPLES: int
PAPER_DT: float
CONTACT_FORCE_CUTOFF_HZ: float
PAPER_RECORD_EVERY: int
LANES: int

def check_actuator(spec: ActuatorSpec) -> None: ...
def check_sampling(spec: SamplingSpec | None) -> None: ...
def check_params(spec: ParamsSpec) -> list[tuple[str, float, str]]: ...
def check_fault(spec: FaultSpec) -> None: ...
def check_noise(spec: NoiseSpec) -> None: ...
def check_controller(spec: ControllerSpec) -> None: ...
def check_gains(spec: AdaptiveGainsSpec) -> None: ...
def check_scenario(spec: ScenarioSpec) -> list[tuple[str, float, str]]: ...
def fault_at(
    spec: FaultSpec, t: NDArray[np.float64]
) -> tuple[NDArray[np.float64], NDArray[np.float64]]: ...
def fault_onsets(spec: FaultSpec) -> tuple[float | None, float | None, float | None]: ...
def check_spd(field: str, matrix: Matrix) -> None: ...
def simulate(spec: ScenarioSpec) -> SimResultSpec: ...
def check_fe_catenary(catenary: FeCatenarySpec) -> None: ...
def check_fe_pantograph(pantograph: dict[str, Any]) -> None: ...
def check_fe_passage(
    catenary: FeCatenarySpec, pantograph: dict[str, Any], run: FeRunSpec
) -> int: ...
def fe_static(catenary: FeCatenarySpec) -> dict[str, Any]: ...
def fe_elasticity(
    catenary: FeCatenarySpec, positions: list[float], force: float
) -> NDArray[np.float64]: ...
def fe_simulate(
    catenary: FeCatenarySpec, pantograph: dict[str, Any], run: FeRunSpec
) -> dict[str, Any]: ...
def fe_pack_width(count: int) -> int: ...
def fe_pack_statistics(
    catenary: FeCatenarySpec,
    passages: list[tuple[dict[str, Any], FeRunSpec]],
    stretches: list[list[tuple[float, float]]],
    lanes: int | None = None,
    workers: int = 0,
) -> list[dict[str, Any]]: ...
def fe_groups_statistics(
    groups: list[
        tuple[FeCatenarySpec, list[tuple[dict[str, Any], FeRunSpec]],
              list[list[tuple[float, float]]]]
    ],
    lanes: int | None = None,
    workers: int = 0,
    trace_thin: int | None = None,
) -> list[list[dict[str, Any]]]: ...
def fe_groups_simulate(
    groups: list[tuple[FeCatenarySpec, list[tuple[dict[str, Any], FeRunSpec]]]],
    lanes: int | None = None,
    workers: int = 0,
) -> list[list[dict[str, Any]]]: ...
def fe_simulate_pack(
    catenary: FeCatenarySpec,
    passages: list[tuple[dict[str, Any], FeRunSpec]],
    lanes: int | None = None,
    workers: int = 0,
) -> list[dict[str, Any]]: ...
def simulate_batch(specs: list[ScenarioSpec], workers: int) -> list[SimResultSpec]: ...
def batch_metrics(
    specs: list[ScenarioSpec],
    windows: list[tuple[float, float]],
    workers: int,
    trace_thin: int | None = None,
) -> list[RunMetricsSpec | None]: ...
def plant_matrices(params: ParamsSpec) -> PlantMatricesSpec: ...
def metrics(
    time: NDArray[np.float64],
    contact_force: NDArray[np.float64],
    contact_force_raw: NDArray[np.float64],
    reference: float,
    t_from: float,
    t_to: float,
) -> MetricsSpec: ...
def effort(
    time: NDArray[np.float64],
    u: NDArray[np.float64],
    delivered: NDArray[np.float64],
    actuator_limited: NDArray[np.bool_],
    t_from: float,
    t_to: float,
) -> EffortSpec: ...
def low_pass(values: NDArray[np.float64], sample_time: float) -> NDArray[np.float64]: ...
def paper_design() -> PaperDesignSpec: ...
def schemas() -> list[dict[str, Any]]: ...
def noise_samples(noise: NoiseSpec, n: int) -> NDArray[np.float64]: ...

@final
class AdaptiveStepper:
    def __new__(cls, controller: AdaptiveFtcSpec, params: ParamsSpec) -> AdaptiveStepper: ...
    def step(self, t: float, xbar: Vector, dt: float) -> float: ...
    def output(self, t: float, xbar: Vector) -> float: ...
    @property
    def k1_hat(self) -> NDArray[np.float64]: ...
    @property
    def k4_hat(self) -> float: ...
    @property
    def k5_hat(self) -> float: ...

@final
class FirmwareStepper:
    def __new__(
        cls,
        controller: ControllerSpec,
        params: ParamsSpec,
        reference: float,
        period: float,
        precision: str,
    ) -> FirmwareStepper: ...
    def step(self, readings: Vector, hold: bool = False) -> float: ...
    @property
    def chi(self) -> float: ...
    @property
    def controller_state(self) -> NDArray[np.float64]: ...
    @property
    def samples(self) -> int: ...
