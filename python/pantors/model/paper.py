"""Section 4 of the paper: its default LMI design, shipped as data, and the integration step it
allows.

The paper gives no LMI weights, and its full uncertainty is infeasible (scale 1; the limit is
0.977). ``pantors study faults`` compared ten designs (scales 0.3-0.9, Bryson's weights or
Q = I, R = 1e-4) on 15 faults: scale 0.3 with Q = I, R = 1e-4 gave the smallest contact-force
spread with the least effort, adaptive or fixed (README, "Where does adaptation pay off?"), so
it is the default since 0.2.0. The earlier default (scale 0.9, Bryson's weights, dt = 1e-5 s)
stays reachable as ``bryson_design()`` with ``BRYSON_DT``.

The default design is not solved at run time: the Rust core ships it (``panto_core::paper``:
P, K1, T, gamma, tau), solved once with cvxpy + Clarabel. So ``Scenario.paper()`` imports no
cvxpy, costs no solve, and gives the same bits on every machine whatever its solver build or
BLAS (a fresh solve moves P in its 7th digit from one BLAS to another). ``paper_design()``
checks LMIs (22)-(23) on the shipped matrices in NumPy; ``solve_paper_design()`` solves them
afresh (tests/core/test_paper.py compares the two).
"""

from __future__ import annotations

import functools

import numpy as np

from .. import _core
from ..lmi import LmiDesign, design_lmi
from ..lmi.design import certify_design
from .params import PantographParams

#: RK4 step of the paper scenario [s], the core's. The paper's x(0) = [0, 0, 0, 0, 1] (frame 1 m
#: off) makes the adaptive laws stiff for the first milliseconds: with the default design RK4
#: diverges from dt = 8.3e-5 s on (within 0.4 ms); 5e-5 s keeps a margin of 1.6 and agrees with
#: 5e-6 s (docs/paper.md, tests/core/test_paper.py).
PAPER_DT: float = _core.PAPER_DT
#: Record every this many steps in the paper scenario (1 kHz), the core's.
PAPER_RECORD_EVERY: int = _core.PAPER_RECORD_EVERY
_SHIPPED = _core.paper_design()
#: Uncertainty scale of the default design, the core's: it covers 30 % of the paper's catenary
#: swing (kc1 = kc0, bc1 = bc0) in Lemma 2; the simulation runs on the full swing.
PAPER_UNCERTAINTY_SCALE: float = _SHIPPED["uncertainty_scale"]
#: State weight Q and input weight R of the default design's LQ bound (21), the core's. Q = I
#: weighs chi [N s], the velocities [m/s] and the displacements [m] alike; R = 1e-4 [1/N^2].
PAPER_Q: np.ndarray = np.diag(_SHIPPED["Q_diag"])
PAPER_R: float = _SHIPPED["R"]
#: The earlier default (0.1.0): scale 0.9 with Bryson's weights (design_lmi's defaults).
#: |P Bbar1| = 127 makes the paper's adaptive laws stiff enough to need dt = 1e-5 s.
BRYSON_UNCERTAINTY_SCALE = 0.9
BRYSON_DT = 1e-5


@functools.lru_cache(maxsize=1)
def paper_design() -> LmiDesign:
    """The LMI design behind ``Scenario.paper()``, as the core ships it: Lemma 2 on the paper
    plant at PAPER_UNCERTAINTY_SCALE (0.3) with Q = PAPER_Q, R = PAPER_R, solved once; its
    LMIs (22)-(23) checked in NumPy here (``verified``). No solver runs. Cached."""
    d = _SHIPPED
    return certify_design(PantographParams.paper(), K1=d["K1"], P=d["P"], T=d["T"],
                          gamma=d["gamma"], tau=d["tau"],
                          uncertainty_scale=PAPER_UNCERTAINTY_SCALE, Q=PAPER_Q, R=PAPER_R,
                          status="shipped")


def solve_paper_design() -> LmiDesign:
    """The same design solved afresh with cvxpy + Clarabel (1-4.5 s; its last digits depend on
    the solver build and the BLAS). ``paper_design()`` is what the package runs."""
    return design_lmi(PantographParams.paper(), uncertainty_scale=PAPER_UNCERTAINTY_SCALE,
                      Q=PAPER_Q, R=PAPER_R)


@functools.lru_cache(maxsize=1)
def bryson_design() -> LmiDesign:
    """The earlier default design: Lemma 2 with Bryson's Q and R (design_lmi's defaults) at
    BRYSON_UNCERTAINTY_SCALE (0.9). Run it at BRYSON_DT: it diverges at PAPER_DT. Cached."""
    return design_lmi(PantographParams.paper(), uncertainty_scale=BRYSON_UNCERTAINTY_SCALE)
