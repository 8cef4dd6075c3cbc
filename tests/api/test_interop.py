"""Exports to python-control and pandas, and the state-space models."""

from __future__ import annotations

import subprocess
import sys

import numpy as np
import pytest

import pantors as pt

control = pytest.importorskip("control")


@pytest.fixture(scope="module")
def short_run(short_scenario: pt.Scenario) -> pt.SimResult:
    return pt.simulate(short_scenario.replace(t_end=0.2, fault=pt.FaultProfile.paper()))


def test_to_control_has_labelled_signals(short_run: pt.SimResult) -> None:
    res = short_run
    resp = res.to_control()
    assert list(resp.state_labels) == ["chi", "x1_dot", "x2_dot", "x1", "x2"]
    assert list(resp.output_labels) == ["contact_force", "contact_force_raw"]
    np.testing.assert_array_equal(resp.outputs[0], res.contact_force)
    np.testing.assert_array_equal(resp.states[3], res.x1)


def test_plant_statespace_matches_plant_matrices() -> None:
    params = pt.PantographParams()
    ss = pt.plant_statespace(params)
    m = pt.plant_matrices(params)
    np.testing.assert_array_equal(ss["plant"].A, m["A"])
    np.testing.assert_array_equal(ss["augmented"].A, m["Abar"])
    # DC gain from the uplift to the contact force of the constant-catenary plant is 1: the
    # static force balance passes the whole uplift to the wire.
    assert control.dcgain(ss["plant"][0, 0]) == pytest.approx(1.0)


def test_to_pandas_columns(short_run: pt.SimResult) -> None:
    pytest.importorskip("pandas")
    df = short_run.to_pandas()
    assert {"chi", "x1", "contact_force", "delivered", "k1_hat_4"} <= set(df.columns)
    assert df.index.name == "time"


def test_lqr_with_integral_action_tracks_the_reference() -> None:
    params = pt.PantographParams(kc1=0.0, bc1=0.0)
    gain = pt.FixedGain.lqr(params)
    m = pt.plant_matrices(params)
    assert np.linalg.eigvals(m["Abar"] + m["Bbar1"] @ gain.K.reshape(1, 5)).real.max() < 0
    res = pt.simulate(pt.Scenario(params=params, controller=gain, x0=(0, 0, 0, 0, 0),
                                  t_end=5.0))
    assert res.metrics(4.0, 5.0).mean == pytest.approx(100.0, abs=0.5)


def test_lqr_by_scipy_riccati_equals_python_control() -> None:
    """FixedGain.lqr needs no python-control (scipy's Riccati solver), and gives its gain."""
    params = pt.PantographParams()
    m = pt.plant_matrices(params)
    q = np.diag([1.0, 100.0, 100.0, 1e4, 1e4])
    k_control, _, _ = control.lqr(m["Abar"], m["Bbar1"], q, 1e-4)
    np.testing.assert_allclose(pt.FixedGain.lqr(params).K, -np.asarray(k_control).reshape(5),
                               rtol=1e-8)


def test_lqr_imports_no_python_control() -> None:
    code = ("import sys; sys.modules['control'] = None; import pantors as pt; "
            "pt.FixedGain.lqr(); print('ok')")
    out = subprocess.run([sys.executable, "-c", code], check=True, capture_output=True,
                         text=True)
    assert out.stdout.strip() == "ok"
