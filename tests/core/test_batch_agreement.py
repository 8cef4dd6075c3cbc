"""How far `batch_metrics`'s rows are from `simulate(...).metrics(...)` on the paper run, over
the README's 50 noise seeds (0-49), both windows, every metric of `reproduce`'s table and every
controller, with the paper's ideal actuator and the realistic one (README, "Studies").
Differences are relative to max(|value|, 1) (N, N/s, %).

Both integrate the same bits (one clock, one multiply-add rule, since 2026-12-24; before, the
scalar loop did not fuse its multiply-adds, and the realistic actuator's chaotic, saturated
loops grew that into rows 23 % apart). What is left is the metrics' own arithmetic: running
sums and Welford's update in the core against NumPy over the recorded trace. Measured: 2.7e-13
at worst (the fixed gain, ideal actuator), 3.3e-14 with the realistic actuator; medians over
the seeds 1.8e-14 at worst. The test holds all of it to 1e-11.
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
#: The bound the README states (measured on seeds 0-49, with a margin).
BOUND = 1e-11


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


@pytest.mark.parametrize("actuator", ["ideal", "realistic"])
def test_rows_agree_with_simulate_to_rounding(actuator: str) -> None:
    rows, medians = _differences(REALISTIC_ACTUATOR if actuator == "realistic" else None,
                                 ("adaptive FTC", "passive 100 N", "fixed LMI gain K1", "PI"))
    assert max(rows.values()) < BOUND, rows
    assert max(medians.values()) < BOUND, medians
