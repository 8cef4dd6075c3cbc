"""Cross-check of the Rust core (pantors.simulate) against the pure-NumPy reference.

Every scenario runs 2 s (or 1 s) at dt = 1e-4 s (the adaptive run from the paper's x0: 1 s at
5e-5 s, since dt = 1e-4 s is RK4-unstable there) with the noise off and a fault whose rho ramps
from 1 to 0.3 between 0.5 s and 0.7 s plus the paper's bias f(t) = 20 sin(3t) N.
Each recorded channel must agree to 1e-9 in the norm-wise relative error
max|a - b| / max(max|b|, tiny), taken per column for 2-D channels.
"""

from __future__ import annotations

from types import SimpleNamespace
from typing import Any

import numpy as np
import pytest
import scipy.linalg as sla

import pantors
import reference_numpy as ref
from scenarios import scenario

RTOL = 1e-9
TINY = np.finfo(float).tiny
DT = 1e-4
T_END = 2.0
RECORD_EVERY = 10
PAPER_X0 = (0.0, 0.0, 0.0, 0.0, 1.0)  # [chi, x1', x2', x1, x2]: x2 = 1 m
MILD_X0 = (0.0, 0.0, 0.0, 0.0, 0.01)  # x2 = 1 cm
CHANNELS = (
    "time", "states", "contact_force", "contact_force_raw", "u", "delivered",
    "rho", "bias", "omega", "k1_hat", "k4_hat", "k5_hat",
)  # fmt: skip

# rho ramps 1 -> 0.3 on [0.5, 0.7] s; f(t) = 20 sin(3 t) N.
FAULT_TIMES = (0.0, 0.5, 0.7)
FAULT_VALUES = (1.0, 1.0, 0.3)
FAULT_SINUSOIDS = ((20.0, 3.0, 0.0),)

# Distinct values everywhere so that swapped masses, dampings or delta indices show up.
SCRAMBLED = {
    "m1": 11.0, "b1": 60.0, "k1": 5000.0, "m2": 14.0, "b2": 80.0, "kc0": 6500.0,
    "kc1": 3000.0, "bc0": 200.0, "bc1": 100.0,
    "deltas": (0.1, -0.2, 0.3, -0.4, 0.5, -0.6, 0.7, -0.8), "speed": 80.0, "span_length": 50.0,
}  # fmt: skip


def rel_err(a: np.ndarray, b: np.ndarray) -> float:
    """max|a - b| / max(max|b|, tiny) per column (2-D) or overall (1-D); the worst column."""
    a = np.asarray(a, dtype=float)
    b = np.asarray(b, dtype=float)
    assert a.shape == b.shape, f"shape {a.shape} != {b.shape}"
    if a.ndim == 1:
        a, b = a[:, None], b[:, None]
    errs = [
        np.max(np.abs(a[:, j] - b[:, j])) / max(np.max(np.abs(b[:, j])), TINY)
        for j in range(a.shape[1])
    ]
    return float(max(errs))


def compare(result: Any, expected: dict[str, np.ndarray]) -> dict[str, float]:
    """Relative error of every recorded channel of a pantors SimResult against the reference."""
    return {name: rel_err(getattr(result, name), expected[name]) for name in CHANNELS}


def assert_agrees(result: Any, expected: dict[str, np.ndarray], label: str) -> None:
    """All channels within RTOL, the run not flagged diverged."""
    assert expected["diverged_at"] is None, f"{label}: reference diverged"
    assert not result.diverged, f"{label}: core flagged divergence at {result.diverged_at}"
    errs = compare(result, expected)
    bad = {k: f"{v:.3e}" for k, v in errs.items() if not v <= RTOL}
    assert not bad, f"{label}: channels off by more than {RTOL:g}: {bad}"


def fault_pair() -> tuple[Any, ref.RefFault]:
    """The same fault for the core and the reference."""
    core = pantors.FaultProfile(
        rho_times=FAULT_TIMES, rho_values=FAULT_VALUES, bias_sinusoids=FAULT_SINUSOIDS
    )
    mine = ref.RefFault(
        rho_times=FAULT_TIMES, rho_values=FAULT_VALUES, bias_sinusoids=FAULT_SINUSOIDS
    )
    return core, mine


def run_core(
    params: Any, fault: Any, controller: Any, x0: tuple[float, ...], t_end: float = T_END
) -> Any:
    """pantors.simulate on one scenario (noise off, y_r = 100 N)."""
    return pantors.simulate(scenario(controller, params, fault, x0=x0, t_end=t_end, dt=DT,
                                     record_every=RECORD_EVERY))


def run_ref(
    params: Any, fault: ref.RefFault, controller: Any, x0: tuple[float, ...], t_end: float = T_END
) -> dict[str, np.ndarray]:
    """The reference on the same scenario."""
    return ref.simulate(
        ref.ref_params(params), fault, controller, reference=100.0, x0=x0, t_end=t_end,
        dt=DT, record_every=RECORD_EVERY,
    )  # fmt: skip


@pytest.fixture(scope="module")
def params() -> Any:
    """The paper's parameters (Table 1, Section 4)."""
    return pantors.PantographParams.paper()


@pytest.fixture(scope="module")
def design(params: Any) -> Any:
    """An object with .K1 (5,) and .P (5x5 SPD): the LMI design when the package has one, else
    an LQR gain on the nominal augmented plant with P from a Lyapunov equation."""
    if hasattr(pantors, "design_lmi"):
        return pantors.design_lmi(params, uncertainty_scale=0.1)
    mats = ref.plant_matrices(ref.ref_params(params))
    abar, bbar = mats["Abar"], mats["Bbar1"]
    q = np.diag([1.0, 1.0, 1.0, 1e4, 1e4])
    r = np.array([[1e-4]])
    x = sla.solve_continuous_are(abar, bbar, q, r)
    k1 = -np.linalg.solve(r, bbar.T @ x)[0]
    acl = abar + bbar @ k1[None, :]
    p = sla.solve_continuous_lyapunov(acl.T, -np.eye(5))
    return SimpleNamespace(K1=k1, P=p)


def gain_of(design: Any) -> np.ndarray:
    """K1 of the design as a 5-vector."""
    return np.asarray(design.K1, dtype=float).reshape(5)


def test_design_is_usable(params: Any, design: Any) -> None:
    """The K1 used below stabilises the nominal augmented plant and P is SPD."""
    mats = ref.plant_matrices(ref.ref_params(params))
    acl = mats["Abar"] + mats["Bbar1"] @ gain_of(design)[None, :]
    assert np.max(np.linalg.eigvals(acl).real) < 0.0
    p = np.asarray(design.P, dtype=float)
    assert p.shape == (5, 5)
    assert np.allclose(p, p.T, rtol=1e-12, atol=0.0)
    assert np.min(np.linalg.eigvalsh(0.5 * (p + p.T))) > 0.0


@pytest.mark.parametrize("values", [{}, SCRAMBLED, {"nominal": True}], ids=["paper", "scr", "nom"])
def test_plant_matrices(values: dict[str, Any]) -> None:
    """pantors.plant_matrices agrees with the matrices derived from eq. (2)."""
    params = pantors.PantographParams(**values)
    core = pantors.plant_matrices(params)
    mine = ref.plant_matrices(ref.ref_params(params))
    for key, expected in mine.items():
        got = np.asarray(core[key], dtype=float)
        assert got.shape == expected.shape, f"{key}: shape {got.shape} != {expected.shape}"
        scale = max(np.max(np.abs(expected)), TINY)
        err = np.max(np.abs(got - expected)) / scale
        assert err <= 1e-12, f"{key}: relative error {err:.3e}\n{got}\n!=\n{expected}"


def test_passive_paper(params: Any) -> None:
    """Passive uplift of 100 N on the paper's plant with the ramping fault."""
    core_fault, ref_fault = fault_pair()
    got = run_core(params, core_fault, pantors.Passive(uplift=100.0), PAPER_X0)
    want = run_ref(params, ref_fault, ref.RefPassive(uplift=100.0), PAPER_X0)
    assert np.min(want["contact_force_raw"]) < 0.0  # the clip of (3) is exercised
    assert_agrees(got, want, "passive")
    assert np.min(got.contact_force) == 0.0


@pytest.mark.parametrize("values", [SCRAMBLED, {"nominal": True}], ids=["scrambled", "nominal"])
def test_passive_other_plants(values: dict[str, Any]) -> None:
    """Passive runs (1 s) on a plant with all-distinct parameters and on the nominal switch."""
    params = pantors.PantographParams(**values)
    core_fault, ref_fault = fault_pair()
    got = run_core(params, core_fault, pantors.Passive(uplift=90.0), MILD_X0, t_end=1.0)
    want = run_ref(params, ref_fault, ref.RefPassive(uplift=90.0), MILD_X0, t_end=1.0)
    assert_agrees(got, want, f"passive {values}")


def test_fixed_gain(params: Any, design: Any) -> None:
    """u = K1 xbar + 50 N with the stabilising K1 of the design."""
    k = gain_of(design)
    core_fault, ref_fault = fault_pair()
    got = run_core(params, core_fault, pantors.FixedGain(k, u0=50.0), PAPER_X0)
    want = run_ref(params, ref_fault, ref.RefFixedGain(tuple(k), u0=50.0), PAPER_X0)
    assert_agrees(got, want, "fixed gain")


def test_pi(params: Any) -> None:
    """u = 100 + 0.5 e + 20 chi (this PI is stabilising on the nominal plant)."""
    mats = ref.plant_matrices(ref.ref_params(params))
    k_equiv = np.concatenate([[20.0], -0.5 * mats["C"][0]])
    acl = mats["Abar"] + mats["Bbar1"] @ k_equiv[None, :]
    assert np.max(np.linalg.eigvals(acl).real) < 0.0
    core_fault, ref_fault = fault_pair()
    got = run_core(params, core_fault, pantors.PI(0.5, 20.0, u0=100.0), PAPER_X0)
    want = run_ref(params, ref_fault, ref.RefPI(kp=0.5, ki=20.0, u0=100.0), PAPER_X0)
    assert_agrees(got, want, "PI")


def test_span_feedforward(params: Any, design: Any) -> None:
    """The span feedforward on K1 + 50 N, three harmonics learning on the contact force with
    the head's inertia term, one of them held by its amplitude bound (the projection), with
    leakage: the core against the reference's plain loops."""
    k = gain_of(design)
    fields = {"u0": 50.0, "omega": 9.7, "phase": 0.3, "harmonics": (1.0, 2.0, 5.0),
              "gains": (40.0, 25.0, 10.0), "lags": (-1.2, -0.9, 0.4),
              "amplitudes": (500.0, 2.0, 500.0), "leakage": 0.05, "head_mass": 12.0}
    core_fault, ref_fault = fault_pair()
    core = pantors.SpanFeedforward(K=k, **fields)
    got = run_core(params, core_fault, core, MILD_X0)
    want = run_ref(params, ref_fault, ref.RefSpanFeedforward(K=tuple(k), **fields), MILD_X0)
    assert_agrees(got, want, "span feedforward")
    # The bound binds: the u of the same loop without it differs.
    free = run_ref(params, ref_fault, ref.RefSpanFeedforward(
        K=tuple(k), **{**fields, "amplitudes": (500.0, 500.0, 500.0)}), MILD_X0)
    assert np.max(np.abs(free["u"] - want["u"])) > 1e-3


def test_observer_feedback(params: Any) -> None:
    """The LQG observer feedback designed on the paper plant (its actuator lag and disturbance
    states, Kalman and LQR gains from lqg.design), its copy of the command clipped at 130 N so
    that the clip binds: the core against the reference's plain matrix algebra."""
    act = pantors.Actuator(u_min=-300.0, u_max=130.0, time_constant=0.01)
    core = pantors.ObserverFeedback.lqg(params, reference=100.0, actuator=act,
                                        static_state=(0.0, 0.0, 0.0, 0.01, 0.02))
    fields = {name: np.array(getattr(core, name)) for name in ("A", "B", "C", "L", "K", "y0")}
    scalars = {name: getattr(core, name) for name in ("k_chi", "u0", "u_op", "u_min", "u_max")}
    core_fault, ref_fault = fault_pair()
    got = run_core(params, core_fault, core, MILD_X0)
    want = run_ref(params, ref_fault, ref.RefObserverFeedback(**fields, **scalars), MILD_X0)
    assert_agrees(got, want, "observer feedback")
    assert np.max(want["u"]) > 130.0  # the clip binds
    wide = run_ref(params, ref_fault, ref.RefObserverFeedback(
        **fields, **{**scalars, "u_max": 1e6}), MILD_X0)
    assert np.max(np.abs(wide["u"] - want["u"])) > 1e-3


def adaptive_pair(design: Any) -> tuple[Any, ref.RefAdaptive]:
    """The adaptive FTC with Section 4's gains and initial estimates, P of the design, for the
    core (gains from AdaptiveGains.paper()) and the reference (the same numbers typed in)."""
    core = pantors.AdaptiveFtc(
        design, gains=pantors.AdaptiveGains.paper(), k1_hat0=(3.0, 2.0, 0.0, 1.0, 0.0),
        k4_hat0=1.0, k5_hat0=2.0,
    )  # fmt: skip
    mine = ref.RefAdaptive(
        P=np.asarray(design.P, dtype=float), Gamma=5.0, gamma1=1000.0, gamma2=1000.0,
        eta=500.0, rho0=3.0, epsilon=2.0, beta=0.01, k1_hat0=(3.0, 2.0, 0.0, 1.0, 0.0),
        k4_hat0=1.0, k5_hat0=2.0,
    )  # fmt: skip
    return core, mine


@pytest.mark.parametrize(
    ("x0", "dt", "t_end"),
    [(MILD_X0, 1e-4, 2.0), (PAPER_X0, 5e-5, 1.0)],
    ids=["mild_x0_dt1e-4", "paper_x0_dt5e-5"],
)
def test_adaptive(params: Any, design: Any, x0: tuple[float, ...], dt: float, t_end: float) -> None:
    """Adaptive FTC through the fault ramp. With the paper's x0 (x2 = 1 m) the first
    milliseconds are so stiff (k5hat' ~ 1e8 1/s, |u| ~ 1e7 N) that dt = 1e-4 s is RK4-unstable
    (see test_adaptive_paper_x0_diverges_at_dt_1e4); at dt = 5e-5 s the run is bounded."""
    core_ctrl, mine = adaptive_pair(design)
    every = int(round(1e-3 / dt))
    got = pantors.simulate(scenario(core_ctrl, params, fault_pair()[0], x0=x0, t_end=t_end,
                                    dt=dt, record_every=every))
    want = ref.simulate(ref.ref_params(params), fault_pair()[1], mine, reference=100.0, x0=x0,
                        t_end=t_end, dt=dt, record_every=every)  # fmt: skip
    assert want["diverged_at"] is None, "reference run diverged"
    assert np.ptp(want["k5_hat"]) > 1e-2 and np.ptp(want["k4_hat"]) > 1e-2, "no adaptation"
    assert_agrees(got, want, f"adaptive x0={x0} dt={dt}")


def test_adaptive_paper_x0_diverges_at_dt_1e4(params: Any, design: Any) -> None:
    """Paper's x0 and gains at dt = 1e-4 s: RK4 blows up on the second step in the reference
    (k5hat ~ 8e4 after one step); the core must flag divergence at the same step and agree on
    the samples recorded before it. (One step of slack on diverged_at: the contract does not fix
    whether it is the start or the end time of the offending step.)"""
    core_ctrl, mine = adaptive_pair(design)
    sc = scenario(core_ctrl, params, fault_pair()[0], x0=PAPER_X0, t_end=0.01, dt=1e-4,
                  record_every=1)
    with pytest.warns(pantors.DivergenceWarning):
        got = pantors.simulate(sc)
    want = ref.simulate(ref.ref_params(params), fault_pair()[1], mine, reference=100.0,
                        x0=PAPER_X0, t_end=0.01, dt=1e-4, record_every=1)  # fmt: skip
    assert want["diverged_at"] is not None and want["diverged_at"] < 1e-3
    assert got.diverged
    assert abs(got.diverged_at - want["diverged_at"]) <= 1e-4 + 1e-12
    n = min(len(got.time), len(want["time"]))
    assert n >= 1
    for name in CHANNELS:
        err = rel_err(np.asarray(getattr(got, name))[:n], want[name][:n])
        assert err <= RTOL, f"{name} before divergence: relative error {err:.3e}"
