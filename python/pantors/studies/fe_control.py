"""`pantors study fe-control`: which controllers meet EN 50367 on the FE catenary at 300, 330
and 360 km/h, before and after the paper's fault, with a realistic actuator, and if none does,
what limits them.

Conditions (each chosen value says why):
- Lines: the controllers are designed on ``DESIGN_LINE`` (its mean static stiffness at the
  contact is the reduced catenary of the model-based designs) and run on it and on
  ``TEST_LINE``, a data set they were not designed on, each lengthened to ``N_SPANS`` spans,
  with the "typical" irregular wires of ``pantors study catenary`` (seed s draws the wires and
  the noise).
- The actuator: ``Actuator.realistic()`` (+/-300 N, 2 kN/s, 10 ms lag), with the paper's fault
  (rho 1 -> 0.2 over 0.2 s, the bias 20 sin(3 t) N) starting as the pantograph passes
  ``FAULT_SUPPORT`` spans; the paper's noise.
- The reference y_r = ``REFERENCE_SHARE`` Fm(v), Fm EN 50367's mean-force curve (chosen: 10 %
  under it, so that the criterion mean <= Fm is not decided by the noise).
- Every controller starts from the static state the passive pantograph holds at y_r: its
  offset u0 is set so that its command there is y_r (a firmware's calibration at power-on);
  the adaptive FTC has no offset and starts from its Section 4 estimates.
- Windows: ``BEFORE`` and ``AFTER``, stretches of three spans on either side of the fault.

Controllers: the paper's four (passive at y_r, PI, the fixed LMI gain K1, the adaptive FTC;
designed on the paper's lumped catenary), and five designed here on the reduced FE catenary
(the paper's two-mass pantograph on a spring of the design line's mean static stiffness):
- the paper's adaptive FTC on an LMI design (Lemma 2) whose plant is that reduced catenary,
  the stiffness's swing along the span as its periodic part (kc1);
- an LQR state feedback on the measured head and frame states with the integral of the force
  error (no stiffness variation);
- an LQG (``ObserverFeedback.lqg``): the same cost, on an estimate from the head and frame
  positions and the load cell only (a Kalman filter on the reduced model with the actuator's
  lag and a disturbance force on the head), the velocities not measured;
- the span-periodic feedforward on the LQR (``SpanFeedforward``, harmonics 1-3 of the span
  frequency, learning on the contact force at the head);
- and the same feedforward behind an ideal actuator (no limits: what the limits cost it).

What limits them, per passage and window: the share of the contact force's variance above the
frequency the actuator can reach at the force's own amplitude (its rate limit R over
2 pi sqrt(2) sigma, or its lag's corner 1 / (2 pi tau), whichever is lower), the share that
repeats span by span (what a span-periodic controller can learn at most), and, for the ideal
actuator's feedforward, the rate its command needs (99th percentile of |du/dt|) against R.
"""

from __future__ import annotations

import functools
import math
from collections.abc import Iterator
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np

from .. import _checks as check
from ..fe import catenary
from ..fe.en50318 import statistics
from ..fe.solve import span_elasticity, static
from ..model.actuator import Actuator
from ..model.controllers import (
    PI,
    AdaptiveFtc,
    FixedGain,
    ObserverFeedback,
    Passive,
    SpanFeedforward,
)
from ..model.faults import FaultProfile
from ..model.paper import PAPER_R, paper_design
from ..model.scenario import Scenario
from ..model.simulate import simulate, simulate_batch
from ..reports.en50367 import target_mean_force
from ..reports.reproduce import PI_BASELINE
from .catenary import LEVELS, spread, with_en50367

#: The line the model-based controllers are designed on, and the one they are tested on.
DESIGN_LINE = "simple_55m"
TEST_LINE = "set_60m"
#: Spans of each line (chosen: room for two three-span windows, a fault between them and a
#: run-in of two spans for the learning).
N_SPANS = 12
#: Where the passage starts, in spans from the first support (chosen: half a span, off the
#: anchor's first span).
START_SPANS = 0.5
#: The windows, in supports from the first: three spans before the fault, three after it.
BEFORE = (2, 5)
AFTER = (6, 9)
#: Where the fault starts, in spans (the ramp of 0.2 s lies before AFTER at every speed).
FAULT_SUPPORT = 5.2
#: The passage ends this far past AFTER [m].
RUN_OUT = 10.0
SPEEDS_KMH = (300.0, 330.0, 360.0)
#: y_r as a share of EN 50367's Fm (module docs).
REFERENCE_SHARE = 0.9
#: The irregularity level of the wires (``pantors study catenary``'s).
LEVEL = "typical"
#: The FE step [s] (EN 50318's run settings).
DT = 2e-4
#: The LQR's control weight R [1/N^2] on xbar' Q xbar + R u^2, Q Bryson's
#: (``FixedGain.lqr``; chosen on the design line at 360 km/h, seed 0, before the fault: 1e-4
#: holds the actuator at a limit 93 % of the time (std 74.2 N), 1e-3 45 % (76.6 N), 1e-2
#: never but does no better than the passive pantograph (84.4 N against 84.0 N)).
LQR_R = 1e-3
#: The input weight R [1/N^2] of the LMI design on the reduced catenary (chosen: the paper
#: design's, with its Q. On the design line at 360 km/h, seed 0, R = 1e-4, 1e-3 and 0.1 all hold
#: the actuator at a limit 100 % of the time (std 145, 174 and 72 N before the fault, with
#: 79, 71 and 48 % loss of contact); 1e-2 and 1 fail numerically in Clarabel).
LMI_R = PAPER_R
#: The feedforward's harmonics of the span frequency and settling time [s] (chosen: the three
#: lowest, whose rates the actuator can deliver at tens of newtons; 1 s is two spans at
#: 360 km/h).
FF_HARMONICS = (1, 2, 3)
FF_TIME_CONSTANT = 1.0
CONTROLLERS = ("passive", "PI", "fixed LMI gain K1", "adaptive FTC",
               "adaptive FTC, reduced catenary", "LQR, reduced catenary",
               "LQG, reduced catenary", "span feedforward", "span feedforward, ideal actuator")
#: The smoke run (CI): one speed, the design line, four controllers, one seed.
QUICK = {"speeds": (360.0,), "lines": (DESIGN_LINE,),
         "controllers": ("passive", "LQR, reduced catenary", "LQG, reduced catenary",
                         "span feedforward")}
#: Seeds a run may ask for (the wires' levels hold for these: ``pantors study catenary``).
MAX_SEEDS = 40


def line(name: str) -> Any:
    """A study line: the bundled data set with ``N_SPANS`` spans."""
    return catenary(name).replace(n_spans=N_SPANS, why="pantors study fe-control: room for "
                                  "two windows, the fault and a run-in")


@dataclass(frozen=True)
class Reduced:
    """The reduced catenary the model-based controllers are designed on: the design line's
    mean static stiffness at the contact [N/m] over a middle span, and half its swing along
    the span [N/m] (the LMI design's periodic part kc1)."""

    stiffness: float
    swing: float

    @classmethod
    def of(cls, name: str = DESIGN_LINE) -> Reduced:
        """From the bundled line's static elasticity along its middle span."""
        e = np.asarray(span_elasticity(catenary(name), 100.0).elasticity)
        return cls(float(1.0 / np.mean(e)), float((1.0 / e.min() - 1.0 / e.max()) / 2.0))

    def params(self, base: Any, span_length: float) -> Any:
        """`base` (PantographParams) on this catenary without its variation: the LQR's and
        LQG's model."""
        return base.replace(kc0=self.stiffness, kc1=0.0, span_length=span_length)

    def lmi_design(self, base: Any, span_length: float) -> Any:
        """Lemma 2 on `base`'s pantograph on this catenary, its swing as the periodic part
        (kc1; bc1 the paper's), at uncertainty scale 1 with the paper design's weights."""
        return _lmi_design(base.replace(kc0=self.stiffness, kc1=self.swing,
                                        span_length=span_length))


@functools.lru_cache(maxsize=4)
def _lmi_design(params: Any) -> Any:
    from ..lmi import design_lmi
    from ..model.paper import PAPER_Q

    return design_lmi(params, uncertainty_scale=1.0, Q=PAPER_Q, R=LMI_R)


def _static_state(cat: Any, start: float, reference: float) -> np.ndarray:
    """xbar at rest on `cat` at `start` [m] under `reference` [N]: the passage's first
    record (one step of the passive pantograph)."""
    sc = Scenario(controller=Passive(reference), reference=reference, catenary=cat,
                  start=start, t_end=DT, dt=DT, record_every=1, fault=FaultProfile.none())
    return np.asarray(simulate(sc).states[0])


def controllers(base: Scenario, cat: Any, reduced: Reduced, start: float,
                reference: float) -> dict[str, tuple[Any, Actuator | None]]:
    """Each controller of ``CONTROLLERS`` (with its actuator) for a passage of `base`'s
    pantograph on `cat` from `start` [m] at y_r = `reference` [N]."""
    xs = _static_state(cat, start, reference)
    act = Actuator.realistic()
    k1 = FixedGain.from_design(paper_design())
    design_params = reduced.params(base.params, cat.span_length)
    lqr = FixedGain.lqr(design_params, R=LQR_R)

    def calibrated(g: FixedGain) -> FixedGain:
        return FixedGain(g.K, u0=reference - float(g.K @ xs))

    lqr = calibrated(lqr)

    def feedforward(actuator: Actuator | None) -> SpanFeedforward:
        return SpanFeedforward.design(lqr, design_params, start=start, harmonics=FF_HARMONICS,
                                      time_constant=FF_TIME_CONSTANT, actuator=actuator,
                                      reference=reference)

    return {
        "passive": (Passive(reference), act),
        "PI": (PI(PI_BASELINE.kp, PI_BASELINE.ki, u0=reference), act),
        "fixed LMI gain K1": (calibrated(k1), act),
        "adaptive FTC": (AdaptiveFtc(paper_design()), act),
        "adaptive FTC, reduced catenary": (AdaptiveFtc(reduced.lmi_design(
            base.params, cat.span_length)), act),
        "LQR, reduced catenary": (lqr, act),
        "LQG, reduced catenary": (ObserverFeedback.lqg(
            design_params, reference=reference, static_state=xs, actuator=act,
            control_weight=LQR_R), act),
        "span feedforward": (feedforward(act), act),
        "span feedforward, ideal actuator": (feedforward(None), None),
    }


def windows(cat: Any) -> dict[str, tuple[float, float]]:
    """The before and after stretches [m]."""
    span = cat.span_length
    return {"before": (BEFORE[0] * span, BEFORE[1] * span),
            "after": (AFTER[0] * span, AFTER[1] * span)}


def scenarios(seeds: int, speeds: tuple[float, ...] = SPEEDS_KMH,
              lines: tuple[str, ...] = (DESIGN_LINE, TEST_LINE),
              controllers_: tuple[str, ...] = CONTROLLERS,
              ) -> Iterator[tuple[dict[str, Any], Scenario]]:
    """(labels, scenario) for every seed, line, speed and controller."""
    from ..reports.reproduce import paper_runs

    reduced = Reduced.of()
    for seed in range(seeds):
        base = paper_runs(seed)["passive 100 N"]
        for name in lines:
            cat = line(name).replace(irregularity=LEVELS[LEVEL].replace(seed=seed),
                                     why=f"pantors study fe-control: {LEVEL} wires, seed {seed}")
            span = cat.span_length
            start = START_SPANS * span
            end = AFTER[1] * span + RUN_OUT
            for speed in speeds:
                v = speed / 3.6
                reference = REFERENCE_SHARE * target_mean_force(speed)
                t_fault = (FAULT_SUPPORT * span - start) / v
                fault = FaultProfile.paper().replace(rho_times=(0.0, t_fault, t_fault + 0.2))
                steps = math.ceil((end - start) / v / DT)
                at_speed = base.replace(params=base.params.replace(speed=v))
                made = controllers(at_speed, cat, reduced, start, reference)
                for cname in controllers_:
                    ctrl, act = made[cname]
                    labels = {"controller": cname, "line": name, "speed_kmh": speed,
                              "seed": seed}
                    yield labels, base.replace(
                        controller=ctrl, actuator=act, reference=reference, catenary=cat,
                        params=base.params.replace(speed=v), fault=fault, dt=DT,
                        record_every=1, start=start, t_end=steps * DT)


def variance_shares(force: np.ndarray, position: np.ndarray, dt: float, span: float,
                    reach_hz: float, top_hz: float = 20.0) -> tuple[float, float]:
    """Of the variance of a window's force [N] sampled every `dt` [s] at `position` [m]: the
    share above `reach_hz` (by its periodogram), and the share at the harmonics of the span
    `span` [m] up to `top_hz` (the least-squares fit of cos and sin of k 2 pi x / span: what
    repeats span by span)."""
    f = force - force.mean()
    var = float(f.var())
    if var <= 0.0 or f.size < 4:
        return 0.0, 0.0
    spec = np.abs(np.fft.rfft(f))[1:] ** 2
    freq = np.fft.rfftfreq(f.size, dt)[1:]
    above = float(spec[freq > reach_hz].sum() / spec.sum())
    speed = float(np.ptp(position)) / (dt * (f.size - 1))
    k_max = max(1, int(top_hz * span / speed))
    phase = 2.0 * np.pi * position / span
    basis = np.column_stack([g(k * phase) for k in range(1, k_max + 1) for g in (np.cos, np.sin)])
    coef, *_ = np.linalg.lstsq(basis, f, rcond=None)
    return above, float(np.var(basis @ coef) / var)


def reach_frequency(actuator: Actuator, std: float) -> float:
    """The frequency [Hz] up to which the actuator can deliver a sinusoid as large as a force of
    std `std` [N] (amplitude sqrt(2) std): its rate limit's R / (2 pi sqrt(2) std), or its
    lag's corner 1 / (2 pi tau), whichever is lower."""
    out = math.inf
    if actuator.rate_max is not None and std > 0.0:
        out = actuator.rate_max / (2.0 * math.pi * math.sqrt(2.0) * std)
    if actuator.time_constant is not None:
        out = min(out, 1.0 / (2.0 * math.pi * actuator.time_constant))
    return out


def passage_rows(labels: dict[str, Any], sc: Scenario, res: Any) -> list[dict[str, Any]]:
    """A passage's rows, one per window: EN 50318's figures of the 20 Hz filtered contact
    force, the control effort and what limits the controller."""
    rows = []
    cat = sc.catenary
    assert cat is not None  # the study's scenarios all run on an FE line
    x = np.asarray(res.passage.position)
    realistic = Actuator.realistic()
    for wname, (a, b) in windows(cat).items():
        row: dict[str, Any] = {**labels, "window": wname, "diverged": bool(res.diverged)}
        if res.diverged:
            rows.append(row)
            continue
        st = statistics(res, (a, b))
        m = (x >= a) & (x <= b)
        t = np.asarray(res.time)[m]
        eff = res.metrics(float(t[0]), float(t[-1]), filtered=True)
        force = np.asarray(res.contact_force_filtered)[m]
        reach = reach_frequency(realistic, float(st.std))
        above, periodic = variance_shares(force, x[m], sc.dt * sc.record_every,
                                          cat.span_length, reach)
        u = np.asarray(res.u)[m]
        row.update(mean=st.mean, std=st.std, stat_min=st.stat_min, max=st.max,
                   min=st.min, loss_of_contact_pct=st.loss_of_contact_pct,
                   u_rms=eff.u_rms, delivered_rms=eff.delivered_rms,
                   limited_pct=eff.limited_pct, reach_hz=reach,
                   share_above_reach=above, share_span_periodic=periodic,
                   command_rate_p99=float(np.percentile(np.abs(np.diff(u)) / sc.dt, 99)))
        rows.append(row)
    return rows


def run_fe_control_study(out: Path, seeds: int = 3, workers: int | None = None,
                         progress: bool = True, quick: bool = False) -> tuple[Any, Path]:
    """Runs the study into `out`: study.csv (a row per passage and window), summary.md and the
    figures. The passages run in chunks through ``simulate_batch`` (their records dropped
    once their rows are taken, so memory stays flat); `quick` runs ``QUICK``'s axes with one
    seed (CI)."""
    import pandas as pd

    n = 1 if quick else check.integer("seeds", seeds, 1, MAX_SEEDS)
    axes: dict[str, Any] = {}
    if quick:
        axes = {"speeds": QUICK["speeds"], "lines": QUICK["lines"],
                "controllers_": QUICK["controllers"]}
    items = list(scenarios(n, **axes))
    chunk = 2 * len(CONTROLLERS)
    rows: list[dict[str, Any]] = []
    spectra: dict[tuple[float, str], tuple[np.ndarray, np.ndarray, float]] = {}
    bar = None
    if progress:
        from tqdm.auto import tqdm

        bar = tqdm(total=len(items), desc="fe-control passages", unit="passage")
    try:
        for i in range(0, len(items), chunk):
            part = items[i:i + chunk]
            results = simulate_batch([sc for _, sc in part], workers=workers, progress=False)
            for (labels, sc), res in zip(part, results, strict=True):
                rows += passage_rows(labels, sc, res)
                if (labels["seed"], labels["line"]) == (0, DESIGN_LINE) and not res.diverged:
                    spectra[(labels["speed_kmh"], labels["controller"])] = spectrum(sc, res)
            if bar is not None:
                bar.update(len(part))
    finally:
        if bar is not None:
            bar.close()
    table = with_en50367(pd.DataFrame(rows))
    out.mkdir(parents=True, exist_ok=True)
    table.to_csv(out / "study.csv", index=False)
    summary = out / "summary.md"
    summary.write_text(summary_markdown(table, n))
    plot_figures(table, out)
    plot_spectra(spectra, out)
    return table, summary


def summary_markdown(table: Any, seeds: int) -> str:
    """The answer: per line, speed, controller and window, how many passages meet EN 50367,
    the std, the loss of contact and the effort (medians [5-95 %] over seeds), then what
    limits them."""
    lines = [f"# pantors study fe-control: EN 50367 on the FE catenary, {seeds} seed(s)", "",
             f"Designed on {DESIGN_LINE}, tested on it and on {TEST_LINE} ({N_SPANS} spans, "
             f"{LEVEL} irregular wires); realistic actuator (+/-300 N, 2 kN/s, 10 ms) with the "
             f"paper's fault from {FAULT_SUPPORT:g} spans; y_r = {REFERENCE_SHARE:g} Fm; "
             "windows of three spans before and after the fault. Medians [5-95 %] over the "
             "seeds (each draws the wires and the noise).", "",
             "| line | speed [km/h] | controller | window | meets EN 50367 | std [N] | "
             "0.3 Fm [N] | loss of contact [%] | delivered rms [N] | actuator limited [%] |",
             "|---|---|---|---|---|---|---|---|---|---|"]
    keys = ["line", "speed_kmh", "controller", "window"]
    for (ln, speed, name, win), g in table.groupby(keys, sort=False):
        lines.append(f"| {ln} | {speed:g} | {name} | {win} | {int(g['en50367'].sum())} of "
                     f"{len(g)} | {spread(g['std'])} | {0.3 * target_mean_force(speed):.1f} | "
                     f"{spread(g['loss_of_contact_pct'])} | {spread(g['delivered_rms'])} | "
                     f"{spread(g['limited_pct'])} |")
    lines += ["", compact_markdown(table), "", limits_markdown(table), ""]
    met = table[table["en50367"]]
    lines += ["Passages that meet EN 50367: " + (
        ", ".join(f"{r.controller} ({r.line}, {r.speed_kmh:g} km/h, {r.window}, seed {r.seed})"
                  for r in met.itertuples()) if len(met) else "none") + ".", ""]
    return "\n".join(lines)


def compact_markdown(table: Any) -> str:
    """The std [N] per controller and speed, a column per window and line (median [5-95 %]
    over the seeds), with 0.3 Fm and the loss of contact and time at a limit before the fault
    over both lines: the table the README shows."""
    lines_ = list(dict.fromkeys(table["line"]))
    cols = [(w, ln) for w in ("before", "after") for ln in lines_]
    head = ("| controller | speed [km/h] | 0.3 Fm [N] | "
            + " | ".join(f"std [N], {w}, {ln}" for w, ln in cols)
            + " | loss [%], before | limited [%], before |")
    out = [head, "|" + "---|" * (5 + len(cols))]
    for (name, speed), g in table.groupby(["controller", "speed_kmh"], sort=False):
        cells = [spread(g[(g["window"] == w) & (g["line"] == ln)]["std"]) for w, ln in cols]
        before = g[g["window"] == "before"]
        out.append(f"| {name} | {speed:g} | {0.3 * target_mean_force(speed):.1f} | "
                   + " | ".join(cells) + f" | {spread(before['loss_of_contact_pct'])} | "
                   f"{spread(before['limited_pct'], 0)} |")
    return "\n".join(out)


def limits_markdown(table: Any) -> str:
    """What limits the controllers, per speed (both lines, healthy window, medians [5-95 %]):
    the actuator's reach, the share of the force's variance above it and the share that
    repeats every span, and the rate the ideal actuator's feedforward commands."""
    head = ("| speed [km/h] | controller | reach [Hz] | variance above reach [%] | "
            "span-periodic variance [%] | command rate p99 [N/s] |")
    out = [head, "|---|---|---|---|---|---|"]
    before = table[(table["window"] == "before") & ~table["diverged"]]
    for (speed, name), g in before.groupby(["speed_kmh", "controller"], sort=False):
        out.append(f"| {speed:g} | {name} | {spread(g['reach_hz'])} | "
                   f"{spread(100 * g['share_above_reach'])} | "
                   f"{spread(100 * g['share_span_periodic'])} | "
                   f"{spread(g['command_rate_p99'], 0)} |")
    return "\n".join(out)


#: Welch segments of the spectra [s] (chosen: 0.5 s, 2 Hz resolution, and several half-
#: overlapping segments in a window of three spans at every speed).
SEGMENT = 0.5


def spectrum(sc: Scenario, res: Any) -> tuple[np.ndarray, np.ndarray, float]:
    """The one-sided power spectral density of the contact force before the fault
    [N^2/Hz] against frequency [Hz] (Welch: Hann segments of ``SEGMENT`` s, half overlapping;
    the force as the pantograph meets it, not filtered), and the actuator's reach there [Hz]."""
    assert sc.catenary is not None
    a, b = windows(sc.catenary)["before"]
    x = np.asarray(res.passage.position)
    f = np.asarray(res.contact_force)[(x >= a) & (x <= b)]
    dt = sc.dt * sc.record_every
    n = int(round(SEGMENT / dt))
    w = np.hanning(n)
    segs = [f[i:i + n] - f[i:i + n].mean() for i in range(0, f.size - n + 1, n // 2)]
    psd = np.mean([np.abs(np.fft.rfft(w * g)) ** 2 for g in segs], axis=0)
    psd *= 2.0 * dt / float(np.sum(w * w))
    std = float(np.asarray(res.contact_force_filtered)[(x >= a) & (x <= b)].std())
    return np.fft.rfftfreq(n, dt), psd, reach_frequency(Actuator.realistic(), std)


def plot_spectra(spectra: dict[tuple[float, str], tuple[np.ndarray, np.ndarray, float]],
                 out: Path) -> list[Path]:
    """The contact force's spectrum before the fault on the design line, seed 0, a panel per
    speed and a line per controller, with the passive pantograph's actuator reach and the
    span and dropper passing frequencies marked (``spectra.png``)."""
    from ..reports import plots

    plt = plots.plt
    speeds = sorted({s for s, _ in spectra})
    if not speeds:
        return []
    fig, axes = plt.subplots(1, len(speeds), figsize=(5.5 * len(speeds), 4), squeeze=False,
                             sharey=True)
    cat = catenary(DESIGN_LINE)
    dropper = float(np.median(np.diff(static(cat).dropper_x)))
    top = 40.0  # [Hz]: twice the 20 Hz the standards filter at
    for ax, speed in zip(axes[0], speeds, strict=True):
        reach = None
        shown: list[float] = []
        for (s, name), (freq, psd, r) in spectra.items():
            if s != speed:
                continue
            ax.semilogy(freq, psd, lw=1.0, label=name)
            shown += list(psd[(freq > 0.0) & (freq <= top)])
            reach = r if name == "passive" or reach is None else reach
        v = speed / 3.6
        ax.axvline(v / cat.span_length, color="grey", ls=":", lw=1.0, label="span passing")
        ax.axvline(v / dropper, color="grey", ls="--", lw=1.0, label="dropper passing")
        if shown:
            ax.set_ylim(0.5 * min(shown), 2.0 * max(shown))
        if reach is not None:
            ax.axvspan(reach, top, color="tab:red", alpha=0.08,
                       label="beyond the actuator's reach")
        ax.set_xlim(0.0, top)
        _label(ax, f"{DESIGN_LINE}, {speed:g} km/h, before the fault (seed 0)",
               "frequency [Hz]", "PSD of the contact force [N^2/Hz]")
    return [_save(fig, axes, out / "spectra.png")]


def _label(ax: Any, title: str, xlabel: str, ylabel: str) -> None:
    """A panel's title, axis labels and grid."""
    ax.set_title(title)
    ax.set_xlabel(xlabel)
    ax.set_ylabel(ylabel)
    ax.grid(alpha=0.3)


def _save(fig: Any, axes: Any, path: Path) -> Path:
    """The legend on the first panel, the figure written to `path` (PNG) and closed."""
    from ..reports import plots

    axes[0][0].legend(fontsize=7)
    fig.tight_layout()
    fig.savefig(path, dpi=120)
    plots.plt.close(fig)
    return path


def plot_figures(table: Any, out: Path) -> list[Path]:
    """The std against speed per controller, a panel per line and window, with its 5-95 %
    band over seeds and 0.3 Fm drawn in (``std_vs_speed.png``)."""
    from ..reports import plots

    plt = plots.plt
    lines_ = list(dict.fromkeys(table["line"]))
    wins = list(dict.fromkeys(table["window"]))
    fig, axes = plt.subplots(len(wins), len(lines_), figsize=(5.5 * len(lines_), 4 * len(wins)),
                             squeeze=False, sharey=True)
    speeds = np.array(sorted(set(table["speed_kmh"])))
    for i, win in enumerate(wins):
        for j, ln in enumerate(lines_):
            ax = axes[i][j]
            sub = table[(table["window"] == win) & (table["line"] == ln)]
            for name, g in sub.groupby("controller", sort=False):
                q = g.groupby("speed_kmh")["std"].quantile([0.05, 0.5, 0.95]).unstack()
                ax.plot(q.index, q[0.5], marker="o", label=name)
                ax.fill_between(q.index, q[0.05], q[0.95], alpha=0.15)
            ax.plot(speeds, [0.3 * target_mean_force(s) for s in speeds], "k--",
                    label="0.3 Fm (EN 50367)")
            _label(ax, f"{ln}, {win} the fault", "speed [km/h]",
                   "std of the 20 Hz filtered contact force [N]")
    return [_save(fig, axes, out / "std_vs_speed.png")]
