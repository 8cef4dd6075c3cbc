"""The scenario the core tests build: y_r = 100 N; the paper plant, no fault and the noise off
unless given."""

from __future__ import annotations

from typing import Any

import pantors

ZERO_X0 = (0.0, 0.0, 0.0, 0.0, 0.0)


def scenario(
    controller: Any,
    params: Any = None,
    fault: Any = None,
    noise: Any = None,
    x0: tuple[float, ...] = ZERO_X0,
    t_end: float = 1.0,
    dt: float = 1e-3,
    record_every: int = 100,
) -> Any:
    """A pantors.Scenario with y_r = 100 N; paper plant, no fault and no noise by default."""
    return pantors.Scenario(
        params=pantors.PantographParams.paper() if params is None else params,
        fault=pantors.FaultProfile.none() if fault is None else fault,
        noise=pantors.Noise.off() if noise is None else noise,
        controller=controller,
        reference=100.0,
        x0=x0,
        t_end=t_end,
        dt=dt,
        record_every=record_every,
    )
