"""Golden hashes of the paper run: the eight runs `pantors reproduce` publishes (the adaptive FTC
and three baselines, with the ideal and the realistic actuator, noise seed 0), hashed over
time, states, contact force, command and delivered force. A refactor of the loop must keep
them to the bit; a change that moves them says so in its commit, with the size of the move,
and updates them here (the hashes are the published numbers' fingerprint).

The core's loop takes its transcendental terms from libm (the adaptive law's exp included, at
each resynchronisation of the clock's recurrences), so the hashes hold on every x86-64 CPU
whatever maths variant glibc picks (test_determinism.py).

Moved once on purpose (issue 24, 2026-12-24): the scalar loop took the lanes' clock
(recurrences instead of libm at each stage time) and the plant multiplies by 1/m1, 1/m2. The
ideal-actuator runs' contact forces moved by at most 1e-10 N (2e-14 relative); the realistic
actuator's adaptive FTC and fixed gain, whose saturated loops are chaotic, left their old
trajectories from 3.8 s and 7.2 s on (README, "Under a realistic actuator").

Moved again (issue 24, 2026-12-24): one multiply-add rule for every f64 loop (fused, as the
lanes always were), so `simulate` and `batch_metrics` integrate the same bits and a pack of one
runs the scalar loop. Ideal actuator: contact forces moved by at most 1.1e-12 N (2e-13
relative); realistic actuator: the adaptive FTC and the fixed gain (chaotic, saturated) left
their old trajectories from 5.06 s and 9.14 s on; the passive and PI runs moved by 1e-12 N."""

from __future__ import annotations

import hashlib

import pytest

import pantors as pt
from pantors.reports.reproduce import REALISTIC_ACTUATOR, paper_runs

GOLDEN = {
    ("ideal", "adaptive FTC"): "aa3a72885ab1136d",
    ("ideal", "passive 100 N"): "5768d87747292309",
    ("ideal", "fixed LMI gain K1"): "39c3696392110bcb",
    ("ideal", "PI"): "a7629a11ff583e55",
    ("realistic", "adaptive FTC"): "b27ee88445be9fae",
    ("realistic", "passive 100 N"): "383ce03ee327ce13",
    ("realistic", "fixed LMI gain K1"): "12c613eb75ef0167",
    ("realistic", "PI"): "19c997ae8489b276",
}


def _digest(res: pt.SimResult) -> str:
    h = hashlib.sha256()
    for arr in (res.time, res.states, res.contact_force, res.u, res.delivered):
        h.update(arr.tobytes())
    return h.hexdigest()[:16]


@pytest.mark.parametrize("actuator", ["ideal", "realistic"])
def test_the_paper_runs_keep_their_bits(actuator: str) -> None:
    runs = paper_runs(seed=0, actuator=REALISTIC_ACTUATOR if actuator == "realistic" else None)
    results = pt.simulate_batch(list(runs.values()), progress=False)
    got = {(actuator, name): _digest(r) for name, r in zip(runs, results, strict=True)}
    want = {k: v for k, v in GOLDEN.items() if k[0] == actuator}
    assert got == want


def test_batch_rows_keep_their_bits() -> None:
    """The lane kernel's rows (every float of every row) for the four controllers with the
    ideal actuator (packs of lanes) and the realistic one (each alone: the scalar loop), 5 seeds
    each."""
    import struct

    h = hashlib.sha256()
    for actuator in (None, REALISTIC_ACTUATOR):
        runs = paper_runs(seed=0, actuator=actuator)
        scs = [sc.replace(noise=sc.noise.replace(seed=s), t_end=4.0,
                          fault=pt.FaultProfile.step(2.5, 0.2))
               for sc in runs.values() for s in range(5)]
        table = pt.batch_metrics(scs, {"a": (1.0, 2.0), "b": (3.0, 4.0)}, progress=False)
        for row in table.rows:
            for key in sorted(row):
                if isinstance(row[key], float):
                    h.update(struct.pack("<d", row[key]))
    assert h.hexdigest()[:16] == GOLDEN_ROWS


#: Hash of the rows of test_batch_rows_keep_their_bits.
GOLDEN_ROWS = "e2f317f496d2d363"
