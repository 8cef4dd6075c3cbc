"""`pantors study sampling --quick`: every setting runs, the summary answers per controller and
delay, the figure is written; and the operating point the study starts from is static."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

import pantors as pt
from pantors.cli import main
from pantors.studies.sampling import CONTROLLERS, operating_point, settings


@pytest.mark.filterwarnings("ignore::pantors.PlausibilityWarning")
def test_the_operating_point_is_static_for_the_reference_force():
    # On the nominal plant (constant catenary, no deltas) a passive 100 N uplift holds it.
    sc = pt.Scenario.paper(noise=pt.Noise.off(), fault=pt.FaultProfile.none(),
                           params=pt.PantographParams.paper().replace(nominal=True),
                           controller=pt.Passive(100.0), t_end=0.2)
    res = pt.simulate(sc.replace(x0=operating_point(sc)))
    assert np.abs(res.contact_force - 100.0).max() < 1e-9
    # With the deltas, the head is in balance there and the suspension carries y_r.
    p = pt.PantographParams.paper()
    _, _, _, x1, x2 = operating_point(sc.replace(params=p))
    assert p.k1 * (x2 - x1) == pytest.approx(100.0, rel=1e-12)
    head = (-p.kc0 * x1 + p.k1 * (x2 - x1)) / p.m1 + p.deltas[2] * x1 + p.deltas[3] * x2
    assert abs(head) < 1e-9


def test_the_quick_settings_are_continuous_then_each_sampled_combination():
    s = settings(quick=True)
    assert s[0].label == "continuous" and s[0].sampling() is None
    assert len(s) == 1 + 2 * 2 * 2 * 2  # rates x delays x precisions x ADC
    assert s[-1].label == "200 Hz, 1 ms, f32, 12-bit"
    assert s[-1].sampling().sensors.contact_force.quantisation == pytest.approx(500.0 / 4096)


@pytest.mark.filterwarnings("ignore::pantors.PlausibilityWarning")
@pytest.mark.filterwarnings("ignore::pantors.DivergenceWarning")
def test_quick_study_runs_and_answers(tmp_path: Path) -> None:
    assert main(["study", "sampling", "--quick", "--out", str(tmp_path), "--no-progress"]) == 0
    summary = (tmp_path / "summary.md").read_text()
    assert "The slowest sample rate that meets EN 50367" in summary
    assert "From the paper's start" in summary
    for c in CONTROLLERS:
        assert f"| {c} | " in summary
    rows = (tmp_path / "study.csv").read_text().splitlines()
    assert len(rows) == 1 + len(CONTROLLERS) * 17
    assert (tmp_path / "en50367.png").stat().st_size > 10_000


@pytest.mark.slow
@pytest.mark.filterwarnings("ignore::pantors.PlausibilityWarning")
@pytest.mark.filterwarnings("ignore::pantors.DivergenceWarning")
def test_the_readme_reads_the_studys_answer(tmp_path: Path) -> None:
    """README's generated sampling block is what `pantors study sampling --seeds 5` answers
    (35 s on 2 cores)."""
    import re

    from pantors.studies.sampling import answer_markdown, run_sampling_study

    table, _ = run_sampling_study(tmp_path, seeds=5, progress=False)
    readme = (Path(__file__).resolve().parents[2] / "README.md").read_text()
    block = re.search(r"<!-- BEGIN generated: sampling -->\n(.*?)<!-- END generated: sampling -->",
                      readme, re.S)
    assert block is not None
    assert block[1] == answer_markdown(table, 5), "rerun pantors study sampling --seeds 5"
