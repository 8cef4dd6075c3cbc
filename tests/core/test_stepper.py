"""The adaptive FTC stepped from Python at a fixed rate, as firmware runs it."""

from __future__ import annotations

import numpy as np
import pytest

import pantors as pt
import reference_numpy as ref


@pytest.fixture(scope="module")
def design() -> pt.LmiDesign:
    return pt.design_lmi(pt.PantographParams(), uncertainty_scale=0.5)


def test_stepper_matches_the_reference_adaptive_laws(design: pt.LmiDesign) -> None:
    params = pt.PantographParams()
    ctrl = pt.AdaptiveFtc(design)
    stepper = ctrl.stepper(params)
    refc = ref.ref_adaptive(ctrl)  # the same (default) gains and initial estimates
    ctx = ref.Context(mats=ref.plant_matrices(ref.ref_params(params)), y_r=100.0)
    z = refc.initial()
    rng = np.random.default_rng(1)
    dt = 1e-4
    for k in range(200):
        t = k * dt
        xbar = np.array([0.2, 0.05, -0.05, 0.0143, 0.0354]) + 1e-3 * rng.standard_normal(5)
        u_ref = refc.output(t, xbar, z, ctx)
        z = ref.rk4_step(lambda tt, zz, xb=xbar: refc.derivative(tt, xb, zz, ctx), t, z, dt)
        u = stepper.step(t, xbar.tolist(), dt)
        assert u == pytest.approx(u_ref, rel=1e-12, abs=1e-12)
    np.testing.assert_allclose(stepper.k1_hat, z[:5], rtol=1e-10, atol=1e-12)
    assert stepper.k4_hat == pytest.approx(z[5], rel=1e-10)
    assert stepper.k5_hat == pytest.approx(z[6], rel=1e-10)


def test_stepper_output_is_the_simulators_first_command(design: pt.LmiDesign) -> None:
    ctrl = pt.AdaptiveFtc(design)
    x0 = (0.0, 0.0, 0.0, 0.0143, 0.0454)
    res = pt.simulate(pt.Scenario(controller=ctrl, x0=x0, t_end=0.01))
    assert ctrl.stepper().output(0.0, list(x0)) == res.u[0]


def test_stepper_refuses_bad_input(design: pt.LmiDesign) -> None:
    stepper = pt.AdaptiveFtc(design).stepper()
    with pytest.raises(ValueError, match="xbar"):
        stepper.step(0.0, [0.0] * 4, 1e-4)
    with pytest.raises(ValueError, match=r"xbar\[2\]"):
        stepper.step(0.0, [0.0, 0.0, float("nan"), 0.0, 0.0], 1e-4)
    with pytest.raises(ValueError, match="dt"):
        stepper.step(0.0, [0.0] * 5, 0.0)
    with pytest.raises(ValueError, match="xbar"):
        stepper.step(0.0, "abcde", 1e-4)
    with pytest.raises(ValueError, match="t has the wrong type"):
        stepper.output("now", [0.0] * 5)
    with pytest.raises(ValueError, match="dt"):
        stepper.step(0.0, [0.0] * 5, None)
    with pytest.raises(ValueError, match="params"):
        pt.AdaptiveFtc(design).stepper("paper")
