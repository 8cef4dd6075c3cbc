"""Scenarios and studies as TOML files (read with the standard library's tomllib, written with
tomli-w).

A scenario file is the scenario's spec (``Scenario.to_core()``) as TOML: the run settings at
the top, then ``[params]``, ``[fault]``, ``[noise]``, ``[controller]`` (with
``[controller.gains]`` for the adaptive FTC), an optional ``[actuator]`` and an optional
``[sampling]`` (the sampled controller: ``period``, ``delay``, ``precision``, ``seed`` and
``[sampling.sensors]``, one sub-table per measured signal, or ``adc_bits``). A study file holds
the base scenario under ``[scenario]``, then ``[sweep]`` (dotted field path = list of values),
``[monte_carlo]`` (``runs``, ``seed``, ``distribution``, ``[monte_carlo.spreads]``),
``[windows]`` (name = [t_from, t_to] [s]) and, on an FE catenary, ``[stretches]`` (name =
[x_from, x_to] [m], position windows), and ``[output]``. Unknown keys are refused, naming the key;
values are checked by the dataclasses, that is by the core.

A scenario on an FE catenary names it at the top, ``catenary = "simple_55m"`` (a bundled name,
or a data file, relative to the scenario file), or as a ``[catenary]`` table: ``base`` (a name
or file) and the values it changes (``n_spans = 4``, ``[catenary.contact_wire]``
``tension = 20000.0``), or every value without a base. A passive FE pantograph is
``pantograph = "en50318_2002"`` or a ``[pantograph]`` table alike; ``start`` and
``contact_stiffness`` are run settings at the top. Pantographs trailing the scenario's own are
``[[trailing]]`` tables, nearest first: ``spacing`` [m], and either nothing else (a pantograph
like the leading one: its passive pantograph, or the paper's with its controller, fault, noise,
actuator and sampling), a passive ``pantograph`` (as above), or a ``[trailing.scenario]`` table
(a scenario on the lumped catenary whose paper pantograph it is, at the same speed).
"""

from __future__ import annotations

import tomllib
from collections.abc import Collection, Mapping
from dataclasses import dataclass, fields
from pathlib import Path
from typing import Any

import numpy as np
import tomli_w

from ..errors import InputError
from . import controllers as ctl
from .actuator import Actuator
from .faults import FaultProfile
from .noise import Noise
from .params import PantographParams
from .sampling import MEASURED_SIGNALS, Sampling, Sensor, Sensors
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


#: The FE data sets a scenario may name, and the scenario field of each.
_FE_PARTS = ("catenary", "pantograph")
#: Why a value a scenario file changes in an FE data set is what it is.
_FILE_GIVES = "set in the scenario file"


def _fe_data_to_toml(data: Any) -> Any:
    """An FE data set as a scenario file names it: its bundled name or file when unchanged,
    else a table of its base and the values changed from it, or every value without a base."""
    from ..fe import data as fe_data

    values = dict(data.to_core())
    if data.path is None:
        return values
    ref = data.path.stem if fe_data.is_bundled(data.path, data.role) else str(data.path)
    base = dict((fe_data.catenary if data.role == "catenary" else fe_data.pantograph)(
        ref).to_core())
    changed = {path: value for path, value in _flat(values).items()
               if _flat(base).get(path) != value}
    if not changed:
        return ref
    table: dict[str, Any] = {"base": ref}
    for path, value in changed.items():
        *parents, leaf = path.split(".")
        at = table
        for key in parents:
            at = at.setdefault(key, {})
        at[leaf] = value
    return table


def _flat(values: Mapping[str, Any], prefix: str = "") -> dict[str, Any]:
    out: dict[str, Any] = {}
    for key, v in values.items():
        if isinstance(v, Mapping):
            out.update(_flat(v, f"{prefix}{key}."))
        else:
            out[f"{prefix}{key}"] = v
    return out


def _fe_data_from_toml(value: object, role: str, folder: Path | None) -> Any:
    """An FE data set a scenario file names (see the module's docstring)."""
    from ..fe import data as fe_data

    load = fe_data.catenary if role == "catenary" else fe_data.pantograph

    def ref(name: object, where: str) -> Any:
        if not isinstance(name, str):
            raise InputError(where, name, f"{where} must be a bundled name or a .toml file, "
                             f"got {name!r}")
        path = Path(name)
        if folder is not None and (name.endswith(".toml") or "/" in name) \
                and not path.is_absolute():
            return load(folder / path)
        return load(name)

    if not isinstance(value, Mapping):
        return ref(value, role)
    table = dict(value)
    if "base" not in table:
        return load(table)
    base = ref(table.pop("base"), f"{role}.base")
    return base.with_values(_flat(table), _FILE_GIVES) if table else base


def scenario_to_toml(sc: Scenario) -> str:
    """The scenario as TOML text. A sampling's perfect sensors are left out (a missing sensor
    table is a perfect sensor), and so is ``[sampling.sensors]`` when all are perfect. On an
    FE catenary the catenary (and a passive pantograph) are named as ``_fe_data_to_toml``
    says, with ``start`` and ``contact_stiffness``, and the trailing pantographs as
    ``[[trailing]]`` tables (see the module's docstring)."""
    return tomli_w.dumps(_plain(_scenario_dict(sc)))


def _scenario_dict(sc: Scenario) -> dict[str, Any]:
    spec: dict[str, Any] = dict(sc.to_core())
    if sc.catenary is not None:
        spec.update(start=sc.start, contact_stiffness=sc.contact_stiffness)
        for part in _FE_PARTS:
            if getattr(sc, part) is not None:
                spec[part] = _fe_data_to_toml(getattr(sc, part))
    if sc.trailing:
        spec["trailing"] = [_trailing_dict(t, sc) for t in sc.trailing]
    if sc.sampling is not None:
        perfect = Sensor()
        sensors = {name: getattr(sc.sampling.sensors, name).to_core()
                   for name in MEASURED_SIGNALS
                   if getattr(sc.sampling.sensors, name) != perfect}
        sampling = {k: v for k, v in spec["sampling"].items() if k != "sensors"}
        spec["sampling"] = {**sampling, "sensors": sensors} if sensors else sampling
    return spec


def _trailing_dict(t: Any, lead: Scenario) -> dict[str, Any]:
    """A trailing pantograph's ``[[trailing]]`` table: its spacing, and its pantograph unless
    it is like the leading one."""
    from .scenario import Scenario

    out: dict[str, Any] = {"spacing": t.spacing}
    p = t.pantograph
    if isinstance(p, Scenario) and p.pantograph is not None:
        p = p.pantograph  # a scenario's passive pantograph is that pantograph
    if not isinstance(p, Scenario):
        out["pantograph"] = _fe_data_to_toml(p)
    elif p.fe_pantograph_spec() != lead.replace(trailing=()).fe_pantograph_spec():
        out["scenario"] = _scenario_dict(p.replace(catenary=None, pantograph=None, start=0.0))
    return out


def _trailing_from_toml(entries: object, lead: Scenario, folder: Path | None) -> tuple[Any, ...]:
    """The ``[[trailing]]`` tables of a scenario file as ``Trailing`` pantographs behind
    `lead` (see the module's docstring)."""
    from .train import Trailing

    if not isinstance(entries, list):
        raise InputError("trailing", entries, "trailing must be an array of tables "
                         "([[trailing]]), nearest first")
    out = []
    for i, entry in enumerate(entries):
        where = f"trailing[{i}]"
        t = _table(entry, where, ("spacing", "pantograph", "scenario"), ("spacing",))
        if "pantograph" in t and "scenario" in t:
            raise InputError(where, sorted(t), f"{where}: give a pantograph or a scenario, "
                             "not both")
        if "pantograph" in t:
            pantograph: Any = _fe_data_from_toml(t["pantograph"], "pantograph", folder)
        elif "scenario" in t:
            pantograph = scenario_from_dict(t["scenario"], f"{where}.scenario", folder)
        else:
            pantograph = lead
        out.append(Trailing(t["spacing"], pantograph))
    return tuple(out)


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
    "passive": (ctl.Passive, {"uplift"}),
    "fixed_gain": (ctl.FixedGain, {"K", "design", "u0"}),
    "pi": (ctl.PI, {"kp", "ki", "u0"}),
    "adaptive": (ctl.AdaptiveFtc, {"P", "design", "gains", "k1_hat0", "k4_hat0", "k5_hat0"}),
    "span_feedforward": (ctl.SpanFeedforward, _names(ctl.SpanFeedforward)),
    "observer_feedback": (ctl.ObserverFeedback, _names(ctl.ObserverFeedback)),
}
#: The controller kinds a file's ``[controller]`` names.
CONTROLLER_KINDS = tuple(_CONTROLLERS)
#: The matrix each kind takes from a design: P for the adaptive FTC, K (= K1) for a fixed gain.
_DESIGN_MATRIX = {"adaptive": "P", "fixed_gain": "K"}
#: Keys of a design recipe: design_lmi's arguments.
DESIGN_RECIPE_KEYS = ("uncertainty_scale", "Q", "R", "gamma", "tau", "split")
#: Q by name in a recipe: the identity (the paper design's), or Bryson's weights
#: (design_lmi's default, ``lmi.default_weights``).
_Q_NAMES = ("identity", "bryson")


def _design(value: object, where: str, params: PantographParams) -> Any:
    """A design from a file: "paper" (the shipped default design) or a recipe table of
    design_lmi's arguments, solved for `params` when the file is read."""
    if value == "paper":
        from .paper import paper_design

        return paper_design()
    if not isinstance(value, Mapping):
        raise InputError(where, value, f"{where} must be \"paper\" or a table of "
                         f"{', '.join(DESIGN_RECIPE_KEYS)} (design_lmi's arguments), got "
                         f"{value!r}")
    recipe = _table(value, where, DESIGN_RECIPE_KEYS)
    q = recipe.get("Q")
    if isinstance(q, str):
        if q not in _Q_NAMES:
            raise InputError(f"{where}.Q", q, f"{where}.Q must be one of {', '.join(_Q_NAMES)}"
                             f", a diagonal (5 numbers) or a 5x5 matrix, got {q!r}")
        recipe["Q"] = np.eye(5) if q == "identity" else None
    from ..lmi import design_lmi

    try:
        return design_lmi(params, **recipe)
    except InputError as err:
        raise InputError(f"{where}.{err.field}", err.value, f"{where}: {err}") from None
    except ValueError as err:  # LmiInfeasibleError: the recipe has no solution
        raise InputError(where, value, f"{where}: {err}") from None


def _controller(d: object, params: PantographParams | None = None,
                where: str = "controller") -> Any:
    """A controller from its table; a ``design`` (for adaptive and fixed_gain) is solved for
    `params` (the paper plant's defaults when None)."""
    table = _table(d, where, {"kind"} | set().union(*(k for _, k in _CONTROLLERS.values())),
                   {"kind"})
    kind = table.pop("kind")
    if kind not in _CONTROLLERS:
        raise InputError(f"{where}.kind", kind, f"{where}.kind must be one of "
                         f"{', '.join(_CONTROLLERS)}, got {kind!r}")
    cls, keys = _CONTROLLERS[kind]
    table = _table(table, where, keys)
    design = None
    if kind in _DESIGN_MATRIX:
        matrix = _DESIGN_MATRIX[kind]
        if ("design" in table) == (matrix in table):
            raise InputError(f"{where}.design", table.get("design"),
                             f"{where} (kind = {kind!r}) needs either design = \"paper\" (or a "
                             f"recipe table) or {matrix}, not "
                             f"{'both' if 'design' in table else 'neither'}")
        if "design" in table:
            design = _design(table.pop("design"), f"{where}.design",
                             params if params is not None else PantographParams())
    if kind == "adaptive":
        gains = _table(table.pop("gains", {}), f"{where}.gains", _names(ctl.AdaptiveGains))
        p = design if design is not None else table.pop("P")
        return ctl.AdaptiveFtc(p, gains=ctl.AdaptiveGains(**gains), **table)
    if kind == "fixed_gain" and design is not None:
        return ctl.FixedGain.from_design(design, **table)
    return cls(**table)


#: The key of ``[sampling.sensors]`` that puts every signal through an ADC (``Sensors.adc``).
ADC_BITS_KEY = "adc_bits"


def _sampling(d: object, where: str = "sampling") -> Sampling:
    """A Sampling from its table: ``period``, ``delay``, ``precision``, ``seed`` and an optional
    ``sensors`` table, one sub-table per measured signal (a missing one is a perfect sensor),
    or ``adc_bits`` for ``Sensors.adc(adc_bits)`` with the listed sub-tables replacing those
    signals' sensors whole."""
    table = _table(d, where, _names(Sampling), {"period"})
    if "sensors" in table:
        at = f"{where}.sensors"
        sensors_t = _table(table.pop("sensors"), at, {*MEASURED_SIGNALS, ADC_BITS_KEY})
        listed = {name: Sensor(**_table(v, f"{at}.{name}", _names(Sensor)))
                  for name, v in sensors_t.items() if name != ADC_BITS_KEY}
        if ADC_BITS_KEY in sensors_t:
            bits = sensors_t[ADC_BITS_KEY]
            if isinstance(bits, bool):
                raise InputError(f"{at}.{ADC_BITS_KEY}", bits, f"{at}.{ADC_BITS_KEY} must be "
                                 f"an int in 1..32, got {bits!r}")
            try:
                table["sensors"] = Sensors.adc(bits, **listed)
            except InputError as err:
                raise InputError(f"{at}.{ADC_BITS_KEY}", err.value,
                                 f"{at}.{ADC_BITS_KEY} must be an int in 1..32, got "
                                 f"{bits!r}") from None
        else:
            table["sensors"] = Sensors(**listed)
    return Sampling(**table)


def scenario_from_dict(d: Mapping[str, Any], where: str = "",
                       folder: Path | None = None) -> Scenario:
    """A Scenario from a parsed scenario table; unknown keys refused. FE data files it names
    by a relative path are looked for in `folder` (the scenario file's)."""
    top = _table(d, where, _names(Scenario) | {"params", "fault", "noise", "controller",
                                                "actuator", "sampling"})
    kw: dict[str, Any] = {}
    for part in _FE_PARTS:
        if part in top:
            kw[part] = _fe_data_from_toml(top.pop(part), part, folder)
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
        kw["controller"] = _controller(top.pop("controller"), kw.get("params"),
                                       f"{where}.controller" if where else "controller")
    if "sampling" in top:
        kw["sampling"] = _sampling(top.pop("sampling"))
    for key in ("x0",):
        if key in top:
            top[key] = tuple(top[key])
    trailing = top.pop("trailing", None)
    sc = Scenario(**kw, **top)
    return sc if trailing is None else sc.replace(
        trailing=_trailing_from_toml(trailing, sc, folder))


def scenario_from_toml(text_or_path: str | Path) -> Scenario:
    """A Scenario from TOML text or a .toml file."""
    return scenario_from_dict(_load(text_or_path), folder=_folder(text_or_path))


def _folder(text_or_path: str | Path) -> Path | None:
    """The folder of a file given by path (None for TOML text)."""
    if isinstance(text_or_path, Path) or str(text_or_path).endswith(".toml"):
        return Path(text_or_path).parent
    return None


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
    windows: dict[str, Any]
    output: dict[str, Any]


def study_from_toml(text_or_path: str | Path) -> Study:
    """A Study from a study file: ``[scenario]`` and at least one of ``[sweep]`` and
    ``[monte_carlo]`` (a sweep over Monte Carlo draws when both), ``[windows]`` and an optional
    ``[output]`` (``table``, ``plots``)."""
    from ..studies.study import monte_carlo, sweep

    doc = _table(_load(text_or_path), "study", {"scenario", "sweep", "monte_carlo", "windows",
                                                "stretches", "output"}, {"scenario"})
    base = scenario_from_dict(doc["scenario"], "scenario", _folder(text_or_path))
    from .._checks import window_pair
    from ..studies.fe_batch import Stretch

    if "windows" not in doc and "stretches" not in doc:
        raise InputError("windows", None, "a study file needs [windows] (name = [t_from, "
                         "t_to] [s]) or, on an FE catenary, [stretches] (name = [x_from, x_to] "
                         "[m])")
    windows_t = _table(doc.get("windows", {}), "windows", doc.get("windows", {}))
    windows: dict[str, Any] = {str(k): window_pair(f"windows.{k}", v)
                               for k, v in windows_t.items()}
    stretches_t = _table(doc.get("stretches", {}), "stretches", doc.get("stretches", {}))
    for k, v in stretches_t.items():
        if str(k) in windows:
            raise InputError(f"stretches.{k}", v, f"stretches.{k}: a window of that name is "
                             "in [windows] already")
        x_from, x_to = window_pair(f"stretches.{k}", v)
        try:
            windows[str(k)] = Stretch(x_from, x_to)
        except InputError as err:
            raise InputError(f"stretches.{k}", v, f"stretches.{k}: {err}") from None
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
        for name in axes:
            _check_optional_part(name, axes[name], base)
        scenarios = sweep(base, {k: _axis(k, v, base.params) for k, v in axes.items()})
    if scenarios is None:
        raise InputError("sweep", None, "a study file needs [sweep] or [monte_carlo]")
    return Study(base, scenarios, windows, output)


#: Scenario fields that are None unless the file gives their table.
_OPTIONAL_PARTS = ("actuator", "sampling")


def _check_optional_part(name: str, values: object, base: Scenario) -> None:
    """A dotted axis into an optional part (``"sampling.period"``) needs the base scenario to
    have that part: there is nothing to change a field of otherwise."""
    head, dot, rest = name.partition(".")
    if dot and head in _OPTIONAL_PARTS and getattr(base, head) is None:
        raise InputError(f"sweep.{name}", values, f"sweep.{name}: the base scenario has no "
                         f"[scenario.{head}] table, so it has no {head} whose {rest} could be "
                         f"swept; give it one, or sweep whole {head} tables "
                         f"({head} = {{label = {{...}}}})")


def _axis(name: str, values: object, params: PantographParams) -> Any:
    if isinstance(values, Mapping):  # {label = table}: a controller or fault per label
        return {label: _value(name, v, params, f"sweep.{name}.{label}")
                for label, v in values.items()}
    if not isinstance(values, list):
        raise InputError(f"sweep.{name}", values, f"sweep.{name} must be a list of values")
    return [_value(name, v, params, f"sweep.{name}[{i}]") for i, v in enumerate(values)]


def _value(name: str, v: object, params: PantographParams, where: str) -> Any:
    """Axis values: numbers as they are; tables are controllers (a design is solved for the
    base scenario's plant), faults, actuators or samplings."""
    if not isinstance(v, Mapping):
        return v
    if name == "controller":
        return _controller(v, params, where)
    if name == "fault":
        return FaultProfile(**_table(v, "fault", _names(FaultProfile)))
    if name == "actuator":
        return Actuator(**_table(v, "actuator", _names(Actuator)))
    if name == "sampling":
        return _sampling(v)
    raise InputError(f"sweep.{name}", v, f"sweep.{name}: a table is a value only for "
                     "controller, fault, actuator or sampling")
