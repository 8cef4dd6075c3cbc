"""The observer-based output feedback (``pt.ObserverFeedback``) and its LQG design: the gains
against python-control's, the checks, the file form, the lanes, the firmware-in-the-loop, and
a run on the FE catenary. The core's law is checked against the NumPy reference in
tests/core/test_reference_crosscheck.py."""

from __future__ import annotations

import numpy as np
import pytest

import pantors as pt
from pantors import fe
from pantors.errors import InputError
from pantors.model import lqg
from pantors.model.controllers import OBSERVER_MEASUREMENTS, OBSERVER_STATES
from pantors.model.files import scenario_from_toml, scenario_to_toml

REST = (0.0, 0.0, 0.0, 0.015, 0.052)


def designed(params: pt.PantographParams, actuator: pt.Actuator | None = None,
             **weights: float) -> pt.ObserverFeedback:
    """The LQG on `params`'s own catenary stiffness, around a rest state at 150 N."""
    return pt.ObserverFeedback.lqg(params, reference=150.0, static_state=REST,
                                   actuator=actuator, **weights)


def quiet(controller: object, t_end: float = 2.0) -> pt.Scenario:
    """The paper scenario with no fault and no noise."""
    return pt.Scenario.paper(controller=controller, t_end=t_end, fault=pt.FaultProfile.none(),
                             noise=pt.Noise.off(), reference=150.0)


def test_gains_are_python_controls_lqr_and_lqe(paper_params: pt.PantographParams) -> None:
    """K (with k_chi) is python-control's lqr of the reduced model with the integral, L its
    lqe with the same noises: an independent Riccati solver."""
    control = pytest.importorskip("control")
    act = pt.Actuator.realistic()
    c = designed(paper_params, act, control_weight=1e-3)
    m = lqg.reduced_model(paper_params, act)
    a, b, cy, cs = m["A"], m["B"], m["Cy"], m["Cs"]
    n = a.shape[0]
    az = np.block([[np.zeros((1, 1)), -cs.reshape(1, n)], [np.zeros((n, 1)), a]])
    bz = np.concatenate([[0.0], b]).reshape(-1, 1)
    q = np.zeros((n + 1, n + 1))
    q[0, 0] = 1.0 / lqg.CHI_SCALE**2
    q[1:5, 1:5] = np.diag(lqg.STATE_WEIGHTS)
    q += lqg.REGULARISE * np.trace(q) * np.eye(n + 1)
    k, _, _ = control.lqr(az, bz, q, np.array([[1e-3]]))
    np.testing.assert_allclose(c.k_chi, -k[0, 0], rtol=1e-6)
    np.testing.assert_allclose(c.K[:n], -k[0, 1:], rtol=1e-6, atol=1e-9 * np.abs(k).max())
    w = np.zeros((n, n))
    w[0, 0] = lqg.ACCELERATION_PSD / paper_params.m1**2
    w[1, 1] = lqg.ACCELERATION_PSD / paper_params.m2**2
    w[n - 1, n - 1] = 2.0 * lqg.DISTURBANCE_STD**2 / lqg.DISTURBANCE_TIME
    v = np.diag([lqg.POSITION_PSD, lqg.POSITION_PSD, lqg.FORCE_PSD])
    gain, _, _ = control.lqe(a, np.eye(n), cy, w, v)
    np.testing.assert_allclose(c.L[:n], gain, rtol=1e-5, atol=1e-6 * np.abs(gain).max())
    poles = lqg.poles(c)
    assert np.all(poles["observer"].real < 0.0) and np.all(poles["regulator"].real < 0.0)


def test_the_operating_point_gives_the_reference(paper_params: pt.PantographParams) -> None:
    """At the rest state with q = 0 the command is y_r, the observer is fed the actuator's
    limits, and an ideal actuator leaves the lag's entry unused (the model has five)."""
    act = pt.Actuator.realistic()
    c = designed(paper_params, act)
    assert c.u0 + c.k_chi * REST[0] == pytest.approx(150.0)
    assert (c.u_min, c.u_max) == (act.u_min, act.u_max)
    assert c.y0[0] == REST[3] and c.y0[1] == REST[4]
    ideal = designed(paper_params)
    assert ideal.u_max >= 1e6
    assert not np.any(ideal.A[5]) and not np.any(ideal.A[:, 5]) and ideal.K[5] == 0.0


@pytest.mark.parametrize(("change", "field"), [
    ({"A": np.full((6, 6), np.nan)}, "controller.A[0]"),
    ({"L": np.pad([[0.0, 0.0, 0.0], [0.0, np.inf, 0.0]], ((0, 4), (0, 0)))}, "controller.L[4]"),
    ({"A": np.zeros((7, 7))}, "controller.A"),
    ({"u_min": 10.0, "u_max": 5.0}, "controller.u_min"),
    ({"y0": (0.0, np.nan)}, "controller.y0[1]"),
])
def test_bad_values_name_their_field(change: dict[str, object], field: str) -> None:
    """Each refusal names the field (matrix entries counted row by row)."""
    fields: dict[str, object] = {"A": np.zeros((2, 2)), "B": np.zeros(2),
                                 "C": np.zeros((3, 2)), "L": np.zeros((2, 3)),
                                 "K": np.zeros(2), **change}
    with pytest.raises(InputError) as err:
        pt.ObserverFeedback(**fields)  # type: ignore[arg-type]
    assert err.value.field == field


def test_smaller_models_are_padded() -> None:
    """A two-state model fills the first two entries; the rest stay zero."""
    c = pt.ObserverFeedback(A=-np.eye(2), B=(1.0, 0.0), C=np.ones((3, 2)), L=np.ones((2, 3)),
                            K=(2.0, 3.0))
    assert c.A.shape == (OBSERVER_STATES, OBSERVER_STATES)
    assert c.L.shape == (OBSERVER_STATES, OBSERVER_MEASUREMENTS)
    assert c.K.tolist() == [2.0, 3.0, 0.0, 0.0, 0.0, 0.0]


def test_file_round_trip(paper_params: pt.PantographParams) -> None:
    """A scenario file holds the controller as a table of its fields."""
    c = designed(paper_params, pt.Actuator.realistic())
    sc = quiet(c, t_end=0.5)
    back = scenario_from_toml(scenario_to_toml(sc))
    assert isinstance(back.controller, pt.ObserverFeedback)
    for name in ("A", "B", "C", "L", "K", "y0"):
        assert np.array_equal(getattr(back.controller, name), getattr(c, name)), name
    assert np.array_equal(pt.simulate(back).u, pt.simulate(sc).u)


def test_lanes_and_sampled_firmware(paper_params: pt.PantographParams) -> None:
    """Three speeds in one pack of the lane kernel give simulate's records, and the same
    controller runs as a 1 kHz f32 firmware step in the loop, close to the continuous one."""
    scs = []
    for v in (80.0, 90.0, 100.0):
        p = paper_params.replace(speed=v)
        scs.append(quiet(designed(p)).replace(params=p))
    for one, packed in zip((pt.simulate(s) for s in scs), pt.simulate_batch(scs), strict=True):
        np.testing.assert_allclose(packed.u, one.u, rtol=1e-10, atol=1e-9)
        assert np.ptp(one.controller_states[:, :5]) > 1e-4  # it estimated
    sampled = scs[0].replace(sampling=pt.Sampling(period=1e-3, precision="f32"))
    a, b = pt.simulate(scs[0]).metrics(1.0, 2.0), pt.simulate(sampled).metrics(1.0, 2.0)
    assert abs(a.mean - b.mean) < 1.0 and abs(a.std - b.std) < 0.2 * a.std + 1.0


def test_it_runs_on_the_fe_catenary_with_the_realistic_actuator() -> None:
    """Through the FE loop with the realistic actuator: no divergence, the mean near y_r."""
    line = fe.catenary("simple_55m").replace(n_spans=4, why="a short line")
    params = pt.PantographParams.paper().replace(speed_kmh=300.0, kc0=3167.0, kc1=0.0,
                                                 span_length=55.0)
    act = pt.Actuator.realistic()
    probe = pt.Scenario.paper(controller=pt.Passive(150.0), catenary=line, params=params,
                              reference=150.0, start=30.0, t_end=2e-4, dt=2e-4,
                              record_every=1, fault=pt.FaultProfile.none())
    rest = pt.simulate(probe).states[0]
    c = pt.ObserverFeedback.lqg(params, reference=150.0, static_state=rest, actuator=act)
    sc = probe.replace(controller=c, actuator=act, t_end=2.0, record_every=5)
    res = pt.simulate(sc)
    assert not res.diverged
    assert abs(res.metrics(1.0, 2.0).mean - 150.0) < 15.0
