"""The old names of renamed things still work for one release, each with a DeprecationWarning
naming the new one (docs/glossary.md: one word per concept)."""

import numpy as np
import pytest

import pantors as pt
from pantors import fe


@pytest.fixture(scope="module")
def run() -> pt.SimResult:
    return pt.simulate(pt.Scenario.paper(t_end=0.05, actuator=pt.Actuator.realistic()))


def test_the_delivered_force_answers_to_its_old_names(run: pt.SimResult) -> None:
    with pytest.warns(DeprecationWarning, match="use SimResult.delivered"):
        assert run.u_applied is run.delivered
    m = run.metrics(0.0, 0.05)
    with pytest.warns(DeprecationWarning, match="use Metrics.delivered_rms"):
        assert m.applied_rms == m.delivered_rms
    with pytest.warns(DeprecationWarning, match="use Metrics.delivered_peak"):
        assert m.applied_peak == m.delivered_peak
    assert "delivered" in run.to_pandas().columns


def test_a_trace_thins_by_thin_and_still_takes_every_and_u_applied(tmp_path) -> None:
    with pytest.warns(DeprecationWarning, match=r"use Traces\(thin=...\)"):
        old = pt.Traces(tmp_path / "a.h5", every=5)
    assert old.thin == 5
    with pytest.warns(DeprecationWarning, match="use delivered"):
        chan = pt.Traces(tmp_path / "b.h5", channels=("time", "u_applied"))
    assert chan.channels == ("time", "delivered")
    with pytest.raises(pt.InputError, match=r"record\.thin must be"):
        pt.Traces(tmp_path / "c.h5", thin=0)


def test_an_fe_run_result_answers_to_applied() -> None:
    res = fe.RunResult(*(np.zeros(2),) * 6, support_uplift=np.zeros((2, 1)),
                       slack_droppers=np.zeros(2, dtype=np.int64), slack_changes=0,
                       steps=2, delivered=np.ones(2))
    with pytest.warns(DeprecationWarning, match="use RunResult.delivered"):
        assert res.applied is res.delivered
