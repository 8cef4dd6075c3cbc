"""Actuator faults, eq. (5): the actuator delivers rho(t) u + f(t)."""

from __future__ import annotations

import dataclasses
from dataclasses import dataclass
from typing import Any, Literal

import numpy as np
from numpy.typing import ArrayLike, NDArray

from .. import _checks as check
from .. import _core
from .._spec import FaultSpec

Interp = Literal["linear", "hold"]


@dataclass(frozen=True)
class FaultProfile:
    """Loss of effectiveness rho(t) in (0, 1] and bias f(t) [N].

    rho(t) runs through the breakpoints (rho_times [s], rho_values), held at the first value
    before the first time and at the last after the last; between breakpoints it is linear
    (``rho_interp="linear"``) or a zero-order hold (``"hold"``). A time given twice is an exact
    step: (10, 10) with values (1, 0.2) jumps from 1 to 0.2 at 10 s (0.2 from 10 s on).

    f(t) = bias_constant + sum(amp * sin(omega t + phase) for amp [N], omega [rad/s], phase [rad]
    in bias_sinusoids) + the piecewise profile (bias_times, bias_values) if given.

    Attributes:
        rho_times: breakpoint times of rho(t) [s], non-decreasing.
        rho_values: rho at those times, in (0, 1] (dimensionless).
        bias_constant: constant part of the bias f(t) [N].
        bias_sinusoids: (amplitude [N], omega [rad/s], phase [rad]) of each sinusoid of f(t).
        bias_times: breakpoint times of the piecewise part of f(t) [s].
        bias_values: the piecewise part of f(t) at those times [N].
        rho_interp: "linear" or "hold" between rho breakpoints.
        bias_interp: "linear" or "hold" between bias breakpoints.
    """

    rho_times: tuple[float, ...] = (0.0,)
    rho_values: tuple[float, ...] = (1.0,)
    bias_constant: float = 0.0
    bias_sinusoids: tuple[tuple[float, float, float], ...] = ()
    bias_times: tuple[float, ...] = ()
    bias_values: tuple[float, ...] = ()
    rho_interp: Interp = "linear"
    bias_interp: Interp = "linear"

    def __post_init__(self) -> None:
        # The core checks (types and values); then the fields are stored as the core read them.
        _core.check_fault(self.to_core())
        for name in ("rho_times", "rho_values", "bias_times", "bias_values"):
            object.__setattr__(self, name, tuple(float(v) for v in getattr(self, name)))
        object.__setattr__(self, "bias_constant", float(self.bias_constant))
        object.__setattr__(self, "bias_sinusoids",
                           tuple(tuple(float(v) for v in s) for s in self.bias_sinusoids))

    @classmethod
    def paper(cls) -> FaultProfile:
        """Section 4: rho = 1 until 10 s, linear to 0.2 at 10.2 s, then 0.2; f = 20 sin(3 t) N."""
        return cls(rho_times=(0.0, 10.0, 10.2), rho_values=(1.0, 1.0, 0.2),
                   bias_sinusoids=((20.0, 3.0, 0.0),))

    @classmethod
    def none(cls) -> FaultProfile:
        """A healthy actuator: rho = 1, f = 0."""
        return cls()

    @classmethod
    def constant(cls, rho: float, bias: float = 0.0) -> FaultProfile:
        """Constant loss of effectiveness rho and constant bias [N]."""
        return cls(rho_values=(rho,), bias_constant=bias)

    @classmethod
    def step(cls, t_fault: float, rho: float, bias: float = 0.0, *,
             bias_from_start: bool = False) -> FaultProfile:
        """A healthy actuator until t_fault [s], then loss of effectiveness `rho` and the bias
        [N] together from t_fault on (exact steps). With `bias_from_start` the bias acts
        throughout instead."""
        t = check.positive("fault.t_fault", t_fault)
        if bias_from_start or bias == 0.0:
            return cls(rho_times=(0.0, t), rho_values=(1.0, rho), rho_interp="hold",
                       bias_constant=bias)
        return cls(rho_times=(0.0, t), rho_values=(1.0, rho), rho_interp="hold",
                   bias_times=(0.0, t), bias_values=(0.0, bias), bias_interp="hold")

    @classmethod
    def from_breakpoints(cls, times: ArrayLike, values: ArrayLike, *, interp: Interp = "linear",
                         **bias: Any) -> FaultProfile:
        """rho through arbitrary breakpoints; bias fields as keywords."""
        return cls(rho_times=tuple(np.asarray(times, float).tolist()),
                   rho_values=tuple(np.asarray(values, float).tolist()), rho_interp=interp, **bias)

    @property
    def fault_time(self) -> float | None:
        """When the fault is complete [s]: the later onset of the parts present (rho leaving 1,
        the bias leaving 0), None without a fault. The paper's fault (bias from 0 s, rho from
        10 s) is at 10 s; a bias-only fault at its bias's onset. Recovery is measured from here.
        The rule is the core's (``FaultProfile::fault_time``)."""
        return _core.fault_onsets(self.to_core())[2]

    def rho_at(self, t: ArrayLike) -> NDArray[np.float64]:
        """rho at times t [s], as the core reads it (same shape as t)."""
        tt = np.asarray(t, float)
        return _core.fault_at(self.to_core(), tt.ravel())[0].reshape(tt.shape)

    def bias_at(self, t: ArrayLike) -> NDArray[np.float64]:
        """f at times t [s], in N, as the core reads it (same shape as t)."""
        tt = np.asarray(t, float)
        return _core.fault_at(self.to_core(), tt.ravel())[1].reshape(tt.shape)

    def replace(self, **changes: Any) -> FaultProfile:
        """A copy with some fields changed (validated again)."""
        return dataclasses.replace(self, **changes)

    def to_core(self) -> FaultSpec:
        """The spec handed to the Rust core (``_core.pyi``: FaultSpec)."""
        return {
            "rho_times": self.rho_times, "rho_values": self.rho_values,
            "rho_interp": self.rho_interp, "bias_constant": self.bias_constant,
            "bias_sinusoids": self.bias_sinusoids,
            "bias_times": self.bias_times, "bias_values": self.bias_values,
            "bias_interp": self.bias_interp,
        }
