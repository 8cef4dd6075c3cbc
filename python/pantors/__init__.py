"""pantors: pantograph-catenary contact-force simulation and adaptive fault-tolerant control.

The plant, faults, noise and controllers run in a Rust core (``pantors._core``) with fixed-step
RK4; this package holds the scenario dataclasses, the LMI design of Lemma 2 (cvxpy + Clarabel),
results, plots and the ``pantors`` command. SI units throughout.
"""

from . import _core
from .actuator import Actuator
from .controllers import PI, AdaptiveFtc, AdaptiveGains, FixedGain, Passive
from .errors import BatchInterrupted, InputError, PlausibilityWarning
from .faults import FaultProfile
from .lmi import (
    LmiDesign,
    LmiInfeasibleError,
    design_lmi,
    max_feasible_uncertainty_scale,
    robustness_report,
)
from .model import plant_matrices, plant_statespace
from .noise import Noise
from .params import PantographParams
from .results import Metrics, SimResult
from .scenario import Scenario
from .simulate import DivergenceWarning, simulate, simulate_batch
from .study import BatchMetrics, Traces, batch_metrics, monte_carlo, sweep

__all__ = [
    "PI",
    "Actuator",
    "AdaptiveFtc",
    "AdaptiveGains",
    "BatchInterrupted",
    "BatchMetrics",
    "DivergenceWarning",
    "FaultProfile",
    "FixedGain",
    "InputError",
    "LmiDesign",
    "LmiInfeasibleError",
    "Metrics",
    "Noise",
    "PantographParams",
    "Passive",
    "PlausibilityWarning",
    "Scenario",
    "SimResult",
    "Traces",
    "batch_metrics",
    "design_lmi",
    "max_feasible_uncertainty_scale",
    "monte_carlo",
    "plant_matrices",
    "plant_statespace",
    "robustness_report",
    "simulate",
    "simulate_batch",
    "sweep",
]

__version__: str = _core.__version__
