"""Numerics and physics checks: RK4 order, static equilibrium, fault profiles, noise, bad input."""

from __future__ import annotations

import math
from typing import Any

import numpy as np
import pytest

import pantors
import reference_numpy as ref
from scenarios import ZERO_X0, scenario

CONSTANT_CATENARY: dict[str, Any] = {"kc1": 0.0, "bc1": 0.0, "deltas": (0.0,) * 8}
ORDER_DTS = (4e-3, 2e-3, 1e-3, 5e-4, 2.5e-4)  # [s]; all divide the 0.1 s record period
# Scenario insists that noise.sample_time is a whole number of steps even with the noise off
# (Noise.off() keeps sample_time = 0.01 s, 2.5 steps of 4e-3 s): a silent noise every 0.02 s.
NOISE_OFF_ORDER: dict[str, Any] = {"power": 0.0, "sample_time": 0.02, "seed": 0}


def observed_orders(finals: list[np.ndarray], scale: np.ndarray) -> list[float]:
    """log2(d_i / d_{i+1}), d_i = max_j |y_j(dt_i) - y_j(dt_{i+1})| / scale_j, dt halved each
    time: the observed order of convergence."""
    diffs = [np.max(np.abs(a - b) / scale) for a, b in zip(finals[:-1], finals[1:], strict=True)]
    return [math.log2(d0 / d1) for d0, d1 in zip(diffs[:-1], diffs[1:], strict=True)]


# --------------------------------------------------------------------------------------------
# RK4 order
# --------------------------------------------------------------------------------------------


@pytest.mark.parametrize("which", ["passive", "pi"])
def test_rk4_order_core(which: str) -> None:
    """State at t = 1 s on the paper's time-varying plant converges with order 4 in dt."""
    controller: Any
    if which == "passive":
        controller = pantors.Passive(uplift=100.0)
    else:
        controller = pantors.PI(0.5, 20.0, u0=100.0)
    finals: list[np.ndarray] = []
    scale = np.ones(5)
    for dt in ORDER_DTS:
        res = pantors.simulate(
            scenario(controller, noise=pantors.Noise(**NOISE_OFF_ORDER), dt=dt, t_end=1.0,
                     record_every=int(round(0.1 / dt)))
        )  # fmt: skip
        assert res.time[-1] == pytest.approx(1.0, abs=1e-12)
        finals.append(np.asarray(res.states[-1], dtype=float))
        scale = np.max(np.abs(res.states), axis=0)
    orders = observed_orders(finals, np.maximum(scale, 1e-300))
    assert all(3.8 <= q <= 4.2 for q in orders), f"observed orders {orders}"


def test_rk4_order_reference() -> None:
    """The reference itself is fourth order (guards the yardstick of the cross-checks)."""
    p = ref.RefParams()
    finals: list[np.ndarray] = []
    scale = np.ones(5)
    for dt in ORDER_DTS:
        res = ref.simulate(p, ref.RefFault(), ref.RefPassive(100.0), x0=ZERO_X0, t_end=1.0,
                           dt=dt, record_every=int(round(0.1 / dt)))  # fmt: skip
        assert res["time"][-1] == pytest.approx(1.0, abs=1e-12)
        finals.append(res["states"][-1])
        scale = np.max(np.abs(res["states"]), axis=0)
    orders = observed_orders(finals, np.maximum(scale, 1e-300))
    assert all(3.8 <= q <= 4.2 for q in orders), f"observed orders {orders}"


# --------------------------------------------------------------------------------------------
# Static equilibrium on a constant catenary
# --------------------------------------------------------------------------------------------


def test_passive_settles_to_uplift() -> None:
    """kc1 = bc1 = 0, deltas 0, uplift F0 = 120 N: F_c -> F0, x1 -> F0/kc0, x2 -> x1 + F0/k1,
    velocities -> 0 and chi' -> y_r - F0 = -20 N (slowest pole ~ -4.6 1/s, 8 s is plenty)."""
    f0 = 120.0
    params = pantors.PantographParams(**CONSTANT_CATENARY)
    res = pantors.simulate(scenario(pantors.Passive(uplift=f0), params, t_end=8.0))
    x1 = f0 / params.kc0
    x2 = x1 + f0 / params.k1
    assert res.contact_force[-1] == pytest.approx(f0, rel=1e-3)
    assert res.contact_force_raw[-1] == pytest.approx(f0, rel=1e-3)
    assert res.states[-1, 3] == pytest.approx(x1, rel=1e-3)
    assert res.states[-1, 4] == pytest.approx(x2, rel=1e-3)
    assert abs(res.states[-1, 1]) < 1e-6 and abs(res.states[-1, 2]) < 1e-6
    one_second = int(round(1.0 / (res.time[1] - res.time[0])))
    chi_rate = (res.states[-1, 0] - res.states[-1 - one_second, 0]) / 1.0
    assert chi_rate == pytest.approx(100.0 - f0, rel=1e-3)
    # The reference on the same scenario reaches the same point.
    mine = ref.simulate(ref.ref_params(params), ref.RefFault(), ref.RefPassive(f0), x0=ZERO_X0,
                        t_end=8.0, dt=1e-3, record_every=100)  # fmt: skip
    np.testing.assert_allclose(res.states, mine["states"], rtol=0, atol=1e-9)


def test_nominal_switch_drops_uncertainty(paper_params: pantors.PantographParams) -> None:
    """nominal=True on the paper's parameters simulates the constant-catenary, delta-free plant."""
    nominal = paper_params.replace(nominal=True)
    constant = pantors.PantographParams(**CONSTANT_CATENARY)
    a = pantors.simulate(scenario(pantors.Passive(uplift=100.0), nominal, t_end=2.0))
    b = pantors.simulate(scenario(pantors.Passive(uplift=100.0), constant, t_end=2.0))
    np.testing.assert_allclose(a.states, b.states, rtol=1e-12, atol=1e-14)
    c = pantors.simulate(scenario(pantors.Passive(uplift=100.0), t_end=2.0))
    assert np.max(np.abs(c.states[:, 3] - a.states[:, 3])) > 1e-4  # the uncertainty matters


# --------------------------------------------------------------------------------------------
# Fault profiles
# --------------------------------------------------------------------------------------------


def test_paper_fault_profile() -> None:
    """rho = 1 until 10 s, 1 - 4 (t - 10) on [10, 10.2] s, 0.2 after; f = 20 sin(3t)."""
    fault = pantors.FaultProfile.paper()
    t = np.array([0.0, 5.0, 10.0, 10.1, 10.2, 15.0])
    np.testing.assert_allclose(fault.rho_at(t), [1.0, 1.0, 1.0, 0.6, 0.2, 0.2], rtol=0, atol=1e-12)
    np.testing.assert_allclose(fault.bias_at(t), 20.0 * np.sin(3.0 * t), rtol=0, atol=1e-12)


def test_step_fault_profile_holds() -> None:
    """FaultProfile.step(10, 0.2): 1 before 10 s, 0.2 from 10 s on (no ramp)."""
    fault = pantors.FaultProfile.step(10.0, 0.2)
    t = np.array([0.0, 9.999, 10.0, 10.1, 30.0])
    np.testing.assert_allclose(fault.rho_at(t), [1.0, 1.0, 0.2, 0.2, 0.2], rtol=0, atol=1e-15)
    np.testing.assert_allclose(fault.bias_at(t), 0.0, rtol=0, atol=0)


def test_none_and_constant_profiles() -> None:
    """none(): rho = 1, f = 0; constant(0.5): rho = 0.5."""
    t = np.array([0.0, 3.0, 50.0])
    np.testing.assert_array_equal(pantors.FaultProfile.none().rho_at(t), 1.0)
    np.testing.assert_array_equal(pantors.FaultProfile.none().bias_at(t), 0.0)
    np.testing.assert_allclose(pantors.FaultProfile.constant(0.5).rho_at(t), 0.5, atol=1e-15)


@pytest.mark.parametrize("interp", ["linear", "hold"])
def test_general_fault_profile(interp: Any) -> None:
    """Breakpoints (1, 0.9), (2, 0.5), (4, 0.7) and a bias of 3 + 2 sin(5t + 0.3) plus breakpoints
    (1, 0), (3, 10): before, at, between and after the breakpoints, against hand values."""
    fault = pantors.FaultProfile(
        rho_times=(1.0, 2.0, 4.0), rho_values=(0.9, 0.5, 0.7), bias_constant=3.0,
        bias_sinusoids=((2.0, 5.0, 0.3),), bias_times=(1.0, 3.0), bias_values=(0.0, 10.0),
        rho_interp=interp, bias_interp=interp,
    )  # fmt: skip
    t = np.array([0.0, 1.0, 1.5, 2.0, 3.0, 4.0, 9.0])
    if interp == "linear":
        rho = [0.9, 0.9, 0.7, 0.5, 0.6, 0.7, 0.7]
        pieces = [0.0, 0.0, 2.5, 5.0, 10.0, 10.0, 10.0]
    else:
        rho = [0.9, 0.9, 0.9, 0.5, 0.5, 0.7, 0.7]
        pieces = [0.0, 0.0, 0.0, 0.0, 10.0, 10.0, 10.0]
    bias = 3.0 + 2.0 * np.sin(5.0 * t + 0.3) + np.array(pieces)
    np.testing.assert_allclose(fault.rho_at(t), rho, rtol=0, atol=1e-12)
    np.testing.assert_allclose(fault.bias_at(t), bias, rtol=0, atol=1e-12)
    mine = ref.RefFault(
        rho_times=(1.0, 2.0, 4.0), rho_values=(0.9, 0.5, 0.7), rho_interp=interp,
        bias_constant=3.0, bias_sinusoids=((2.0, 5.0, 0.3),), bias_times=(1.0, 3.0),
        bias_values=(0.0, 10.0), bias_interp=interp,
    )  # fmt: skip
    np.testing.assert_allclose([mine.rho(ti) for ti in t], rho, rtol=0, atol=1e-12)
    np.testing.assert_allclose([mine.bias(ti) for ti in t], bias, rtol=0, atol=1e-12)


# --------------------------------------------------------------------------------------------
# Noise
# --------------------------------------------------------------------------------------------

NOISE_POWER = 100.0
NOISE_TS = 1e-3  # [s]


def noise_run(seed: int, sample_time: float = NOISE_TS, t_end: float = 100.0) -> np.ndarray:
    """omega (N, 2) recorded every step of dt = 1e-3 s on the passive paper plant."""
    noise = pantors.Noise(power=NOISE_POWER, sample_time=sample_time, seed=seed)
    res = pantors.simulate(
        scenario(pantors.Passive(uplift=100.0), noise=noise, t_end=t_end, dt=1e-3, record_every=1)
    )
    omega = np.asarray(res.omega, dtype=float)
    assert omega.shape == (int(round(t_end / 1e-3)) + 1, 2)
    return omega


@pytest.fixture(scope="module")
def omega_seed7() -> np.ndarray:
    """1e5 + 1 held samples of both streams, seed 7."""
    return noise_run(7)


def test_noise_variance_and_independence(omega_seed7: np.ndarray) -> None:
    """Each sample ~ N(0, power/Ts): variance within 5 %, mean ~ 0, the two streams and
    consecutive samples uncorrelated."""
    w = omega_seed7
    expected_var = NOISE_POWER / NOISE_TS
    for j in range(2):
        assert np.var(w[:, j]) == pytest.approx(expected_var, rel=0.05)
        assert abs(np.mean(w[:, j])) < 5.0 * math.sqrt(expected_var / len(w))
        assert abs(np.corrcoef(w[:-1, j], w[1:, j])[0, 1]) < 0.02
    assert abs(np.corrcoef(w[:, 0], w[:, 1])[0, 1]) < 0.02


def test_noise_seeds(omega_seed7: np.ndarray) -> None:
    """Same seed: identical streams; another seed: different, uncorrelated streams."""
    again = noise_run(7)
    np.testing.assert_array_equal(again, omega_seed7)
    other = noise_run(8)
    assert not np.array_equal(other, omega_seed7)
    for j in range(2):
        assert abs(np.corrcoef(other[:, j], omega_seed7[:, j])[0, 1]) < 0.02


def test_noise_is_held_for_sample_time() -> None:
    """Ts = 10 dt: the sample changes about once every 10 steps (1000 changes in 10 s)."""
    w = noise_run(3, sample_time=1e-2, t_end=10.0)
    changes = np.count_nonzero(np.diff(w, axis=0) != 0.0, axis=0)
    assert np.all((changes >= 995) & (changes <= 1001)), f"changes per stream {changes}"


# --------------------------------------------------------------------------------------------
# Bad input
# --------------------------------------------------------------------------------------------


@pytest.mark.parametrize(
    ("changes", "field"),
    [
        ({"m1": 0.0}, "m1"),
        ({"m1": float("nan")}, "m1"),
        ({"k1": -1.0}, "k1"),
        ({"deltas": (1.0,) * 7}, "deltas"),
    ],
)
def test_bad_params_raise(changes: dict[str, Any], field: str) -> None:
    """PantographParams rejects non-physical values with a ValueError naming the field."""
    with pytest.raises(ValueError, match=field):
        pantors.PantographParams(**changes)
