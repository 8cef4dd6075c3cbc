"""`pantors study catenary`: on the FE catenary, which controllers meet EN 50367, at which speed
and on how irregular a line?

The paper's pantograph with each controller of ``pantors reproduce`` (the passive 100 N
pantograph, the PI, the fixed LMI gain K1 and the adaptive FTC; the paper's noise, a healthy
actuator: the fault is issue 23's question, not this one's) runs along the bundled
``simple_55m`` line, lengthened to ``N_SPANS`` spans of 55 m, at each speed, on wires as
designed and on two levels of installation irregularity (``LEVELS``), over seeds: seed s is
the noise's and the wires' draw. It runs alone, or with a second pantograph like it (the same
controller, its own noise draw) ``SPACINGS`` metres behind. Each pantograph's EN 50318
figures are streamed over two spans, ``STRETCH_SUPPORTS`` (EN 50318 evaluates two spans in the
middle of its line), by ``batch_metrics``, no trace kept; a trailing pantograph's over the
same spans, as it passes them.

A pantograph meets EN 50367 when its 20 Hz filtered contact force there satisfies the
standard's three criteria (``pantors.reports.en50367``: mean <= Fm, sigma <= 0.3 Fm,
mean - 3 sigma > 0) and it never loses contact (as ``pantors study sampling`` counts it). A
combination passes when every seed's pantograph does.

Every layout's leading pantograph starts at ``START`` (the largest spacing: a trailing one
starts at the first support, both on the wire at rest in the static state), so a single
pantograph and a pair's leading one run in alike, 240 m before the stretch; a passage runs
until its last pantograph is 10 m past the stretch.
"""

from __future__ import annotations

import math
from collections.abc import Iterator
from pathlib import Path
from typing import Any

import numpy as np

from .. import _checks as check
from ..fe import Irregularity, catenary
from ..model.faults import FaultProfile
from ..model.scenario import Scenario
from ..model.train import Trailing
from ..reports.en50367 import target_mean_force
from ..reports.reproduce import paper_runs
from .fe_batch import Stretch
from .study import batch_metrics

#: The line: the bundled data set, lengthened to N_SPANS spans (chosen: room for a pair 200 m
#: apart to run in before the stretch and out after it, 220 m from either anchor).
LINE = "simple_55m"
N_SPANS = 14
#: The evaluated stretch: from support 8 to support 10 (two spans, 440-550 m).
STRETCH_SUPPORTS = (8, 10)
#: Train speeds [km/h].
SPEEDS_KMH = (250.0, 300.0, 330.0, 360.0)
#: The controllers, by their ``pantors reproduce`` names.
CONTROLLERS = ("passive 100 N", "PI", "fixed LMI gain K1", "adaptive FTC")
#: Irregularity levels: the contact wire's height deviation at the droppers (rms [m], the
#: default band and PSD exponent 2) and the dropper-length errors (std [m]). Chosen, not
#: measured (no source we could read gives levels): "poor" is the largest pair on a 0.5 mm
#: grid at which every draw of seeds 0-39 of the line holds with all droppers taut at rest
#: (2.5 mm of height, or 2 mm of length error, loses seed 1 on its 14 spans); "typical" is
#: 1 mm of each.
LEVELS: dict[str, Irregularity] = {
    "none": Irregularity(),
    "typical": Irregularity(height_rms=0.001, dropper_length_std=0.001),
    "poor": Irregularity(height_rms=0.002, dropper_length_std=0.0015),
}
#: Seeds the levels were checked to hold for (tests/fe/test_fe_catenary_study.py).
MAX_SEEDS = 40
#: The FE step [s] and recording: the EN 50318 run settings' (``fe.run_settings("en50318")``).
DT = 2e-4
#: Pantographs: alone (None), or a second one this far behind [m].
SPACINGS: tuple[float | None, ...] = (None, 200.0)
#: Where every layout's leading pantograph starts [m]: the largest spacing.
START = 200.0
#: The trailing pantograph's noise seed is the leading one's plus this (chosen: independent
#: draws for the two pantographs of a seed, none of them another seed's).
TRAILING_NOISE_SEED = 1_000_000
#: The smoke run (CI): one speed, two levels, two controllers, one seed, both layouts.
QUICK = {"speeds": (300.0,), "levels": ("none", "typical"),
         "controllers": ("passive 100 N", "adaptive FTC")}


def line() -> Any:
    """The study's line: ``LINE`` with ``N_SPANS`` spans."""
    return catenary(LINE).replace(n_spans=N_SPANS, why="pantors study catenary: room for a "
                                  "pair of pantographs")


def stretch() -> Stretch:
    """The evaluated stretch [m]: ``STRETCH_SUPPORTS``."""
    span = catenary(LINE).span_length
    first, last = STRETCH_SUPPORTS
    return Stretch(first * span, last * span)


def layout_name(spacing: float | None) -> str:
    """The label of a layout: "single", or the spacing ("200 m")."""
    return "single" if spacing is None else f"{spacing:g} m"


def scenarios(seeds: int, speeds: tuple[float, ...] = SPEEDS_KMH,
              levels: tuple[str, ...] = tuple(LEVELS),
              controllers: tuple[str, ...] = CONTROLLERS,
              spacings: tuple[float | None, ...] = SPACINGS,
              ) -> Iterator[tuple[dict[str, Any], Scenario]]:
    """(labels, scenario) for every speed, level, controller, layout and seed; the leading
    pantograph starts at ``START``, and the passage runs until the last pantograph is 10 m
    past the evaluated stretch."""
    wires_as_designed = line()
    end = stretch().x_to + 10.0
    for seed in range(seeds):
        runs = paper_runs(seed)
        for level in levels:
            wires = wires_as_designed.replace(irregularity=LEVELS[level].replace(seed=seed),
                                 why=f"pantors study catenary: {level} wires, seed {seed}")
            for speed in speeds:
                for name in controllers:
                    for spacing in spacings:
                        sc = runs[name]
                        v = speed / 3.6
                        behind = 0.0 if spacing is None else spacing
                        # The last pantograph to `end`: a whole number of steps.
                        steps = math.ceil((end + behind - START) / v / DT)
                        labels = {"controller": name, "level": level, "speed_kmh": speed,
                                  "pantographs": layout_name(spacing), "seed": seed}
                        lead = sc.replace(catenary=wires, params=sc.params.replace(speed=v),
                                          fault=FaultProfile.none(), dt=DT, record_every=1,
                                          start=START, t_end=steps * DT)
                        if spacing is not None:
                            second = lead.replace(noise=lead.noise.replace(
                                seed=lead.noise.seed + TRAILING_NOISE_SEED))
                            lead = lead.replace(trailing=(Trailing(spacing, second),))
                        yield labels, lead


#: The figures the study reads, a pantograph each.
_FIGURES = ("mean", "std", "stat_max", "stat_min", "max", "min", "uplift_mm",
            "loss_of_contact_pct", "samples")


def per_pantograph(table: Any) -> Any:
    """The study's rows a pantograph each (long form): a column ``pantograph`` ("single",
    "leading" or "trailing"), its figures in the plain columns (a trailing pantograph's from
    its ``trailing1.`` columns)."""
    import pandas as pd

    trailing_cols = [f"trailing1.{k}" for k in _FIGURES]
    plain = table.drop(columns=[c for c in trailing_cols if c in table])
    single = plain["pantographs"] == "single"
    parts = [plain[single].assign(pantograph="single"),
             plain[~single].assign(pantograph="leading")]
    if (~single).any():
        back = table[~single].drop(columns=list(_FIGURES)).rename(
            columns=dict(zip(trailing_cols, _FIGURES, strict=True)))
        parts.append(back.assign(pantograph="trailing"))
    return pd.concat(parts, ignore_index=True)


def with_en50367(rows: Any) -> Any:
    """`rows` (columns speed_kmh, mean, std, stat_min, loss_of_contact_pct, diverged) with Fm
    (``fm``) and EN 50367's verdict (``en50367``): mean <= Fm, sigma <= 0.3 Fm,
    mean - 3 sigma > 0 and no loss of contact, on a passage that did not diverge."""
    fm = rows["speed_kmh"].map(target_mean_force)
    ok = ((rows["mean"] <= fm) & (rows["std"] <= 0.3 * fm) & (rows["stat_min"] > 0.0)
          & (rows["loss_of_contact_pct"] == 0.0) & ~rows["diverged"])
    return rows.assign(fm=fm, en50367=ok)


def verdict(table: Any) -> Any:
    """Each pantograph's EN 50367 verdict (column ``en50367``) and Fm, a row a pantograph
    (``per_pantograph``)."""
    return with_en50367(per_pantograph(table))


def run_catenary_study(out: Path, seeds: int = 3, workers: int | None = None,
                       progress: bool = True, quick: bool = False) -> tuple[Any, Path]:
    """Runs the study into `out`: study.csv (every pantograph of every passage), summary.md
    (the answer) and the figures. `quick` runs ``QUICK``'s axes with one seed (for CI)."""
    n = 1 if quick else check.integer("seeds", seeds, 1, MAX_SEEDS)
    axes = QUICK if quick else {}
    items = scenarios(n, **axes)  # type: ignore[arg-type]
    table = verdict(batch_metrics(items, stretch(), workers=workers,
                                  progress=progress).to_pandas())
    out.mkdir(parents=True, exist_ok=True)
    table.to_csv(out / "study.csv", index=False)
    summary = out / "summary.md"
    summary.write_text(summary_markdown(table, n))
    plot_figures(table, out)
    return table, summary


def spread(s: Any, digits: int = 1) -> str:
    """Median [5-95 %] of a column, `digits` decimals ("-" when it holds no value)."""
    v = s.dropna().to_numpy()
    if not v.size:
        return "-"
    return (f"{np.median(v):.{digits}f} [{np.percentile(v, 5):.{digits}f}-"
            f"{np.percentile(v, 95):.{digits}f}]")


_GROUPS = ["controller", "level", "speed_kmh", "pantograph"]


def summary_markdown(table: Any, seeds: int) -> str:
    """The answer: per controller, level, speed and pantograph (single, or leading and
    trailing of a pair), how many seeds meet EN 50367, with the filtered std and the loss of
    contact over the seeds (median and 5-95 %)."""
    a, b = stretch().x_from, stretch().x_to
    pair = ", ".join(layout_name(d) for d in SPACINGS if d is not None)
    lines = [f"# pantors study catenary: EN 50367 on the FE catenary ({LINE}, {N_SPANS} "
             f"spans; evaluated over {a:g}-{b:g} m, the leading pantograph from {START:g} m)",
             "",
             f"{seeds} seed(s) a combination (the noise's and the wires' draw); a pantograph "
             "meets EN 50367 when mean <= Fm, sigma <= 0.3 Fm, mean - 3 sigma > 0 and no loss "
             "of contact, of the 20 Hz filtered contact force over the stretch. Healthy "
             f"actuator, the paper's noise; a single pantograph, or a pair ({pair} apart, the "
             "same controller, each its own noise draw).", "",
             "| controller | wires | speed [km/h] | pantograph | meets EN 50367 | std [N] | "
             "0.3 Fm [N] | loss of contact [%] |", "|---|---|---|---|---|---|---|---|"]
    for (name, level, speed, which), g in table.groupby(_GROUPS, sort=False):
        lines.append(f"| {name} | {level} | {speed:g} | {which} | {int(g['en50367'].sum())} "
                     f"of {len(g)} | {spread(g['std'])} | "
                     f"{0.3 * target_mean_force(speed):.1f} | "
                     f"{spread(g['loss_of_contact_pct'])} |")
    lines += ["", compact_markdown(table), "", pair_markdown(table)]
    passing = table.groupby(_GROUPS, sort=False)["en50367"].all()
    met = [f"{c} ({lv}, {s:g} km/h, {w})" for (c, lv, s, w), ok in passing.items() if ok]
    lines += ["", "Combinations where every seed meets EN 50367: "
              + (", ".join(met) if met else "none") + ".", ""]
    return "\n".join(lines)


def compact_markdown(table: Any) -> str:
    """The std of a single pantograph's filtered contact force [N] (median [5-95 %] over the
    seeds) per controller and speed, a column per level of wires, and 0.3 Fm beside: the table
    the README shows."""
    table = table[table["pantograph"] == "single"]
    levels = list(dict.fromkeys(table["level"]))
    head = ("| controller | speed [km/h] | 0.3 Fm [N] | "
            + " | ".join(f"std [N], {lv} wires" for lv in levels) + " |")
    lines = [head, "|" + "---|" * (3 + len(levels))]
    for (name, speed), g in table.groupby(["controller", "speed_kmh"], sort=False):
        cells = [spread(g[g["level"] == lv]["std"]) for lv in levels]
        lines.append(f"| {name} | {speed:g} | {0.3 * target_mean_force(speed):.1f} | "
                     + " | ".join(cells) + " |")
    return "\n".join(lines)


def pair_markdown(table: Any) -> str:
    """A pair's leading and trailing pantographs side by side: per controller and speed, the
    std [N] (median [5-95 %] over seeds and wires) and the loss of contact [%] of each, and the
    single pantograph's std beside."""
    if not (table["pantograph"] == "trailing").any():
        return ""
    head = ("| controller | speed [km/h] | 0.3 Fm [N] | std [N], single | std [N], leading | "
            "std [N], trailing | loss [%], leading | loss [%], trailing |")
    lines = [head, "|" + "---|" * 8]
    for (name, speed), g in table.groupby(["controller", "speed_kmh"], sort=False):
        of = {w: g[g["pantograph"] == w] for w in ("single", "leading", "trailing")}
        lines.append(f"| {name} | {speed:g} | {0.3 * target_mean_force(speed):.1f} | "
                     + " | ".join(spread(of[w]["std"]) for w in of) + " | "
                     + " | ".join(spread(of[w]["loss_of_contact_pct"])
                                  for w in ("leading", "trailing")) + " |")
    return "\n".join(lines)


def plot_figures(table: Any, out: Path) -> list[Path]:
    """A single pantograph's std distribution per controller and wires (over seeds and
    speeds), and each metric against speed with its 5-95 % band over seeds, per controller, a
    panel per level of wires (``reports.plots``' study figures); and, for the pairs, the
    trailing pantograph's figures against the leading one's, passage by passage."""
    from ..reports import plots

    frame = table.drop(columns=["fm", "en50367"])  # verdicts, not labels to split by
    single = frame[frame["pantograph"] == "single"].drop(columns=["pantograph", "pantographs"])
    paths = [out / "distribution_std.png"]
    fig = plots.plot_study_distribution(single, "std", by="controller", pool=("speed_kmh",),
                                        path=paths[0])
    plots.plt.close(fig)
    for metric in ("std", "mean", "loss_of_contact_pct"):
        paths.append(out / f"{metric}_vs_speed.png")
        fig = plots.plot_study_axis(single, "speed_kmh", metric, by="controller",
                                    facet="level", path=paths[-1])
        plots.plt.close(fig)
    keys = ["controller", "level", "speed_kmh", "pantographs", "seed"]
    lead = frame[frame["pantograph"] == "leading"].set_index(keys)
    back = frame[frame["pantograph"] == "trailing"].set_index(keys)
    if len(back):
        paths.append(out / "trailing_vs_leading.png")
        fig = plots.plot_pairs(lead, back, ("std", "loss_of_contact_pct"), by="controller",
                               names=("leading pantograph", "trailing pantograph"),
                               path=paths[-1])
        plots.plt.close(fig)
    return paths
