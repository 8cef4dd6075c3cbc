"""The flagship study's machinery, on its quick setting (one design per weight set, two
faults, one seed): every case runs, the summary answers per fault, the figures are written."""

from __future__ import annotations

from pathlib import Path

import numpy as np

from pantors.cli import main
from pantors.studies.faultstudy import fault_kinds


def test_fault_kinds_start_at_the_fault_time() -> None:
    kinds = fault_kinds()
    assert len(kinds) == 15
    t = np.array([9.99, 10.0, 10.5, 12.5])
    osc = kinds[("rho oscillating", "0.6 +/- 0.3 at 3 Hz")]
    assert osc.rho_at(t)[0] == 1.0 and abs(osc.rho_at([10.0 + 1 / 12])[0] - 0.9) < 0.01
    sine = kinds[("bias sinusoid", "50 N at 20 rad/s")]
    assert sine.bias_at([9.0])[0] == 0.0
    assert abs(sine.bias_at([10.0 + np.pi / 40])[0] - 50.0) < 0.5
    assert kinds[("both", "rho 0.5 + 30 N")].fault_time == 10.0


def test_quick_study_runs_and_answers(tmp_path: Path) -> None:
    assert main(["study", "faults", "--quick", "--seeds", "1", "--out", str(tmp_path),
                 "--no-progress"]) == 0
    summary = (tmp_path / "summary.md").read_text()
    assert "Adaptive FTC minus its own fixed gain" in summary
    rows = (tmp_path / "study.csv").read_text().splitlines()
    assert len(rows) == 1 + 2 * 7  # 2 faults x (2 designs x 2 + LQR-I, PI, passive)
    assert any((tmp_path / "figures").glob("*.png"))
    assert not (tmp_path / "study.ckpt").exists()
