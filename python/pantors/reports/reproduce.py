"""`pantors reproduce`: Section 4 of the paper with the baselines beside it, figures and metrics."""

from __future__ import annotations

import json
import math
import time
from dataclasses import dataclass
from pathlib import Path
from typing import Any, Literal

import numpy as np

from ..errors import InputError
from ..model.actuator import Actuator
from ..model.controllers import PI, AdaptiveFtc, FixedGain, Passive
from ..model.paper import PAPER_R, paper_design
from ..model.results import SimResult
from ..model.sampling import Sampling, Sensors
from ..model.scenario import Scenario
from ..model.simulate import simulate_batch
from ..studies.study import batch_metrics
from . import plots
from .en50367 import SOURCE

#: Windows of the metrics table [s]: before the fault (after the start-up transient) and after.
PRE_FAULT = (5.0, 10.0)
POST_FAULT = (15.0, 20.0)
#: PI baseline: u = 100 N + 0.5 e + 5 chi (a hand-tuned, well-damped PI on the contact force).
PI_BASELINE = PI(kp=0.5, ki=5.0, u0=100.0)
METRIC_COLUMNS = ("mean", "std", "min", "max", "stat_min", "stat_max", "loss_of_contact_pct",
                  "rms_error", "u_rms", "u_peak", "delivered_rms", "delivered_peak", "limited_pct")
#: The variant's actuator: +/-300 N, 2 kN/s, 10 ms lag (Actuator.realistic; README says why).
REALISTIC_ACTUATOR = Actuator.realistic()
#: Noise seeds of the seed spread published beside the single-seed tables (``--seeds``).
SPREAD_SEEDS = 50
#: The quantiles of the seed spread: 5 %, median, 95 % (numpy's default, linear interpolation).
SPREAD_QUANTILES = (0.05, 0.5, 0.95)


#: Where a variant's runs start: the paper's x0 = [0, 0, 0, 0, 1] (the frame 1 m off), or the
#: closed loop's static operating point (``pantors.studies.sampling.operating_point``).
STARTS = ("paper", "operating-point")


@dataclass(frozen=True)
class RunVariant:
    """How `reproduce` changes the paper's runs: the controllers as sampled firmware
    (``sampling``; None: continuous, the paper's) and where the runs start (``start``: "paper",
    the paper's x0, or "operating-point", the closed loop's static state). The passive
    pantograph has no firmware: it is never sampled, only started where the others are.
    ``RunVariant()`` is the paper's runs (every function here treats it as ``variant=None``)."""

    sampling: Sampling | None = None
    start: Literal["paper", "operating-point"] = "paper"

    def __post_init__(self) -> None:
        if self.sampling is not None and not isinstance(self.sampling, Sampling):
            raise InputError("sampling", self.sampling, "sampling must be a Sampling or None, "
                             f"got {type(self.sampling).__name__}")
        if self.start not in STARTS:
            raise InputError("start", self.start, f"start must be one of {', '.join(STARTS)}, "
                             f"got {self.start!r}")
        if self.sampling is not None:  # its period and delay against the paper's step dt
            Scenario.paper(controller=Passive(100.0)).replace(sampling=self.sampling)

    @property
    def is_paper(self) -> bool:
        """Whether this is the paper's runs unchanged (continuous, from the paper's x0)."""
        return self.sampling is None and self.start == "paper"

    def apply(self, scenario: Scenario) -> Scenario:
        """`scenario` with this variant: sampled (unless its controller is the passive one)
        and started at this variant's start."""
        changes: dict[str, Any] = {}
        if self.sampling is not None and not isinstance(scenario.controller, Passive):
            changes["sampling"] = self.sampling
        if self.start == "operating-point":
            from ..studies.sampling import operating_point  # it imports this module

            changes["x0"] = operating_point(scenario)
        return scenario.replace(**changes) if changes else scenario

    @property
    def adc_bits(self) -> int | None:
        """The bits of ``Sensors.adc`` if the sensors are that ADC, None if they are perfect
        (raises for other sensors: say them with ``sampling.sensors``)."""
        sensors = Sensors() if self.sampling is None else self.sampling.sensors
        if sensors == Sensors():
            return None
        for bits in range(1, 33):
            if sensors == Sensors.adc(bits):
                return bits
        raise ValueError("the sensors are not Sensors.adc(bits)")

    def _sensors_label(self) -> str:
        try:
            bits = self.adc_bits
        except ValueError:
            return "sensors as given"
        return "exact readings" if bits is None else f"{bits}-bit ADC"

    @property
    def sampling_label(self) -> str:
        """How the controllers run: "continuous" or "sampled 1000 Hz, delay 0 ms, f64, exact
        readings"."""
        s = self.sampling
        if s is None:
            return "continuous"
        return (f"sampled {s.rate_hz:g} Hz, delay {1e3 * s.delay:g} ms, {s.precision}, "
                + self._sensors_label())

    @property
    def label(self) -> str:
        """A short name for titles: "sampled 1000 Hz, delay 0 ms, f64, exact readings, from
        the operating point"."""
        return self.sampling_label + (", from the operating point"
                                      if self.start == "operating-point"
                                      else ", from the paper's x0")

    def to_payload(self, runs: dict[str, Scenario]) -> dict[str, Any]:
        """What metrics.json says of the variant, with the x0 and the sampled controllers of
        its `runs` (``paper_runs(variant=self)``)."""
        s = self.sampling
        try:
            bits: int | str | None = self.adc_bits
        except ValueError:
            bits = "custom"
        return {"label": self.label,
                "sample_rate_hz": None if s is None else s.rate_hz,
                "period_s": None if s is None else s.period,
                "delay_s": None if s is None else s.delay,
                "precision": None if s is None else s.precision,
                "adc_bits": bits,
                "sampling": None if s is None else s.to_core(),
                "start": self.start, "x0": list(next(iter(runs.values())).x0),
                "sampled_controllers": [k for k, v in runs.items() if v.sampling is not None]}


def _variant(variant: RunVariant | None) -> RunVariant | None:
    """None for the paper's runs (None or a variant that changes nothing)."""
    if variant is not None and not isinstance(variant, RunVariant):
        raise InputError("variant", variant, "variant must be a RunVariant or None, got "
                         f"{type(variant).__name__}")
    return None if variant is None or variant.is_paper else variant


@dataclass
class Reproduction:
    """What `reproduce` made: the runs, the metrics rows and the files written."""

    results: dict[str, SimResult]
    rows: list[dict[str, Any]]
    recovery: list[dict[str, Any]]
    files: list[Path]
    seconds: float
    #: The metrics.json payload (seed-0 rows and the seed spread, both actuators).
    metrics: dict[str, Any] | None = None


def paper_runs(seed: int = 0, actuator: Actuator | None = None, *,
               variant: RunVariant | None = None) -> dict[str, Scenario]:
    """The paper scenario with the adaptive FTC and three baselines on the same plant, faults
    and noise: the passive pantograph (100 N), the LMI gain K1 without adaptation, and a PI;
    with the paper's ideal actuator, or `actuator`; changed by `variant` (``RunVariant``)."""
    design = paper_design()
    base = Scenario.paper(controller=AdaptiveFtc(design), actuator=actuator)
    base = base.replace(noise=base.noise.replace(seed=seed))
    runs = {
        "adaptive FTC": base,
        "passive 100 N": base.replace(controller=Passive(100.0)),
        "fixed LMI gain K1": base.replace(controller=FixedGain.from_design(design)),
        "PI": base.replace(controller=PI_BASELINE),
    }
    variant = _variant(variant)
    return runs if variant is None else {k: variant.apply(v) for k, v in runs.items()}


def metrics_rows(results: dict[str, SimResult]) -> list[dict[str, Any]]:
    """One row per controller and window."""
    rows = []
    for name, res in results.items():
        for label, (a, b) in (("before fault", PRE_FAULT), ("after fault", POST_FAULT)):
            row: dict[str, Any] = {"controller": name, "window": f"{label} [{a:g}, {b:g}] s",
                                   "diverged_at": res.diverged_at}
            if res.diverged and (res.diverged_at or 0.0) < b:
                row.update({c: None for c in METRIC_COLUMNS})
            else:
                row.update({c: getattr(res.metrics(a, b), c) for c in METRIC_COLUMNS})
            rows.append(row)
    return rows


#: Band [N] around the reference within which the span-averaged force counts as recovered.
RECOVERY_BAND = 10.0


def recovery_rows(results: dict[str, SimResult]) -> list[dict[str, Any]]:
    """Per controller: seconds from the fault onset until the contact force averaged over one
    span passage stays within RECOVERY_BAND of the reference (None: never)."""
    return [{"controller": name, "band_N": RECOVERY_BAND,
             "recovery_s": res.recovery_time(RECOVERY_BAND)} for name, res in results.items()]


def recovery_table(rows: list[dict[str, Any]]) -> str:
    """The recovery times as a markdown table."""
    lines = [f"| controller | recovery to +/-{RECOVERY_BAND:g} N (span-averaged F_c) [s] |",
             "|---|---|"]
    for r in rows:
        v = "never" if r["recovery_s"] is None else f"{r['recovery_s']:.2f}"
        lines.append(f"| {r['controller']} | {v} |")
    return "\n".join(lines)


def markdown_table(rows: list[dict[str, Any]]) -> str:
    """The metrics as a markdown table (forces in N, loss of contact and time limited in %)."""
    head = ["controller", "window", "mean [N]", "std [N]", "min [N]", "max [N]",
            "mean-3s [N]", "mean+3s [N]", "loss of contact [%]", "RMS error [N]", "u RMS [N]",
            "u peak [N]", "delivered RMS [N]", "delivered peak [N]", "actuator limited [%]"]
    lines = ["| " + " | ".join(head) + " |", "|" + "---|" * len(head)]
    for r in rows:
        vals = ["diverged" if r[c] is None else f"{r[c]:.2f}" for c in METRIC_COLUMNS]
        lines.append(f"| {r['controller']} | {r['window']} | " + " | ".join(vals) + " |")
    return "\n".join(lines)


def en50367_table(results: dict[str, SimResult], window: tuple[float, float]) -> str:
    """Each run's 20 Hz filtered contact force over `window` against EN 50367 (AC lines)."""
    head = ["controller", "mean [N]", "sigma [N]", "mean-3 sigma [N]", "Fm [N]",
            "mean <= Fm", "sigma <= 0.3 Fm", "mean-3 sigma > 0"]
    lines = ["| " + " | ".join(head) + " |", "|" + "---|" * len(head)]
    for name, res in results.items():
        if res.diverged:
            lines.append(f"| {name} | diverged |" + " |" * (len(head) - 2))
            continue
        a = res.assess_en50367(*window)
        m = a.metrics
        verdicts = " | ".join("pass" if c.passed else "FAIL" for c in a.criteria)
        lines.append(f"| {name} | {m.mean:.1f} | {m.std:.1f} | {m.stat_min:.1f} | "
                     f"{a.target_mean:.1f} | {verdicts} |")
    return "\n".join(lines)


def seed_spread(seeds: range, actuator: Actuator | None = None, workers: int | None = None,
                progress: bool = False, *, variant: RunVariant | None = None
                ) -> list[dict[str, Any]]:
    """The metrics of `paper_runs` over the noise seeds `seeds`, per controller and window, as
    the median and the 5 % and 95 % quantiles (SPREAD_QUANTILES) over the seeds that did not
    diverge in the window. Metrics only, through ``batch_metrics`` (the core's lane kernel)."""
    base = paper_runs(seeds.start if len(seeds) else 0, actuator, variant=variant)
    items = [({"controller": name, "seed": s}, sc.replace(noise=sc.noise.replace(seed=s)))
             for name, sc in base.items() for s in seeds]
    windows = {"before fault": PRE_FAULT, "after fault": POST_FAULT}
    table = batch_metrics(items, windows, workers=workers, progress=progress)
    out = []
    for name in base:
        mine = [r for r in table.rows if r["controller"] == name]
        for label, (a, b) in windows.items():
            row: dict[str, Any] = {"controller": name, "window": f"{label} [{a:g}, {b:g}] s",
                                   "seeds": len(mine)}
            finite = [r for r in mine if not math.isnan(r[f"{label}.mean"])]
            row["diverged"] = len(mine) - len(finite)
            for q, key in zip(SPREAD_QUANTILES, ("p5", "median", "p95"), strict=True):
                row[key] = {c: (float(np.quantile([r[f"{label}.{c}"] for r in finite], q))
                                if finite else None) for c in METRIC_COLUMNS}
            out.append(row)
    return out


def spread_table(rows: list[dict[str, Any]]) -> str:
    """The seed spread as a markdown table: median [5 %, 95 %] per metric."""
    head = ["controller", "window", "seeds", "mean [N]", "std [N]", "min [N]", "max [N]",
            "mean-3s [N]", "mean+3s [N]", "loss of contact [%]", "RMS error [N]", "u RMS [N]",
            "u peak [N]", "delivered RMS [N]", "delivered peak [N]", "actuator limited [%]"]
    lines = ["| " + " | ".join(head) + " |", "|" + "---|" * len(head)]
    for r in rows:
        vals = ["diverged" if r["median"][c] is None else
                f"{r['median'][c]:.2f} [{r['p5'][c]:.2f}, {r['p95'][c]:.2f}]"
                for c in METRIC_COLUMNS]
        runs = str(r["seeds"]) + (f" ({r['diverged']} diverged)" if r["diverged"] else "")
        lines.append(f"| {r['controller']} | {r['window']} | {runs} | " + " | ".join(vals) + " |")
    return "\n".join(lines)


#: Scenarios per simulate_batch call of ``trace_spread`` (their traces are dropped after it).
_TRACE_CHUNK = 8


def trace_spread(seeds: range, actuator: Actuator | None = None, workers: int | None = None,
                 *, variant: RunVariant | None = None) -> list[dict[str, Any]]:
    """What needs the trace, over the noise seeds `seeds`, per controller: EN 50367 on the
    20 Hz filtered force over POST_FAULT (median [5 %, 95 %] of mean, sigma and mean - 3 sigma,
    and how many seeds pass each criterion) and the recovery time (``recovery_rows``: how many
    seeds recover, and the median and largest time of those that do). Runs ``simulate`` in
    small chunks, so the traces never pile up."""
    base = paper_runs(seeds.start if len(seeds) else 0, actuator, variant=variant)
    out = []
    for name, sc in base.items():
        en: list[tuple[float, float, float, list[bool]]] = []
        rec: list[float | None] = []
        runs = [sc.replace(noise=sc.noise.replace(seed=s)) for s in seeds]
        for i in range(0, len(runs), _TRACE_CHUNK):
            for res in simulate_batch(runs[i:i + _TRACE_CHUNK], workers=workers,
                                      progress=False):
                rec.append(res.recovery_time(RECOVERY_BAND))
                if res.diverged:
                    continue
                a = res.assess_en50367(*POST_FAULT)
                en.append((a.metrics.mean, a.metrics.std, a.metrics.stat_min,
                           [c.passed for c in a.criteria]))
        row: dict[str, Any] = {"controller": name, "seeds": len(runs),
                               "diverged": len(runs) - len(en)}
        for q, key in zip(SPREAD_QUANTILES, ("p5", "median", "p95"), strict=True):
            row[key] = {c: (float(np.quantile([e[j] for e in en], q)) if en else None)
                        for j, c in enumerate(("mean", "sigma", "mean_minus_3sigma"))}
        row["passed"] = [sum(e[3][k] for e in en) for k in range(len(en[0][3]))] if en else []
        done = [t for t in rec if t is not None]
        row["recovery"] = {"band_N": RECOVERY_BAND, "recovered": len(done),
                           "median_s": float(np.median(done)) if done else None,
                           "max_s": max(done) if done else None}
        out.append(row)
    return out


def trace_spread_tables(rows: list[dict[str, Any]]) -> str:
    """``trace_spread`` as two markdown tables: EN 50367, then the recovery."""
    head = ["controller", "seeds", "mean [N]", "sigma [N]", "mean-3 sigma [N]",
            "mean <= Fm", "sigma <= 0.3 Fm", "mean-3 sigma > 0"]
    lines = ["| " + " | ".join(head) + " |", "|" + "---|" * len(head)]
    for r in rows:
        vals = [("diverged" if r["median"][c] is None else
                 f"{r['median'][c]:.1f} [{r['p5'][c]:.1f}, {r['p95'][c]:.1f}]")
                for c in ("mean", "sigma", "mean_minus_3sigma")]
        ok = [f"{n} of {r['seeds'] - r['diverged']} pass" for n in r["passed"]]
        lines.append(f"| {r['controller']} | {r['seeds']} | " + " | ".join(vals + ok) + " |")
    rec = [f"| controller | seeds | recovered to +/-{RECOVERY_BAND:g} N | median [s] | "
           "largest [s] |", "|---|---|---|---|---|"]
    for r in rows:
        v = r["recovery"]
        t = ["-" if v[k] is None else f"{v[k]:.2f}" for k in ("median_s", "max_s")]
        rec.append(f"| {r['controller']} | {r['seeds']} | {v['recovered']} | {t[0]} | {t[1]} |")
    return "\n".join(lines) + "\n\n" + "\n".join(rec)


def _spread_intro(seeds: range) -> str:
    return (f"Over noise seeds {seeds.start}-{seeds.stop - 1} ({len(seeds)} runs per "
            "controller; metrics only, through `batch_metrics`): median [5 %, 95 %].")


def en50367_rows(results: dict[str, SimResult], window: tuple[float, float]
                 ) -> list[dict[str, Any]]:
    """What `en50367_table` shows, as data: per run, the 20 Hz filtered force's mean, sigma and
    mean - 3 sigma over `window`, Fm and each criterion's verdict (None: diverged)."""
    rows = []
    for name, res in results.items():
        row: dict[str, Any] = {"controller": name}
        if res.diverged:
            row.update(mean=None, sigma=None, mean_minus_3sigma=None, Fm=None, passed=None)
        else:
            a = res.assess_en50367(*window)
            row.update(mean=a.metrics.mean, sigma=a.metrics.std,
                       mean_minus_3sigma=a.metrics.stat_min, Fm=a.target_mean,
                       passed={c.name: c.passed for c in a.criteria})
        rows.append(row)
    return rows


def _describe(a: Actuator) -> str:
    lag = "" if a.time_constant is None else f", lag {a.time_constant:g} s"
    rate = "" if a.rate_max is None else f", {a.rate_max:g} N/s"
    return f"{a.u_min:g} to {a.u_max:g} N{rate}{lag}"


def reproduce(out: Path, seed: int = 0, progress: bool = True,
              seeds: int = SPREAD_SEEDS, *, variant: RunVariant | None = None) -> Reproduction:
    """Runs the paper scenario and the baselines, with the paper's ideal actuator and with
    REALISTIC_ACTUATOR, writes the PNGs, metrics.md and metrics.json into `out`, and returns
    what it made (`results`, `rows` and `recovery` are the ideal actuator's, as in the paper;
    the realistic variant is in the files). Beside seed `seed`'s tables it publishes the seed
    spread over seeds `seed` .. `seed + seeds - 1` (``seed_spread``; 0 skips it). `variant`
    (``RunVariant``) runs the controllers as sampled firmware and/or from another start; the
    files say it (their titles, metrics.md's header, metrics.json's "variant")."""
    if isinstance(seeds, bool) or not isinstance(seeds, int) or seeds < 0:
        raise InputError("seeds", seeds, f"--seeds must be a whole number >= 0, got {seeds!r}")
    variant = _variant(variant)
    start = time.perf_counter()
    out.mkdir(parents=True, exist_ok=True)
    results, results_limited = paper_results(seed, progress, variant=variant)
    adaptive = results["adaptive FTC"]
    panels = {"adaptive FTC": adaptive, "passive 100 N": results["passive 100 N"]}
    # The figures leave out the start-up from the paper's x0 (the frame 1 m off), and say so;
    # from the operating point there is none to leave out.
    t_min = 0.0 if variant is not None and variant.start == "operating-point" else 0.5

    def tail(runs: dict[str, SimResult]) -> str:
        """The variant and the runs that diverged, under a figure's title."""
        if variant is None:
            return ""
        gone = [f"{k} at {1e3 * r.diverged_at:.3g} ms" for k, r in runs.items()
                if r.diverged_at is not None]
        return f"\n{variant.label}" + ("; diverged: " + ", ".join(gone) if gone else "")

    figures = {
        "fig2_displacements.png": plots.plot_displacements(
            panels, title="Displacements of the masses (paper Fig. 2, with the passive run)"
            + tail(panels)),
        "fig3_velocities.png": plots.plot_velocities(
            panels, title="Velocities of the masses (paper Fig. 3, with the passive run)"
            + tail(panels)),
        "fig4_contact_force.png": plots.plot_contact_force(
            panels, t_min=t_min, title="Contact force (paper Fig. 4)" + tail(panels)),
        "contact_force_all_controllers.png": plots.plot_contact_force_panels(
            results, t_min=t_min, title="Contact force, four controllers, ideal actuator"
            + tail(results)),
        "contact_force_realistic_actuator.png": plots.plot_contact_force_panels(
            results_limited, t_min=t_min,
            title=f"Contact force, four controllers, actuator {_describe(REALISTIC_ACTUATOR)}"
            + tail(results_limited)),
        "effort_realistic_actuator.png": plots.plot_effort(
            results_limited, t_min=t_min, title="Commanded and delivered force, actuator "
            f"{_describe(REALISTIC_ACTUATOR)}" + tail(results_limited)),
        "adaptive_parameters.png": plots.plot_adaptive(
            adaptive, title="Adaptive estimates and the actuator's loss of effectiveness"
            + tail({"adaptive FTC": adaptive})),
    }
    files = []
    for name, fig in figures.items():
        plots.save(fig, out / name)
        plots.plt.close(fig)
        files.append(out / name)
    payload = metrics_payload(results, results_limited, seed, seeds, progress, variant=variant)
    (out / "metrics.md").write_text(metrics_markdown(payload, results, results_limited))
    (out / "metrics.json").write_text(json.dumps(payload, indent=2))
    files += [out / "metrics.md", out / "metrics.json"]
    return Reproduction(results, payload["rows"], payload["recovery"], files,
                        time.perf_counter() - start, payload)


def paper_results(seed: int = 0, progress: bool = False, *, variant: RunVariant | None = None
                  ) -> tuple[dict[str, SimResult], dict[str, SimResult]]:
    """The runs of `paper_runs(seed, variant=variant)` with the ideal actuator and with
    REALISTIC_ACTUATOR."""
    scenarios = paper_runs(seed, variant=variant)
    limited = paper_runs(seed, REALISTIC_ACTUATOR, variant=variant)
    runs = simulate_batch([*scenarios.values(), *limited.values()], progress=progress, chunk=1)
    return (dict(zip(scenarios.keys(), runs[:len(scenarios)], strict=True)),
            dict(zip(limited.keys(), runs[len(scenarios):], strict=True)))


def metrics_payload(results: dict[str, SimResult], results_limited: dict[str, SimResult],
                    seed: int = 0, seeds: int = SPREAD_SEEDS,
                    progress: bool = False, *, variant: RunVariant | None = None
                    ) -> dict[str, Any]:
    """What metrics.json holds: seed `seed`'s rows and recovery times for both actuators, and
    (if `seeds` > 0) the spread over `seeds` noise seeds from `seed` on (``seed_spread``); with
    a `variant` (the one `results` ran with), what it is ("variant", ``RunVariant.to_payload``)
    and the spreads run with it."""
    variant = _variant(variant)
    design = paper_design()
    spread_seeds = range(seed, seed + seeds)
    payload: dict[str, Any] = {
        "seed": seed, "lmi_uncertainty_scale": design.uncertainty_scale,
        "windows": {"before_fault": PRE_FAULT, "after_fault": POST_FAULT},
        "rows": metrics_rows(results), "recovery": recovery_rows(results),
        "en50367": en50367_rows(results, POST_FAULT),
        "realistic_actuator": {"actuator": REALISTIC_ACTUATOR.to_core(),
                               "rows": metrics_rows(results_limited),
                               "recovery": recovery_rows(results_limited),
                               "en50367": en50367_rows(results_limited, POST_FAULT)}}
    if variant is not None:
        payload["variant"] = variant.to_payload(paper_runs(seed, variant=variant))
    if seeds > 0:
        payload["spread_seeds"] = {"first": spread_seeds.start, "count": len(spread_seeds),
                                   "quantiles": list(SPREAD_QUANTILES),
                                   "source": "batch_metrics"}
        payload["spread"] = seed_spread(spread_seeds, progress=progress, variant=variant)
        payload["trace_spread"] = trace_spread(spread_seeds, variant=variant)
        payload["realistic_actuator"]["spread"] = seed_spread(
            spread_seeds, REALISTIC_ACTUATOR, progress=progress, variant=variant)
    return payload


def _vector(values: list[float]) -> str:
    return "[" + ", ".join(f"{v:.6g}" for v in values) + "]"


def variant_markdown(variant: dict[str, Any]) -> str:
    """metrics.md's paragraph on the variant (metrics.json's "variant")."""
    if variant["sample_rate_hz"] is None:
        how = "The controllers run continuously (the paper's reading)"
    else:
        adc = variant["adc_bits"]
        sensors = ("exact readings" if adc is None else "sensors as given in metrics.json"
                   if adc == "custom" else f"a {adc}-bit ADC over each signal's span "
                   "(`Sensors.adc`)")
        sampled = variant["sampled_controllers"]
        how = (f"The controllers ({', '.join(sampled)}) run as sampled firmware at "
               f"{variant['sample_rate_hz']:g} Hz (period {1e3 * variant['period_s']:g} ms), "
               f"delay {1e3 * variant['delay_s']:g} ms, {variant['precision']}, {sensors}; "
               "each command is held until the next and the drive holds 0 N until the first "
               "arrives. The passive pantograph has no firmware: it runs continuously, 100 N")
    start = ("from the closed loop's static operating point "
             "(`pantors.studies.sampling.operating_point`)"
             if variant["start"] == "operating-point" else "from the paper's x0")
    return f"**Variant: {variant['label']}.** {how}; every run starts {start}, x0 = " \
        f"{_vector(variant['x0'])}."


def metrics_markdown(payload: dict[str, Any], results: dict[str, SimResult],
                     results_limited: dict[str, SimResult]) -> str:
    """metrics.md: the seed's tables, each with the seed spread beside it (if computed)."""
    seed = payload["seed"]
    design = paper_design()
    dt = results["adaptive FTC"].scenario.dt
    lim = payload["realistic_actuator"]
    spread = ideal_spread = limited_spread = trace_spread_md = ""
    if "spread" in payload:
        s = payload["spread_seeds"]
        spread_seeds = range(s["first"], s["first"] + s["count"])
        spread = _spread_intro(spread_seeds)
        ideal_spread = f"{spread}\n\n" + spread_table(payload["spread"]) + "\n\n"
        limited_spread = (f"{spread} The loop saturates and is chaotic: one seed's figures are "
                          "one draw.\n\n" + spread_table(lim["spread"]) + "\n\n")
        trace_spread_md = (f"Over noise seeds {spread_seeds.start}-{spread_seeds.stop - 1} "
                           "(`simulate`, the trace): EN 50367 as above, median [5 %, 95 %], "
                           "and the recovery time.\n\n"
                           + trace_spread_tables(payload["trace_spread"]) + "\n\n")
    variant = payload.get("variant")
    x0 = "[0, 0, 0, 0, 1]" if variant is None else _vector(variant["x0"])
    return ("# pantors reproduce: Section 4 of the paper\n\n"
            "Scenario: 360 km/h, span 65 m, kc1 = kc0 = 7000 N/m, bc1 = bc0 = 240 N s/m, "
            f"deltas 1, noise power 100 (Ts = 0.01 s, seed {seed}), rho(t) 1 -> 0.2 over "
            f"10-10.2 s, f = 20 sin(3t) N, y_r = 100 N, x0 = {x0}, RK4 dt = "
            f"{dt:g} s.\n"
            f"LMI design (Lemma 2) at uncertainty scale {design.uncertainty_scale:g} with "
            f"Q = I, R = {PAPER_R:g} (the default, chosen by `pantors study faults`). "
            f"Metrics windows: before the fault {PRE_FAULT[0]:g}-{PRE_FAULT[1]:g} s, after it "
            f"{POST_FAULT[0]:g}-{POST_FAULT[1]:g} s.\n\n"
            + ("" if variant is None else variant_markdown(variant) + "\n\n")
            + "## The paper's ideal actuator\n\n"
            f"Seed {seed}:\n\n"
            + markdown_table(payload["rows"]) + "\n\n" + ideal_spread
            + recovery_table(payload["recovery"]) + "\n\n"
            f"EN 50367 ({SOURCE}), contact force low-passed at 20 Hz, "
            f"{POST_FAULT[0]:g}-{POST_FAULT[1]:g} s, seed {seed}:\n\n"
            + en50367_table(results, POST_FAULT) + "\n\n" + trace_spread_md
            + f"## A realistic actuator: {_describe(REALISTIC_ACTUATOR)}, anti-windup on\n\n"
            f"Seed {seed}:\n\n"
            + markdown_table(lim["rows"]) + "\n\n" + limited_spread
            + recovery_table(lim["recovery"]) + "\n\n"
            f"EN 50367, 20 Hz filtered, {POST_FAULT[0]:g}-{POST_FAULT[1]:g} s, seed {seed}:\n\n"
            + en50367_table(results_limited, POST_FAULT) + "\n")
