"""Scenarios and studies as TOML files, and the `pantors run` / `pantors batch` commands."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

import pantors as pt
from pantors.cli import main
from pantors.model.files import study_from_toml

EXAMPLES = Path(__file__).resolve().parents[2] / "examples" / "files"


@pytest.mark.parametrize("sc", [
    pt.Scenario.paper(t_end=0.5),
    pt.Scenario.paper(t_end=0.5, actuator=pt.Actuator.realistic(),
                      controller=pt.FixedGain(K=[0.0, -50.0, -500.0, 0.0, -1000.0], u0=100.0)),
    pt.Scenario(t_end=0.5, fault=pt.FaultProfile(bias_sinusoids=((5.0, 2.0, 0.1),),
                                                bias_times=(0.0, 0.2), bias_values=(0.0, 3.0)),
                controller=pt.PI(), noise=pt.Noise(seed=2**64 - 1)),
], ids=["paper", "actuator-fixed", "pi-bias"])
def test_toml_round_trip_gives_the_same_run(sc: pt.Scenario) -> None:
    back = pt.Scenario.from_toml(sc.to_toml())
    assert back.to_toml() == sc.to_toml()
    a, b = pt.simulate(sc), pt.simulate(back)
    assert a.states.tobytes() == b.states.tobytes()
    assert np.array_equal(a.delivered, b.delivered)


@pytest.mark.parametrize(("text", "field"), [
    ("t_ende = 2.0", "t_ende"),
    ("[params]\nmass = 12.0", "params.mass"),
    ("[controller]\nkind = 'pi'\nkp = 1.0\nkd = 2.0", "controller.kd"),
    ("[controller]\nkind = 'lqr'", "controller.kind"),
    ("[params]\nm1 = -1.0", "params.m1"),
    ("[actuator]\nu_min = 1.0\nu_max = 0.0", "actuator.u_max"),
    ("t_end = [", "toml"),
])
def test_unknown_keys_and_bad_values_are_refused_naming_the_key(text: str, field: str) -> None:
    with pytest.raises(pt.InputError) as info:
        pt.Scenario.from_toml(text)
    assert info.value.field == field


def test_a_study_file_reads_to_a_lazy_sweep() -> None:
    study = study_from_toml(EXAMPLES / "speed_sweep.toml")
    assert len(study.scenarios) == 12
    assert study.windows == {"before": (5.0, 10.0), "after": (12.0, 16.0)}
    labels, sc = next(iter(study.scenarios))
    assert labels["params.speed"] == 70.0 and isinstance(sc.controller, pt.PI)
    with pytest.raises(pt.InputError) as info:
        study_from_toml("[scenario]\n[windows]\nall = [0.0, 1.0]\n[swep]\n")
    assert info.value.field == "study.swep"


def test_run_and_batch_commands(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    sc = tmp_path / "short.toml"
    sc.write_text(pt.Scenario(t_end=1.0, controller=pt.PI()).to_toml())
    assert main(["run", str(sc), "--out", str(tmp_path / "run")]) == 0
    assert (tmp_path / "run" / "contact_force.png").exists()
    assert "EN 50367" in (tmp_path / "run" / "metrics.md").read_text()
    study = tmp_path / "study.toml"
    study.write_text("[scenario]\nt_end = 1.0\n[scenario.controller]\nkind = 'pi'\nkp = 0.5\n"
                     "ki = 5.0\nu0 = 100.0\n[sweep]\n'noise.seed' = [0, 1, 2]\n"
                     "[windows]\nall = [0.5, 1.0]\n")
    out = tmp_path / "table.csv"
    assert main(["batch", str(study), "--out", str(out), "--no-progress"]) == 0
    lines = out.read_text().splitlines()
    assert len(lines) == 4 and "all.mean" in lines[0]
    assert not out.with_name("table.csv.ckpt").exists()
    out.with_name("table.csv.ckpt").write_text("stale")
    assert main(["batch", str(study), "--out", str(out), "--no-progress"]) == 2
    assert "--resume" in capsys.readouterr().err


BUSY_SAMPLING = pt.Sampling(1e-3, delay=5e-4, precision="f32", seed=7, sensors=pt.Sensors(
    contact_force=pt.Sensor(bandwidth=200.0, noise=0.5, quantisation=500.0 / 4096, bias=1.5),
    head_velocity=pt.Sensor(noise=0.01)))


def test_a_sampled_scenario_round_trips_writing_only_the_sensors_that_are_not_perfect() -> None:
    sc = pt.Scenario(t_end=0.05, controller=pt.PI(), sampling=BUSY_SAMPLING)
    text = sc.to_toml()
    assert "[sampling.sensors.contact_force]" in text and "head_position" not in text
    back = pt.Scenario.from_toml(text)
    assert back.sampling == sc.sampling and back.to_toml() == text
    a, b = pt.simulate(sc), pt.simulate(back)
    assert a.states.tobytes() == b.states.tobytes()
    assert np.array_equal(a.firmware.command, b.firmware.command)
    plain = pt.Scenario(t_end=0.05, sampling=pt.Sampling(1e-3))
    assert "[sampling.sensors" not in plain.to_toml()
    assert pt.Scenario.from_toml(plain.to_toml()).sampling == plain.sampling


def test_adc_bits_puts_every_signal_through_an_adc_with_listed_sensors_replacing() -> None:
    sc = pt.Scenario.from_toml("t_end = 0.05\n[sampling]\nperiod = 1e-3\n[sampling.sensors]\n"
                               "adc_bits = 10\n[sampling.sensors.contact_force]\nnoise = 1.0\n")
    assert sc.sampling is not None
    assert sc.sampling.sensors == pt.Sensors.adc(10, contact_force=pt.Sensor(noise=1.0))


@pytest.mark.parametrize(("text", "field"), [
    ("[sampling]\nperiod = 1e-3\n[sampling.sensors.contact_force]\nnoize = 1.0",
     "sampling.sensors.contact_force.noize"),
    ("[sampling]\nperiod = 1e-3\nprecision = 'f16'", "sampling.precision"),
    ("[sampling]\ndelay = 0.0", "sampling.period"),
    ("[sampling]\nperiod = 1e-3\n[sampling.sensors]\nhead_speed = {}",
     "sampling.sensors.head_speed"),
    ("[sampling]\nperiod = 1e-3\n[sampling.sensors]\nadc_bits = 0", "sampling.sensors.adc_bits"),
])
def test_a_bad_sampling_is_refused_naming_the_key(text: str, field: str) -> None:
    with pytest.raises(pt.InputError) as info:
        pt.Scenario.from_toml("t_end = 0.05\n" + text)
    assert info.value.field == field


STUDY_BASE = ("[scenario]\nt_end = 0.05\n[scenario.controller]\nkind = 'pi'\n"
              "[windows]\nall = [0.0, 0.05]\n")


def test_a_study_file_sweeps_the_sampling_period_and_whole_samplings() -> None:
    study = study_from_toml(STUDY_BASE + "[scenario.sampling]\nperiod = 1e-3\n"
                            "[sweep]\n'sampling.period' = [1e-3, 5e-4]\n")
    periods = [(labels["sampling.period"], sc.sampling.period) for labels, sc in study.scenarios]
    assert periods == [(1e-3, 1e-3), (5e-4, 5e-4)]
    study = study_from_toml(STUDY_BASE + "[sweep.sampling]\nslow = {period = 2e-3, delay = 1e-3}"
                            "\nadc = {period = 1e-4, sensors = {adc_bits = 12}}\n")
    samplings = {labels["sampling"]: sc.sampling for labels, sc in study.scenarios}
    assert samplings == {"slow": pt.Sampling(2e-3, delay=1e-3),
                         "adc": pt.Sampling(1e-4, sensors=pt.Sensors.adc(12))}
    with pytest.raises(pt.InputError) as info:
        study_from_toml(STUDY_BASE + "[sweep]\n'sampling.period' = [1e-3]\n")
    assert info.value.field == "sweep.sampling.period"
    assert "[scenario.sampling]" in str(info.value)
