"""The package's controllers on the FE catenary (issue 12): the paper's pantograph driven by
each controller, and `pantors reproduce --catenary fe` on a short line."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

from pantors import Passive, fe
from pantors.errors import InputError
from pantors.fe import en50318
from pantors.fe import reproduce as fe_reproduce
from pantors.model.actuator import Actuator
from pantors.model.faults import FaultProfile
from pantors.model.noise import Noise
from pantors.model.scenario import Scenario


def _short() -> fe.FeCatenary:
    return fe.catenary("simple_55m").with_values({"n_spans": 4}, "a short line for tests")


def _run(distance: float, speed: float = 80.0) -> dict[str, float]:
    return {**fe.run_settings("en50318").to_core(), "speed": speed, "start": 0.0,
            "distance": distance}


def test_a_passive_pantograph_presses_with_its_uplift_on_average() -> None:
    sc = Scenario.paper(controller=Passive(100.0)).replace(fault=FaultProfile.none(),
                                                           noise=Noise.off())
    res = fe.simulate_scenario(_short(), sc, _run(190.0))
    assert res.command is not None and np.all(res.command == 100.0)
    s = en50318.statistics(res, (55.0, 165.0))
    # The frame has no spring: the mean contact force is the uplift, less the frame damping's
    # share while the pantograph rises and falls with the wire (zero on average).
    assert s.mean == pytest.approx(100.0, abs=3.0)


def test_the_fault_scales_and_biases_the_command() -> None:
    sc = Scenario.paper(controller=Passive(100.0)).replace(
        fault=FaultProfile.step(0.5, 0.4, 10.0), noise=Noise.off())
    res = fe.simulate_scenario(_short(), sc, _run(100.0))
    assert res.delivered is not None
    before, after = res.time < 0.5 - 1e-9, res.time > 0.5 + 1e-3
    assert np.allclose(res.delivered[before], 100.0)
    assert np.allclose(res.delivered[after], 0.4 * 100.0 + 10.0)


def test_the_record_holds_the_firmware_its_fault_noise_and_limits() -> None:
    act = Actuator.realistic()
    sc = Scenario.paper().replace(actuator=act, fault=FaultProfile.step(0.5, 0.4, 10.0),
                                  noise=Noise(power=100.0, seed=3))
    res = fe.simulate_scenario(_short(), sc, _run(80.0))
    n = len(res)
    assert res.states is not None and res.states.shape == (n, 5)
    assert res.rho is not None and res.bias is not None and res.omega is not None
    assert res.actuator_limited is not None and res.actuator_limited.dtype == np.bool_
    assert res.controller_states is not None and res.controller_states.shape[0] == n
    # rho and f are the fault's at each record's time; x1 is the head's height.
    np.testing.assert_array_equal(res.rho, sc.fault.rho_at(res.time))
    np.testing.assert_array_equal(res.bias, sc.fault.bias_at(res.time))
    np.testing.assert_array_equal(res.states[:, 3], res.head)
    # The noise is the scenario's stream, each sample held 0.01 s (50 steps of 2e-4 s).
    pairs = sc.noise.samples(int(np.ceil(res.time[-1] / 0.01)) + 1)
    held = pairs[np.minimum(((np.arange(n) - 1).clip(0)) // 50, len(pairs) - 1)]
    np.testing.assert_array_equal(res.omega[1:], held[1:])
    # The adaptive estimates start where the scenario's controller starts them.
    np.testing.assert_allclose(res.controller_states[0, :5], sc.controller.k1_hat0)
    # The realistic actuator's rate limit binds somewhere in the run (after the fault's step).
    assert res.actuator_limited.any()


def test_a_passive_chain_has_no_firmware_channels() -> None:
    res = fe.simulate(_short(), fe.pantograph("en50318_2002"), _run(20.0))
    assert res.states is None and res.rho is None and res.controller_states is None


def test_a_limited_actuator_bounds_what_it_delivers() -> None:
    act = Actuator.realistic()
    sc = Scenario.paper().replace(actuator=act, fault=FaultProfile.none(), noise=Noise.off())
    res = fe.simulate_scenario(_short(), sc, _run(150.0))
    assert res.delivered is not None and res.command is not None
    assert res.delivered.max() <= act.u_max + 1e-9 and res.delivered.min() >= act.u_min - 1e-9
    # The rate limit binds: the delivered force moves at most rate_max a second.
    assert act.rate_max is not None
    step = np.diff(res.delivered) / np.diff(res.time)
    assert np.abs(step).max() <= act.rate_max * (1 + 1e-9)


def test_an_actuator_too_fast_for_the_step_is_refused() -> None:
    sc = Scenario.paper().replace(actuator=Actuator(u_min=-500.0, u_max=500.0, rate_max=1e4))
    with pytest.raises(InputError, match="actuator.time_constant"):
        fe.simulate_scenario(_short(), sc, {**_run(50.0), "dt": 5e-4})


def test_reproduce_on_the_fe_catenary_writes_its_table_and_figure(tmp_path: Path) -> None:
    out = fe_reproduce.reproduce_fe(tmp_path, progress=False, catenary=_short(), t_fault=0.9)
    assert {f.name for f in out.files} == {"metrics_fe.md", "contact_force_fe.png",
                                           "command_fe.png"}
    assert len(out.rows) == 8
    rows = {(r["controller"], r["window"]): r for r in out.rows}
    # The passive pantograph loses 80 % of its uplift at the fault: its mean force falls (in
    # the short window after it, still on its way down).
    assert (rows[("passive 100 N", "after the fault")]["mean"]
            < 0.8 * rows[("passive 100 N", "before the fault")]["mean"])
    for r in out.rows:
        assert np.isfinite([r["mean"], r["std"], r["u_rms"]]).all()


def test_a_passage_has_the_lumped_runs_metrics() -> None:
    sc = Scenario.paper().replace(actuator=Actuator.realistic(), noise=Noise.off(),
                                  fault=FaultProfile.none())
    res = fe.simulate_scenario(_short(), sc, _run(80.0))
    m = res.metrics(0.2, 0.9, reference=sc.reference)
    inside = (res.time >= 0.2) & (res.time <= 0.9)
    f = res.contact_force[inside]
    assert m.samples == inside.sum() and (m.t_from, m.t_to) == (0.2, 0.9)
    assert m.mean == pytest.approx(f.mean(), rel=1e-12)
    assert m.std == pytest.approx(f.std(), rel=1e-9)
    assert m.loss_of_contact_pct == pytest.approx(100.0 * np.mean(f <= 0.0))
    assert res.command is not None and res.delivered is not None
    assert m.u_rms == pytest.approx(np.sqrt(np.mean(res.command[inside] ** 2)), rel=1e-12)
    assert m.delivered_peak == pytest.approx(np.abs(res.delivered[inside]).max())
    assert m.rms_error == pytest.approx(np.sqrt(np.mean((sc.reference - f) ** 2)), rel=1e-9)
    filtered = res.metrics(0.2, 0.9, reference=sc.reference, filtered=True)
    assert filtered.std < m.std  # the 20 Hz low-pass takes the fast part off
    passive = fe.simulate(_short(), fe.pantograph("en50318_2002"), _run(20.0))
    pm = passive.metrics(reference=120.0)
    assert np.isnan(pm.u_rms) and pm.samples == len(passive)
    with pytest.raises(InputError, match="past the end of the passage"):
        passive.metrics(0.0, 99.0, reference=120.0)


def test_a_sampled_firmware_runs_on_the_fe_catenary() -> None:
    """At the FE step with no delay the sampled firmware is the stepped one but for chi (the
    rectangle sum of its readings) and the held xbar: the forces agree closely. At 1 kHz with
    a 1 ms delay and an ADC it holds each command for 5 FE steps of 2e-4 s."""
    from pantors.model.sampling import Sampling, Sensors

    sc = Scenario.paper().replace(fault=FaultProfile.none(), noise=Noise.off())
    run = _run(60.0)
    stepped = fe.simulate_scenario(_short(), sc, run)
    dt = run["dt"]
    every = fe.simulate_scenario(_short(), sc.replace(sampling=Sampling(dt)), run)
    assert np.sqrt(np.mean((every.contact_force - stepped.contact_force) ** 2)) < 0.5
    slow = fe.simulate_scenario(_short(), sc.replace(sampling=Sampling(
        1e-3, delay=1e-3, sensors=Sensors.adc(12))), run)
    assert slow.command is not None and slow.diverged_at is None
    k = np.flatnonzero(slow.time > 2e-3)[:40]
    # The command changes only at the firmware's samples, every 5 steps.
    changes = np.flatnonzero(np.diff(slow.command[k]) != 0.0)
    assert len(changes) > 0 and np.all(np.diff(changes) % 5 == 0)
    assert slow.controller_states is not None and np.any(slow.controller_states != 0.0)
    with pytest.raises(InputError, match="sampling.period"):
        fe.simulate_scenario(_short(), sc.replace(sampling=Sampling(3e-4)), run)


def test_a_pack_runs_each_passage_as_it_runs_alone() -> None:
    active = fe.scenario_pantograph(Scenario.paper())
    passive = fe.pantograph("en50318_2002")
    passages = [(active, _run(20.0)), (passive, _run(30.0, speed=90.0)), (passive, _run(20.0))]
    pack = fe.simulate_pack(_short(), passages, lanes=2)
    assert len(pack) == 3
    for (pantograph, run), res in zip(passages, pack, strict=True):
        alone = fe.simulate(_short(), pantograph, run)
        np.testing.assert_array_equal(res.contact_force, alone.contact_force)
        np.testing.assert_array_equal(res.support_uplift, alone.support_uplift)
        assert res.slack_changes == alone.slack_changes
    assert pack[0].command is not None and pack[1].command is None
    with pytest.raises(InputError, match=r"passages\[1\]\.run\.dt"):
        fe.simulate_pack(_short(), [passages[0], (passive, {**_run(20.0), "dt": 1e-4})])
    with pytest.raises(InputError, match="lanes"):
        fe.simulate_pack(_short(), passages[:1], lanes=3)
    with pytest.raises(InputError, match=r"passages\[0\]"):
        fe.simulate_pack(_short(), [(passive,)])  # type: ignore[list-item]


def test_pack_statistics_are_the_recorded_passages_en50318_figures() -> None:
    active = fe.scenario_pantograph(Scenario.paper())
    passive = fe.pantograph("en50318_2002")
    passages = [(active, _run(150.0)), (passive, _run(160.0, speed=90.0))]
    stretches = [(55.0, 110.0), (20.0, 140.0)]
    streamed = fe.pack_statistics(_short(), passages, stretches, lanes=2, workers=2)
    for (pantograph, run), got in zip(passages, streamed, strict=True):
        alone = fe.simulate(_short(), pantograph, run)
        assert (got.steps, got.slack_changes, got.diverged_at) == (
            alone.steps, alone.slack_changes, None)
        for stretch, s in zip(stretches, got.stretches, strict=True):
            want = en50318.statistics(alone, stretch)
            assert s.samples == want.samples and s.stretch == want.stretch
            for m in en50318.METRICS:
                assert getattr(s, m) == pytest.approx(getattr(want, m), rel=1e-9, abs=1e-9), m
    with pytest.raises(InputError, match=r"stretches\[1\]"):
        fe.pack_statistics(_short(), passages[:1], [(55.0, 110.0), (90.0, 80.0)])
    with pytest.raises(InputError, match=r"stretches\[0\]"):
        fe.pack_statistics(_short(), passages[:1], [(180.0, 200.0)])  # no record reaches it
