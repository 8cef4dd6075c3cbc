"""`pantors reproduce`: Section 4 of the paper with the baselines beside it, figures and metrics."""

from __future__ import annotations

import json
import math
import time
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np

from ..errors import InputError
from ..model.actuator import Actuator
from ..model.controllers import PI, AdaptiveFtc, FixedGain, Passive
from ..model.paper import PAPER_R, paper_design
from ..model.results import SimResult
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


def paper_runs(seed: int = 0, actuator: Actuator | None = None) -> dict[str, Scenario]:
    """The paper scenario with the adaptive FTC and three baselines on the same plant, faults
    and noise: the passive pantograph (100 N), the LMI gain K1 without adaptation, and a PI;
    with the paper's ideal actuator, or `actuator`."""
    design = paper_design()
    base = Scenario.paper(controller=AdaptiveFtc(design), actuator=actuator)
    base = base.replace(noise=base.noise.replace(seed=seed))
    return {
        "adaptive FTC": base,
        "passive 100 N": base.replace(controller=Passive(100.0)),
        "fixed LMI gain K1": base.replace(controller=FixedGain.from_design(design)),
        "PI": base.replace(controller=PI_BASELINE),
    }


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
                progress: bool = False) -> list[dict[str, Any]]:
    """The metrics of `paper_runs` over the noise seeds `seeds`, per controller and window, as
    the median and the 5 % and 95 % quantiles (SPREAD_QUANTILES) over the seeds that did not
    diverge in the window. Metrics only, through ``batch_metrics`` (the core's lane kernel)."""
    base = paper_runs(seeds.start if len(seeds) else 0, actuator)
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


def trace_spread(seeds: range, actuator: Actuator | None = None, workers: int | None = None
                 ) -> list[dict[str, Any]]:
    """What needs the trace, over the noise seeds `seeds`, per controller: EN 50367 on the
    20 Hz filtered force over POST_FAULT (median [5 %, 95 %] of mean, sigma and mean - 3 sigma,
    and how many seeds pass each criterion) and the recovery time (``recovery_rows``: how many
    seeds recover, and the median and largest time of those that do). Runs ``simulate`` in
    small chunks, so the traces never pile up."""
    base = paper_runs(seeds.start if len(seeds) else 0, actuator)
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
              seeds: int = SPREAD_SEEDS) -> Reproduction:
    """Runs the paper scenario and the baselines, with the paper's ideal actuator and with
    REALISTIC_ACTUATOR, writes the PNGs, metrics.md and metrics.json into `out`, and returns
    what it made (`results`, `rows` and `recovery` are the ideal actuator's, as in the paper;
    the realistic variant is in the files). Beside seed `seed`'s tables it publishes the seed
    spread over seeds `seed` .. `seed + seeds - 1` (``seed_spread``; 0 skips it)."""
    if isinstance(seeds, bool) or not isinstance(seeds, int) or seeds < 0:
        raise InputError("seeds", seeds, f"--seeds must be a whole number >= 0, got {seeds!r}")
    start = time.perf_counter()
    out.mkdir(parents=True, exist_ok=True)
    results, results_limited = paper_results(seed, progress)
    adaptive = results["adaptive FTC"]
    panels = {"adaptive FTC": adaptive, "passive 100 N": results["passive 100 N"]}
    figures = {
        "fig2_displacements.png": plots.plot_displacements(
            panels, title="Displacements of the masses (paper Fig. 2, with the passive run)"),
        "fig3_velocities.png": plots.plot_velocities(
            panels, title="Velocities of the masses (paper Fig. 3, with the passive run)"),
        "fig4_contact_force.png": plots.plot_contact_force(
            panels, t_min=0.5, title="Contact force (paper Fig. 4)"),
        "contact_force_all_controllers.png": plots.plot_contact_force_panels(
            results, t_min=0.5, title="Contact force, four controllers, ideal actuator"),
        "contact_force_realistic_actuator.png": plots.plot_contact_force_panels(
            results_limited, t_min=0.5,
            title=f"Contact force, four controllers, actuator {_describe(REALISTIC_ACTUATOR)}"),
        "effort_realistic_actuator.png": plots.plot_effort(
            results_limited, t_min=0.5, title="Commanded and delivered force, actuator "
            f"{_describe(REALISTIC_ACTUATOR)}"),
        "adaptive_parameters.png": plots.plot_adaptive(adaptive),
    }
    files = []
    for name, fig in figures.items():
        plots.save(fig, out / name)
        plots.plt.close(fig)
        files.append(out / name)
    payload = metrics_payload(results, results_limited, seed, seeds, progress)
    (out / "metrics.md").write_text(metrics_markdown(payload, results, results_limited))
    (out / "metrics.json").write_text(json.dumps(payload, indent=2))
    files += [out / "metrics.md", out / "metrics.json"]
    return Reproduction(results, payload["rows"], payload["recovery"], files,
                        time.perf_counter() - start, payload)


def paper_results(seed: int = 0, progress: bool = False
                  ) -> tuple[dict[str, SimResult], dict[str, SimResult]]:
    """The runs of `paper_runs(seed)` with the ideal actuator and with REALISTIC_ACTUATOR."""
    scenarios = paper_runs(seed)
    limited = paper_runs(seed, REALISTIC_ACTUATOR)
    runs = simulate_batch([*scenarios.values(), *limited.values()], progress=progress, chunk=1)
    return (dict(zip(scenarios.keys(), runs[:len(scenarios)], strict=True)),
            dict(zip(limited.keys(), runs[len(scenarios):], strict=True)))


def metrics_payload(results: dict[str, SimResult], results_limited: dict[str, SimResult],
                    seed: int = 0, seeds: int = SPREAD_SEEDS,
                    progress: bool = False) -> dict[str, Any]:
    """What metrics.json holds: seed `seed`'s rows and recovery times for both actuators, and
    (if `seeds` > 0) the spread over `seeds` noise seeds from `seed` on (``seed_spread``)."""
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
    if seeds > 0:
        payload["spread_seeds"] = {"first": spread_seeds.start, "count": len(spread_seeds),
                                   "quantiles": list(SPREAD_QUANTILES),
                                   "source": "batch_metrics"}
        payload["spread"] = seed_spread(spread_seeds, progress=progress)
        payload["trace_spread"] = trace_spread(spread_seeds)
        payload["realistic_actuator"]["spread"] = seed_spread(
            spread_seeds, REALISTIC_ACTUATOR, progress=progress)
    return payload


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
    return ("# pantors reproduce: Section 4 of the paper\n\n"
            "Scenario: 360 km/h, span 65 m, kc1 = kc0 = 7000 N/m, bc1 = bc0 = 240 N s/m, "
            f"deltas 1, noise power 100 (Ts = 0.01 s, seed {seed}), rho(t) 1 -> 0.2 over "
            "10-10.2 s, f = 20 sin(3t) N, y_r = 100 N, x0 = [0, 0, 0, 0, 1], RK4 dt = "
            f"{dt:g} s.\n"
            f"LMI design (Lemma 2) at uncertainty scale {design.uncertainty_scale:g} with "
            f"Q = I, R = {PAPER_R:g} (the default, chosen by `pantors study faults`). "
            f"Metrics windows: before the fault {PRE_FAULT[0]:g}-{PRE_FAULT[1]:g} s, after it "
            f"{POST_FAULT[0]:g}-{POST_FAULT[1]:g} s.\n\n"
            "## The paper's ideal actuator\n\n"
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
