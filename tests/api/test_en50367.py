"""The 20 Hz contact-force filter and the EN 50367 assessment."""

from __future__ import annotations

import dataclasses

import numpy as np
import pytest
from scipy import signal

import pantors as pt
from pantors import _core
from pantors.reports.en50367 import assess, target_mean_force


def test_core_filter_is_scipy_butterworth_4_started_at_steady_state() -> None:
    rng = np.random.default_rng(1)
    dt = 1e-3
    x = 100.0 + 50.0 * rng.standard_normal(5000)
    sos = signal.butter(4, 20.0, fs=1.0 / dt, output="sos")
    expected, _ = signal.sosfilt(sos, x, zi=signal.sosfilt_zi(sos) * x[0])
    np.testing.assert_allclose(_core.low_pass(x, dt), expected, rtol=1e-9, atol=1e-9)


def test_filtered_metrics_differ_from_raw_only_in_the_force_statistics() -> None:
    res = pt.simulate(pt.Scenario(t_end=2.0, noise=pt.Noise(seed=3)))
    raw, filt = res.metrics(1.0, 2.0), res.metrics(1.0, 2.0, filtered=True)
    assert filt.std < raw.std  # the 20 Hz filter removes the noise's high frequencies
    assert filt.loss_of_contact_pct == raw.loss_of_contact_pct  # always of the raw C x
    assert filt.u_rms == raw.u_rms
    np.testing.assert_allclose(res.contact_force_filtered,
                               _core.low_pass(res.contact_force, 1e-3))


def test_filter_refuses_samples_too_sparse_for_20_hz() -> None:
    res = pt.simulate(pt.Scenario(t_end=1.0, dt=1e-3, record_every=30))
    with pytest.raises(pt.InputError) as info:
        res.metrics(filtered=True)
    # Said in the fields the user wrote: dt * record_every = 0.03 s.
    assert info.value.field == "record_every" and "dt" in str(info.value)


def test_target_mean_force_is_en50367_for_ac_lines() -> None:
    assert target_mean_force(0.0) == 70.0
    assert target_mean_force(360.0) == pytest.approx(0.00097 * 360.0**2 + 70.0)  # 195.7 N


def _metrics(mean: float, std: float) -> pt.Metrics:
    base = pt.simulate(pt.Scenario(t_end=0.1)).metrics()
    return dataclasses.replace(base, mean=mean, std=std, stat_min=mean - 3 * std,
                               stat_max=mean + 3 * std)


@pytest.mark.parametrize(("mean", "std", "passes"), [
    (150.0, 40.0, (True, True, True)),    # Fm(300) = 157.3 N: sigma 40 <= 47.2, 150 - 120 > 0
    (170.0, 40.0, (False, True, True)),   # mean above Fm
    (150.0, 48.0, (True, False, True)),   # sigma above 0.3 Fm, mean - 3 sigma still > 0
    (100.0, 40.0, (True, True, False)),   # mean - 3 sigma < 0
])
def test_assessment_passes_and_fails_line_by_line(mean: float, std: float,
                                                  passes: tuple[bool, bool, bool]) -> None:
    a = assess(_metrics(mean, std), 300.0)
    assert tuple(c.passed for c in a.criteria) == passes
    assert a.passed is all(passes)
    assert all("EN 50367" in c.source for c in a.criteria)
    assert "FAIL" in a.markdown() or all(passes)


def test_the_paper_run_passes_en50367_with_the_default_design_and_failed_with_bryson() -> None:
    """What the paper does not say: at 360 km/h its contact force passes EN 50367 with the
    default design (scale 0.3, Q = I) and failed on its ripple with the earlier one (scale 0.9,
    Bryson's weights), the catenary being the same."""
    from pantors.model.paper import BRYSON_DT, bryson_design

    sc = pt.Scenario.paper(t_end=20.0)
    a = pt.simulate(sc).assess_en50367(15.0, 20.0)
    assert a.target_mean == pytest.approx(195.712)
    assert [c.passed for c in a.criteria] == [True, True, True]
    earlier = sc.replace(controller=pt.AdaptiveFtc(bryson_design()), dt=BRYSON_DT,
                         record_every=100)
    b = pt.simulate(earlier).assess_en50367(15.0, 20.0)
    assert [c.passed for c in b.criteria] == [True, False, False]
