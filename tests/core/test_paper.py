"""Section 4 reproduced: what the paper claims against what the simulation shows."""

from __future__ import annotations

import json
import subprocess
import sys
import warnings

import numpy as np
import pytest

import pantors as pt
from pantors import _core
from pantors.cli import main
from pantors.lmi.design import design_lmi_fixed_p
from pantors.model.paper import (
    BRYSON_DT,
    PAPER_DT,
    PAPER_Q,
    PAPER_R,
    PAPER_UNCERTAINTY_SCALE,
    bryson_design,
    solve_paper_design,
)


@pytest.fixture(scope="module")
def paper_runs(paper_scenario: pt.Scenario) -> dict[str, pt.SimResult]:
    sc = paper_scenario
    runs = pt.simulate_batch([sc, sc.replace(controller=pt.Passive(100.0))], progress=False)
    return {"adaptive": runs[0], "passive": runs[1]}


def test_full_paper_uncertainty_is_infeasible_and_design_scale_is_inside_the_limit(
    paper_params: pt.PantographParams, paper_design: pt.LmiDesign,
) -> None:
    with pytest.raises(pt.LmiInfeasibleError) as info:
        pt.design_lmi(paper_params, uncertainty_scale=1.0)
    limit = info.value.max_feasible_scale
    assert limit is not None and PAPER_UNCERTAINTY_SCALE < limit < 1.0
    assert paper_design.uncertainty_scale == PAPER_UNCERTAINTY_SCALE


def test_shipped_design_satisfies_the_lmis_and_matches_a_fresh_solve(
    paper_params: pt.PantographParams, paper_design: pt.LmiDesign,
) -> None:
    """The design the core ships (panto_core::paper) is what Scenario.paper() runs; the NumPy
    check of (22)-(23) on it has strict signs; P alone is a certificate (with X = P^-1 held,
    (22)-(23) are feasible in W, T, gamma, tau); and a fresh cvxpy + Clarabel solve lands on it
    to the solver's tolerance (its last digits depend on the solver build and the BLAS)."""
    shipped = _core.paper_design()
    np.testing.assert_array_equal(paper_design.P, shipped["P"])
    np.testing.assert_array_equal(paper_design.K1, shipped["K1"])
    assert paper_design.solver_status == "shipped" and paper_design.verified
    assert paper_design.lmi22_max_eig is not None and paper_design.lmi22_max_eig < 0.0
    assert paper_design.lmi23_min_eig is not None and paper_design.lmi23_min_eig > 0.0
    sc = pt.Scenario.paper()
    assert isinstance(sc.controller, pt.AdaptiveFtc)
    np.testing.assert_array_equal(sc.controller.P, shipped["P"])

    P = np.asarray(shipped["P"], dtype=np.float64)
    cert = design_lmi_fixed_p(paper_params, P, uncertainty_scale=PAPER_UNCERTAINTY_SCALE,
                              Q=PAPER_Q, R=PAPER_R)
    np.testing.assert_array_equal(cert.P, 0.5 * (P + P.T))
    assert cert.tau is not None and cert.tau > 0.0
    assert cert.lmi22_max_eig_scaled is not None and cert.lmi22_max_eig_scaled < 0.0
    assert cert.lmi23_min_eig_scaled is not None and cert.lmi23_min_eig_scaled > 0.0
    assert cert.P_min_eig > 0.0 and cert.verified

    fresh = solve_paper_design()
    assert fresh.verified and fresh.gamma is not None and paper_design.gamma is not None
    # Clarabel's default tolerances are 1e-8 on the scaled problem; across BLAS builds P moved
    # in its 7th digit, and on an AMD EPYC with cvxpy 1.9.4 and Clarabel 0.11.1 (2026-12-22)
    # by 1.6e-6 of its largest entry. K1 comes out of the solve through P's inverse (P's
    # condition number is 5e5), so it moves more: 3.0e-5 of its largest entry on that machine.
    # 1e-5 (P) and 1e-4 (K1) hold that with a margin and still fail on any other design (the
    # next weight set differs in its first digit).
    np.testing.assert_allclose(fresh.P, P, rtol=0.0, atol=1e-5 * np.abs(P).max())
    np.testing.assert_allclose(fresh.K1, paper_design.K1, rtol=0.0,
                               atol=1e-4 * np.abs(paper_design.K1).max())
    assert fresh.gamma == pytest.approx(paper_design.gamma, rel=1e-5)
    assert fresh.objective == pytest.approx(paper_design.objective, rel=1e-5)


def test_import_and_paper_scenario_load_no_solver() -> None:
    """`import pantors` and `Scenario.paper()` import no cvxpy (so neither JAX, which cvxpy
    imports when it is installed): the design is data."""
    code = ("import sys, pantors; pantors.Scenario.paper(); "
            "bad = [m for m in ('cvxpy', 'jax', 'clarabel') if m in sys.modules]; "
            "assert not bad, bad")
    subprocess.run([sys.executable, "-c", code], check=True)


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


def test_milder_catenary_keeps_the_force_spread_small(paper_scenario: pt.Scenario) -> None:
    params = pt.PantographParams(kc1=0.3 * 7000.0, bc1=0.3 * 240.0)
    sc = paper_scenario.replace(params=params, noise=pt.Noise.off())
    m = pt.simulate(sc).metrics(15.0, 20.0)
    assert m.std < 10.0
    assert abs(m.mean - 100.0) < 2.0


def test_paper_x0_is_too_stiff_for_rk4_at_1e4_but_converges_at_the_paper_step(
    paper_scenario: pt.Scenario,
) -> None:
    base = paper_scenario.replace(noise=pt.Noise.off(), t_end=0.5)
    assert base.dt == PAPER_DT == 5e-5
    with pytest.warns(pt.DivergenceWarning):
        coarse = pt.simulate(base.replace(dt=1e-4, record_every=10))
    assert coarse.diverged and coarse.diverged_at is not None and coarse.diverged_at < 1e-3
    fine = pt.simulate(base)
    finer = pt.simulate(base.replace(dt=5e-6, record_every=200))
    assert not fine.diverged and not finer.diverged
    assert np.abs(fine.contact_force - finer.contact_force).max() < 0.5


def test_default_design_beats_the_earlier_bryson_design_after_the_fault(
    paper_scenario: pt.Scenario,
) -> None:
    """The study's choice (scale 0.3, Q = I, R = 1e-4) against the earlier default (scale 0.9,
    Bryson's weights at its own dt = 1e-5 s) on the paper run: a far smaller spread and no
    loss of contact after the fault, with less effort; and the Bryson design cannot run at
    PAPER_DT."""
    short = paper_scenario.replace(t_end=13.0)
    default = pt.simulate(short).metrics(11.0, 13.0)
    earlier_sc = short.replace(controller=pt.AdaptiveFtc(bryson_design()), dt=BRYSON_DT,
                               record_every=round(1e-3 / BRYSON_DT))
    earlier = pt.simulate(earlier_sc).metrics(11.0, 13.0)
    assert default.std < 0.5 * earlier.std
    assert default.loss_of_contact_pct == 0.0 < earlier.loss_of_contact_pct
    with pytest.warns(pt.DivergenceWarning):
        stiff = pt.simulate(earlier_sc.replace(dt=PAPER_DT, record_every=20, t_end=0.01))
    assert stiff.diverged


def test_fixed_lmi_gain_and_pi_track_without_faults(
    paper_scenario: pt.Scenario, paper_design: pt.LmiDesign,
) -> None:
    design = paper_design
    base = paper_scenario.replace(noise=pt.Noise.off(), fault=pt.FaultProfile.none(),
                                  params=pt.PantographParams(kc1=0.0, bc1=0.0), t_end=10.0)
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        fixed = pt.simulate(base.replace(controller=pt.FixedGain.from_design(design)))
        pi = pt.simulate(base.replace(controller=pt.PI(kp=0.5, ki=5.0, u0=100.0)))
    for res in (fixed, pi):
        assert res.metrics(8.0, 10.0).mean == pytest.approx(100.0, abs=0.5)


def test_reproduce_writes_figures_and_metrics(tmp_path, capsys) -> None:  # type: ignore[no-untyped-def]
    # Two seeds of spread keep it short; the README's 50 are checked by test_readme_tables.py.
    assert main(["reproduce", "--out", str(tmp_path), "--no-progress", "--seeds", "2"]) == 0
    for name in ("fig2_displacements.png", "fig3_velocities.png", "fig4_contact_force.png",
                 "adaptive_parameters.png", "metrics.md", "metrics.json"):
        assert (tmp_path / name).stat().st_size > 1000, name
    data = json.loads((tmp_path / "metrics.json").read_text())
    rows = {(r["controller"], r["window"].split(" [")[0]): r for r in data["rows"]}
    assert abs(rows[("adaptive FTC", "after fault")]["mean"] - 100.0) < 5.0
    assert data["spread_seeds"] == {"first": 0, "count": 2, "quantiles": [0.05, 0.5, 0.95],
                                    "source": "batch_metrics"}
    spread = {(r["controller"], r["window"].split(" [")[0]): r for r in data["spread"]}
    s = spread[("adaptive FTC", "after fault")]
    assert s["seeds"] == 2 and s["p5"]["std"] <= s["median"]["std"] <= s["p95"]["std"]
    assert len(data["realistic_actuator"]["spread"]) == len(data["rows"])
    assert "| adaptive FTC |" in capsys.readouterr().out


def test_designs_near_the_feasibility_limit_are_too_stiff_for_the_paper_gains(
    paper_params: pt.PantographParams, paper_design: pt.LmiDesign, paper_scenario: pt.Scenario,
) -> None:
    near = pt.design_lmi(paper_params, uncertainty_scale=0.95)
    b1 = np.array([0.0, 0.0, 1.0 / 13.0, 0.0, 0.0])
    assert np.linalg.norm(near.P @ b1) > 2.0 * np.linalg.norm(bryson_design().P @ b1)
    assert np.linalg.norm(bryson_design().P @ b1) > 5.0 * np.linalg.norm(paper_design.P @ b1)
    with pytest.warns(pt.DivergenceWarning):
        res = pt.simulate(paper_scenario.replace(controller=pt.AdaptiveFtc(near), t_end=0.01,
                                                 dt=BRYSON_DT, record_every=100))
    assert res.diverged_at is not None and res.diverged_at < 1e-3


def test_the_adaptive_defaults_are_section_4s_gains_and_initial_estimates() -> None:
    # Typed in from Section 4 (READING-NOTES: "alpha = 2" read as epsilon); the package's
    # defaults come from the core's AdaptiveGains::paper / AdaptiveState::paper.
    law = _core.paper_adaptive_law()
    g = pt.AdaptiveGains()
    assert np.array_equal(g.Gamma, 5.0 * np.eye(5))
    assert np.array_equal(law["gains"]["Gamma"], 5.0 * np.eye(5))
    section_4 = {"gamma1": 1000.0, "gamma2": 1000.0, "eta": 500.0, "rho0": 3.0,
                 "epsilon": 2.0, "beta": 0.01}
    for name, value in section_4.items():
        assert getattr(g, name) == value == law["gains"][name], name
    ftc = pt.AdaptiveFtc(pt.model.paper.paper_design())
    assert tuple(ftc.k1_hat0) == (3.0, 2.0, 0.0, 1.0, 0.0) == tuple(law["k1_hat0"])
    assert (ftc.k4_hat0, ftc.k5_hat0) == (1.0, 2.0) == (law["k4_hat0"], law["k5_hat0"])
