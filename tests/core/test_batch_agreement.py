"""How far `batch_metrics`'s rows are from `simulate(...).metrics(...)` on the paper run, over
the README's 50 noise seeds (0-49), both windows, every metric of `reproduce`'s table and every
controller (README, "Studies"). Differences are relative to max(|value|, 1) (N, N/s, %).

- The paper's ideal actuator: the loop is smooth, and the lanes' fused multiply-adds leave
  rounding differences only (both loops take the time-only terms from the same clock since
  2026-12-24; before, the scalar loop's libm terms gave up to 1.2e-11). Measured: 2.8e-13 at
  worst (the fixed gain), 8.8e-14 for the adaptive FTC, 5e-14 for the PI and the passive
  pantograph; medians over the seeds 2e-14. The test holds all of it to 1e-11.
- The realistic actuator (+/-300 N, 2 kN/s, 10 ms): the adaptive FTC and the fixed gain sit at
  a limit 84-99 % of the time, their loops are chaotic, and those rounding differences grow
  into another draw. Measured: rows differ by up to 23 % (the adaptive FTC's u RMS) and 14 %
  (the fixed gain's u peak); the medians over the seeds agree within 2.1 %. The test holds
  rows to 50 % and medians to 4 %. The PI's and the passive pantograph's rows agree to
  6e-14 (the PI's limit binds 8.6 % of the time before the fault at seed 0; its loop stays
  smooth), as test_lanes.py checks on short runs.
"""

from __future__ import annotations

import numpy as np
import pytest

from pantors import batch_metrics, simulate_batch
from pantors.reports.reproduce import (
    METRIC_COLUMNS,
    POST_FAULT,
    PRE_FAULT,
    REALISTIC_ACTUATOR,
    SPREAD_SEEDS,
    paper_runs,
)

pytestmark = pytest.mark.slow  # tens of seconds: CI runs it with pytest -m slow

WINDOWS = {"before": PRE_FAULT, "after": POST_FAULT}
#: The bounds the README states (measured on seeds 0-49, with a margin).
IDEAL_BOUND = 1e-11
LIMITED_ROW_BOUND = 0.5
LIMITED_MEDIAN_BOUND = 0.04


def _differences(actuator: object, controllers: tuple[str, ...]
                 ) -> tuple[dict[str, float], dict[str, float]]:
    """Per controller: the largest row difference (relative to max(|value|, 1)) over seeds,
    windows and metrics, and the largest difference of the medians over the seeds."""
    runs = paper_runs(0, actuator)  # type: ignore[arg-type]
    row_diff: dict[str, float] = {}
    median_diff: dict[str, float] = {}
    for name in controllers:
        base = runs[name]
        scs = [base.replace(noise=base.noise.replace(seed=s)) for s in range(SPREAD_SEEDS)]
        rows = batch_metrics(scs, WINDOWS, progress=False).rows
        worst = worst_median = 0.0
        after = []
        for i in range(0, len(scs), 10):  # keep few traces in memory at once
            for row, res in zip(rows[i:i + 10], simulate_batch(scs[i:i + 10], progress=False),
                                strict=True):
                for w, (a, b) in WINDOWS.items():
                    m = res.metrics(a, b)
                    for c in METRIC_COLUMNS:
                        ref = getattr(m, c)
                        worst = max(worst, abs(row[f"{w}.{c}"] - ref) / max(abs(ref), 1.0))
                after.append(res.metrics(*POST_FAULT))
        for c in METRIC_COLUMNS:
            mb = float(np.median([r[f"after.{c}"] for r in rows]))
            ms = float(np.median([getattr(m, c) for m in after]))
            worst_median = max(worst_median, abs(mb - ms) / max(abs(ms), 1.0))
        row_diff[name], median_diff[name] = worst, worst_median
    return row_diff, median_diff


def test_ideal_actuator_rows_agree_to_rounding() -> None:
    rows, medians = _differences(None, ("adaptive FTC", "passive 100 N", "fixed LMI gain K1",
                                        "PI"))
    assert max(rows.values()) < IDEAL_BOUND, rows
    assert max(medians.values()) < IDEAL_BOUND, medians


@pytest.mark.parametrize("name", ["adaptive FTC", "fixed LMI gain K1"])
def test_realistic_actuator_rows_are_another_draw_of_the_same_spread(name: str) -> None:
    rows, medians = _differences(REALISTIC_ACTUATOR, (name,))
    assert rows[name] < LIMITED_ROW_BOUND, rows
    assert medians[name] < LIMITED_MEDIAN_BOUND, medians
