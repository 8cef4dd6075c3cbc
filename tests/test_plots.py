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
