"""Figures of a run (matplotlib, Agg backend): the paper's Figs. 2-4 and the adaptive estimates."""

from __future__ import annotations

from collections.abc import Mapping
from pathlib import Path

import matplotlib
import numpy as np

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
from matplotlib.axes import Axes  # noqa: E402

from .model import AUGMENTED_STATE_NAMES  # noqa: E402
from .results import SimResult  # noqa: E402


def _mark_fault(ax: Axes, res: SimResult) -> None:
    t_fault = res.scenario.fault.fault_time
    if t_fault is not None:
        ax.axvline(t_fault, color="tab:purple", ls="-", lw=1.0, alpha=0.6,
                   label=f"fault at {t_fault:g} s")


def _save(fig: plt.Figure, path: Path) -> Path:
    fig.tight_layout()
    fig.savefig(path, dpi=120)
    plt.close(fig)
    return path


def _zoom_past_start(ax: Axes, res: SimResult, values: np.ndarray, unit: str) -> None:
    """Scale the axis to the run after its first 0.2 s when the start-up transient (the paper's
    x2(0) = 1 m) would flatten the rest, and say how far the transient went."""
    split = res.time >= min(0.2, float(res.time[-1]))
    late, early = values[split], values[~split]
    lo, hi = float(late.min()), float(late.max())
    pad = 0.1 * (hi - lo) if hi > lo else 1.0
    if early.size and (early.min() < lo - 3 * pad or early.max() > hi + 3 * pad):
        ax.set_ylim(lo - pad, hi + pad)
        ax.annotate(f"first 0.2 s off scale: {early.min():.4g} to {early.max():.4g} {unit}",
                    xy=(0.01, 0.9), xycoords="axes fraction", fontsize=8)


def _two_masses(res: SimResult, path: Path, cols: tuple[int, int], scale: float, unit: str,
                title: str) -> Path:
    """Head (top) and frame (bottom) state columns of xbar, times `scale`, in `unit`."""
    fig, axes = plt.subplots(2, 1, figsize=(9, 5.5), sharex=True)
    names = ("head", "frame")
    for ax, col, name in zip(axes, cols, names, strict=True):
        values = scale * res.states[:, col]
        ax.plot(res.time, values, lw=0.6)
        ax.set_ylabel(f"{AUGMENTED_STATE_NAMES[col]} ({name}) [{unit}]")
        _zoom_past_start(ax, res, values, unit)
        _mark_fault(ax, res)
        ax.grid(alpha=0.3)
    axes[0].legend(loc="upper right")
    axes[-1].set_xlabel("time [s]")
    fig.suptitle(title)
    return _save(fig, path)


def plot_displacements(res: SimResult, path: Path) -> Path:
    """Fig. 2: displacements x1 (head) and x2 (frame) [mm]."""
    return _two_masses(res, path, (3, 4), 1e3, "mm", "Displacements of the masses (paper Fig. 2)")


def plot_velocities(res: SimResult, path: Path) -> Path:
    """Fig. 3: velocities x1' and x2' [m/s]."""
    return _two_masses(res, path, (1, 2), 1.0, "m/s", "Velocities of the masses (paper Fig. 3)")


#: Line styles cycled over the runs, so runs that nearly coincide stay distinguishable.
_STYLES = ("-", "--", "-.", ":")


def plot_contact_force(results: Mapping[str, SimResult], path: Path,
                       t_min: float = 0.0, title: str = "Contact force") -> Path:
    """The contact force of each run against the reference, fault instant marked (the paper's
    Fig. 4 for its runs); below it the force averaged over one span passage L / v
    (``SimResult.span_mean``), which removes the catenary's ripple and shows the mean level the
    controllers hold."""
    first = next(iter(results.values()))
    fig, axes = plt.subplots(2, 1, figsize=(10, 7), sharex=True)
    for i, (name, res) in enumerate(results.items()):
        style = _STYLES[i % len(_STYLES)]
        keep = res.time >= t_min
        axes[0].plot(res.time[keep], res.contact_force[keep], lw=0.5, ls=style, label=name,
                     alpha=0.8)
        t, mean = res.span_mean()
        axes[1].plot(t[t >= t_min], mean[t >= t_min], lw=1.3, ls=style, label=name)
    for ax in axes:
        ax.axhline(first.scenario.reference, color="k", ls="--", lw=1,
                   label=f"reference {first.scenario.reference:g} N")
        _mark_fault(ax, first)
        ax.grid(alpha=0.3)
    p = first.scenario.params
    axes[0].set_ylabel("contact force F_c [N]")
    axes[1].set_ylabel(f"F_c averaged over a span ({p.span_length / p.speed:.2f} s) [N]")
    axes[1].set_xlabel("time [s]")
    axes[1].legend(loc="upper right", fontsize=8, ncol=2)
    fig.suptitle(title)
    return _save(fig, path)


def plot_adaptive(res: SimResult, path: Path) -> Path:
    """The adaptive estimates K1hat, k4hat, k5hat and the loss of effectiveness rho(t)."""
    fig, axes = plt.subplots(4, 1, figsize=(9, 9), sharex=True)
    labels = ("chi", "x1'", "x2'", "x1", "x2")
    for i in range(5):
        axes[0].plot(res.time, res.k1_hat[:, i], lw=0.8, label=f"K1hat[{labels[i]}]")
    axes[0].set_ylabel("K1hat")
    axes[0].legend(fontsize=7, ncol=5, loc="upper right")
    axes[1].plot(res.time, res.k4_hat, lw=0.8)
    axes[1].set_ylabel("k4hat")
    axes[2].plot(res.time, res.k5_hat, lw=0.8)
    axes[2].set_ylabel("k5hat")
    axes[2].set_yscale("symlog", linthresh=1.0)
    axes[3].plot(res.time, res.rho, lw=1.2, color="tab:red")
    axes[3].set_ylabel("rho(t)")
    axes[3].set_ylim(0, 1.05)
    axes[3].set_xlabel("time [s]")
    for ax in axes:
        ax.grid(alpha=0.3)
    fig.suptitle("Adaptive estimates and the actuator's loss of effectiveness")
    return _save(fig, path)
