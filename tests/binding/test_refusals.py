"""Refusals name what the user wrote, and a batch warns once per kind of implausible value.

- the 20 Hz filter's limit is said in dt and record_every, not its internal sample_time;
- a metrics window past t_end is refused (SimResult.metrics, assess_en50367, batch_metrics);
- speed and speed_kmh together are refused, even at speed = 100;
- plausibility warnings point at the caller's line, and a batch gives one summary per field
  and slip (how many scenarios, the slip, an example value);
- the bundled data files cite no issue of the project.
"""

from __future__ import annotations

import warnings
from pathlib import Path

import pytest

import pantors as pt

HERE = str(Path(__file__).resolve())


def _field(fn: object) -> pt.InputError:
    with pytest.raises(pt.InputError) as info:
        fn()  # type: ignore[operator]
    return info.value


def test_the_filter_limit_names_dt_and_record_every() -> None:
    res = pt.simulate(pt.Scenario(t_end=2.0, dt=0.01, record_every=10, x0=(0.0,) * 5))
    for fn in (lambda: res.metrics(1.0, 2.0, filtered=True), lambda: res.assess_en50367(1, 2),
               lambda: res.contact_force_filtered):
        err = _field(fn)
        assert err.field == "record_every" and err.value == 10
        assert "dt" in str(err) and "record_every" in str(err) and "0.1 s" in str(err)
        assert "sample_time" not in str(err)


def test_a_window_past_t_end_is_refused() -> None:
    res = pt.simulate(pt.Scenario(t_end=5.0))
    for fn in (lambda: res.metrics(5.0, 20.0), lambda: res.assess_en50367(5.0, 20.0)):
        err = _field(fn)
        assert err.field == "t_to" and err.value == 20.0
        assert "t_end = 5.0" in str(err) and "5-20 s" in str(err)
    assert res.metrics(0.0, 5.0).t_to == 5.0 and res.metrics().t_to == 5.0
    err = _field(lambda: pt.batch_metrics([pt.Scenario(t_end=1.0)], {"late": (0.5, 2.0)},
                                          progress=False))
    assert err.field == "window['late'].t_to" and "t_end = 1.0" in str(err)


def test_speed_and_speed_kmh_together_are_refused() -> None:
    for speed in (100.0, 50.0):
        err = _field(lambda s=speed: pt.PantographParams(speed=s, speed_kmh=200))
        assert err.field == "speed_kmh" and err.value == 200
    assert pt.PantographParams(speed_kmh=200).speed == pytest.approx(200 / 3.6)
    assert pt.PantographParams(speed=100.0).speed == 100.0


def test_a_warning_points_at_the_callers_line() -> None:
    p = pt.PantographParams()
    with pytest.warns(pt.PlausibilityWarning) as record:
        p.replace(kc1=9000.0)  # through dataclasses.replace
        pt.Scenario(t_end=2.0, fault=pt.FaultProfile.step(30.0, 0.5))
    assert [w.filename for w in record] == [HERE, HERE]


def test_a_batch_warns_once_per_kind_with_the_count_and_an_example() -> None:
    base = pt.Scenario.paper(t_end=0.3, fault=pt.FaultProfile.step(0.2, 0.5))
    mc = pt.monte_carlo(base, 200, seed=1, spreads={"params.k1": 0.1, "params.kc0": 0.05})
    with warnings.catch_warnings(record=True) as record:
        warnings.simplefilter("always")
        pt.batch_metrics(mc, (0.1, 0.3), progress=False)
    found = [w for w in record if issubclass(w.category, pt.PlausibilityWarning)]
    assert len(found) == 1, [str(w.message) for w in found]
    msg = str(found[0].message)
    assert found[0].message.field == "params.kc1"  # type: ignore[union-attr]
    assert " of 200 scenarios" in msg and "below zero" in msg and "params.kc1 = 7000" in msg
    assert found[0].filename == HERE
    # A generator handed to simulate_batch is summarised alike.
    with warnings.catch_warnings(record=True) as record:
        warnings.simplefilter("always")
        pt.simulate_batch((sc for _, sc in pt.monte_carlo(pt.Scenario(t_end=0.05), 20,
                                                          spreads={"params.kc0": 0.05})),
                          progress=False)
    found = [w for w in record if issubclass(w.category, pt.PlausibilityWarning)]
    assert len(found) == 1 and " of 20 scenarios" in str(found[0].message)


def test_the_data_files_cite_no_issue_of_the_project() -> None:
    data = Path(pt.__file__).parent / "data"
    for path in data.rglob("*.toml"):
        text = path.read_text().lower()
        assert "issue" not in text and "this project" not in text, path
        assert "verified = false" in text, path
    from pantors.fe import en50318

    assert "issue" not in en50318.SOURCE
