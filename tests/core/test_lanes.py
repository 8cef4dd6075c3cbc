"""batch_metrics runs in the core's lane kernel: from Python too, its rows agree with
simulate().metrics to 1e-9 for every controller and drive, and do not depend on what shares a
pack, the workers or the chunking."""

from __future__ import annotations

import warnings

import pytest

import pantors as pt

AFTER = {"w": (0.7, 1.0)}  # after the fault at 0.6 s
WINDOW = {"w": (0.3, 0.5)}
KEYS = ("mean", "std", "min", "max", "stat_min", "stat_max", "loss_of_contact_pct",
        "rms_error", "iae", "u_rms", "u_peak", "delivered_rms", "delivered_peak", "limited_pct")


def _scenarios(paper_design: pt.LmiDesign) -> list[pt.Scenario]:
    base = pt.Scenario.paper(t_end=1.0, fault=pt.FaultProfile.step(0.6, 0.4, bias=15.0))
    controllers = [pt.AdaptiveFtc(paper_design), pt.FixedGain.from_design(paper_design),
                   pt.PI(kp=0.5, ki=5.0, u0=100.0), pt.Passive(100.0)]
    out = []
    for c in controllers:
        for actuator in (None, pt.Actuator.realistic()):
            out.append(base.replace(controller=c, actuator=actuator))
    return out


def test_rows_agree_with_simulate_for_every_controller_and_drive(
    paper_design: pt.LmiDesign,
) -> None:
    scs = _scenarios(paper_design)
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", pt.PlausibilityWarning)
        rows = pt.batch_metrics(scs, AFTER, progress=False).rows
        for sc, row in zip(scs, rows, strict=True):
            m = pt.simulate(sc).metrics(*AFTER["w"])
            assert row["w.samples"] == m.samples
            for k in KEYS:
                assert row[f"w.{k}"] == pytest.approx(getattr(m, k), rel=1e-9, abs=1e-9), k


def test_a_row_does_not_depend_on_its_pack_mates(paper_design: pt.LmiDesign) -> None:
    base = pt.Scenario.paper(t_end=0.5, controller=pt.AdaptiveFtc(paper_design))
    many = [base.replace(noise=base.noise.replace(seed=s)) for s in range(11)]
    together = pt.batch_metrics(many, WINDOW, progress=False, workers=2).rows
    alone = [pt.batch_metrics([sc], WINDOW, progress=False, workers=1).rows[0] for sc in many]
    assert alone == together
    one_by_one = pt.batch_metrics(many, WINDOW, progress=False, workers=1, chunk=1).rows
    assert one_by_one == together
