"""`pantors reproduce`: Section 4 of the paper with the baselines beside it, figures and metrics."""

from __future__ import annotations

import json
import time
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from . import plots
from .actuator import Actuator
from .controllers import PI, AdaptiveFtc, FixedGain, Passive
from .en50367 import SOURCE
from .paper import PAPER_R, paper_design
from .results import SimResult
from .scenario import Scenario
from .simulate import simulate_batch

#: Windows of the metrics table [s]: before the fault (after the start-up transient) and after.
PRE_FAULT = (5.0, 10.0)
POST_FAULT = (15.0, 20.0)
#: PI baseline: u = 100 N + 0.5 e + 5 chi (a hand-tuned, well-damped PI on the contact force).
PI_BASELINE = PI(kp=0.5, ki=5.0, u0=100.0)
METRIC_COLUMNS = ("mean", "std", "min", "max", "stat_min", "stat_max", "loss_of_contact_pct",
                  "rms_error", "u_rms", "u_peak", "applied_rms", "applied_peak", "limited_pct")
#: The variant's actuator: +/-300 N, 2 kN/s, 10 ms lag (Actuator.realistic; README says why).
REALISTIC_ACTUATOR = Actuator.realistic()


@dataclass
class Reproduction:
    """What `reproduce` made: the runs, the metrics rows and the files written."""

    results: dict[str, SimResult]
    rows: list[dict[str, Any]]
    recovery: list[dict[str, Any]]
    files: list[Path]
    seconds: float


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


def _describe(a: Actuator) -> str:
    lag = "" if a.time_constant is None else f", lag {a.time_constant:g} s"
    rate = "" if a.rate_max is None else f", {a.rate_max:g} N/s"
    return f"{a.u_min:g} to {a.u_max:g} N{rate}{lag}"


def reproduce(out: Path, seed: int = 0, progress: bool = True) -> Reproduction:
    """Runs the paper scenario and the baselines, with the paper's ideal actuator and with
    REALISTIC_ACTUATOR, writes the PNGs, metrics.md and metrics.json into `out`, and returns
    what it made (`results`, `rows` and `recovery` are the ideal actuator's, as in the paper;
    the realistic variant is in the files)."""
    start = time.perf_counter()
    out.mkdir(parents=True, exist_ok=True)
    scenarios = paper_runs(seed)
    limited = paper_runs(seed, REALISTIC_ACTUATOR)
    runs = simulate_batch([*scenarios.values(), *limited.values()], progress=progress, chunk=1)
    results = dict(zip(scenarios.keys(), runs[:len(scenarios)], strict=True))
    results_limited = dict(zip(limited.keys(), runs[len(scenarios):], strict=True))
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
    rows = metrics_rows(results)
    rows_limited = metrics_rows(results_limited)
    recovery = recovery_rows(results)
    recovery_limited = recovery_rows(results_limited)
    design = paper_design()
    md = ("# pantors reproduce: Section 4 of the paper\n\n"
          f"Scenario: 360 km/h, span 65 m, kc1 = kc0 = 7000 N/m, bc1 = bc0 = 240 N s/m, deltas 1, "
          f"noise power 100 (Ts = 0.01 s, seed {seed}), rho(t) 1 -> 0.2 over 10-10.2 s, "
          f"f = 20 sin(3t) N, y_r = 100 N, x0 = [0, 0, 0, 0, 1], RK4 dt = "
          f"{adaptive.scenario.dt:g} s.\n"
          f"LMI design (Lemma 2) at uncertainty scale {design.uncertainty_scale:g} with "
          f"Q = I, R = {PAPER_R:g} (the default, chosen by `pantors study faults`). "
          f"Metrics windows: before the fault {PRE_FAULT[0]:g}-{PRE_FAULT[1]:g} s, after it "
          f"{POST_FAULT[0]:g}-{POST_FAULT[1]:g} s.\n\n"
          "## The paper's ideal actuator\n\n"
          + markdown_table(rows) + "\n\n" + recovery_table(recovery) + "\n\n"
          f"EN 50367 ({SOURCE}), contact force low-passed at 20 Hz, "
          f"{POST_FAULT[0]:g}-{POST_FAULT[1]:g} s:\n\n"
          + en50367_table(results, POST_FAULT) + "\n\n"
          f"## A realistic actuator: {_describe(REALISTIC_ACTUATOR)}, anti-windup on\n\n"
          + markdown_table(rows_limited) + "\n\n" + recovery_table(recovery_limited) + "\n\n"
          f"EN 50367, 20 Hz filtered, {POST_FAULT[0]:g}-{POST_FAULT[1]:g} s:\n\n"
          + en50367_table(results_limited, POST_FAULT) + "\n")
    (out / "metrics.md").write_text(md)
    (out / "metrics.json").write_text(json.dumps(
        {"seed": seed, "lmi_uncertainty_scale": design.uncertainty_scale,
         "windows": {"before_fault": PRE_FAULT, "after_fault": POST_FAULT}, "rows": rows,
         "recovery": recovery,
         "realistic_actuator": {"actuator": REALISTIC_ACTUATOR.to_core(), "rows": rows_limited,
                                "recovery": recovery_limited}},
        indent=2))
    files += [out / "metrics.md", out / "metrics.json"]
    return Reproduction(results, rows, recovery, files, time.perf_counter() - start)
