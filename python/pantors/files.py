"""Scenarios and studies as TOML files (read with the standard library's tomllib, written with
tomli-w).

A scenario file is the scenario's spec (``Scenario.to_core()``) as TOML: the run settings at
the top, then ``[params]``, ``[fault]``, ``[noise]``, ``[controller]`` (with
``[controller.gains]`` for the adaptive FTC) and an optional ``[actuator]``. A study file holds
the base scenario under ``[scenario]``, then ``[sweep]`` (dotted field path = list of values),
``[monte_carlo]`` (``runs``, ``seed``, ``distribution``, ``[monte_carlo.spreads]``),
``[windows]`` (name = [t_from, t_to]) and ``[output]``. Unknown keys are refused, naming the key;
values are checked by the dataclasses, that is by the core.
"""

from __future__ import annotations

import tomllib
from collections.abc import Collection, Mapping
from dataclasses import dataclass, fields
from pathlib import Path
from typing import Any

import numpy as np
import tomli_w

from .actuator import Actuator
from .controllers import PI, AdaptiveFtc, AdaptiveGains, FixedGain, Passive
from .errors import InputError
from .faults import FaultProfile
from .noise import Noise
from .params import PantographParams
from .scenario import Scenario


def _plain(x: Any) -> Any:
    """Spec values as TOML can hold them (arrays as lists, tuples as lists)."""
    if isinstance(x, np.ndarray):
        return x.tolist()
    if isinstance(x, Mapping):
        return {k: _plain(v) for k, v in x.items() if v is not None}
    if isinstance(x, (list, tuple)):
        return [_plain(v) for v in x]
    return x


def scenario_to_toml(sc: Scenario) -> str:
    """The scenario as TOML text."""
    return tomli_w.dumps(_plain(sc.to_core()))


def _table(d: object, where: str, allowed: Collection[str], required: Collection[str] = ()
           ) -> dict[str, Any]:
    if not isinstance(d, Mapping):
        raise InputError(where, d, f"{where} must be a table, got {d!r}")
    for key in d:
        if key not in allowed:
            raise InputError(f"{where}.{key}" if where else key, d[key],
                             f"unknown key {key!r} in {where or 'the scenario'}; known: "
                             f"{', '.join(sorted(allowed))}")
    for key in required:
        if key not in d:
            raise InputError(f"{where}.{key}" if where else key, None,
                             f"{where or 'the scenario'} needs {key!r}")
    return dict(d)


def _names(cls: type) -> set[str]:
    return {f.name for f in fields(cls) if f.init}


_CONTROLLERS: dict[str, tuple[type, set[str]]] = {
    "passive": (Passive, {"uplift"}),
    "fixed_gain": (FixedGain, {"K", "u0"}),
    "pi": (PI, {"kp", "ki", "u0"}),
    "adaptive": (AdaptiveFtc, {"P", "gains", "k1_hat0", "k4_hat0", "k5_hat0"}),
}


def _controller(d: object) -> Any:
    table = _table(d, "controller", {"kind"} | set().union(*(k for _, k in _CONTROLLERS.values())),
                   {"kind"})
    kind = table.pop("kind")
    if kind not in _CONTROLLERS:
        raise InputError("controller.kind", kind, f"controller.kind must be one of "
                         f"{', '.join(_CONTROLLERS)}, got {kind!r}")
    cls, keys = _CONTROLLERS[kind]
    table = _table(table, "controller", keys)
    if kind == "adaptive":
        gains = _table(table.pop("gains", {}), "controller.gains", _names(AdaptiveGains))
        return AdaptiveFtc(table.pop("P"), gains=AdaptiveGains(**gains), **table)
    return cls(**table)


def scenario_from_dict(d: Mapping[str, Any], where: str = "") -> Scenario:
    """A Scenario from a parsed scenario table; unknown keys refused."""
    top = _table(d, where, _names(Scenario) | {"params", "fault", "noise", "controller",
                                                "actuator"})
    kw: dict[str, Any] = {}
    extra = {"params": {"speed_kmh"}}  # constructor-only fields
    for key, cls in (("params", PantographParams), ("noise", Noise), ("actuator", Actuator)):
        if key in top:
            kw[key] = cls(**_table(top.pop(key), key, _names(cls) | extra.get(key, set())))
    if "fault" in top:
        fault = _table(top.pop("fault"), "fault", _names(FaultProfile))
        if "bias_sinusoids" in fault:
            fault["bias_sinusoids"] = tuple(tuple(s) for s in fault["bias_sinusoids"])
        kw["fault"] = FaultProfile(**fault)
    if "controller" in top:
        kw["controller"] = _controller(top.pop("controller"))
    for key in ("x0",):
        if key in top:
            top[key] = tuple(top[key])
    return Scenario(**kw, **top)


def scenario_from_toml(text_or_path: str | Path) -> Scenario:
    """A Scenario from TOML text or a .toml file."""
    return scenario_from_dict(_load(text_or_path))


def _load(text_or_path: str | Path) -> dict[str, Any]:
    text = (Path(text_or_path).read_text() if isinstance(text_or_path, Path)
            or str(text_or_path).endswith(".toml") else str(text_or_path))
    try:
        return tomllib.loads(text)
    except tomllib.TOMLDecodeError as err:
        raise InputError("toml", str(text_or_path)[:80], f"not valid TOML: {err}") from None


@dataclass(frozen=True)
class Study:
    """A study file, read: the scenarios (lazy), the windows and where the table goes."""

    base: Scenario
    scenarios: Any
    windows: dict[str, tuple[float, float]]
    output: dict[str, Any]


def study_from_toml(text_or_path: str | Path) -> Study:
    """A Study from a study file: ``[scenario]`` and at least one of ``[sweep]`` and
    ``[monte_carlo]`` (a sweep over Monte Carlo draws when both), ``[windows]`` and an optional
    ``[output]`` (``table``, ``plots``)."""
    from .study import monte_carlo, sweep

    doc = _table(_load(text_or_path), "study", {"scenario", "sweep", "monte_carlo", "windows",
                                                "output"}, {"scenario", "windows"})
    base = scenario_from_dict(doc["scenario"], "scenario")
    windows_t = _table(doc["windows"], "windows", set(doc["windows"]))
    windows = {str(k): (v[0], v[1]) if isinstance(v, list) and len(v) == 2 else v
               for k, v in windows_t.items()}
    output = _table(doc.get("output", {}), "output", {"table", "plots"})
    scenarios: Any = None
    if "monte_carlo" in doc:
        mc = _table(doc["monte_carlo"], "monte_carlo", {"runs", "seed", "distribution",
                                                        "spreads"}, {"runs"})
        scenarios = monte_carlo(base, mc["runs"], seed=mc.get("seed", 0),
                                spreads=mc.get("spreads", {}),
                                distribution=mc.get("distribution", "uniform"))
    if "sweep" in doc:
        axes = _table(doc["sweep"], "sweep", set(doc["sweep"]))
        if scenarios is not None:
            raise InputError("sweep", axes, "a study file takes [sweep] or [monte_carlo], not "
                             "both (sweep a monte_carlo field by seed instead)")
        scenarios = sweep(base, {k: _axis(k, v) for k, v in axes.items()})
    if scenarios is None:
        raise InputError("sweep", None, "a study file needs [sweep] or [monte_carlo]")
    return Study(base, scenarios, windows, output)


def _axis(name: str, values: object) -> Any:
    if isinstance(values, Mapping):  # {label = table}: a controller or fault per label
        return {label: _value(name, v) for label, v in values.items()}
    if not isinstance(values, list):
        raise InputError(f"sweep.{name}", values, f"sweep.{name} must be a list of values")
    return [_value(name, v) for v in values]


def _value(name: str, v: object) -> Any:
    """Axis values: numbers as they are; tables are controllers, faults or noise."""
    if not isinstance(v, Mapping):
        return v
    if name == "controller":
        return _controller(v)
    if name == "fault":
        return FaultProfile(**_table(v, "fault", _names(FaultProfile)))
    if name == "actuator":
        return Actuator(**_table(v, "actuator", _names(Actuator)))
    raise InputError(f"sweep.{name}", v, f"sweep.{name}: a table is a value only for "
                     "controller, fault or actuator")
