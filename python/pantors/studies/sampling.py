"""`pantors study sampling`: what sample rate, delay, precision and ADC does each controller
need before it is ported?

The paper's scenario (360 km/h, its fault from 10 s, noise power 100, y_r = 100 N) started at
the static operating point (``operating_point``; chosen: firmware is switched on with the
pantograph raised against the wire, and no sampled adaptive FTC survives the paper's start
with the frame 1 m off, at any rate up to 20 kHz: ``paper_start_rows`` says when each
diverges) with the adaptive FTC, the fixed LMI gain K1 and the PI of ``pantors reproduce``,
each run continuously (the paper's reading) and as sampled firmware
(``Sampling``) over the sample rate, the delay, the precision and the quantisation of a 12-bit
ADC over ``ADC_SPANS``, over noise seeds. Every run's contact force is low-passed at 20 Hz and
held against EN 50367 in the window before the fault and the window after it.

A run meets EN 50367 in a window when the 20 Hz filtered force satisfies the standard's
three criteria (``pantors.reports.en50367.assess``: mean <= Fm, sigma <= 0.3 Fm, mean -
3 sigma > 0) and it never loses contact there (chosen: a loss of contact is what the
statistical minimum stands for; counting it directly is stricter). A setting passes when every
seed's run passes both windows.
"""

from __future__ import annotations

import math
from collections.abc import Iterator
from dataclasses import dataclass
from pathlib import Path
from typing import Any, Literal

import numpy as np

from .. import _checks as check
from ..model.results import SimResult
from ..model.sampling import ADC_SPANS, Sampling, Sensors
from ..model.scenario import Scenario
from ..model.simulate import simulate_batch
from ..reports.en50367 import assess
from ..reports.reproduce import POST_FAULT, PRE_FAULT, paper_runs

#: The controllers studied: ``pantors reproduce``'s, without the passive pantograph (it has no
#: firmware to sample).
CONTROLLERS = ("adaptive FTC", "fixed LMI gain K1", "PI")
#: Sample rates [Hz]; None is the continuous controller (the paper's).
RATES_HZ: tuple[float | None, ...] = (None, 5000.0, 2000.0, 1000.0, 500.0, 200.0)
#: Delays from a sample to its command acting [s].
DELAYS_S = (0.0, 5e-4, 1e-3, 2e-3)
PRECISIONS: tuple[Literal["f64", "f32"], ...] = ("f64", "f32")
#: ADC resolutions [bits]; None for exact readings.
ADC_BITS: tuple[int | None, ...] = (None, 12)
#: The windows [s] (``reproduce``'s).
WINDOWS = {"before": PRE_FAULT, "after": POST_FAULT}
#: The smoke run's axes (CI): continuous, 1 kHz and 200 Hz; no delay and 1 ms.
QUICK_RATES_HZ: tuple[float | None, ...] = (None, 1000.0, 200.0)
QUICK_DELAYS_S = (0.0, 1e-3)
#: The rates [Hz] tried from the paper's own start (frame 1 m off), one seed.
PAPER_START_RATES_HZ = (20000.0, 5000.0, 1000.0)
#: Runs simulated at once: their traces are dropped once their metrics are taken, so memory
#: stays flat however many runs the study has.
CHUNK = 16


@dataclass(frozen=True)
class Setting:
    """How the controller runs: continuously (rate None) or sampled."""

    rate_hz: float | None
    delay_s: float = 0.0
    precision: Literal["f64", "f32"] = "f64"
    adc_bits: int | None = None

    @property
    def label(self) -> str:
        """A short name: "continuous" or "1000 Hz, 1 ms, f32, 12-bit"."""
        if self.rate_hz is None:
            return "continuous"
        adc = "exact" if self.adc_bits is None else f"{self.adc_bits}-bit"
        return f"{self.rate_hz:g} Hz, {1e3 * self.delay_s:g} ms, {self.precision}, {adc}"

    def sampling(self) -> Sampling | None:
        """The scenario's sampling for this setting."""
        if self.rate_hz is None:
            return None
        sensors = Sensors() if self.adc_bits is None else Sensors.adc(self.adc_bits)
        return Sampling(1.0 / self.rate_hz, delay=self.delay_s, precision=self.precision,
                        sensors=sensors)


def settings(quick: bool = False) -> list[Setting]:
    """Continuous, then every sampled combination of the axes (the quick axes with `quick`)."""
    rates = QUICK_RATES_HZ if quick else RATES_HZ
    delays = QUICK_DELAYS_S if quick else DELAYS_S
    out = [Setting(None)]
    for rate in rates:
        if rate is None:
            continue
        for delay in delays:
            for precision in PRECISIONS:
                for bits in ADC_BITS:
                    out.append(Setting(rate, delay, precision, bits))
    return out


def operating_point(sc: Scenario) -> tuple[float, ...]:
    """The static state [chi, x1', x2', x1, x2] of the closed loop on the mean catenary kc0:
    the head suspension carries y_r, k1 (x2 - x1) = y_r, and the head is in balance,
    -kc0 x1 + y_r + m1 (delta_3 x1 + delta_4 x2) = 0 (eq. 2 with Delta A1's constant part; no
    deltas on the nominal plant) [m]."""
    p = sc.params
    d3, d4 = (0.0, 0.0) if p.nominal else (p.deltas[2], p.deltas[3])
    y = sc.reference
    x1 = y * (1.0 + p.m1 * d4 / p.k1) / (p.kc0 - p.m1 * (d3 + d4))
    return (0.0, 0.0, 0.0, x1, x1 + y / p.k1)


def scenarios(seeds: int, setting_list: list[Setting]
              ) -> Iterator[tuple[dict[str, Any], Scenario]]:
    """(labels, scenario) for every controller, setting and seed, from the operating point.
    Labels: rate_hz NaN for the continuous controller, adc_bits 0 for exact readings."""
    for seed in range(seeds):
        runs = {k: v.replace(x0=operating_point(v)) for k, v in paper_runs(seed).items()}
        for name in CONTROLLERS:
            for s in setting_list:
                labels = {"controller": name, "setting": s.label,
                          "rate_hz": math.nan if s.rate_hz is None else s.rate_hz,
                          "delay_ms": 1e3 * s.delay_s, "precision": s.precision,
                          "adc_bits": 0 if s.adc_bits is None else s.adc_bits,
                          "seed": seed}
                yield labels, runs[name].replace(sampling=s.sampling())


def evaluate(res: SimResult) -> dict[str, Any]:
    """A run's filtered EN 50367 figures per window, and whether it met the standard there."""
    row: dict[str, Any] = {"diverged_at": res.diverged_at}
    speed_kmh = 3.6 * res.scenario.params.speed
    for w, (a, b) in WINDOWS.items():
        if res.diverged and (res.diverged_at or 0.0) < b:
            row.update({f"{w}.{k}": math.nan for k in ("mean", "std", "stat_min",
                                                        "loss_of_contact_pct", "u_rms")})
            row[f"{w}.en50367"] = False
            continue
        verdict = assess(res.metrics(a, b, filtered=True), speed_kmh)
        m = verdict.metrics
        raw = res.metrics(a, b)
        row.update({f"{w}.mean": m.mean, f"{w}.std": m.std, f"{w}.stat_min": m.stat_min,
                    f"{w}.loss_of_contact_pct": raw.loss_of_contact_pct,
                    f"{w}.u_rms": raw.u_rms})
        row[f"{w}.en50367"] = bool(verdict.passed and raw.loss_of_contact_pct == 0.0)
    return row


def run_sampling_study(out: Path, seeds: int = 3, workers: int | None = None,
                       progress: bool = True, quick: bool = False) -> tuple[Any, Path]:
    """Runs the study into `out`: study.csv (every run), summary.md (the answer) and
    en50367.png. `quick` runs the quick axes with one seed (for CI)."""
    import pandas as pd
    from tqdm.auto import tqdm

    n = 1 if quick else check.integer("seeds", seeds, 1)
    setting_list = settings(quick)
    items = list(scenarios(n, setting_list))
    out.mkdir(parents=True, exist_ok=True)
    rows: list[dict[str, Any]] = []
    with tqdm(total=len(items), desc="study sampling", unit="run", disable=not progress) as bar:
        for i in range(0, len(items), CHUNK):
            part = items[i:i + CHUNK]
            results = simulate_batch([sc for _, sc in part], workers=workers, progress=False)
            rows.extend({**labels, **evaluate(res)}
                        for (labels, _), res in zip(part, results, strict=True))
            bar.update(len(part))
    table = pd.DataFrame(rows)
    table.to_csv(out / "study.csv", index=False)
    summary = out / "summary.md"
    summary.write_text(summary_markdown(table, n) + paper_start_markdown(workers))
    plot_en50367(table, out / "en50367.png")
    return table, summary


def _passes(table: Any) -> Any:
    """Per controller and setting: whether every seed met EN 50367 in both windows, whether any
    diverged, the median and 5-95 % of the filtered std after the fault."""
    t = table.assign(ok=table["before.en50367"] & table["after.en50367"],
                     div=table["diverged_at"].notna())
    g = t.groupby(["controller", "setting"], sort=False)
    return g.agg(passes=("ok", "all"), pass_share=("ok", "mean"), diverged=("div", "sum"),
                 runs=("ok", "size"),
                 std_median=("after.std", "median"),
                 std_p5=("after.std", lambda s: np.nanpercentile(s, 5) if s.notna().any()
                         else math.nan),
                 std_p95=("after.std", lambda s: np.nanpercentile(s, 95) if s.notna().any()
                          else math.nan)).reset_index()


def _lowest_passing_rate(table: Any, controller: str, delay_ms: float, precision: str,
                         adc: int) -> float | None:
    """The lowest sample rate [Hz] from which every faster rate passes too, at that delay,
    precision and ADC resolution [bits] (0: exact readings); None if even the fastest
    fails."""
    t = table[(table["controller"] == controller) & table["rate_hz"].notna()
              & (table["delay_ms"] == delay_ms) & (table["precision"] == precision)
              & (table["adc_bits"] == adc)]
    ok = (t["before.en50367"] & t["after.en50367"]).groupby(t["rate_hz"]).all()
    lowest = None
    for rate in sorted(ok.index, reverse=True):
        if not ok[rate]:
            break
        lowest = float(rate)
    return lowest


def _rate_cell(rate: float | None) -> str:
    return "none" if rate is None else f">= {rate:g} Hz"


def answer_markdown(table: Any, seeds: int) -> str:
    """The study's answer in two tables (the README's): per controller, whether it meets
    EN 50367 continuously, the slowest sample rate that still does at each delay (f64 with
    exact readings; f32 with the 12-bit ADC) and the rates at which runs diverged; then the
    adaptive FTC's filtered std after the fault per rate (no delay, f64, exact readings),
    median and 5-95 % over the seeds."""
    p = _passes(table)
    sampled = table[table["rate_hz"].notna()]
    delays = sorted(sampled["delay_ms"].unique())
    head = " | ".join(f"{d:g} ms" for d in delays)
    lines = [f"Slowest sample rate meeting EN 50367 in every one of {seeds} seeds, by delay "
             "(f64 with exact readings / f32 with a 12-bit ADC):", "",
             f"| controller | continuous | {head} | diverged at |",
             "|---|---|" + "---|" * len(delays) + "---|"]
    for c in CONTROLLERS:
        cont = p[(p["controller"] == c) & (p["setting"] == "continuous")]
        cells = []
        for d in delays:
            a = _rate_cell(_lowest_passing_rate(table, c, d, "f64", 0))
            b = _rate_cell(_lowest_passing_rate(table, c, d, "f32", 12))
            cells.append(a if a == b else f"{a} / {b}")
        div = sampled[(sampled["controller"] == c) & sampled["diverged_at"].notna()]
        rates = sorted({float(r) for r in div["rate_hz"]}, reverse=True)
        diverged = ", ".join(f"{r:g} Hz" for r in rates) or "no rate"
        lines.append(f"| {c} | {'meets' if bool(cont['passes'].all()) else 'fails'} | "
                     + " | ".join(cells) + f" | {diverged} |")
    rows = p[p["controller"] == CONTROLLERS[0]]
    picks = [("continuous", "continuous")] + [
        (f"{r:g} Hz", Setting(r).label) for r in RATES_HZ if r is not None
        and Setting(r).label in set(rows["setting"])]
    lines += ["", f"{CONTROLLERS[0]}, filtered std after the fault [N], median (5-95 %) over "
              f"the seeds, no delay, f64, exact readings:", "",
              "| " + " | ".join(name for name, _ in picks) + " |",
              "|" + "---|" * len(picks)]
    cells = []
    for _, label in picks:
        r = rows[rows["setting"] == label].iloc[0]
        cells.append("diverged" if math.isnan(r["std_median"]) else
                     f"{r['std_median']:.2f} ({r['std_p5']:.2f}-{r['std_p95']:.2f})")
    lines.append("| " + " | ".join(cells) + " |")
    return "\n".join(lines) + "\n"


def summary_markdown(table: Any, seeds: int) -> str:
    """The answer: per controller, the slowest rate that still meets EN 50367 at each delay
    (f64, exact readings, and f32 with the 12-bit ADC), where runs diverge, and the full
    table of settings."""
    p = _passes(table)
    lines = [f"# pantors study sampling: {seeds} seed(s) per setting", "",
             "EN 50367 (20 Hz filtered, both windows, no loss of contact) on the paper's "
             "scenario at 360 km/h, from the closed loop's operating point; a setting passes "
             "when every seed passes.", "", "## The answer", "", answer_markdown(table, seeds),
             "## The slowest sample rate that meets EN 50367", "",
             "| controller | continuous | delay [ms] | f64, exact readings | f32, 12-bit ADC |",
             "|---|---|---|---|---|"]
    delays = sorted(table["delay_ms"][table["rate_hz"].notna()].unique())
    for c in CONTROLLERS:
        cont = p[(p["controller"] == c) & (p["setting"] == "continuous")]
        cont_ok = "meets" if bool(cont["passes"].all()) else "fails"
        for d in delays:
            cells = []
            for precision, adc in (("f64", 0), ("f32", 12)):
                r = _lowest_passing_rate(table, c, d, precision, adc)
                cells.append("none of the rates" if r is None else f">= {r:g} Hz")
            lines.append(f"| {c} | {cont_ok} | {d:g} | {cells[0]} | {cells[1]} |")
    lines += ["", "## Divergence", ""]
    div = p[p["diverged"] > 0]
    if div.empty:
        lines.append("No run diverged.")
    else:
        for _, r in div.iterrows():
            first = table[(table["controller"] == r["controller"])
                          & (table["setting"] == r["setting"])]["diverged_at"].min()
            lines.append(f"- {r['controller']}, {r['setting']}: {int(r['diverged'])} of "
                         f"{int(r['runs'])} runs diverged (first at {first:.4g} s)")
    lines += ["", "## Every setting", "",
              "| controller | setting | passes | share of seeds | filtered std after the fault "
              "[N]: median (5-95 %) |", "|---|---|---|---|---|"]
    for _, r in p.iterrows():
        lines.append(f"| {r['controller']} | {r['setting']} | {'yes' if r['passes'] else 'no'} "
                     f"| {r['pass_share']:.0%} | {r['std_median']:.2f} ({r['std_p5']:.2f}-"
                     f"{r['std_p95']:.2f}) |")
    spans = ", ".join(f"{k} {v:g}" for k, v in ADC_SPANS.items())
    lines += ["", f"ADC spans (m, m/s, N): {spans}."]
    return "\n".join(lines) + "\n"


def paper_start_rows(workers: int | None = None) -> list[dict[str, Any]]:
    """Each controller sampled at ``PAPER_START_RATES_HZ`` (no delay, f64, exact readings,
    seed 0) from the paper's own start x0 = [0, 0, 0, 0, 1]: when it diverges, if it does."""
    runs = paper_runs(0)
    cases = [(c, r) for c in CONTROLLERS for r in PAPER_START_RATES_HZ]
    results = simulate_batch([runs[c].replace(sampling=Sampling(1.0 / r)) for c, r in cases],
                             workers=workers, progress=False)
    return [{"controller": c, "rate_hz": r, "diverged_at": res.diverged_at}
            for (c, r), res in zip(cases, results, strict=True)]


def paper_start_markdown(workers: int | None = None) -> str:
    """The paper's start, sampled: a short section of the summary."""
    lines = ["", "## From the paper's start (frame 1 m off), sampled, seed 0", "",
             "| controller | " + " | ".join(f"{r:g} Hz" for r in PAPER_START_RATES_HZ) + " |",
             "|---|" + "---|" * len(PAPER_START_RATES_HZ)]
    rows = paper_start_rows(workers)
    for c in CONTROLLERS:
        cells = [("diverges at " + f"{r['diverged_at'] * 1e3:.2f} ms"
                  if r["diverged_at"] is not None else "runs")
                 for r in rows if r["controller"] == c]
        lines.append(f"| {c} | " + " | ".join(cells) + " |")
    return "\n".join(lines) + "\n"


def plot_en50367(table: Any, path: Path) -> Path:
    """One panel per controller and precision/ADC: the share of seeds meeting EN 50367 over
    sample rate (x) and delay (y), the median filtered std after the fault written in each
    cell."""
    from ..reports import plots

    plt = plots.plt
    sampled = table[table["rate_hz"].notna()]
    rates = sorted(sampled["rate_hz"].unique(), reverse=True)
    delays = sorted(sampled["delay_ms"].unique())
    variants = (("f64", 0), ("f32", 12))
    fig, axes = plt.subplots(len(variants), len(CONTROLLERS),
                             figsize=(4.2 * len(CONTROLLERS), 3.2 * len(variants)),
                             squeeze=False, layout="constrained")
    image = None
    for row, (precision, adc) in enumerate(variants):
        for col, c in enumerate(CONTROLLERS):
            ax = axes[row][col]
            share = np.full((len(delays), len(rates)), np.nan)
            std = np.full_like(share, np.nan)
            for i, d in enumerate(delays):
                for j, r in enumerate(rates):
                    t = sampled[(sampled["controller"] == c) & (sampled["rate_hz"] == r)
                                & (sampled["delay_ms"] == d)
                                & (sampled["precision"] == precision)
                                & (sampled["adc_bits"] == adc)]
                    if len(t):
                        share[i, j] = (t["before.en50367"] & t["after.en50367"]).mean()
                        std[i, j] = t["after.std"].median()
            image = ax.imshow(share, vmin=0, vmax=1, cmap="RdYlGn", origin="lower",
                              aspect="auto")
            for i in range(len(delays)):
                for j in range(len(rates)):
                    text = "div." if math.isnan(std[i, j]) else f"{std[i, j]:.0f}"
                    ax.text(j, i, text, ha="center", va="center", fontsize=8)
            ax.set_xticks(range(len(rates)), [f"{r:g}" for r in rates])
            ax.set_yticks(range(len(delays)), [f"{d:g}" for d in delays])
            ax.set_xlabel("sample rate [Hz]")
            ax.set_ylabel("delay [ms]")
            adc_name = "exact readings" if adc == 0 else f"{adc}-bit ADC"
            ax.set_title(f"{c}\n{precision}, {adc_name}", fontsize=9)
    if image is not None:
        fig.colorbar(image, ax=axes, label="share of seeds meeting EN 50367 (both windows)")
    fig.suptitle("Sampled firmware on the paper's scenario: EN 50367 pass share; cells: "
                 "median filtered std after the fault [N]", fontsize=10)
    fig.savefig(path, dpi=120)  # constrained layout, so not plots.save's tight one
    plt.close(fig)
    return path
