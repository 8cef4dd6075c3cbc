"""Section 4 reproduced: what the paper claims against what the simulation shows."""

from __future__ import annotations

import json
import warnings

import numpy as np
import pytest

import pantors as pt
from pantors import _core
from pantors.cli import main
from pantors.paper import PAPER_UNCERTAINTY_SCALE, paper_design


@pytest.fixture(scope="module")
def paper_runs() -> dict[str, pt.SimResult]:
    sc = pt.Scenario.paper()
    runs = pt.simulate_batch([sc, sc.replace(controller=pt.Passive(100.0))], progress=False)
    return {"adaptive": runs[0], "passive": runs[1]}


def test_full_paper_uncertainty_is_infeasible_and_design_scale_is_inside_the_limit() -> None:
    with pytest.raises(pt.LmiInfeasibleError) as info:
        pt.design_lmi(pt.PantographParams.paper(), uncertainty_scale=1.0)
    limit = info.value.max_feasible_scale
    assert limit is not None and PAPER_UNCERTAINTY_SCALE < limit < 1.0
    assert paper_design().uncertainty_scale == PAPER_UNCERTAINTY_SCALE


def test_rust_paper_p_matches_the_python_design() -> None:
    p = paper_design().P
    np.testing.assert_allclose(np.asarray(_core.paper_p()), p, rtol=1e-9, atol=1e-9 * abs(p).max())


def test_adaptive_parameters_stay_bounded_and_nothing_diverges(paper_runs: dict) -> None:
    res = paper_runs["adaptive"]
    assert not res.diverged and res.time[-1] == pytest.approx(20.0)
    for arr in (res.k1_hat, res.k4_hat, res.k5_hat, res.states):
        assert np.all(np.isfinite(arr))
    # After the start-up transient the estimates live in a bounded band (Theorem 1).
    late = res.time >= 1.0
    assert np.abs(res.k1_hat[late]).max() < 50.0
    assert 0.0 < res.k4_hat[late].max() < 50.0
    assert res.k5_hat[late].max() < 1e4


def test_adaptive_holds_the_mean_after_the_fault_and_passive_does_not(paper_runs: dict) -> None:
    adaptive = paper_runs["adaptive"].metrics(15.0, 20.0)
    passive = paper_runs["passive"].metrics(15.0, 20.0)
    assert abs(adaptive.mean - 100.0) < 5.0
    # The passive uplift drops with rho = 0.2.
    assert passive.mean < 60.0
    # Averaged over whole spans (which removes the catenary ripple) the adaptive force returns
    # to within 10 N of the reference within a few seconds; the passive one never does.
    recovery = paper_runs["adaptive"].recovery_time(10.0)
    assert recovery is not None and recovery < 5.0
    assert paper_runs["passive"].recovery_time(10.0) is None


def test_milder_catenary_keeps_the_force_spread_small() -> None:
    params = pt.PantographParams(kc1=0.3 * 7000.0, bc1=0.3 * 240.0)
    sc = pt.Scenario.paper(params=params, noise=pt.Noise.off())
    m = pt.simulate(sc).metrics(15.0, 20.0)
    assert m.std < 10.0
    assert abs(m.mean - 100.0) < 2.0


def test_paper_x0_is_too_stiff_for_rk4_at_1e4_but_converges_at_1e5() -> None:
    base = pt.Scenario.paper(noise=pt.Noise.off(), t_end=0.5)
    with pytest.warns(pt.DivergenceWarning):
        coarse = pt.simulate(base.replace(dt=1e-4, record_every=10))
    assert coarse.diverged and coarse.diverged_at is not None and coarse.diverged_at < 1e-3
    fine = pt.simulate(base)
    finer = pt.simulate(base.replace(dt=5e-6, record_every=200))
    assert not fine.diverged and not finer.diverged
    assert np.abs(fine.contact_force - finer.contact_force).max() < 0.5


def test_fixed_lmi_gain_and_pi_track_without_faults() -> None:
    design = paper_design()
    base = pt.Scenario.paper(noise=pt.Noise.off(), fault=pt.FaultProfile.none(),
                             params=pt.PantographParams(kc1=0.0, bc1=0.0), t_end=10.0)
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        fixed = pt.simulate(base.replace(controller=pt.FixedGain.from_design(design)))
        pi = pt.simulate(base.replace(controller=pt.PI(kp=0.5, ki=5.0, u0=100.0)))
    for res in (fixed, pi):
        assert res.metrics(8.0, 10.0).mean == pytest.approx(100.0, abs=0.5)


def test_reproduce_writes_figures_and_metrics(tmp_path, capsys) -> None:  # type: ignore[no-untyped-def]
    assert main(["reproduce", "--out", str(tmp_path), "--no-progress"]) == 0
    for name in ("fig2_displacements.png", "fig3_velocities.png", "fig4_contact_force.png",
                 "adaptive_parameters.png", "metrics.md", "metrics.json"):
        assert (tmp_path / name).stat().st_size > 1000, name
    data = json.loads((tmp_path / "metrics.json").read_text())
    rows = {(r["controller"], r["window"].split(" [")[0]): r for r in data["rows"]}
    assert abs(rows[("adaptive FTC", "after fault")]["mean"] - 100.0) < 5.0
    assert "| adaptive FTC |" in capsys.readouterr().out


def test_designs_near_the_feasibility_limit_are_too_stiff_for_the_paper_gains() -> None:
    near = pt.design_lmi(pt.PantographParams.paper(), uncertainty_scale=0.95)
    b1 = np.array([0.0, 0.0, 1.0 / 13.0, 0.0, 0.0])
    assert np.linalg.norm(near.P @ b1) > 2.0 * np.linalg.norm(paper_design().P @ b1)
    with pytest.warns(pt.DivergenceWarning):
        res = pt.simulate(pt.Scenario.paper(controller=pt.AdaptiveFtc(near), t_end=0.01))
    assert res.diverged_at is not None and res.diverged_at < 1e-3
