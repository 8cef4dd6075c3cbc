"""Plots return their Figure (so users can restyle them), draw into a given axes, and say
"paper Fig." only when asked."""

from __future__ import annotations

import matplotlib

matplotlib.use("Agg")

import matplotlib.pyplot as plt  # noqa: E402
import pytest  # noqa: E402
from matplotlib.figure import Figure  # noqa: E402

import pantors as pt  # noqa: E402
from pantors.reports import plots  # noqa: E402


@pytest.fixture(scope="module")
def runs() -> dict[str, pt.SimResult]:
    base = pt.Scenario(t_end=1.0, fault=pt.FaultProfile.step(0.5, 0.5))
    return {"passive": pt.simulate(base), "PI": pt.simulate(base.replace(controller=pt.PI()))}


def test_every_plot_returns_its_figure_and_saves_on_request(runs, tmp_path) -> None:  # type: ignore[no-untyped-def]
    one = runs["PI"]
    figures = [
        plots.plot_displacements(runs), plots.plot_velocities(one),
        plots.plot_contact_force(runs, t_min=0.1), plots.plot_contact_force_panels(runs),
        plots.plot_effort(runs), plots.plot_adaptive(one),
    ]
    for fig in figures:
        assert isinstance(fig, Figure)
        assert "paper" not in fig.get_suptitle()
        plt.close(fig)
    fig = plots.plot_contact_force(runs, tmp_path / "f.png", title="mine")
    assert (tmp_path / "f.png").stat().st_size > 1000 and fig.get_suptitle() == "mine"
    plt.close(fig)


def test_a_panel_draws_into_the_callers_axes(runs) -> None:  # type: ignore[no-untyped-def]
    fig, ax = plt.subplots()
    assert plots.plot_contact_force_panel(runs["PI"], ax, label="PI") is ax
    assert len(ax.lines) >= 3 and ax.get_title() == "PI"
    plt.close(fig)


def test_a_late_start_is_explained_on_the_figure(runs) -> None:  # type: ignore[no-untyped-def]
    fig = plots.plot_contact_force_panels(runs, t_min=0.2)
    texts = [t.get_text() for ax in fig.axes for t in ax.texts]
    assert any("first 0.2 s not shown" in t for t in texts)
    plt.close(fig)


def test_study_figures(tmp_path) -> None:  # type: ignore[no-untyped-def]
    base = pt.Scenario(t_end=0.5, fault=pt.FaultProfile.step(0.2, 0.5))
    study = pt.sweep(base, {"params.speed": [50.0, 100.0], "reference": [80.0, 100.0],
                            "controller": {"PI": pt.PI(), "passive": pt.Passive()},
                            "noise.seed": range(2)})
    table = pt.batch_metrics(study, {"after": (0.3, 0.5)}, progress=False)
    files = table.plot(tmp_path)
    names = {f.name for f in files}
    assert "distribution_after.std.png" in names
    assert "after.std_vs_params.speed.png" in names and "after.mean_vs_reference.png" in names
    assert "heatmap_after.mean_params.speed_reference.png" in names
    assert all(f.stat().st_size > 1000 for f in files)
    fig = plots.plot_study_axis(table, "params.speed", "after.std")
    # One line per controller and reference: the other sweep axis is not pooled.
    assert isinstance(fig, Figure) and len(fig.axes[0].lines) == 4
    plt.close(fig)


# --- figures that do not mislead (issue 17) ---------------------------------------------------

import math  # noqa: E402

import numpy as np  # noqa: E402

from pantors.studies import faultstudy  # noqa: E402
from pantors.studies.study import METRIC_NAMES, BatchMetrics  # noqa: E402


def _unflagged_off_scale(fig: Figure) -> list[str]:
    """The data lines of `fig` that leave their axes without a note saying so."""
    bad = []
    for ax in fig.axes:
        lo, hi = ax.get_ylim()
        notes = " ".join(t.get_text() for t in ax.texts)
        for line in ax.lines:
            if line.get_transform() is not ax.transData:  # axvline, axhline: not data in y
                continue
            y = np.asarray(line.get_ydata(), dtype=float)
            y = y[np.isfinite(y)]
            if ((y < lo) | (y > hi)).any() and f"{line.get_label()} off scale" not in notes:
                bad.append(f"{ax.get_ylabel()}: {line.get_label()}")
    return bad


def test_traces_that_leave_the_axes_say_so() -> None:
    # The second run settles far from the first: Fig. 2 used to scale to the first run only.
    base = pt.Scenario.paper(t_end=1.0, controller=pt.Passive(100.0),  # x0: frame 1 m off
                             fault=pt.FaultProfile.step(0.5, 0.5))
    runs = {"passive 100 N": pt.simulate(base),
            "passive 400 N": pt.simulate(base.replace(controller=pt.Passive(400.0)))}
    for fig in (plots.plot_displacements(runs), plots.plot_velocities(runs),
                plots.plot_contact_force(runs, t_min=0.1), plots.plot_effort(runs)):
        assert _unflagged_off_scale(fig) == []
        plt.close(fig)
    fig = plots.plot_displacements({"passive 100 N": runs["passive 100 N"]})
    notes = " ".join(t.get_text() for t in fig.axes[1].texts)
    assert "from 0.2 s on" in notes and "% of the time" in notes  # the start-up, flagged
    plt.close(fig)


def test_fit_past_start_and_the_flag() -> None:
    x = np.linspace(0.0, 10.0, 1001)
    spike = np.where(x < 0.5, -3400.0, 100.0 + 50.0 * np.sin(x))
    fig, ax = plt.subplots()
    ax.plot(x, spike, label="PI")
    assert plots.fit_past_start(ax, [("PI", x, spike)], 1.0)
    assert ax.get_ylim()[0] > 0.0  # the spike no longer sets the scale
    notes = plots.flag_off_scale(ax, [("PI", x, spike)], "N", of="of the passage")
    assert notes == ["PI off scale 5 % of the passage (-3400 to 150 N)"]
    assert _unflagged_off_scale(fig) == []
    plt.close(fig)


def test_effort_draws_the_actuators_limits_on_linear_axes() -> None:
    sc = pt.Scenario(t_end=1.0, controller=pt.PI(kp=50.0, ki=500.0),
                     actuator=pt.Actuator.realistic())
    fig = plots.plot_effort({"PI": pt.simulate(sc)})
    ax = fig.axes[0]
    assert ax.get_yscale() == "linear"
    levels = {float(line.get_ydata()[0]) for line in ax.lines
              if line.get_transform() is not ax.transData}
    assert {-300.0, 300.0} <= levels
    assert _unflagged_off_scale(fig) == []
    plt.close(fig)


def test_no_unflagged_symlog(runs) -> None:  # type: ignore[no-untyped-def]
    for fig in (plots.plot_effort(runs), plots.plot_adaptive(runs["PI"])):
        for ax in fig.axes:
            assert ax.get_yscale() == "linear" or "symlog" in ax.get_ylabel()
        plt.close(fig)


def test_every_metric_column_has_its_unit() -> None:
    assert set(METRIC_NAMES) <= set(plots.UNITS)
    assert plots.column_label("after.std") == "after.std [N]"
    assert plots.column_label("loss_of_contact_pct") == "loss_of_contact_pct [%]"
    assert plots.column_label("params.speed") == "params.speed [m/s]"
    assert plots.display_name("AdaptiveFtc") == "adaptive FTC"
    assert plots.file_name("after.std_vs_design scale.png") == "after.std_vs_design_scale.png"
    assert plots.file_name("heatmap_x_0.6 +/- 0.3 at 3 Hz.png") == "heatmap_x_0.6_-_0.3_at_3_Hz.png"


@pytest.fixture(scope="module")
def sweep_table() -> BatchMetrics:
    base = pt.Scenario(t_end=0.5, fault=pt.FaultProfile.step(0.2, 0.5))
    study = pt.sweep(base, {"params.speed": [50.0, 100.0], "reference": [80.0, 100.0],
                            "controller": {"PI": pt.PI(), "passive": pt.Passive()},
                            "noise.seed": range(2)})
    return pt.batch_metrics(study, {"after": (0.3, 0.5)}, progress=False)


def test_study_lines_group_by_every_axis_but_the_seed(sweep_table) -> None:  # type: ignore[no-untyped-def]
    fig = plots.plot_study_axis(sweep_table, "params.speed", "after.std")
    ax = fig.axes[0]
    # One line per controller and reference (the 5-95 % band spans the two seeds only).
    assert {line.get_label() for line in ax.lines} == {
        "PI, reference 80 N", "PI, reference 100 N", "passive, reference 80 N",
        "passive, reference 100 N"}
    assert ax.get_xlabel() == "params.speed [m/s]" and ax.get_ylabel() == "after.std [N]"
    assert "pooled" not in ax.get_title() and "2 runs over noise.seed" in ax.get_title()
    plt.close(fig)
    fig = plots.plot_study_axis(sweep_table, "params.speed", "after.std", pool=["reference"])
    assert len(fig.axes[0].lines) == 2 and "pooled over reference" in fig.axes[0].get_title()
    plt.close(fig)
    fig = plots.plot_study_axis(sweep_table, "params.speed", "after.std", facet="reference")
    assert [a.get_title() for a in fig.axes] == ["reference 80", "reference 100"]
    assert all(len(a.lines) == 2 for a in fig.axes)
    plt.close(fig)


def test_study_boxes_group_by_every_axis_but_the_seed(sweep_table) -> None:  # type: ignore[no-untyped-def]
    fig = plots.plot_study_distribution(sweep_table, "after.std")
    ax = fig.axes[0]
    labels = [t.get_text() for t in ax.get_xticklabels()]
    assert len(labels) == 8 and len(set(labels)) == 8  # 2 controllers x 2 speeds x 2 references
    assert "PI, params.speed 50 m/s, reference 80 N" in labels
    assert ax.get_ylabel() == "after.std [N]" and "each box: 2 runs" in ax.get_title()
    plt.close(fig)


def test_study_heatmaps_one_per_metric_with_values_in_cells(sweep_table, tmp_path) -> None:  # type: ignore[no-untyped-def]
    files = sweep_table.plot(tmp_path, metrics=("mean", "std"))
    names = {f.name for f in files}
    assert {"heatmap_after.mean_params.speed_reference.png",
            "heatmap_after.std_params.speed_reference.png"} <= names
    assert all(" " not in n for n in names)
    fig = plots.plot_study_heatmap(sweep_table, "params.speed", "reference", "after.std")
    panels = [a for a in fig.axes if a.images]
    assert [a.get_title() for a in panels] == ["PI", "passive"]  # not pooled over controllers
    for a in panels:
        cells = [t.get_text() for t in a.texts]
        assert len(cells) == 4 and all(c.replace(".", "").isdigit() for c in cells)
        assert a.get_xlabel() == "params.speed [m/s]" and a.get_ylabel() == "reference [N]"
    plt.close(fig)


def test_a_heatmap_takes_labelled_faults(tmp_path) -> None:  # type: ignore[no-untyped-def]
    base = pt.Scenario(t_end=0.5, controller=pt.PI())
    study = pt.sweep(base, {"fault": {"rho 0.2": pt.FaultProfile.step(0.2, 0.2),
                                      "bias 30 N": pt.FaultProfile.step(0.2, 1.0, bias=30.0)},
                            "params.speed": [50.0, 100.0], "noise.seed": range(2)})
    table = pt.batch_metrics(study, {"after": (0.3, 0.5)}, progress=False)
    fig = plots.plot_study_heatmap(table, "params.speed", "fault", "after.std")
    ax = fig.axes[0]
    assert [t.get_text() for t in ax.get_yticklabels()] == ["rho 0.2", "bias 30 N"]
    assert len(ax.texts) == 4
    plt.close(fig)
    names = {f.name for f in table.plot(tmp_path, metrics=("std",))}
    assert "heatmap_after.std_fault_params.speed.png" in names


def test_controller_kinds_by_their_display_names() -> None:
    base = pt.Scenario.paper(t_end=0.3, fault=pt.FaultProfile.step(0.2, 0.5))
    table = pt.batch_metrics([base, base.replace(controller=pt.Passive())], (0.1, 0.3),
                             progress=False)
    fig = plots.plot_study_distribution(table, "std")
    labels = [t.get_text() for t in fig.axes[0].get_xticklabels()]
    assert labels == ["adaptive FTC", "passive"]
    plt.close(fig)


def _fault_study_table() -> BatchMetrics:
    """A fault study's table, made up: two designs of which one is much worse, and LQR-I."""
    rows = []
    for fault, severity in (("rho step", "rho 0.2"), ("bias step", "30 N")):
        for ctrl, scale, weights, std in (("adaptive FTC", 0.3, "Q=I, R=1e-4", 25.0),
                                          ("adaptive FTC", 0.9, "Bryson", 70.0),
                                          ("fixed LMI gain", 0.3, "Q=I, R=1e-4", 30.0),
                                          ("fixed LMI gain", 0.9, "Bryson", 69.0),
                                          ("LQR-I", math.nan, "-", 55.0)):
            for seed in range(3):
                row = {"fault": fault, "severity": severity, "controller": ctrl,
                       "design scale": scale, "design weights": weights, "seed": seed,
                       "diverged": False, "diverged_at": None}
                for w in ("before", "after"):
                    row.update({f"{w}.{m}": std + seed for m in METRIC_NAMES})
                rows.append(row)
    return BatchMetrics(rows, {"before": (5.0, 10.0), "after": (15.0, 20.0)})


def test_fault_study_boxes_one_per_design(tmp_path, monkeypatch) -> None:  # type: ignore[no-untyped-def]
    plt.close("all")
    monkeypatch.setattr(plots.plt, "close", lambda fig=None: None)  # keep them to look at
    files = faultstudy.write_figures(_fault_study_table(), tmp_path)
    names = {f.name for f in files}
    assert all(" " not in n for n in names)
    assert {"distribution_after.std.png", "heatmap_after.std.png",
            "after.std_vs_design_scale.png"} <= names
    figures = [plt.figure(n) for n in plt.get_fignums()]
    box = next(f for f in figures if f.axes[0].get_ylabel() == "after.std [N]"
               and "each box" in f.axes[0].get_title())
    labels = [t.get_text() for t in box.axes[0].get_xticklabels()]
    assert sorted(labels) == sorted([
        "adaptive FTC\ndesign 0.3 / Q=I, R=1e-4", "adaptive FTC\ndesign 0.9 / Bryson",
        "fixed LMI gain\ndesign 0.3 / Q=I, R=1e-4", "fixed LMI gain\ndesign 0.9 / Bryson",
        "LQR-I"])
    assert "pooled over fault (2 values)" in box.axes[0].get_title()
    heat = next(f for f in figures if f.axes[0].images and "after.std" in f.get_suptitle())
    assert len(heat.axes[0].texts) == 2 * 5  # faults x (controller, design), in the cells
    lines = next(f for f in figures if "after.std against design scale" in f.get_suptitle())
    assert len(lines.axes) == 2 and all(len(a.lines) == 4 for a in lines.axes)
    monkeypatch.undo()
    plt.close("all")
