"""The FE catenary's results do not move with the mesh or the step (issue 12's convergence
criterion): EN 50318's statistics of a passage at 300 km/h change by less than 1 % from
elements of 0.25 m to 0.125 m, and when dt is halved. On 4 spans of the bundled 55 m
catenary (the middle two analysed), so that the test takes seconds; BENCHMARKS.md has the
10-span figures."""

from __future__ import annotations

import numpy as np
import pytest

from pantors import fe
from pantors.fe import en50318

QUANTITIES = ("mean", "std", "stat_max", "max", "min", "uplift_mm")


def _passage(element_length: float, dt: float) -> dict[str, float]:
    cat = fe.catenary("simple_55m").with_values({"n_spans": 4}, "a 4-span convergence test")
    v = en50318.validate(cat, fe.pantograph("en50318_2002"), speeds_kmh=(300.0,),
                         element_length=element_length, dt=dt)
    out: dict[str, float] = v.as_dict()["300"]
    return out


@pytest.fixture(scope="module")
def reference() -> dict[str, float]:
    return _passage(0.25, 2e-4)


@pytest.mark.parametrize(("element_length", "dt"), [(0.125, 2e-4), (0.25, 1e-4)])
def test_the_statistics_move_less_than_1_percent_with_the_mesh_and_the_step(
        reference: dict[str, float], element_length: float, dt: float) -> None:
    finer = _passage(element_length, dt)
    for q in QUANTITIES:
        assert abs(finer[q] - reference[q]) <= 0.01 * abs(reference[q]), (q, finer, reference)
    # mean - 3 std sits near 0 N, where a relative change means little: held to 1 % of the mean.
    assert abs(finer["stat_min"] - reference["stat_min"]) <= 0.01 * reference["mean"]
    # A share of samples: a halved dt counts twice as many, so it may move by a sample or two.
    assert abs(finer["loss_of_contact_pct"] - reference["loss_of_contact_pct"]) <= 0.05


def test_the_span_is_stiffest_at_its_supports_and_the_summary_says_so() -> None:
    cat = fe.catenary("simple_55m")
    el = fe.span_elasticity(cat, 120.0)
    e = el.elasticity
    # Linear statics: the uplift is proportional to the force.
    assert np.allclose(fe.span_elasticity(cat, 60.0).uplift, 0.5 * el.uplift)
    assert e[len(e) // 2] > 1.5 * e[0] > 0
    assert 0.0 < el.uniformity < 100.0
    line = el.summary(cat)
    assert "mm/N at the support" in line and "mm/N at mid-span" in line
