"""Plots return their Figure (so users can restyle them), draw into a given axes, and say
"paper Fig." only when asked."""

from __future__ import annotations

import matplotlib

matplotlib.use("Agg")

import matplotlib.pyplot as plt  # noqa: E402
import pytest  # noqa: E402
from matplotlib.figure import Figure  # noqa: E402

import pantors as pt  # noqa: E402
from pantors import plots  # noqa: E402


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
    assert isinstance(fig, Figure) and len(fig.axes[0].lines) == 2  # one line per controller
    plt.close(fig)
