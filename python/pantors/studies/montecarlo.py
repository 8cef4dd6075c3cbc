"""Monte Carlo over noise seeds (and optionally random plant parameters) for several
controllers: per-run contact-force metrics, their spread across runs, and a box plot."""

from __future__ import annotations

import dataclasses
import json
from collections.abc import Callable, Iterator
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np

from .. import _checks as check
from ..errors import InputError
from ..model.controllers import Controller
from ..model.results import Metrics
from ..model.scenario import Scenario
from .study import batch_metrics, monte_carlo

#: Metrics summarised across runs.
SUMMARY_FIELDS = ("mean", "std", "stat_min", "stat_max", "loss_of_contact_pct", "rms_error",
                  "u_rms", "delivered_rms", "limited_pct")


@dataclass(frozen=True)
class MonteCarloResult:
    """Per-run metrics of each controller over one window.

    Attributes:
        metrics: controller name -> one Metrics per run (None where the run diverged first).
        seeds: the noise seed of each run.
        window: (t_from, t_to) [s] of the metrics.
        params_spread: relative spread of the random plant parameters (0 = nominal plant).
    """

    metrics: dict[str, list[Metrics | None]]
    seeds: list[int]
    window: tuple[float, float]
    params_spread: float

    def summary(self) -> dict[str, dict[str, Any]]:
        """Per controller: the median and the 5-95 % range of each metric across runs, and
        the number of diverged runs."""
        out: dict[str, dict[str, Any]] = {}
        for name, runs in self.metrics.items():
            ok = [m for m in runs if m is not None]
            row: dict[str, Any] = {"runs": len(runs), "diverged": len(runs) - len(ok)}
            for f in SUMMARY_FIELDS:
                v = np.array([getattr(m, f) for m in ok])
                row[f] = ({"median": float(np.median(v)), "p5": float(np.percentile(v, 5)),
                           "p95": float(np.percentile(v, 95))} if v.size else None)
            out[name] = row
        return out

    def markdown(self) -> str:
        """The summary as a markdown table: median [5 %, 95 %] across runs."""
        head = ["controller", "runs", "diverged"] + [f.replace("_", " ") for f in SUMMARY_FIELDS]
        lines = [f"{len(self.seeds)} runs per controller; metrics over {self.window[0]:g}-"
                 f"{self.window[1]:g} s; plant spread +/-{100 * self.params_spread:g} %", "",
                 "| " + " | ".join(head) + " |", "|" + "---|" * len(head)]
        for name, row in self.summary().items():
            cells = [name, str(row["runs"]), str(row["diverged"])]
            for f in SUMMARY_FIELDS:
                s = row[f]
                cells.append("-" if s is None else
                             f"{s['median']:.1f} [{s['p5']:.1f}, {s['p95']:.1f}]")
            lines.append("| " + " | ".join(cells) + " |")
        return "\n".join(lines)


#: The plant parameters a run draws when the spread is > 0.
SPREAD_FIELDS = ("m1", "b1", "k1", "m2", "b2", "kc0", "bc0")


class _Sized:
    """`n` items made by `make()` as they are consumed, with a len() (for the progress bar)."""

    def __init__(self, n: int, make: Callable[[], Iterator[Any]]) -> None:
        self.n, self.make = n, make

    def __len__(self) -> int:
        return self.n

    def __iter__(self) -> Iterator[Any]:
        return self.make()


def run_monte_carlo(base: Scenario, controllers: dict[str, Controller], runs: int, *,
                    window: tuple[float, float], seed: int = 0, params_spread: float = 0.0,
                    workers: int | None = None, progress: bool = True) -> MonteCarloResult:
    """`runs` draws per controller on `base`, the draws of ``pantors.monte_carlo(base, runs,
    seed, spreads)`` (the one Monte Carlo of the package: draw i from numpy's
    ``SeedSequence(seed, spawn_key=(i,))``): each run's noise seed and, with params_spread > 0,
    its plant (m1, b1, k1, m2, b2, kc0, bc0 each times U(1 - spread, 1 + spread)). Every
    controller runs on the same draws, so their differences are the controllers'. The runs go
    to the Rust core through ``batch_metrics``: metrics only, no traces, so memory stays flat
    however many runs."""
    n = check.integer("runs", runs, 1)
    spread = check.non_negative("params_spread", params_spread)
    if spread >= 1.0:
        raise InputError("params_spread", params_spread,
                         f"params_spread must be < 1, got {params_spread!r}")
    master = check.integer("seed", seed, 0)
    draws = monte_carlo(base, n, seed=master,
                        spreads={f"params.{f}": spread for f in SPREAD_FIELDS} if spread else {})
    seeds = [sc.noise.seed for _, sc in draws]
    names = list(controllers)
    t_from, t_to = window

    def labelled() -> Iterator[tuple[dict[str, Any], Scenario]]:
        # Built as batch_metrics consumes them, so an implausible plant is warned about once
        # for the whole batch.
        for name in names:
            for labels, sc in draws:
                yield {"controller": name, "seed": labels["noise.seed"]}, sc.replace(
                    controller=controllers[name])

    rows = batch_metrics(_Sized(len(names) * n, labelled), (t_from, t_to), workers=workers,
                         progress=progress).rows
    metrics: dict[str, list[Metrics | None]] = {}
    fields = [f.name for f in dataclasses.fields(Metrics) if f.name not in ("t_from", "t_to")]
    for i, name in enumerate(names):
        metrics[name] = [
            # A run that diverged before the window's end has no whole window.
            None if row["diverged"] and row["diverged_at"] < t_to else Metrics(
                t_from=t_from, t_to=t_to, **{f: row[f] for f in fields})
            for row in rows[i * n:(i + 1) * n]]
    return MonteCarloResult(metrics, seeds, (t_from, t_to), spread)


def plot_monte_carlo(mc: MonteCarloResult, path: Path) -> Path:
    """Box plots across runs of the mean and the standard deviation of the contact force."""
    from ..reports import plots

    fig, axes = plots.plt.subplots(1, 2, figsize=(11, 4.5))
    names = list(mc.metrics)
    for ax, field in zip(axes, ("mean", "std"), strict=True):
        data = [[getattr(m, field) for m in mc.metrics[n] if m is not None] for n in names]
        ax.boxplot(data, tick_labels=[plots.display_name(n) for n in names])
        ax.set_ylabel(f"{field} of F_c [{plots.UNITS[field]}]")
        ax.grid(alpha=0.3)
        ax.tick_params(axis="x", labelrotation=15)
    axes[0].axhline(100.0, color="k", ls="--", lw=1, label="reference 100 N")
    axes[0].legend(fontsize=8)
    spread = 100 * mc.params_spread
    fig.suptitle(f"Monte Carlo: {len(mc.seeds)} runs per controller, window "
                 f"{mc.window[0]:g}-{mc.window[1]:g} s, plant spread +/-{spread:g} %")
    plots.save(fig, path)
    plots.plt.close(fig)
    return path


def write_monte_carlo(mc: MonteCarloResult, out: Path) -> list[Path]:
    """montecarlo.md, montecarlo.json (every run's metrics) and montecarlo.png in `out`."""
    out.mkdir(parents=True, exist_ok=True)
    md = out / "montecarlo.md"
    md.write_text("# pantors Monte Carlo\n\n" + mc.markdown() + "\n")
    js = out / "montecarlo.json"
    js.write_text(json.dumps({
        "seeds": mc.seeds, "window": mc.window, "params_spread": mc.params_spread,
        "summary": mc.summary(),
        "runs": {n: [None if m is None else m.as_dict() for m in ms]
                 for n, ms in mc.metrics.items()}}, indent=1))
    return [md, js, plot_monte_carlo(mc, out / "montecarlo.png")]
