"""The actuator model (pantors.Actuator): saturation, rate limit, first-order lag and
anti-windup, each checked against what its definition implies."""

from __future__ import annotations

import numpy as np
import pytest

import pantors as pt

DT = 1e-4


def _run(actuator: pt.Actuator | None, controller: object = None, t_end: float = 0.5,
         **changes: object) -> pt.SimResult:
    sc = pt.Scenario(t_end=t_end, dt=DT, record_every=1, x0=(0.0,) * 5,
                     controller=controller if controller is not None else pt.Passive(100.0),
                     actuator=actuator, **changes)  # type: ignore[arg-type]
    return pt.simulate(sc)


def test_no_actuator_and_wide_static_limits_give_the_same_bits() -> None:
    ideal = _run(None, pt.PI())
    wide = _run(pt.Actuator(-1e12, 1e12), pt.PI())
    assert ideal.states.tobytes() == wide.states.tobytes()
    assert ideal.delivered.tobytes() == wide.delivered.tobytes()
    assert not wide.actuator_limited.any()


def test_saturation_clips_the_delivered_force_and_flags_it() -> None:
    # A stiff PI asks for far more than 150 N while the start transient lasts.
    res = _run(pt.Actuator(0.0, 150.0), pt.PI(kp=20.0, ki=200.0, u0=100.0))
    demand = res.rho * res.u + res.bias
    assert res.delivered.min() >= 0.0 and res.delivered.max() <= 150.0
    np.testing.assert_array_equal(res.delivered, np.clip(demand, 0.0, 150.0))
    np.testing.assert_array_equal(res.actuator_limited, (demand < 0.0) | (demand > 150.0))
    assert res.actuator_limited.any() and not res.actuator_limited.all()


def test_rate_limit_bounds_the_slope_of_the_delivered_force() -> None:
    rate = 2000.0
    # Passive 100 N, then the fault halves rho at 0.1 s: the demand drops by 50 N at once.
    fault = pt.FaultProfile.step(0.1, 0.5)
    res = _run(pt.Actuator(-300.0, 300.0, rate_max=rate), fault=fault)
    slope = np.diff(res.delivered) / DT
    assert np.max(np.abs(slope)) <= rate * (1 + 1e-9)
    # The 50 N drop takes 25 ms at 2 kN/s: limited for about that long, then it settles.
    after = res.time >= 0.1
    limited_time = res.actuator_limited[after].sum() * DT
    assert limited_time == pytest.approx(0.025, abs=2e-3)
    assert res.delivered[-1] == pytest.approx(50.0, abs=1e-6)


def test_first_order_lag_follows_one_minus_exp() -> None:
    tau = 0.02
    fault = pt.FaultProfile.step(0.1, 0.5)
    res = _run(pt.Actuator(-300.0, 300.0, time_constant=tau), fault=fault)
    after = res.time >= 0.1 + DT  # from the first step that sees the new demand
    t = res.time[after] - res.time[after][0]
    f0 = res.delivered[after][0]
    expected = 50.0 + (f0 - 50.0) * np.exp(-t / tau)
    np.testing.assert_allclose(res.delivered[after], expected, atol=1e-6)


def test_anti_windup_holds_the_integral_while_saturated() -> None:
    pi = pt.PI(kp=0.5, ki=50.0, u0=0.0)
    limits = dict(u_min=0.0, u_max=60.0)  # below the 100 N the PI needs: saturated for good
    held = _run(pt.Actuator(**limits), pi, t_end=1.0)
    wound = _run(pt.Actuator(**limits, anti_windup=False), pi, t_end=1.0)
    # Without anti-windup chi integrates the ~40 N shortfall, and u runs far past the limit.
    assert wound.chi[-1] > 40.0 and wound.u[-1] > 30 * 60.0
    # With it, chi moves only while the command is inside the limits, so u stays at the edge.
    assert held.chi[-1] < 0.05 * wound.chi[-1]
    assert held.u[-1] == pytest.approx(60.0, rel=0.01)
    # Between two limited samples chi mostly does not move at all; it does where an inner RK4
    # stage of that step fell inside the limits (the command chatters at the edge).
    lim = held.actuator_limited
    both = lim[:-1] & lim[1:]
    steps = np.diff(held.chi)[both]
    assert steps.size > 1000 and np.count_nonzero(steps) < 0.2 * steps.size


def test_dynamic_actuator_starts_at_the_initial_demand() -> None:
    res = _run(pt.Actuator(-300.0, 300.0, rate_max=2000.0, time_constant=0.01))
    assert res.delivered[0] == pytest.approx(100.0)
    assert not res.actuator_limited.any()


def test_effort_metrics_report_command_delivery_and_limits() -> None:
    res = _run(pt.Actuator(0.0, 150.0), pt.PI(kp=20.0, ki=200.0, u0=100.0))
    m = res.metrics()
    assert m.u_rms == pytest.approx(float(np.sqrt(np.mean(res.u**2))))
    assert m.u_peak == pytest.approx(float(np.max(np.abs(res.u))))
    assert m.delivered_peak <= 150.0
    assert m.limited_pct == pytest.approx(100.0 * res.actuator_limited.mean())
