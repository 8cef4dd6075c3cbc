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
trajectories from 3.8 s and 7.2 s on (README, "Under a realistic actuator")."""

from __future__ import annotations

import hashlib

import pytest

import pantors as pt
from pantors.reports.reproduce import REALISTIC_ACTUATOR, paper_runs

GOLDEN = {
    ("ideal", "adaptive FTC"): "74c9ba2371f319c9",
    ("ideal", "passive 100 N"): "f4a7657d74a91c6f",
    ("ideal", "fixed LMI gain K1"): "d76fcfd5ae1bf29e",
    ("ideal", "PI"): "25ac023bb02d6a89",
    ("realistic", "adaptive FTC"): "c68188b7013f3192",
    ("realistic", "passive 100 N"): "3273ca14f0c7a3cb",
    ("realistic", "fixed LMI gain K1"): "58c09f3d8922241d",
    ("realistic", "PI"): "060d198e47fd1c6e",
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
    ideal actuator (packs of lanes) and the realistic one (one lane a pack), 5 seeds each."""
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
GOLDEN_ROWS = "8f6d33c47657f685"
