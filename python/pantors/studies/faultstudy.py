"""`pantors study faults`: where does adaptation pay off?

The paper's adaptive FTC against the same LMI design without adaptation (the fixed gain K1),
LQR with integral action, a PI and the passive pantograph, over fault kinds and severities,
noise seeds and LMI designs (uncertainty scale and weights). Every run goes through
``batch_metrics`` (metrics only), so the study scales.

Fault kinds (from ``T_FAULT`` on, on the paper's plant, noise and reference):
- loss of effectiveness as a step, a ramp over 2 s, and an oscillating rho(t) at 0.5 and 3 Hz;
- bias as a step, and as sinusoids of growing amplitude and frequency;
- a step of both at once.
"""

from __future__ import annotations

import itertools
import math
from collections.abc import Iterator
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np

from .. import _checks as check
from ..lmi import LmiInfeasibleError, design_lmi
from ..model.controllers import PI, AdaptiveFtc, Controller, FixedGain, Passive
from ..model.faults import FaultProfile
from ..model.paper import BRYSON_DT
from ..model.params import PantographParams
from ..model.scenario import Scenario
from .study import BatchMetrics, batch_metrics

#: When every fault starts [s], and the metrics windows [s] around it.
T_FAULT = 10.0
BEFORE = (5.0, 10.0)
AFTER = (15.0, 20.0)
#: The LMI designs: uncertainty scales, and the weights (Q, R) of (21).
SCALES = (0.3, 0.5, 0.7, 0.9, 0.93)
WEIGHTS: dict[str, tuple[Any, Any]] = {"Bryson": (None, None), "Q=I, R=1e-4": (np.eye(5), 1e-4)}
#: RK4 step of every run [s]: the one the stiffest design of the study (scale 0.9, Bryson)
#: allows from the paper's x0. The default design would run at PAPER_DT (5e-5 s) too.
STUDY_DT = BRYSON_DT


def _oscillating_rho(freq_hz: float, mean: float = 0.6, amp: float = 0.3,
                     t_end: float = 20.0) -> FaultProfile:
    """rho(t) = mean + amp sin(2 pi f (t - T_FAULT)) from T_FAULT on, 1 before, as linear
    breakpoints 40 per period (within 0.3 % of the sine)."""
    period = 1.0 / freq_hz
    times = np.arange(T_FAULT, t_end + period / 40, period / 40)
    values = mean + amp * np.sin(2 * np.pi * freq_hz * (times - T_FAULT))
    return FaultProfile(rho_times=(0.0, T_FAULT, *times.tolist()),
                        rho_values=(1.0, 1.0, *values.tolist()))


def fault_kinds() -> dict[tuple[str, str], FaultProfile]:
    """(kind, severity) -> the fault."""
    t = T_FAULT
    kinds: dict[tuple[str, str], FaultProfile] = {}
    for r in (0.8, 0.5, 0.2):
        kinds[("rho step", f"rho {r:g}")] = FaultProfile.step(t, r)
        kinds[("rho ramp", f"rho {r:g}")] = FaultProfile(rho_times=(0.0, t, t + 2.0),
                                                          rho_values=(1.0, 1.0, r))
    for f in (0.5, 3.0):
        kinds[("rho oscillating", f"0.6 +/- 0.3 at {f:g} Hz")] = _oscillating_rho(f)
    for b in (10.0, 30.0, 60.0):
        kinds[("bias step", f"{b:g} N")] = FaultProfile.step(t, 1.0, bias=b)
    for amp, omega in ((20.0, 3.0), (50.0, 3.0), (50.0, 20.0)):
        kinds[("bias sinusoid", f"{amp:g} N at {omega:g} rad/s")] = _bias_sinusoid_from(
            t, amp, omega)
    kinds[("both", "rho 0.5 + 30 N")] = FaultProfile.step(t, 0.5, bias=30.0)
    return kinds


def _bias_sinusoid_from(t: float, amp: float, omega: float) -> FaultProfile:
    """A bias amp sin(omega (t' - t)) from t on: a sinusoid times a hold step, written as the
    sinusoid's own breakpoints (50 per period, linear) so it starts at t exactly."""
    period = 2 * np.pi / omega
    times = np.arange(t, 20.0 + period / 50, period / 50)
    values = amp * np.sin(omega * (times - t))
    return FaultProfile(bias_times=(0.0, t, *times.tolist()),
                        bias_values=(0.0, 0.0, *values.tolist()))


@dataclass(frozen=True)
class Design:
    """One LMI design of the study: its scale, its weights' name, and its controllers."""

    scale: float
    weights: str
    adaptive: AdaptiveFtc
    fixed: FixedGain


def designs(params: PantographParams, scales: tuple[float, ...] = SCALES,
            weights: dict[str, tuple[Any, Any]] | None = None) -> list[Design]:
    """The LMI designs of every scale and weight set that Lemma 2 can solve."""
    out = []
    for (name, (q, r)), s in itertools.product((weights or WEIGHTS).items(), scales):
        try:
            d = design_lmi(params, uncertainty_scale=s, Q=q, R=r)
        except LmiInfeasibleError:
            continue
        out.append(Design(s, name, AdaptiveFtc(d), FixedGain.from_design(d)))
    return out


def baselines(params: PantographParams) -> dict[str, Controller]:
    """The controllers that do not depend on the LMI design."""
    return {"LQR-I": FixedGain.lqr(params), "PI": PI(kp=0.5, ki=5.0, u0=100.0),
            "passive 100 N": Passive(100.0)}


def scenarios(seeds: int = 3, design_list: list[Design] | None = None,
              faults: dict[tuple[str, str], FaultProfile] | None = None
              ) -> Iterator[tuple[dict[str, Any], Scenario]]:
    """(labels, scenario) of the whole study, lazily: every fault, controller and seed."""
    params = PantographParams.paper()
    base = Scenario.paper(dt=STUDY_DT, record_every=round(1e-3 / STUDY_DT))
    ds = designs(params) if design_list is None else design_list
    fs = fault_kinds() if faults is None else faults
    controllers: list[tuple[dict[str, Any], Controller]] = []
    for d in ds:
        pair: tuple[tuple[str, Controller], ...] = (("adaptive FTC", d.adaptive),
                                                    ("fixed LMI gain", d.fixed))
        for kind, c in pair:
            controllers.append(({"controller": kind, "design scale": d.scale,
                                 "design weights": d.weights}, c))
    for name, b in baselines(params).items():
        controllers.append(({"controller": name, "design scale": math.nan,
                             "design weights": "-"}, b))
    for (kind, severity), fault in fs.items():
        for labels, ctrl in controllers:
            for seed in range(seeds):
                sc = base.replace(fault=fault, controller=ctrl,
                                  noise=base.noise.replace(seed=seed))
                yield ({"fault": kind, "severity": severity, **labels, "seed": seed}, sc)


def run_fault_study(out: Path, seeds: int = 3, workers: int | None = None,
                    progress: bool = True, quick: bool = False) -> tuple[BatchMetrics, Path]:
    """Runs the study into `out`: study.csv (every run), summary.md (the answer) and the
    figures. `quick` keeps one design per weight set and two faults (for tests)."""
    n = check.integer("seeds", seeds, 1)
    params = PantographParams.paper()
    if quick:
        ds = designs(params, scales=(0.5,))
        fs = dict(itertools.islice(fault_kinds().items(), 2))
    else:
        ds, fs = designs(params), fault_kinds()
    out.mkdir(parents=True, exist_ok=True)
    study = list(scenarios(n, ds, fs))
    table = batch_metrics(study, {"before": BEFORE, "after": AFTER}, workers=workers,
                          progress=progress, checkpoint=out / "study.ckpt")
    table.to_pandas().to_csv(out / "study.csv", index=False)
    (out / "study.ckpt").unlink()
    summary = out / "summary.md"
    summary.write_text(summary_markdown(table))
    write_figures(table, out / "figures")
    return table, summary


def _design_names(df: Any) -> Any:
    """Each row's LMI design as "scale / weights" ("-" for the baselines)."""
    return np.where(df["design weights"] == "-", "-",
                    df["design scale"].map(lambda s: f"{s:g}") + " / " + df["design weights"])


#: The metrics of the study's figures, in both windows.
FIGURE_METRICS = ("std", "loss_of_contact_pct", "u_rms")


def write_figures(table: BatchMetrics, out: Path) -> list[Path]:
    """The study's figures into `out`, for each of FIGURE_METRICS in both windows. No figure
    pools designs: the ten LMI designs do not behave alike, and one "adaptive FTC" box over all
    of them would hide the best one behind the worst.

    - ``distribution_<metric>.png``: one box per controller and design, each over every fault
      and seed (the title says so);
    - ``heatmap_<metric>.png``: the median over seeds per fault (rows) and controller and
      design (columns), written in the cells;
    - ``<metric>_vs_design_scale.png`` (with more than one scale): one panel per fault, one line
      per controller and weight set, median and 5-95 % band over seeds.
    """
    from ..reports import plots

    df = table.to_pandas()
    design = _design_names(df)
    df["fault"] = df["fault"] + ": " + df["severity"]
    df["design"] = design
    df["controller, design"] = np.where(design == "-", df["controller"],
                                        df["controller"] + " " + design)
    out.mkdir(parents=True, exist_ok=True)
    files = []

    def keep(fig: Any, name: str) -> None:
        path = out / plots.file_name(name)
        plots.save(fig, path)
        plots.plt.close(fig)
        files.append(path)

    lmi = df[df["design weights"] != "-"]
    for window in ("after", "before"):
        for metric in FIGURE_METRICS:
            col = f"{window}.{metric}"
            keep(plots.plot_study_distribution(df[["controller", "design", "fault", "seed", col]],
                                               col, pool=["fault"]),
                 f"distribution_{col}.png")
            keep(plots.plot_study_heatmap(df[["controller, design", "fault", "seed", col]],
                                          "controller, design", "fault", col),
                 f"heatmap_{col}.png")
            if lmi["design scale"].nunique() > 1:
                keep(plots.plot_study_axis(
                    lmi[["controller", "design scale", "design weights", "fault", "seed", col]],
                    "design scale", col, facet="fault"), f"{col}_vs_design_scale.png")
    return files


def summary_markdown(table: BatchMetrics) -> str:
    """The answer: per fault, the median (over seeds) after-fault std, loss of contact and u
    RMS of each controller and design; and where adaptation beats its own fixed gain."""
    df = table.to_pandas()
    df["design"] = _design_names(df)
    keys = ["fault", "severity", "controller", "design"]
    med = df.groupby(keys, sort=False)[["after.std", "after.loss_of_contact_pct",
                                        "after.u_rms", "diverged"]].median()
    lines = ["# pantors study faults: where does adaptation pay off?\n",
             f"{len(df)} runs; metrics over {AFTER[0]:g}-{AFTER[1]:g} s after a fault at "
             f"{T_FAULT:g} s; medians over seeds.\n",
             "| fault | severity | controller | design (scale / weights) | std [N] | "
             "loss of contact [%] | u RMS [N] | diverged |", "|---|---|---|---|---|---|---|---|"]
    for (fault, sev, ctrl, design), r in med.iterrows():
        lines.append(f"| {fault} | {sev} | {ctrl} | {design} | {r['after.std']:.1f} | "
                     f"{r['after.loss_of_contact_pct']:.2f} | {r['after.u_rms']:.0f} | "
                     f"{'yes' if r['diverged'] else ''} |")
    # Adaptation against its own fixed gain, design by design.
    lines += ["", "## Adaptive FTC minus its own fixed gain (same design), median over seeds",
              "", "| fault | severity | design | d std [N] | d loss of contact [pp] |",
              "|---|---|---|---|---|"]
    for (fault, sev, design), part in df[df["design"] != "-"].groupby(
            ["fault", "severity", "design"], sort=False):
        a = part[part["controller"] == "adaptive FTC"]
        f = part[part["controller"] == "fixed LMI gain"]
        if len(a) and len(f):
            d_std = a["after.std"].median() - f["after.std"].median()
            loss = "after.loss_of_contact_pct"
            d_loss = a[loss].median() - f[loss].median()
            lines.append(f"| {fault} | {sev} | {design} | {d_std:+.2f} | {d_loss:+.2f} |")
    best = med.reset_index().sort_values("after.std").groupby(["fault", "severity"],
                                                               sort=False).head(1)
    lines += ["", "## Lowest after-fault std per fault", "",
              "| fault | severity | controller | design | std [N] |", "|---|---|---|---|---|"]
    for _, r in best.iterrows():
        lines.append(f"| {r['fault']} | {r['severity']} | {r['controller']} | {r['design']} | "
                     f"{r['after.std']:.1f} |")
    return "\n".join(lines) + "\n"
