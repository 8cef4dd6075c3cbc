"""The FE catenary model held against EN 50318's reference ranges, evaluated as the standard
does.

Source: EN 50318:2002, "Railway applications - Current collection systems - Validation of
simulation of the dynamic interaction between pantograph and overhead contact line": a model of
its reference catenary and pantograph must give statistics of the contact force, and the uplift
at the steady arms, inside the ranges of its table, at 250 and 300 km/h. We could not consult
the standard (it is licensed): the ranges below are as public papers quote them, and so are
the bundled data sets (``meta.verified = false`` in each).

The evaluation of one passage (``evaluate``):

- the contact force is low-passed at 20 Hz by the core's 4th-order Butterworth
  (``_core.low_pass``), over the whole passage, so the analysed stretch sees no start-up of the
  filter: causally by default (``phase="causal"``: it lags by about 21 ms), or forward and
  back (``phase="zero"``: no lag, the magnitude squared, so -6 dB at 20 Hz instead of -3 dB).
  We could not read which the standard means (chosen: causal, as a measuring chain filters);
  ``validate`` states the phase it used;
- only the records whose position lies in the analysed stretch count, by default the middle
  spans (``middle_supports``: spans 5 and 6 of 10), away from the start-up of the run and from
  the anchored ends;
- mean, std (population), stat_max / stat_min = mean +/- 3 std, max and min are of the filtered
  force; loss_of_contact_pct is the share of the stretch's records whose raw force is 0;
- uplift_mm is the largest upward displacement of the contact wire at a support of the stretch
  (a steady arm), over the whole passage: the stretch's last support rises as the pantograph
  leaves the stretch.
"""

from __future__ import annotations

import dataclasses
import json
import sys
from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import TYPE_CHECKING, Any

import numpy as np
from numpy.typing import NDArray

from .. import _checks as check
from .. import _core, fe
from ..errors import InputError
from . import DataSet, RunResult
from .catenary_model import FeCatenary
from .pantograph_model import FePantograph, MovingForce

if TYPE_CHECKING:
    from ..model.results import SimResult

#: Where the ranges come from.
SOURCE = "EN 50318:2002 reference ranges as quoted in public papers; unverified"
#: How the 20 Hz filter may run: causal (forward) or zero-phase (forward and back).
FILTER_PHASES = ("causal", "zero")
#: The evaluation's choices and their defaults (``validate``'s keywords): the filter's phase,
#: and the pantograph's aerodynamic uplift coefficient c [N s^2/m^2] (c v^2 on top of its
#: static force; 0: none, as the bundled reference pantograph is given).
OPTIONS: Mapping[str, Any] = {"filter_phase": "causal", "aero_uplift": 0.0,
                               "ground_spring": "start", "ground_spring_force": 0.0}
#: Where a chain pantograph's ground spring (its last spring) is relaxed: at the start height
#: (the core's start at rest), or at the pantograph's mean static working height over the
#: analysed stretch ("static": the static force then holds there, not at the start).
GROUND_SPRINGS = ("start", "static")
#: The evaluated quantities, in the order of the table.
METRICS = ("mean", "std", "stat_max", "stat_min", "max", "min", "uplift_mm",
           "loss_of_contact_pct")
#: Unit and label of each quantity.
LABELS = {"mean": "mean [N]", "std": "standard deviation [N]",
          "stat_max": "statistical max, mean + 3 std [N]",
          "stat_min": "statistical min, mean - 3 std [N]", "max": "max [N]", "min": "min [N]",
          "uplift_mm": "uplift at the steady arm [mm]",
          "loss_of_contact_pct": "loss of contact [%]"}
#: The reference ranges (low, high), both included, by train speed [km/h].
RANGES: Mapping[int, Mapping[str, tuple[float, float]]] = {
    250: {"mean": (110.0, 120.0), "std": (26.0, 31.0), "stat_max": (190.0, 210.0),
          "stat_min": (20.0, 40.0), "max": (175.0, 210.0), "min": (50.0, 75.0),
          "uplift_mm": (48.0, 55.0), "loss_of_contact_pct": (0.0, 0.0)},
    300: {"mean": (110.0, 120.0), "std": (32.0, 40.0), "stat_max": (210.0, 230.0),
          "stat_min": (-5.0, 20.0), "max": (190.0, 225.0), "min": (30.0, 55.0),
          "uplift_mm": (55.0, 65.0), "loss_of_contact_pct": (0.0, 0.0)},
}

Array = NDArray[np.float64]


def ranges_for(speed_kmh: float) -> Mapping[str, tuple[float, float]] | None:
    """The reference ranges at `speed_kmh`, or None if the standard gives none there."""
    for speed, ranges in RANGES.items():
        if abs(speed_kmh - speed) < 1e-9:
            return ranges
    return None


def speed_key(speed_kmh: float) -> str:
    """How a speed keys the results and the JSON: 250.0 -> "250"."""
    return f"{speed_kmh:g}"


def middle_supports(n_spans: int) -> tuple[int, int]:
    """First and last support (counted from 0) of the analysed stretch: the two middle spans
    for an even count (10 spans: supports 4 to 6, spans 5 and 6 as the 10-span reference model
    is analysed), the middle span for an odd one. Far from both anchors and from the run's
    start, so neither the start-up transient nor the ends enter the statistics."""
    n = check.integer("n_spans", n_spans, 1)
    half = n // 2
    return (half - 1, half + 1) if n % 2 == 0 else (half, half + 1)


@dataclass(frozen=True)
class Statistics:
    """One passage over the analysed stretch.

    Attributes:
        mean, std, max, min: of the 20 Hz low-passed contact force [N] (std: population).
        stat_max, stat_min: mean +/- 3 std [N].
        uplift_mm: largest upward displacement at a support of the stretch [mm].
        loss_of_contact_pct: share of the stretch's records with no contact force [%].
        samples: records in the stretch.
        stretch: the stretch [m from the first support], both ends included.
    """

    mean: float
    std: float
    stat_max: float
    stat_min: float
    max: float
    min: float
    uplift_mm: float
    loss_of_contact_pct: float
    samples: int
    stretch: tuple[float, float]

    def as_dict(self) -> dict[str, float]:
        """The evaluated quantities (``METRICS``) as a plain dict."""
        return {m: float(getattr(self, m)) for m in METRICS}


def passage_of(result: RunResult | SimResult) -> RunResult:
    """The FE passage of a result: a ``RunResult`` as it is, a ``SimResult``'s ``passage``
    (refused for a run on the lumped catenary, which has no positions nor supports)."""
    if isinstance(result, RunResult):
        return result
    passage = getattr(result, "passage", None)
    if not isinstance(passage, RunResult):
        raise InputError("result", type(result).__name__, "the EN 50318 evaluation needs an FE "
                         "passage (a run on an FE catenary: Scenario(catenary=...)), got a "
                         f"{type(result).__name__} without one")
    return passage


def filtered_force(result: RunResult | SimResult, phase: str = "causal") -> Array:
    """The contact force low-passed at 20 Hz (the core's filter, started at the first record's
    value) [N]: forward (`phase` "causal"), or forward then back over the reversed output
    ("zero": no phase lag; the back pass starts at the forward pass's last value)."""
    run = passage_of(result)
    check_phase(phase)
    forward = _core.low_pass(run.contact_force, run.sample_time)
    if phase == "causal":
        return forward
    return np.ascontiguousarray(_core.low_pass(forward[::-1].copy(), run.sample_time)[::-1])


def check_phase(phase: object, field: str = "phase") -> str:
    """Refuses a filter phase other than ``FILTER_PHASES``, naming `field`."""
    if phase not in FILTER_PHASES:
        raise InputError(field, phase, f"{field} must be one of {', '.join(FILTER_PHASES)}, "
                         f"got {phase!r}")
    return str(phase)


def statistics(result: RunResult | SimResult, stretch: tuple[float, float], *,
               phase: str = "causal") -> Statistics:
    """The EN 50318 statistics of `result` (an FE passage: ``fe.simulate``'s, or the
    ``SimResult`` of a scenario on an FE catenary) over the records with a position in
    `stretch` [m], both ends included, of the force filtered with `phase`
    (``filtered_force``)."""
    result = passage_of(result)
    a, b = check.finite("stretch[0]", stretch[0]), check.finite("stretch[1]", stretch[1])
    if b <= a:
        raise InputError("stretch", stretch, f"the stretch must end after it starts, got "
                         f"{a:g}-{b:g} m")
    # _core.metrics picks its samples by its first array: given the positions, it windows by
    # position. Its loss of contact counts raw forces <= 0, here a penalty force of 0.
    try:
        m = _core.metrics(result.position, filtered_force(result, phase), result.contact_force,
                          0.0, a, b)
    except InputError as err:
        if err.field in ("t_from", "t_to"):
            raise InputError("stretch", stretch, f"no record has its position in the stretch "
                             f"{a:g}-{b:g} m") from None
        raise
    tol = 1e-9 * max(1.0, abs(a), abs(b))
    inside = (result.support_x >= a - tol) & (result.support_x <= b + tol)
    if not inside.any():
        raise InputError("stretch", stretch, f"no support lies in the stretch {a:g}-{b:g} m, "
                         "so there is no steady-arm uplift to evaluate")
    uplift = 1e3 * float(np.max(result.support_uplift[:, inside]))
    return Statistics(mean=m["mean"], std=m["std"], stat_max=m["stat_max"],
                      stat_min=m["stat_min"], max=m["max"], min=m["min"], uplift_mm=uplift,
                      loss_of_contact_pct=m["loss_of_contact_pct"], samples=m["samples"],
                      stretch=(a, b))


@dataclass(frozen=True, eq=False)
class SpeedResult:
    """The evaluation at one speed.

    Attributes:
        speed_kmh: the train speed [km/h].
        statistics: the evaluated quantities.
        ranges: the reference ranges at this speed (None where the standard gives none).
        result: the passage.
        phase: the 20 Hz filter's phase ("causal" or "zero").
    """

    speed_kmh: float
    statistics: Statistics
    ranges: Mapping[str, tuple[float, float]] | None
    result: RunResult
    phase: str = "causal"

    @property
    def in_range(self) -> dict[str, bool] | None:
        """Per quantity, whether it lies in its range (ends included)."""
        if self.ranges is None:
            return None
        values = self.statistics.as_dict()
        return {m: bool(lo <= values[m] <= hi) for m, (lo, hi) in self.ranges.items()}

    @property
    def filtered(self) -> Array:
        """The passage's 20 Hz low-passed contact force [N], every record."""
        return filtered_force(self.result, self.phase)


def evaluate(result: RunResult | SimResult, speed_kmh: float, supports: tuple[int, int], *,
             phase: str = "causal") -> SpeedResult:
    """One passage (a ``RunResult``, or the ``SimResult`` of a scenario on an FE catenary)
    evaluated over the stretch between supports ``supports[0]`` and ``supports[1]`` (counted
    from 0), its force filtered with `phase`, and held against the ranges at `speed_kmh`."""
    result = passage_of(result)
    if result.diverged_at is not None:
        raise RuntimeError(f"the run diverged at t = {result.diverged_at:.6g} s: its record "
                           "stops there, so there is nothing to hold against the standard")
    i, j = _supports(supports, result.support_x.shape[0] - 1)
    stretch = (float(result.support_x[i]), float(result.support_x[j]))
    speed = check.finite("speed_kmh", speed_kmh)
    return SpeedResult(speed, statistics(result, stretch, phase=phase), ranges_for(speed), result,
                       check_phase(phase))


def _supports(supports: object, n_spans: int) -> tuple[int, int]:
    first, last = check.pair("supports", supports, "(first, last) support indices")
    i = check.integer("supports[0]", first, 0, n_spans - 1)
    j = check.integer("supports[1]", last, i + 1, n_spans)
    return i, j


@dataclass(frozen=True, eq=False)
class Validation:
    """The model at each speed against the reference ranges.

    Attributes:
        speeds: speed key ("250") -> its evaluation, in the order run.
        catenary, pantograph, run_settings: the data sets run (after any override).
        supports: first and last support of the analysed stretch (counted from 0).
        stretch: the analysed stretch [m from the first support].
        options: the evaluation's choices, as ``validate`` took them: ``filter_phase`` and
            ``aero_uplift`` [N s^2/m^2] (the pantograph's aerodynamic uplift c v^2 added to
            its static force at each speed).
    """

    speeds: Mapping[str, SpeedResult]
    catenary: FeCatenary
    pantograph: FePantograph
    run_settings: DataSet
    supports: tuple[int, int]
    stretch: tuple[float, float]
    options: Mapping[str, Any] = dataclasses.field(default_factory=lambda: dict(OPTIONS))

    @property
    def passed(self) -> bool:
        """Every quantity at every speed with ranges lies in its range."""
        return all(all(r.values()) for s in self.speeds.values()
                   if (r := s.in_range) is not None)

    def as_dict(self) -> dict[str, Any]:
        """Per speed key the quantities, then "ranges" and "in_range" keyed alike, and "meta"
        (the data sets' names and verified flags, the stretch)."""
        out: dict[str, Any] = {k: s.statistics.as_dict() for k, s in self.speeds.items()}
        out["ranges"] = {k: None if s.ranges is None else
                         {m: [float(lo), float(hi)] for m, (lo, hi) in s.ranges.items()}
                         for k, s in self.speeds.items()}
        out["in_range"] = {k: s.in_range for k, s in self.speeds.items()}
        out["meta"] = {
            "standard": SOURCE,
            "catenary": self.catenary.meta(), "pantograph": self.pantograph.meta(),
            "run_settings": self.run_settings.meta(),
            "supports": list(self.supports), "stretch_m": [float(x) for x in self.stretch],
            "element_length": self.catenary.element_length,
            "dt": self.run_settings.values.get("dt"),
            "samples": {k: s.statistics.samples for k, s in self.speeds.items()},
            "options": dict(self.options),
        }
        return out

    def options_text(self) -> str:
        """The evaluation's choices in words, for the report."""
        phase = self.options.get("filter_phase", "causal")
        c = float(self.options.get("aero_uplift", 0.0))
        words = ["20 Hz filter " + ("causal (forward, about 21 ms lag)" if phase == "causal"
                                    else "zero-phase (forward and back, -6 dB at 20 Hz)")]
        if c == 0.0:
            words.append("no aerodynamic uplift")
        else:
            forces = ", ".join(f"{c * (s.speed_kmh / 3.6) ** 2:.1f} N at {s.speed_kmh:g} km/h"
                               for s in self.speeds.values())
            words.append(f"aerodynamic uplift c v^2 with c = {c:g} N s^2/m^2 ({forces}) on "
                         "top of the static force")
        if self.options.get("ground_spring", "start") == "start":
            words.append("the pantograph's ground spring relaxed at its start height")
        else:
            words.append("the pantograph's ground spring relaxed at its mean static height over "
                         "the stretch (a constant "
                         f"{float(self.options.get('ground_spring_force', 0.0)):+.2f} N on the "
                         "static force)")
        return "; ".join(words)

    def to_json(self) -> str:
        """``as_dict()`` as JSON text."""
        return json.dumps(self.as_dict(), indent=2)

    def markdown(self) -> str:
        """A table: per speed our value, the range and whether it is in range."""
        sets = (self.catenary, self.pantograph, self.run_settings)
        a, b = self.stretch
        lines = [f"EN 50318:2002 validation: catenary {self.catenary.name}, pantograph "
                 f"{self.pantograph.name}, run settings {self.run_settings.name}",
                 f"contact force low-passed at 20 Hz, analysed from support {self.supports[0]} "
                 f"to support {self.supports[1]} ({a:g}-{b:g} m); ranges: {SOURCE}",
                 f"evaluation: {self.options_text()}", ""]
        head, rule = "| quantity |", "|---|"
        for s in self.speeds.values():
            head += f" {s.speed_kmh:g} km/h | range | in range |"
            rule += "---|---|---|"
        lines += [head, rule]
        for m in METRICS:
            row = f"| {LABELS[m]} |"
            for s in self.speeds.values():
                ok = s.in_range
                rng = "-" if s.ranges is None else _range_text(s.ranges[m])
                verdict = "-" if ok is None else ("yes" if ok[m] else "NO")
                row += f" {_value_text(m, getattr(s.statistics, m))} | {rng} | {verdict} |"
            lines.append(row)
        unverified = [f"{d.role} {d.name}" for d in sets if not d.verified]
        if unverified:
            lines += ["", "Not verified against their sources (meta.verified = false): "
                      + ", ".join(unverified) + ". A result in range does not validate them."]
        return "\n".join(lines)


def _value_text(metric: str, value: float) -> str:
    # A tenth of a newton or millimetre; the loss with 3 digits, so a small one is not 0.
    return f"{value:.3g}" if metric == "loss_of_contact_pct" else f"{value:.1f}"


def _range_text(r: tuple[float, float]) -> str:
    lo, hi = r
    return f"{lo:g}" if lo == hi else f"{lo:g} to {hi:g}"


def validate(catenary: FeCatenary | DataSet | Mapping[str, Any] | str | Path,
             pantograph: FePantograph | DataSet | Mapping[str, Any] | str | Path,
             speeds_kmh: Sequence[float] = (250.0, 300.0), *,
             run_settings: DataSet | Mapping[str, Any] | str | Path = "en50318",
             supports: tuple[int, int] | None = None, margin: float | None = None,
             element_length: float | None = None, dt: float | None = None,
             filter_phase: str = "causal", aero_uplift: float = 0.0,
             ground_spring: str = "start", progress: bool = False) -> Validation:
    """Runs the pantograph along the catenary at each speed and evaluates each passage as
    EN 50318 does (see the module's docstring).

    Args:
        catenary, pantograph, run_settings: data sets, dicts of values, files or bundled
            names (``pantors.fe.bundled``).
        speeds_kmh: train speeds [km/h]; the standard gives ranges at 250 and 300.
        supports: first and last support of the analysed stretch (default
            ``middle_supports(n_spans)``).
        margin: how far before the last support (the anchor) the run ends [m]; default half a
            span, which keeps the pantograph off the anchored end yet well past the stretch.
        element_length: overrides the catenary's largest element [m].
        dt: overrides the run settings' time step [s].
        filter_phase: the 20 Hz filter's phase, "causal" or "zero" (``filtered_force``).
        aero_uplift: the pantograph's aerodynamic uplift coefficient c [N s^2/m^2]: c v^2 is
            added to its static force (a moving force's force) at each speed v [m/s]; 0 (the
            default) leaves the pantograph as given.
        ground_spring: where a chain pantograph's last (ground) spring is relaxed: "start"
            (default: at its height at the start, as the core starts it at rest) or "static"
            (at its mean static height over the analysed stretch: the spring's k times that
            height less the start's is added to the static force, so the static force holds
            where the stretch is). We could not read which the standard means.
        progress: say on stderr which speed is running.

    Every run starts at the first support (the start-up transient dies out before the middle
    spans) and ends `margin` before the last one.
    """
    cat, pan = fe.catenary(catenary), fe.pantograph(pantograph)
    rs = fe.run_settings(run_settings)
    if element_length is not None:
        cat = cat.replace(element_length=element_length, why="validate(element_length=...)")
    if dt is not None:
        rs = rs.with_values({"dt": dt}, "validate(dt=...)")
    check_phase(filter_phase, "filter_phase")
    c_aero = check.non_negative("aero_uplift", aero_uplift)
    if ground_spring not in GROUND_SPRINGS:
        raise InputError("ground_spring", ground_spring, "ground_spring must be one of "
                         f"{', '.join(GROUND_SPRINGS)}, got {ground_spring!r}")
    speeds = [check.finite(f"speeds_kmh[{i}]", v) for i, v in enumerate(speeds_kmh)]
    keys = [speed_key(v) for v in speeds]
    if not speeds or len(set(keys)) != len(keys):
        raise InputError("speeds_kmh", speeds_kmh, f"speeds_kmh must hold at least one speed, "
                         f"each once, got {list(speeds_kmh)!r}")
    support_x = fe.static(cat).support_x
    n_spans = support_x.shape[0] - 1
    sel = middle_supports(n_spans) if supports is None else _supports(supports, n_spans)
    span = float(support_x[1] - support_x[0])
    gap = 0.5 * span if margin is None else check.non_negative("margin", margin)
    start, end = float(support_x[0]), float(support_x[-1]) - gap
    if end <= support_x[sel[1]]:
        raise InputError("margin", gap, f"a margin of {gap:g} m ends the run at {end:g} m, "
                         f"not past the analysed stretch's end {support_x[sel[1]]:g} m")
    spring_force = 0.0
    if ground_spring == "static":
        spring_force = ground_spring_force(cat, pan, (float(support_x[sel[0]]),
                                                      float(support_x[sel[1]])), start)
        pan = pan.replace(static_force=pan.static_force + spring_force,  # type: ignore[union-attr]
                          why=f"validate(ground_spring='static'): {spring_force:+.3g} N")
    results: dict[str, SpeedResult] = {}
    for key, v in zip(keys, speeds, strict=True):
        run = rs.with_values({"speed": v / 3.6, "start": start, "distance": end - start},
                             f"validate(): {v:g} km/h from {start:g} m to {end:g} m")
        if progress:
            print(f"  {v:g} km/h: {end - start:g} m from {start:g} m ...", file=sys.stderr,
                  flush=True)
        results[key] = evaluate(fe.simulate(cat, with_aero_uplift(pan, c_aero, v / 3.6), run), v,
                                sel, phase=filter_phase)
    return Validation(results, cat, pan, rs, sel,
                      (float(support_x[sel[0]]), float(support_x[sel[1]])),
                      {"filter_phase": filter_phase, "aero_uplift": c_aero,
                       "ground_spring": ground_spring, "ground_spring_force": spring_force})


def ground_spring_force(cat: FeCatenary, panto: FePantograph, stretch: tuple[float, float],
                        start: float) -> float:
    """The constant force [N] that moves a chain pantograph's ground spring's rest from its
    start height to its mean static height over `stretch` [m]: k_last times the mean of the
    contact wire's static height under the static force there (``fe.static`` plus
    ``fe.elasticity``) less that height at `start` [m] (the head and the frame sit a constant
    offset above the wire at rest, which cancels). A moving force has no spring: refused."""
    if isinstance(panto, MovingForce):
        raise InputError("ground_spring", "static", "ground_spring='static' needs a chain "
                         "pantograph; a moving force has no spring")
    k_last = panto.k3 if panto.k3 is not None else panto.k2
    f0 = panto.static_force
    x = np.linspace(stretch[0], stretch[1], 221)
    st = fe.static(cat)
    height = np.interp(x, st.x, st.contact_wire) + fe.elasticity(cat, x, f0)
    at_start = float(np.interp(start, st.x, st.contact_wire) + fe.elasticity(cat, [start], f0)[0])
    return float(k_last * (height.mean() - at_start))


def with_aero_uplift(pantograph: FePantograph, c: float, speed: float) -> FePantograph:
    """`pantograph` with the aerodynamic uplift c v^2 [N] (c [N s^2/m^2], speed v [m/s]) on
    top of its static force (a moving force's force); itself when c is 0."""
    if c == 0.0:
        return pantograph
    lift = c * speed * speed
    why = f"aerodynamic uplift {c:g} N s^2/m^2 at {speed:g} m/s"
    if isinstance(pantograph, MovingForce):
        return pantograph.replace(force=pantograph.force + lift, why=why)
    return pantograph.replace(static_force=pantograph.static_force + lift, why=why)
