"""pantors: pantograph-catenary contact-force simulation and adaptive fault-tolerant control.

The plant, faults, noise and controllers run in a Rust core (``pantors._core``) with fixed-step
RK4; this package holds the scenario dataclasses, the LMI design of Lemma 2 (cvxpy + Clarabel),
results, plots and the ``pantors`` command. SI units throughout.
"""

# The names below load on first use (PEP 562): `import pantors` itself imports nothing heavy, so
# the `pantors` command (pantors.cli) starts in a few milliseconds and handles Ctrl-C from its
# first line, and a script pays only for what it uses.
from __future__ import annotations

import importlib
import sys
import types
from typing import TYPE_CHECKING, Any

if TYPE_CHECKING:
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

    __version__: str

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

#: Where each public name lives.
_EXPORTS = {
    "PI": "controllers",
    "Actuator": "actuator",
    "AdaptiveFtc": "controllers",
    "AdaptiveGains": "controllers",
    "BatchInterrupted": "errors",
    "BatchMetrics": "study",
    "DivergenceWarning": "simulate",
    "FaultProfile": "faults",
    "FixedGain": "controllers",
    "InputError": "errors",
    "LmiDesign": "lmi",
    "LmiInfeasibleError": "lmi",
    "Metrics": "results",
    "Noise": "noise",
    "PantographParams": "params",
    "Passive": "controllers",
    "PlausibilityWarning": "errors",
    "Scenario": "scenario",
    "SimResult": "results",
    "Traces": "study",
    "batch_metrics": "study",
    "design_lmi": "lmi",
    "max_feasible_uncertainty_scale": "lmi",
    "monte_carlo": "study",
    "plant_matrices": "model",
    "plant_statespace": "model",
    "robustness_report": "lmi",
    "simulate": "simulate",
    "simulate_batch": "simulate",
    "sweep": "study",
}


def __getattr__(name: str) -> Any:
    """A public name (imported from its module on first use), ``__version__`` (the core's), or
    a submodule (``pantors.study``)."""
    if name == "__version__":
        from ._core import __version__

        return __version__
    module = _EXPORTS.get(name)
    if module is not None:
        value = getattr(importlib.import_module(f".{module}", __name__), name)
        globals()[name] = value
        return value
    try:
        return importlib.import_module(f".{name}", __name__)
    except ModuleNotFoundError as err:
        if err.name != f"{__name__}.{name}":
            raise
    raise AttributeError(f"module {__name__!r} has no attribute {name!r}")


def __dir__() -> list[str]:
    return sorted({*globals(), *_EXPORTS, "__version__"})


class _Package(types.ModuleType):
    """The package's module type. The import system binds each submodule it loads to the
    package's attribute of that name; ``pantors.simulate`` is the function, not its module."""

    def __setattr__(self, name: str, value: Any) -> None:
        if name == "simulate" and isinstance(value, types.ModuleType):
            value = value.simulate
        super().__setattr__(name, value)


sys.modules[__name__].__class__ = _Package
