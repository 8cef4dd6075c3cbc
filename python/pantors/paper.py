"""Section 4 of the paper: its LMI design, cached, and the integration step its transient needs."""

from __future__ import annotations

import functools

from . import _core
from .lmi import LmiDesign, design_lmi
from .params import PantographParams

#: RK4 step of the paper scenario [s], the core's. The paper's x(0) = [0, 0, 0, 0, 1] (frame 1 m
#: off) makes the adaptive laws stiff for the first milliseconds (u reaches ~2 MN, k5hat ~2e3):
#: RK4 at 1e-4 s is unstable there and diverges at t = 0.2 ms; 1e-5 s agrees with 2e-6 s
#: (docs/paper.md).
PAPER_DT: float = _core.PAPER_DT
#: Record every this many steps in the paper scenario (1 kHz), the core's.
PAPER_RECORD_EVERY: int = _core.PAPER_RECORD_EVERY
#: Uncertainty scale of the paper design. LMIs (22)-(23) are infeasible at the paper's full
#: uncertainty (scale 1: kc(t) touches 0 once a span, where the integrator loses
#: stabilizability); the feasibility limit is 0.977. Towards it |P Bbar1| grows fast (127 at
#: 0.9, 202 at 0.93, 252 at 0.94, ~1e3 at 0.97) and the paper's adaptive gains with its x0 get
#: stiffer: at PAPER_DT designs up to 0.93 integrate, 0.94 and above diverge within 40 us (0.97
#: even at 2e-6 s). 0.9 keeps a margin from that edge (tests/test_paper.py checks the facts).
PAPER_UNCERTAINTY_SCALE = 0.9


@functools.lru_cache(maxsize=1)
def paper_design() -> LmiDesign:
    """The LMI design behind ``Scenario.paper()``: Lemma 2 with the default Q, R on the paper
    plant at PAPER_UNCERTAINTY_SCALE (0.9) of its catenary uncertainty. Cached."""
    return design_lmi(PantographParams.paper(), uncertainty_scale=PAPER_UNCERTAINTY_SCALE)
