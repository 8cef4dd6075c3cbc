"""`pantors reproduce --catenary fe`: the paper's four controllers on the finite-element
catenary instead of the lumped spring.

The controllers are those of ``pantors reproduce`` (the adaptive FTC designed on the lumped
model as in the paper, the passive 100 N, the fixed LMI gain K1 and the PI), on the same
pantograph, noise and reference. What has to change on a real catenary, and why:

- the speed is the paper's (``params.speed``, 100 m/s), but a run is as long as the catenary
  (10 spans of 55 m: 5.2 s, not 20 s), so the paper's fault (rho 1 -> 0.2 over 0.2 s, the bias
  20 sin(3 t) N from the start) is moved from 10 s to ``FE_FAULT_TIME`` = 2.5 s, when the
  pantograph is in the fifth span;
- the controller runs as firmware at the FE step and its command is held over the step
  (``pantors.fe.simulate_scenario``), or as the sampled firmware of a ``RunVariant``'s
  ``sampling`` (its period and delay whole numbers of the FE step); a variant's start does
  not apply, the passage starts pressing with the reference force;
- the statistics are EN 50318's (20 Hz low-pass, ``pantors.fe.en50318.statistics``) over two
  stretches: before the fault (from the second support to the fault) and after it (from the end
  of the ramp to one and a half spans before the far anchor).
"""

from __future__ import annotations

import time
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np

from .. import fe
from ..errors import InputError
from ..model.faults import FaultProfile
from ..model.scenario import Scenario
from ..reports import plots
from ..reports.reproduce import RunVariant, paper_runs
from . import en50318

#: When the paper's fault starts on the FE catenary [s] (the paper: 10 s).
FE_FAULT_TIME = 2.5
#: How long the paper's loss of effectiveness takes to ramp from 1 to 0.2 [s].
FAULT_RAMP = 0.2


def fe_fault(t_fault: float = FE_FAULT_TIME) -> FaultProfile:
    """The paper's fault with its ramp starting at `t_fault` [s]: rho 1 until t_fault, linear
    to 0.2 at t_fault + 0.2 s, then 0.2; the bias 20 sin(3 t) N throughout, as in Section 4."""
    paper = FaultProfile.paper()
    return paper.replace(rho_times=(0.0, t_fault, t_fault + FAULT_RAMP))


def fe_runs(seed: int = 0, t_fault: float = FE_FAULT_TIME, *,
            variant: RunVariant | None = None) -> dict[str, Scenario]:
    """``pantors.reports.reproduce.paper_runs`` with the fault moved to `t_fault` [s]; with a
    `variant`, its controllers sampled (``_fe_variant``: a start is refused)."""
    variant = _fe_variant(variant)
    return {name: sc.replace(fault=fe_fault(t_fault))
            for name, sc in paper_runs(seed, variant=variant).items()}


def _fe_variant(variant: RunVariant | None) -> RunVariant | None:
    """`variant` for the FE passage: its sampling; a start other than the paper's refused (the
    FE run has no x0: it starts pressing with the reference force)."""
    if variant is None:
        return None
    if not isinstance(variant, RunVariant):
        raise InputError("variant", variant, "variant must be a RunVariant or None, got "
                         f"{type(variant).__name__}")
    if variant.start != "paper":
        raise InputError("start", variant.start, f"start {variant.start!r} does not apply "
                         "on the FE catenary: the passage starts pressing with the reference "
                         "force, it has no x0")
    return None if variant.is_paper else variant


@dataclass(frozen=True, eq=False)
class FeReproduction:
    """What `reproduce_fe` made: the passages, the rows of the table and the files written."""

    results: dict[str, fe.RunResult]
    rows: list[dict[str, Any]]
    files: list[Path]
    seconds: float


def _stretches(support_x: np.ndarray, speed: float, t_fault: float) -> dict[str, tuple[float,
                                                                                      float]]:
    span = float(support_x[1] - support_x[0])
    x_fault = speed * t_fault
    return {"before the fault": (float(support_x[1]), x_fault),
            "after the fault": (speed * (t_fault + FAULT_RAMP), float(support_x[-1]) - 1.5 * span)}


def _rows(results: dict[str, fe.RunResult], stretches: dict[str, tuple[float, float]]
          ) -> list[dict[str, Any]]:
    rows = []
    for name, res in results.items():
        for window, stretch in stretches.items():
            s = en50318.statistics(res, stretch)
            sel = (res.position >= stretch[0]) & (res.position <= stretch[1])
            u = res.command[sel] if res.command is not None else np.full(sel.sum(), np.nan)
            rows.append({"controller": name, "window": window,
                         "from_m": stretch[0], "to_m": stretch[1],
                         "mean": s.mean, "std": s.std, "max": s.max, "min": s.min,
                         "loss_of_contact_pct": s.loss_of_contact_pct,
                         "uplift_mm": s.uplift_mm,
                         "u_rms": float(np.sqrt(np.mean(u ** 2)))})
    return rows


def markdown_table(rows: list[dict[str, Any]]) -> str:
    """The rows as a Markdown table."""
    head = ("| controller | window [m] | mean [N] | std [N] | max [N] | min [N] | "
            "loss of contact [%] | steady-arm uplift [mm] | u RMS [N] |\n"
            "|---|---|---|---|---|---|---|---|---|\n")
    body = "".join(
        f"| {r['controller']} | {r['window']} ({r['from_m']:.0f}-{r['to_m']:.0f}) | "
        f"{r['mean']:.1f} | {r['std']:.1f} | {r['max']:.1f} | {r['min']:.1f} | "
        f"{r['loss_of_contact_pct']:.1f} | {r['uplift_mm']:.1f} | {r['u_rms']:.0f} |\n"
        for r in rows)
    return head + body


def _plot(results: dict[str, fe.RunResult], x_fault: float, path: Path, tail: str = ""
          ) -> None:
    import matplotlib.pyplot as plt

    fig, axes = plt.subplots(len(results), 1, figsize=(10, 2.4 * len(results)), sharex=True,
                             squeeze=False)
    for ax, (name, res) in zip(axes[:, 0], results.items(), strict=True):
        ax.plot(res.position, res.contact_force, lw=0.4, color="0.6", label="raw")
        ax.plot(res.position, en50318.filtered_force(res), lw=1.0, label="low-passed at 20 Hz")
        ax.axvline(x_fault, color="tab:red", ls="--", lw=1.0, label="fault starts")
        for xs in res.support_x:
            ax.axvline(xs, color="0.8", lw=0.5)
        ax.set_title(name, fontsize=10)
        ax.set_ylabel("contact force [N]")
        ax.grid(alpha=0.3)
    axes[0, 0].legend(loc="upper right", fontsize=8)
    axes[-1, 0].set_xlabel("position from the first support [m] (grey: supports)")
    fig.suptitle("The paper's controllers on the FE catenary (simple 55 m), paper's fault at "
                 f"{FE_FAULT_TIME:g} s" + tail)
    fig.tight_layout()
    fig.savefig(path, dpi=120)
    plt.close(fig)


def _plot_command(results: dict[str, fe.RunResult], x_fault: float, x_start: float,
                  path: Path, tail: str = "") -> None:
    """The delivered force along the passage; the y axis fits it from `x_start` [m] on when the
    start-up from x0 before would flatten the rest, and the figure says what it leaves off."""
    import matplotlib.pyplot as plt

    fig, ax = plt.subplots(figsize=(10, 3.8))
    traces = [(name, res.position, res.delivered) for name, res in results.items()
              if res.delivered is not None]
    for name, x, values in traces:
        ax.plot(x, values, lw=0.7, label=name)
    fitted = plots.fit_past_start(ax, traces, x_start)
    plots.flag_off_scale(ax, traces, "N", of="of the passage",
                         head=f"axes fit the passage from {x_start:.0f} m on (the start-up from "
                         "x0 before leaves them)" if fitted else "")
    ax.axvline(x_fault, color="tab:red", ls="--", lw=1.0, label="fault starts")
    ax.set_xlabel("position from the first support [m]")
    ax.set_ylabel("delivered force rho u + f [N]")
    ax.set_title("What each controller's faulty actuator delivers on the FE catenary" + tail)
    ax.grid(alpha=0.3)
    ax.legend(fontsize=8, ncol=3)
    fig.tight_layout()
    fig.savefig(path, dpi=120)
    plt.close(fig)


def reproduce_fe(out: Path, seed: int = 0, progress: bool = True,
                 catenary: fe.FeCatenary | fe.DataSet | str | Path = "simple_55m",
                 run_settings: str | Path = "en50318",
                 t_fault: float = FE_FAULT_TIME, *,
                 variant: RunVariant | None = None) -> FeReproduction:
    """Runs the four controllers over the catenary; writes ``metrics_fe.md``,
    ``contact_force_fe.png`` and ``command_fe.png`` to `out`. A `variant` (``RunVariant``)
    runs the controllers as its sampled firmware (a start is refused: ``_fe_variant``); its
    period and delay must be whole numbers of the run's step (``sampling.period``,
    ``sampling.delay`` refused before any file is written)."""
    from tqdm import tqdm

    start = time.perf_counter()
    variant = _fe_variant(variant)
    cat = fe.catenary(catenary)
    support_x = fe.static(cat).support_x
    span = float(support_x[1] - support_x[0])
    runs = fe_runs(seed, t_fault, variant=variant)
    speed = next(iter(runs.values())).params.speed
    run = {**fe.run_settings(run_settings).to_core(), "speed": speed, "start": 0.0,
           "distance": float(support_x[-1]) - 0.5 * span}
    results = {name: fe.simulate_scenario(cat, sc, run)
               for name, sc in tqdm(runs.items(), desc="FE runs", disable=not progress)}
    rows = _rows(results, _stretches(support_x, speed, t_fault))
    out.mkdir(parents=True, exist_ok=True)
    table = out / "metrics_fe.md"
    sampled = "" if variant is None else (
        f" The controllers ({', '.join(k for k, v in runs.items() if v.sampling is not None)}) "
        f"run as firmware, {variant.sampling_label} "
        f"(FE step {run['dt']:g} s); the passive pantograph has no firmware.")
    table.write_text(
        f"The paper's controllers on the FE catenary {cat.name} at {speed * 3.6:.0f} km/h, the "
        f"paper's fault from {t_fault:g} s (x = {speed * t_fault:.0f} m); EN 50318 statistics "
        "(20 Hz low-pass; loss of contact on the raw force)." + sampled + "\n\n"
        + markdown_table(rows))
    figure = out / "contact_force_fe.png"
    title = "" if variant is None else "\n" + variant.sampling_label
    _plot(results, speed * t_fault, figure, title)
    effort = out / "command_fe.png"
    _plot_command(results, speed * t_fault, speed * plots.START_UP, effort, title)
    return FeReproduction(results, rows, [table, figure, effort], time.perf_counter() - start)
