"""Tests of the Lemma 2 LMI design (python/pantors/lmi/)."""

from __future__ import annotations

import subprocess
import sys
import time

import numpy as np
import pytest
import scipy.linalg as sla

from pantors.errors import InputError
from pantors.lmi import (
    LmiDesign,
    LmiInfeasibleError,
    design_lmi,
    design_lmi_matrices,
    max_feasible_uncertainty_scale,
    robustness_report,
    uncertainty_structure,
)
from pantors.model import plant_matrices
from pantors.model.params import PantographParams


def _toy() -> dict[str, np.ndarray]:
    """A well-conditioned controllable 5-state chain with one uncertain row."""
    A = np.array([
        [-1.0, 1.0, 0.0, 0.0, 0.0],
        [0.0, -2.0, 1.0, 0.0, 0.0],
        [0.0, 0.0, 0.5, 1.0, 0.0],
        [0.0, 0.0, 0.0, -1.0, 1.0],
        [0.0, 0.0, 0.0, 0.0, -1.5],
    ])
    B1 = np.array([[0.0], [0.0], [0.0], [0.0], [1.0]])
    B2 = np.array([[1.0, 0.0], [0.0, 0.0], [0.0, 0.5], [0.0, 0.0], [0.0, 0.0]])
    H = np.array([[0.0], [0.5], [0.0], [0.0], [0.0]])
    E = np.array([[0.0, 0.3, 0.0, 0.2, 0.0]])
    return {"A": A, "B1": B1, "B2": B2, "H": H, "E": E}


def _known_answer(m: dict[str, np.ndarray], gamma: float, tau: float) -> np.ndarray:
    """Stabilising solution of the Riccati equation whose sub-level set (22) describes.

    A'P + PA + Q + E'E/tau - P (B R^-1 B' - B2 B2'/gamma - tau H H') P = 0 with Q = I, R = 1;
    minimising trace(T), T >= P, over (22)-(23) with fixed gamma, tau gives this P and
    K1 = -R^-1 B' P.
    """
    G = np.hstack([m["B1"], m["B2"], m["H"]])
    Rbig = np.diag([1.0, -gamma, -gamma, -1.0 / tau])
    Qbig = np.eye(5) + m["E"].T @ m["E"] / tau
    return sla.solve_continuous_are(m["A"], G, Qbig, Rbig)


def test_toy_matches_riccati_with_and_without_scaling() -> None:
    m = _toy()
    gamma, tau = 10.0, 1.0
    P_are = _known_answer(m, gamma, tau)
    K_are = -(m["B1"].T @ P_are).reshape(5)
    args = (m["A"], m["B1"], m["B2"], m["H"], m["E"], np.eye(5), 1.0)
    plain = design_lmi_matrices(*args, gamma=gamma, tau=tau)
    scaled = design_lmi_matrices(*args, gamma=gamma, tau=tau,
                                 state_scale=[10.0, 0.1, 3.0, 0.3, 1.0], input_scale=5.0,
                                 disturbance_scale=0.2)
    for d in (plain, scaled):
        assert d.verified
        np.testing.assert_allclose(d.P, P_are, rtol=2e-3, atol=2e-4)
        np.testing.assert_allclose(d.K1, K_are, rtol=2e-3, atol=2e-4)
    np.testing.assert_allclose(scaled.P, plain.P, rtol=1e-3, atol=1e-4)
    np.testing.assert_allclose(scaled.K1, plain.K1, rtol=1e-3, atol=1e-4)


def test_toy_free_gamma_tau_same_with_and_without_scaling() -> None:
    m = _toy()
    args = (m["A"], m["B1"], m["B2"], m["H"], m["E"], np.eye(5), 1.0)
    plain = design_lmi_matrices(*args)
    scaled = design_lmi_matrices(*args, state_scale=[10.0, 0.1, 3.0, 0.3, 1.0], input_scale=5.0,
                                 disturbance_scale=0.2)
    assert plain.verified and scaled.verified
    assert plain.gamma is not None and scaled.gamma is not None
    assert scaled.gamma == pytest.approx(plain.gamma, rel=1e-3)
    assert scaled.objective == pytest.approx(plain.objective, rel=1e-3)
    np.testing.assert_allclose(scaled.K1, plain.K1, rtol=5e-3, atol=1e-3)
    np.testing.assert_allclose(scaled.P, plain.P, rtol=5e-3, atol=1e-3)


def test_uncertainty_structure_reproduces_delta_abar1() -> None:
    p = PantographParams(deltas=(1.0, -2.0, 0.5, 3.0, 1.0, 1.0, 1.0, 1.0))
    scale, s = 0.7, 0.3  # s = sin(2 pi v t / L)
    want = np.zeros((5, 5))
    want[1, 1:] = [-scale * p.bc1 / p.m1 * s + 1.0, -2.0, -scale * p.kc1 / p.m1 * s + 0.5, 3.0]
    F = np.diag([s, 1.0, -1.0, 1.0, 1.0])  # sign(delta_i)
    for split in ("balanced", "uniform"):
        H, E = uncertainty_structure(p, scale, split=split)
        assert H.shape == (5, 5) and E.shape == (5, 5)
        np.testing.assert_allclose(H @ F @ E, want, atol=1e-9)
    H0, E0 = uncertainty_structure(PantographParams(deltas=(0.0,) * 8), 0.0)
    assert H0.shape == (5, 0) and E0.shape == (0, 5)


def test_paper_plant_small_scale_is_feasible_and_fast(paper_params: PantographParams) -> None:
    p = paper_params
    t0 = time.perf_counter()
    d = design_lmi(p, uncertainty_scale=0.1)
    assert time.perf_counter() - t0 < 2.0
    assert d.verified
    assert d.lmi22_max_eig is not None and d.lmi22_max_eig < 0.0
    assert d.lmi22_max_eig_scaled is not None and d.lmi22_max_eig_scaled < 0.0
    assert d.lmi23_min_eig_scaled is not None and d.lmi23_min_eig_scaled > 0.0
    assert d.P.shape == (5, 5) and d.K1.shape == (5,)
    assert np.all(np.linalg.eigvalsh(d.P) > 0.0)
    np.testing.assert_allclose(d.P @ d.X, np.eye(5), atol=1e-6)
    m = plant_matrices(p)
    Acl = m["Abar"] + m["Bbar1"] @ d.K1.reshape(1, 5)
    assert np.max(np.linalg.eigvals(Acl).real) < 0.0
    # The common P is a Lyapunov function at every vertex of F (quadratic stability).
    for v in ((1.0,) * 5, (-1.0,) * 5, (1.0, -1.0, 1.0, -1.0, 1.0)):
        Av = Acl + d.H @ np.diag(v) @ d.E
        assert np.max(np.linalg.eigvalsh(Av.T @ d.P + d.P @ Av)) < 0.0
    rep = robustness_report(d, p)
    assert rep.eigenvalues.shape == (32, 5) and rep.all_hurwitz
    assert rep.cost_bound == pytest.approx(float(d.T[4, 4]))
    assert rep.cost_bound is not None and rep.cost_bound >= rep.lyapunov_value


def test_impossible_uncertainty_raises_with_largest_feasible_scale(
    paper_params: PantographParams,
) -> None:
    p = paper_params
    with pytest.raises(LmiInfeasibleError) as info:
        design_lmi(p, uncertainty_scale=5.0)
    err = info.value
    assert not err.solver_failed
    assert err.scale == 5.0
    assert err.max_feasible_scale is not None and 0.9 < err.max_feasible_scale < 1.0
    msg = str(err)
    assert "infeasible" in msg and "5.0" in msg
    assert f"largest feasible uncertainty_scale: {err.max_feasible_scale:.6g}" in msg
    assert max_feasible_uncertainty_scale(p) == pytest.approx(err.max_feasible_scale)


def _good_p() -> np.ndarray:
    return np.diag([1.0, 2.0, 3.0, 4.0, 5.0])


def test_lmi_design_from_user_arrays() -> None:
    d = LmiDesign(K1=[3.0, 2.0, 0.0, 1.0, 0.0], P=_good_p())
    assert d.K1.shape == (5,) and d.P_min_eig == pytest.approx(1.0)
    assert d.verified is None and d.T is None
    with pytest.raises(ValueError, match="cost_bound needs T"):
        d.cost_bound([0.0, 0.0, 0.0, 0.0, 1.0])


def test_lmi_design_rejects_nonsymmetric_p() -> None:
    P = _good_p()
    P[0, 1] = 0.5
    with pytest.raises(InputError, match="must be symmetric") as info:
        LmiDesign(K1=np.zeros(5), P=P)
    assert info.value.field == "P"


def test_lmi_design_rejects_indefinite_p() -> None:
    P = _good_p()
    P[2, 2] = -1.0
    with pytest.raises(InputError, match="must be positive definite") as info:
        LmiDesign(K1=np.zeros(5), P=P)
    assert info.value.field == "P"


@pytest.mark.parametrize("k1", [np.zeros(4), np.zeros((1, 5)), np.zeros(6)])
def test_lmi_design_rejects_wrong_k1_shape(k1: np.ndarray) -> None:
    with pytest.raises(ValueError, match="K1 must have shape"):
        LmiDesign(K1=k1, P=_good_p())


def test_lmi_design_rejects_wrong_p_shape() -> None:
    with pytest.raises(ValueError, match="P must have shape"):
        LmiDesign(K1=np.zeros(5), P=np.eye(4))


def test_importing_pantors_does_not_import_cvxpy() -> None:
    """cvxpy is loaded by the first LMI solve, not by ``import pantors`` or ``pantors.lmi``."""
    code = ("import sys, pantors, pantors.lmi, pantors.model.paper; "
            "assert 'cvxpy' not in sys.modules, 'cvxpy imported'")
    subprocess.run([sys.executable, "-c", code], check=True)


def test_design_arrays_are_read_only_copies() -> None:
    K1, P = np.array([3.0, 2.0, 0.0, 1.0, 0.0]), _good_p()
    d = LmiDesign(K1=K1, P=P, W=np.ones(5), state_scale=np.ones(5))
    K1[0], P[0, 0] = 99.0, 99.0  # the design holds copies
    assert d.K1[0] == 3.0 and d.P[0, 0] == 1.0
    for arr in (d.K1, d.P, d.W, d.state_scale):
        assert arr is not None and not arr.flags.writeable
        with pytest.raises(ValueError, match="read-only"):
            arr[0] = 1.0


def test_solved_design_arrays_are_read_only(paper_design: LmiDesign) -> None:
    for name in ("K1", "P", "X", "W", "T", "H", "E", "state_scale"):
        arr = getattr(paper_design, name)
        assert isinstance(arr, np.ndarray) and not arr.flags.writeable, name
    with pytest.raises(ValueError, match="read-only"):
        paper_design.P[0, 0] = 0.0


@pytest.mark.parametrize(
    ("changes", "field"),
    [
        ({"gamma": -1.0}, "gamma"),
        ({"tau": float("nan")}, "tau"),
        ({"uncertainty_scale": -0.5}, "uncertainty_scale"),
        ({"W": np.zeros(4)}, "W"),
        ({"X": -np.eye(5)}, "X"),
        ({"H": np.zeros((5, 1))}, "E"),
    ],
)
def test_design_refusals_name_the_field(changes: dict, field: str) -> None:
    with pytest.raises(InputError) as info:
        LmiDesign(K1=np.zeros(5), P=_good_p(), **changes)
    assert info.value.field == field


@pytest.mark.parametrize(
    ("kwargs", "field"),
    [
        ({"uncertainty_scale": -1.0}, "uncertainty_scale"),
        ({"gamma": 0.0}, "gamma"),
        ({"R": [1.0, 2.0]}, "R"),
        ({"Q": np.ones((5, 4))}, "Q"),
        ({"split": "sideways"}, "split"),
    ],
)
def test_design_lmi_refusals_name_the_field(
    paper_params: PantographParams, kwargs: dict, field: str
) -> None:
    with pytest.raises(InputError) as info:
        design_lmi(paper_params, **kwargs)
    assert info.value.field == field
