"""The FE catenary against an independent implementation of the same model: the numpy/scipy
peer of ``benches/fe_peer_scipy.py`` (its own mesh, statics, assembly, banded LAPACK
Cholesky, Newmark step, contact and slack droppers). pantors' solver is its own (a band
L D L^T, the history in increment form, subnormal tails flushed), so this pins what those
changes may move: every record and every EN 50318 statistic of a 4-span passage at
300 km/h agree to far below the figures' own precision. Measured: 3.3e-9 at worst (the
minimum force), the records about 3e-10; the peer's own two solvers differ by as much."""

from __future__ import annotations

import sys
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parents[2] / "benches"))

import fe_peer_scipy  # noqa: E402  (a bench script, imported from its folder)

# Far above the measured 3.3e-9 and the peer's own solver-to-solver floor, far below any
# difference in the model: a dropper or contact state taken one step apart moves a figure by
# 1e-3 or more.
AGREEMENT = 1e-7


def test_every_record_and_statistic_agrees_with_the_scipy_peer() -> None:
    out = fe_peer_scipy.check(n_spans=4, floor=False, verbose=False)
    assert "stat std" in out, "the passage must cross the middle spans"
    worst = {k: v for k, v in out.items() if v > AGREEMENT}
    assert not worst, worst
