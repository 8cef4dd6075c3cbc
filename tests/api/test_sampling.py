"""The controller as sampled firmware from Python: the commands of a sampled run are the
firmware step's on what it read (bit for bit, f64 and f32), sampled scenarios run in every
tool (simulate, batch_metrics, sweep), and bad settings are refused by field."""

from __future__ import annotations

import numpy as np
import pytest

import pantors as pt
from pantors.model.sampling import MEASURED_SIGNALS

#: Near the operating point, so a short run is about the steady loop.
X0 = (0.0, 0.0, 0.0, 0.0143, 0.0454)


def _paper(**changes: object) -> pt.Scenario:
    return pt.Scenario.paper(**{"t_end": 0.5, "x0": X0, **changes})


def _busy() -> pt.Sensors:
    """Every sensor filters, biases, adds noise and quantises."""
    return pt.Sensors.adc(12, contact_force=pt.Sensor(bandwidth=300.0, noise=0.5,
                                                      quantisation=0.1, bias=1.0),
                          frame_position=pt.Sensor(bandwidth=500.0, noise=1e-5,
                                                   quantisation=5e-5, bias=-1e-5))


@pytest.mark.filterwarnings("ignore::pantors.PlausibilityWarning")
@pytest.mark.parametrize("precision", ["f64", "f32"])
def test_recorded_readings_replayed_through_the_firmware_give_the_same_commands(precision):
    sc = _paper(actuator=pt.Actuator.realistic(),
                sampling=pt.Sampling(1e-3, delay=1e-3, precision=precision, sensors=_busy(),
                                     seed=4))
    out = pt.simulate(sc)
    fw = out.firmware
    assert fw is not None and len(fw) == 501
    assert fw.readings.shape == (501, 5)
    assert fw.hold.any(), "the realistic actuator binds at some samples"
    stepper = pt.firmware_stepper(sc)
    again = np.array([stepper.step(r, bool(h)) for r, h in zip(fw.readings, fw.hold,
                                                                strict=True)])
    assert again.tobytes() == fw.command.tobytes()
    assert stepper.samples == 501
    if precision == "f32":
        assert np.array_equal(fw.command.astype(np.float32).astype(np.float64), fw.command)
        assert np.array_equal(fw.readings.astype(np.float32).astype(np.float64), fw.readings)


@pytest.mark.filterwarnings("ignore::pantors.PlausibilityWarning")
def test_the_actuator_holds_each_command_from_its_sample_plus_the_delay():
    sc = _paper(t_end=0.1, dt=1e-4, record_every=1,
                sampling=pt.Sampling(5e-4, delay=1e-3))
    out = pt.simulate(sc)
    cmd = out.firmware.command
    k = np.arange(len(out))
    want = np.where(k < 10, 0.0, cmd[np.maximum(k - 10, 0) // 5])
    assert np.array_equal(out.u, want)


@pytest.mark.filterwarnings("ignore::pantors.PlausibilityWarning")
def test_a_continuous_run_has_no_firmware_record_and_its_bits_do_not_see_sampling():
    sc = _paper(t_end=0.2)
    a = pt.simulate(sc)
    assert a.firmware is None
    b = pt.simulate(sc.replace(sampling=pt.Sampling(1e-3)).replace(sampling=None))
    assert a.contact_force.tobytes() == b.contact_force.tobytes()


@pytest.mark.filterwarnings("ignore::pantors.PlausibilityWarning")
def test_batch_metrics_runs_sampled_scenarios_as_simulate_does_whatever_their_pack_mates():
    sampled = [_paper(sampling=pt.Sampling(p, delay=d, sensors=_busy(), seed=s))
               for p, d, s in ((1e-3, 0.0, 1), (5e-4, 1e-3, 2))]
    mixed = [sampled[0], _paper(), sampled[1], _paper(noise=pt.Noise(100.0, 0.01, seed=3))]
    window = {"all": (0.1, 0.5)}
    rows = pt.batch_metrics(mixed, window, progress=False).rows
    alone = [pt.batch_metrics([sc], window, progress=False).rows[0] for sc in sampled]
    for row, single, sc in zip((rows[0], rows[2]), alone, sampled, strict=True):
        m = pt.simulate(sc).metrics(0.1, 0.5)
        for name in ("mean", "std", "max", "min", "u_rms", "delivered_rms"):
            assert row[f"all.{name}"] == single[f"all.{name}"]
            assert row[f"all.{name}"] == pytest.approx(getattr(m, name), rel=1e-12, abs=1e-12)


@pytest.mark.filterwarnings("ignore::pantors.PlausibilityWarning")
def test_a_sweep_over_the_sample_period():
    base = _paper(t_end=0.2, sampling=pt.Sampling(1e-3))
    study = pt.sweep(base, {"sampling.period": [1e-3, 5e-4, 2e-4]})
    periods = [sc.sampling.period for _, sc in study]
    assert periods == [1e-3, 5e-4, 2e-4]
    rows = pt.batch_metrics(study, {"all": (0.05, 0.2)}, progress=False).rows
    assert [r["sampling.period"] for r in rows] == periods
    assert len({r["all.std"] for r in rows}) == 3


@pytest.mark.filterwarnings("ignore::pantors.PlausibilityWarning")
def test_the_recording_budget_counts_the_firmware_samples():
    sc = _paper(sampling=pt.Sampling(1e-3))
    assert sc.n_firmware_samples == 501
    assert sc.output_bytes == (sc.n_records * pt.model.scenario.BYTES_PER_SAMPLE
                               + 501 * pt.model.sampling.FIRMWARE_BYTES_PER_SAMPLE)


@pytest.mark.filterwarnings("ignore::pantors.PlausibilityWarning")
@pytest.mark.parametrize(("make", "field"), [
    (lambda: _paper(dt=1e-4, sampling=pt.Sampling(1.5e-4)), "sampling.period"),
    (lambda: _paper(dt=1e-4, sampling=pt.Sampling(1e-3, delay=5e-5)), "sampling.delay"),
    (lambda: pt.Sampling(0.0), "sampling.period"),
    (lambda: pt.Sampling(1e-3, delay=-1e-3), "sampling.delay"),
    (lambda: pt.Sampling(1e-3, precision="f16"), "sampling.precision"),
    (lambda: pt.Sampling(1e-3, sensors=pt.Sensors(head_velocity=pt.Sensor(noise=-1.0))),
     "sampling.sensors.head_velocity.noise"),
    (lambda: pt.Sampling(1e-3, sensors=pt.Sensors(contact_force=pt.Sensor(bandwidth=0.0))),
     "sampling.sensors.contact_force.bandwidth"),
    (lambda: pt.Sampling(1e-3, sensors=pt.Sensors(frame_position=pt.Sensor(
        quantisation=float("nan")))), "sampling.sensors.frame_position.quantisation"),
    (lambda: pt.Sampling(1e-3, sensors=pt.Sensors(head_position=5.0)),  # type: ignore[arg-type]
     "sensors.head_position"),
    (lambda: _paper(sampling=1e-3), "sampling"),
    (lambda: pt.firmware_stepper(_paper()), "sampling"),
    (lambda: pt.Sensors.adc(0), "bits"),
])
def test_bad_sampling_is_refused_naming_the_field(make, field):
    with pytest.raises(pt.InputError) as err:
        make()
    assert err.value.field == field


def test_the_measured_signals_are_named_plainly():
    assert MEASURED_SIGNALS == ("head_position", "head_velocity", "frame_position",
                                "frame_velocity", "contact_force")
    assert pt.Sensors.adc(12).contact_force.quantisation == pytest.approx(500.0 / 4096)
