"""`pantors study fe-control` (issue 23): its controllers start where the passive pantograph
rests, its limit figures measure what they say, and the quick run writes its table, summary
and figure with EN 50367's verdict."""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np
import pytest

from pantors import fe
from pantors.model.actuator import Actuator
from pantors.reports.en50367 import target_mean_force
from pantors.studies import fe_control as study


def test_the_wires_hold_on_both_lines_for_every_seed() -> None:
    for name in (study.DESIGN_LINE, study.TEST_LINE):
        line = study.line(name)
        for seed in range(study.MAX_SEEDS):
            wires = line.replace(irregularity=study.LEVELS[study.LEVEL].replace(seed=seed))
            assert fe.static(wires).dropper_tension.min() > 0.0, (name, seed)


def test_every_state_feedback_commands_the_reference_at_rest() -> None:
    """The calibrated offsets: at the static state each state feedback commands y_r, as the
    passive pantograph's uplift does."""
    labels, sc = next(iter(study.scenarios(1, speeds=(330.0,), lines=(study.TEST_LINE,))))
    reference = study.REFERENCE_SHARE * target_mean_force(330.0)
    assert sc.reference == pytest.approx(reference)
    xs = study._static_state(sc.catenary, sc.start, reference)
    made = study.controllers(sc, sc.catenary, study.Reduced.of(), sc.start, reference)
    for name in ("fixed LMI gain K1", "LQR, reduced catenary", "span feedforward"):
        ctrl, act = made[name]
        assert float(ctrl.K @ xs) + ctrl.u0 == pytest.approx(reference, rel=1e-12), name
        assert act == Actuator.realistic()
    lqg, act = made["LQG, reduced catenary"]
    assert lqg.u0 + lqg.k_chi * xs[0] == pytest.approx(reference, rel=1e-12)
    assert (lqg.u_min, lqg.u_max) == (act.u_min, act.u_max)
    assert lqg.y0[:2].tolist() == [xs[3], xs[4]]
    ideal, act = made["span feedforward, ideal actuator"]
    assert act is None and ideal.omega == pytest.approx(2 * math.pi * sc.params.speed / 60.0)


def test_the_feedforward_is_designed_for_its_passages_speed() -> None:
    """Each passage's span feedforward learns at its own span frequency 2 pi v / L."""
    for speed in (300.0, 330.0):
        (labels, sc), = study.scenarios(1, speeds=(speed,), lines=(study.TEST_LINE,),
                                        controllers_=("span feedforward",))
        assert sc.params.speed == pytest.approx(speed / 3.6)
        assert sc.controller.omega == pytest.approx(2 * math.pi * sc.params.speed / 60.0)


def test_the_limit_figures() -> None:
    """reach = min(R / (2 pi sqrt(2) sigma), 1 / (2 pi tau)); a force at the span's harmonics is
    all span-periodic, and the share of its third harmonic (5.45 Hz at 100 m/s on 55 m, a
    tenth of its variance) lies above a 5 Hz reach; a 12 Hz tone lies all above it."""
    act = Actuator.realistic()
    assert study.reach_frequency(act, 50.0) == pytest.approx(2000.0 / (2 * math.pi
                                                                        * math.sqrt(2) * 50))
    assert study.reach_frequency(act, 1.0) == pytest.approx(1.0 / (2 * math.pi * 0.01))
    dt, span, v = 2e-4, 55.0, 100.0
    t = np.arange(0.0, 3 * span / v, dt)
    x = v * t
    periodic = 30 * np.cos(2 * np.pi * x / span) + 10 * np.sin(6 * np.pi * x / span + 1.0)
    above, share = study.variance_shares(100 + periodic, x, dt, span, 5.0)
    assert share == pytest.approx(1.0, abs=1e-9) and above == pytest.approx(0.1, abs=0.01)
    tone = 20 * np.sin(2 * np.pi * 12.3 * t)
    above, share = study.variance_shares(100 + tone, x, dt, span, 5.0)
    assert above > 0.95 and share < 0.2


def test_the_spectrum_integrates_to_the_variance() -> None:
    """Welch's PSD over the window holds the force's variance (Parseval), up to what the
    method drops: each segment's mean (the force below 2 Hz moves it) and the weight the Hann
    window takes off each segment's ends, on a force that is not stationary. Measured 7.5 %
    low here; held to 12 %."""
    labels, sc = next(iter(study.scenarios(1, speeds=(300.0,), lines=(study.DESIGN_LINE,),
                                           controllers_=("passive",))))
    res = study.simulate(sc.replace(noise=sc.noise.replace(seed=3)))
    freq, psd, reach = study.spectrum(sc, res)
    a, b = study.windows(sc.catenary)["before"]
    x = np.asarray(res.passage.position)
    var = np.asarray(res.contact_force)[(x >= a) & (x <= b)].var()
    assert np.sum(psd) * (freq[1] - freq[0]) == pytest.approx(var, rel=0.12)
    assert 1.0 < reach < 16.0


def test_the_quick_study(tmp_path: Path) -> None:
    table, summary = study.run_fe_control_study(tmp_path, quick=True, progress=False)
    assert len(table) == 2 * len(study.QUICK["controllers"])
    assert set(table["window"]) == {"before", "after"}
    assert {p.name for p in tmp_path.iterdir()} >= {"study.csv", "summary.md",
                                                    "std_vs_speed.png", "spectra.png"}
    text = summary.read_text()
    assert "| simple_55m | 360 | span feedforward | after |" in text
    assert "variance above reach [%]" in text
    fm = target_mean_force(360.0)
    for _, r in table.iterrows():
        assert r["en50367"] == (r["mean"] <= fm and r["std"] <= 0.3 * fm
                                and r["stat_min"] > 0.0 and r["loss_of_contact_pct"] == 0.0)
        assert 0.0 <= r["share_above_reach"] <= 1.0 and 0.0 <= r["share_span_periodic"] <= 1.0
    # The fault costs the passive pantograph most of its force: rho = 0.2 of its uplift.
    passive = table[table["controller"] == "passive"].set_index("window")
    assert passive.loc["after", "mean"] < 0.5 * passive.loc["before", "mean"]
