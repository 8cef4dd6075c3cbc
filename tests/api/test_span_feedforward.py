"""The span-periodic adaptive feedforward (``pt.SpanFeedforward``): its design, its checks, its
file form, its lanes, and what it does on the lumped and the FE catenary. The core's law is
checked against the NumPy reference in tests/core/test_reference_crosscheck.py."""

from __future__ import annotations

import numpy as np
import pytest

import pantors as pt
from pantors import fe
from pantors.errors import InputError
from pantors.model.controllers import UNBOUNDED_AMPLITUDE
from pantors.model.files import scenario_from_toml, scenario_to_toml


@pytest.fixture(scope="module")
def base(paper_design: pt.LmiDesign) -> pt.FixedGain:
    """The LMI gain K1, no offset."""
    return pt.FixedGain.from_design(paper_design)


def quiet(controller: object, t_end: float = 20.0) -> pt.Scenario:
    """The paper scenario with no fault and no noise: only the catenary's span-periodic
    stiffness moves the force."""
    return pt.Scenario.paper(controller=controller, t_end=t_end, fault=pt.FaultProfile.none(),
                             noise=pt.Noise.off())


def test_it_learns_the_span_periodic_force_on_the_lumped_catenary(
        base: pt.FixedGain, paper_params: pt.PantographParams) -> None:
    """On the paper's catenary (stiffness varying over each span) the feedforward on K1 takes
    most of the force's variation away once it has learned: measured 32.2 N -> 6.5 N over
    10-20 s. The test holds it under a third of the fixed gain's. It learns on C x, which the
    paper's lumped model calls the contact force (learning on the head's contact force, C x
    plus its inertia term, raises the std of C x to 60.5 N: another force)."""
    ff = pt.SpanFeedforward.design(base, paper_params, harmonics=(1, 2, 3),
                                   on_contact_force=False)
    fixed = pt.simulate(quiet(base)).metrics(10.0, 20.0)
    learned = pt.simulate(quiet(ff)).metrics(10.0, 20.0)
    assert learned.std < fixed.std / 3.0, (learned.std, fixed.std)
    assert abs(learned.mean - 100.0) < 1.0


def test_design_lags_and_gains_follow_the_loop(base: pt.FixedGain,
                                               paper_params: pt.PantographParams) -> None:
    """phi_j = -arg G and gamma_j = 2 / (|G| T) of the closed loop's response to the contact
    force, computed here by python-control's frequency response of the same loop."""
    control = pytest.importorskip("control")
    from pantors.model.plant import plant_matrices

    ff = pt.SpanFeedforward.design(base, paper_params, harmonics=(1, 3), time_constant=0.5)
    assert ff.head_mass == paper_params.m1
    m = plant_matrices(paper_params)
    a = m["Abar"] + m["Bbar1"] @ base.K.reshape(1, 5)
    for j, n in enumerate((1.0, 3.0)):
        w = n * ff.omega
        row = np.hstack([[0.0], m["C"][0]]) + paper_params.m1 * w * w * np.eye(5)[3]
        g = complex(control.ss(a, m["Bbar1"], row.reshape(1, 5), 0.0)(1j * w))
        assert ff.lags[j] == pytest.approx(-np.angle(g), rel=1e-9)
        assert ff.gains[j] == pytest.approx(2.0 / (abs(g) * 0.5), rel=1e-9)
    assert ff.harmonics == (1.0, 3.0, 0.0) and ff.gains[2] == 0.0
    assert ff.omega == pytest.approx(2 * np.pi * paper_params.speed / paper_params.span_length)


def test_design_shares_the_actuators_headroom_and_rate(base: pt.FixedGain,
                                                       paper_params: pt.PantographParams) -> None:
    """A_j = 0.5 min(u_max - y_r, rate_max / (n_j omega)); without the reference it refuses."""
    act = pt.Actuator.realistic()
    ff = pt.SpanFeedforward.design(base, paper_params, actuator=act, reference=150.0)
    for n, a in zip(ff.harmonics, ff.amplitudes, strict=True):
        assert a == pytest.approx(0.5 * min(300.0 - 150.0, 2000.0 / (n * ff.omega)))
    with pytest.raises(InputError, match="reference"):
        pt.SpanFeedforward.design(base, paper_params, actuator=act)


@pytest.mark.parametrize(("change", "field"), [
    ({"harmonics": (1.0, 2.5)}, "controller.harmonics[1]"),
    ({"harmonics": (1.0, 2.0, 3.0, 4.0)}, "controller.harmonics"),
    ({"gains": (1.0, -1.0)}, "controller.gains[1]"),
    ({"amplitudes": (0.0, 1.0, 1.0)}, "controller.amplitudes[0]"),
    ({"omega": float("nan")}, "controller.omega"),
    ({"head_mass": -1.0}, "controller.head_mass"),
])
def test_bad_values_name_their_field(change: dict[str, object], field: str) -> None:
    """Each refusal names the field and the value."""
    fields: dict[str, object] = {"K": np.zeros(5), "omega": 10.0, **change}
    with pytest.raises(InputError) as err:
        pt.SpanFeedforward(**fields)  # type: ignore[arg-type]
    assert err.value.field == field


def test_fewer_slots_are_padded_with_slots_off() -> None:
    """Two harmonics given: the third slot has no harmonic, gain or lag, and the guard bound."""
    ff = pt.SpanFeedforward(K=np.zeros(5), omega=10.0, harmonics=(1, 2), gains=(5.0, 3.0),
                            lags=(0.1, 0.2), amplitudes=(40.0, 30.0))
    assert ff.harmonics == (1.0, 2.0, 0.0) and ff.gains == (5.0, 3.0, 0.0)
    assert ff.lags == (0.1, 0.2, 0.0)
    assert ff.amplitudes == (40.0, 30.0, UNBOUNDED_AMPLITUDE)


def test_file_round_trip(base: pt.FixedGain, paper_params: pt.PantographParams) -> None:
    """A scenario file holds the controller as a table of its fields."""
    ff = pt.SpanFeedforward.design(base, paper_params, harmonics=(1, 2), leakage=0.1)
    sc = quiet(ff, t_end=0.5)
    back = scenario_from_toml(scenario_to_toml(sc))
    assert isinstance(back.controller, pt.SpanFeedforward)
    for name in ("omega", "u0", "phase", "harmonics", "gains", "lags", "amplitudes",
                 "leakage", "head_mass"):
        assert getattr(back.controller, name) == getattr(ff, name), name
    assert np.array_equal(back.controller.K, ff.K)
    assert np.array_equal(pt.simulate(back).u, pt.simulate(sc).u)


def test_lanes_agree_with_simulate(base: pt.FixedGain,
                                   paper_params: pt.PantographParams) -> None:
    """Scenarios at three speeds run in one pack of the lane kernel give simulate's records
    (the sines are libm's in every lane)."""
    scs = []
    for v in (80.0, 90.0, 100.0):
        p = paper_params.replace(speed=v)
        scs.append(quiet(pt.SpanFeedforward.design(base, p), t_end=2.0).replace(params=p))
    for one, packed in zip((pt.simulate(s) for s in scs), pt.simulate_batch(scs), strict=True):
        np.testing.assert_allclose(packed.u, one.u, rtol=1e-10, atol=1e-9)
        assert np.ptp(one.controller_states[:, :6]) > 1.0  # it learned


def test_it_runs_on_the_fe_catenary_with_the_realistic_actuator(base: pt.FixedGain) -> None:
    """Through the FE loop: the coefficients move, and the correction applied stays within its
    bounds (the states may pass them by a step's overshoot: measured 2-9 %, held to 15 %)."""
    line = fe.catenary("simple_55m").replace(n_spans=4, why="a short line")
    params = pt.PantographParams.paper().replace(speed_kmh=300.0, kc0=3167.0, kc1=0.0,
                                                 span_length=55.0)
    act = pt.Actuator.realistic()
    ff = pt.SpanFeedforward.design(base, params, start=30.0, actuator=act, reference=150.0)
    sc = pt.Scenario.paper(controller=ff, catenary=line, params=params, actuator=act,
                           reference=150.0, start=30.0, t_end=2.0, dt=2e-4, record_every=5,
                           fault=pt.FaultProfile.none())
    res = pt.simulate(sc)
    assert not res.diverged
    z = res.controller_states
    radius = np.hypot(z[:, 0:6:2], z[:, 1:6:2])
    assert radius.max() > 1.0
    bounds = np.asarray(ff.amplitudes)
    assert np.all(radius <= 1.15 * bounds)
    # The first record is the static state's uplift, before the controller's first command.
    applied = res.u[1:] - (res.states[1:] @ ff.K + ff.u0)
    assert np.max(np.abs(applied)) <= bounds.sum() * (1 + 1e-9)
