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
import importlib.util
import sys
import types
import warnings
from typing import TYPE_CHECKING, Any, cast

if TYPE_CHECKING:
    from .errors import BatchInterrupted, InputError, PlausibilityWarning
    from .lmi import (
        LmiDesign,
        LmiInfeasibleError,
        design_lmi,
        max_feasible_uncertainty_scale,
        robustness_report,
    )
    from .model.actuator import Actuator
    from .model.controllers import (
        PI,
        AdaptiveFtc,
        AdaptiveGains,
        FixedGain,
        ObserverFeedback,
        Passive,
        SpanFeedforward,
    )
    from .model.faults import FaultProfile
    from .model.noise import Noise
    from .model.params import PantographParams
    from .model.plant import plant_matrices, plant_statespace
    from .model.results import Metrics, SimResult
    from .model.sampling import FirmwareRecord, Sampling, Sensor, Sensors, firmware_stepper
    from .model.scenario import Scenario
    from .model.simulate import DivergenceWarning, simulate, simulate_batch
    from .model.train import Trailing
    from .studies.fe_batch import Stretch
    from .studies.study import BatchMetrics, Traces, batch_metrics, monte_carlo, sweep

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
    "FirmwareRecord",
    "FixedGain",
    "InputError",
    "LmiDesign",
    "LmiInfeasibleError",
    "Metrics",
    "Noise",
    "PantographParams",
    "Passive",
    "PlausibilityWarning",
    "Sampling",
    "Scenario",
    "Sensor",
    "Sensors",
    "SimResult",
    "SpanFeedforward",
    "ObserverFeedback",
    "Traces",
    "Trailing",
    "Stretch",
    "batch_metrics",
    "design_lmi",
    "firmware_stepper",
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
    "PI": "model.controllers",
    "Actuator": "model.actuator",
    "AdaptiveFtc": "model.controllers",
    "AdaptiveGains": "model.controllers",
    "BatchInterrupted": "errors",
    "BatchMetrics": "studies.study",
    "DivergenceWarning": "model.simulate",
    "FaultProfile": "model.faults",
    "FirmwareRecord": "model.sampling",
    "FixedGain": "model.controllers",
    "SpanFeedforward": "model.controllers",
    "ObserverFeedback": "model.controllers",
    "InputError": "errors",
    "LmiDesign": "lmi",
    "LmiInfeasibleError": "lmi",
    "Metrics": "model.results",
    "Noise": "model.noise",
    "PantographParams": "model.params",
    "Passive": "model.controllers",
    "PlausibilityWarning": "errors",
    "Sampling": "model.sampling",
    "Scenario": "model.scenario",
    "Trailing": "model.train",
    "Sensor": "model.sampling",
    "Sensors": "model.sampling",
    "SimResult": "model.results",
    "Traces": "studies.study",
    "Stretch": "studies.fe_batch",
    "batch_metrics": "studies.study",
    "design_lmi": "lmi",
    "firmware_stepper": "model.sampling",
    "max_feasible_uncertainty_scale": "lmi",
    "monte_carlo": "studies.study",
    "plant_matrices": "model.plant",
    "plant_statespace": "model.plant",
    "robustness_report": "lmi",
    "simulate": "model.simulate",
    "simulate_batch": "model.simulate",
    "sweep": "studies.study",
}

#: The modules that moved into subpackages (0.3), old name -> new: importing the old name
#: still works, with a DeprecationWarning, until the next release.
_MOVED = {
    "params": "model.params",
    "faults": "model.faults",
    "noise": "model.noise",
    "actuator": "model.actuator",
    "controllers": "model.controllers",
    "scenario": "model.scenario",
    "results": "model.results",
    "simulate": "model.simulate",
    "paper": "model.paper",
    "files": "model.files",
    "file_reference": "model.file_reference",
    "study": "studies.study",
    "montecarlo": "studies.montecarlo",
    "faultstudy": "studies.faultstudy",
    "plots": "reports.plots",
    "reproduce": "reports.reproduce",
    "en50367": "reports.en50367",
    "en50318": "fe.en50318",
    "fe_reproduce": "fe.reproduce",
}


class _MovedModules:
    """Imports an old module name (``pantors.study``) as its new module, which it is (the same
    object: patching one patches the other), with a DeprecationWarning. A meta path finder and
    loader by its methods (the import system asks no more): not by importlib.abc, whose import
    pulls in tempfile, shutil and lzma before the command can hold a Ctrl-C."""

    #: Old name -> the new module's own spec, while the import system handles the old name.
    _specs: dict[str, Any] = {}

    def find_spec(self, fullname: str, path: Any = None, target: Any = None) -> Any:
        package, _, leaf = fullname.rpartition(".")
        if package != __name__ or leaf not in _MOVED:
            return None
        # A loader by its methods (typeshed asks for load_module, which the import system no
        # longer calls).
        return importlib.util.spec_from_loader(fullname, cast(Any, self))

    def create_module(self, spec: Any) -> types.ModuleType:
        new = f"{__name__}.{_MOVED[spec.name.rpartition('.')[2]]}"
        warnings.warn(f"{spec.name} moved to {new}; the old name goes in the next release",
                      DeprecationWarning, stacklevel=2)
        module = importlib.import_module(new)
        self._specs[spec.name] = module.__spec__
        return module

    def exec_module(self, module: types.ModuleType) -> None:
        # The import system set the old name's spec on the module: give it back its own.
        alias = module.__spec__
        if alias is not None:
            module.__spec__ = self._specs.pop(alias.name)


sys.meta_path.append(_MovedModules())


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
