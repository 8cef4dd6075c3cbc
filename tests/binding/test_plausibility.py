"""Plausible slips warn (PlausibilityWarning, naming the likely slip); impossible values are
refused; the speed can be given in km/h."""

from __future__ import annotations

import warnings

import pytest

import pantors as pt


@pytest.mark.parametrize(("build", "field", "hint"), [
    (lambda: pt.PantographParams(speed=360.0), "params.speed", "speed_kmh=360"),
    (lambda: pt.PantographParams(speed=3600.0), "params.speed", "12960 km/h"),
    (lambda: pt.PantographParams(kc0=7.0, kc1=0.0), "params.kc0", "7000 N/m"),
    (lambda: pt.PantographParams(m1=12000.0), "params.m1", "12 kg"),
    (lambda: pt.PantographParams(kc1=9000.0), "params.kc1", "below zero"),
    (lambda: pt.Scenario(t_end=0.05, controller=pt.Passive(-100.0)), "controller.uplift",
     "pulls the head"),
    (lambda: pt.Scenario(t_end=2.0, fault=pt.FaultProfile.step(30.0, 0.5)), "fault.fault_time",
     "after t_end"),
])
def test_slips_warn_with_the_likely_slip(build, field: str, hint: str) -> None:  # type: ignore[no-untyped-def]
    with pytest.warns(pt.PlausibilityWarning, match=hint) as record:
        build()
    assert [w.message.field for w in record if isinstance(w.message, pt.PlausibilityWarning)
            ] == [field]


def test_the_paper_and_usual_values_do_not_warn() -> None:
    with warnings.catch_warnings():
        warnings.simplefilter("error", pt.PlausibilityWarning)
        pt.Scenario.paper()
        pt.PantographParams(speed_kmh=320.0, kc0=5000.0, kc1=2000.0, m1=8.0, m2=15.0)
        pt.Scenario(t_end=20.0, fault=pt.FaultProfile.step(10.0, 0.5))


def test_impossible_values_are_refused() -> None:
    with pytest.raises(pt.InputError) as info:
        pt.Scenario(t_end=0.05, reference=-100.0)  # a contact force cannot pull
    assert info.value.field == "reference"


def test_speed_can_be_given_in_kmh() -> None:
    p = pt.PantographParams(speed_kmh=360.0)
    assert p.speed == pytest.approx(100.0) and p.speed_kmh == pytest.approx(360.0)
    assert p.replace(speed_kmh=180.0).speed == pytest.approx(50.0)
    assert p.replace(speed=50.0).speed == 50.0
    with pytest.raises(pt.InputError) as info:
        pt.PantographParams(speed=50.0, speed_kmh=360.0)
    assert info.value.field == "speed_kmh"
    with pytest.raises(pt.InputError):
        pt.PantographParams(speed_kmh="fast")  # type: ignore[arg-type]


def test_fault_time_covers_bias_faults() -> None:
    assert pt.FaultProfile.paper().fault_time == 10.0  # bias from 0 s, rho from 10 s
    assert pt.FaultProfile(bias_constant=5.0).fault_time == 0.0
    assert pt.FaultProfile(bias_times=(0.0, 3.0), bias_values=(0.0, 20.0),
                           bias_interp="hold").fault_time == 3.0
    assert pt.FaultProfile.none().fault_time is None


def test_a_design_near_the_feasibility_limit_says_why_it_diverges() -> None:
    """Scale 0.96 is verified by the LMI but too stiff for the paper's gains at dt = 1e-5 s:
    the divergence warning says it blew up at the start and what to try."""
    design = pt.design_lmi(pt.PantographParams(), uncertainty_scale=0.96)
    assert design.verified
    sc = pt.Scenario.paper(controller=pt.AdaptiveFtc(design), t_end=10.0, dt=1e-5,
                           record_every=100)
    with pytest.warns(pt.DivergenceWarning, match="RK4 at dt = 1e-05 s is most likely unstable"):
        res = pt.simulate(sc)
    assert res.diverged_at is not None and res.diverged_at < 1e-4
