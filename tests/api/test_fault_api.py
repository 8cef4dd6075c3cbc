"""The fault API: steps that step everything, exact steps through breakpoints, and a recovery
time that a late noise excursion does not void."""

from __future__ import annotations

import numpy as np
import pytest

import pantors as pt


def test_step_steps_rho_and_the_bias_together() -> None:
    f = pt.FaultProfile.step(t_fault=4.0, rho=0.4, bias=10.0)
    t = np.array([0.0, 3.999, 4.0, 9.0])
    np.testing.assert_array_equal(f.rho_at(t), [1.0, 1.0, 0.4, 0.4])
    np.testing.assert_array_equal(f.bias_at(t), [0.0, 0.0, 10.0, 10.0])
    assert f.fault_time == 4.0
    old = pt.FaultProfile.step(4.0, 0.4, bias=10.0, bias_from_start=True)
    np.testing.assert_array_equal(old.bias_at(t), [10.0] * 4)


def test_an_exact_step_can_be_written_through_breakpoints() -> None:
    f = pt.FaultProfile(rho_times=(0.0, 10.0, 10.0), rho_values=(1.0, 1.0, 0.2))
    np.testing.assert_array_equal(f.rho_at([9.999, 10.0, 20.0]), [1.0, 0.2, 0.2])
    assert f.fault_time == 10.0
    res = pt.simulate(pt.Scenario(t_end=0.2, dt=1e-4, record_every=1, fault=pt.FaultProfile(
        rho_times=(0.0, 0.1, 0.1), rho_values=(1.0, 1.0, 0.5))))
    assert res.rho[res.time < 0.1].max() == 1.0 and res.rho[res.time >= 0.1].max() == 0.5


def test_a_bias_only_fault_has_a_fault_time_and_a_recovery() -> None:
    fault = pt.FaultProfile(bias_times=(0.0, 3.0, 3.0), bias_values=(0.0, 0.0, 30.0))
    assert fault.fault_time == 3.0
    res = pt.simulate(pt.Scenario.paper(t_end=8.0, fault=fault))
    assert res.recovery_time() is not None


def test_recovery_with_a_dwell_survives_a_late_excursion() -> None:
    # The default design never leaves the band (recovery 0); the earlier Bryson design at 0.9
    # takes 1.66 s (its published figure, README until 0.1.0), which is what this test needs.
    from pantors.model.paper import BRYSON_DT, bryson_design

    assert pt.simulate(pt.Scenario.paper(t_end=14.0)).recovery_time(10.0) == 0.0
    res = pt.simulate(pt.Scenario.paper(controller=pt.AdaptiveFtc(bryson_design()),
                                        dt=BRYSON_DT, record_every=100))
    base = res.recovery_time(10.0)
    assert base == pytest.approx(1.66, abs=0.01)
    # An excursion at the very end voids "back for good"; a dwell of 5 spans does not care.
    spoiled = res.contact_force.copy()
    spoiled[res.time > res.time[-1] - 0.3] += 200.0
    hacked = pt.SimResult(**{**res.__dict__, "contact_force": spoiled})
    assert hacked.recovery_time(10.0) is None
    span = res.scenario.params.span_length / res.scenario.params.speed
    assert hacked.recovery_time(10.0, dwell=5 * span) == pytest.approx(base, abs=0.05)
    with pytest.raises(pt.InputError):
        res.recovery_time(10.0, dwell=-1.0)
