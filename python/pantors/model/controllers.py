"""Controllers of the uplift u [N]: the paper's adaptive robust FTC and the baselines."""

from __future__ import annotations

import dataclasses
from dataclasses import dataclass, field
from typing import Any, Protocol

import numpy as np
from numpy.typing import ArrayLike, NDArray

from .. import _checks as check
from .. import _core
from .._spec import AdaptiveFtcSpec, AdaptiveGainsSpec, FixedGainSpec, PassiveSpec, PISpec
from ..errors import InputError


class HasP(Protocol):
    """Anything carrying a Lyapunov matrix P (5x5), such as an LmiDesign."""

    @property
    def P(self) -> NDArray[np.float64]:  # noqa: N802 - the paper's name
        """Lyapunov matrix P (5x5)."""
        ...


def _stored(value: object) -> NDArray[np.float64]:
    """A read-only float64 copy of an array the core has accepted."""
    return check.read_only(np.array(value, dtype=np.float64))


@dataclass(frozen=True)
class Passive:
    """The passive pantograph: a constant static uplift [N] (air spring or spring loading).

    Attributes:
        uplift: the static uplift force [N].
    """

    uplift: float = 100.0

    def __post_init__(self) -> None:
        _core.check_controller(self.to_core())
        object.__setattr__(self, "uplift", float(self.uplift))

    def to_core(self) -> PassiveSpec:
        """The spec handed to the Rust core."""
        return {"kind": "passive", "uplift": self.uplift}


@dataclass(frozen=True, eq=False)
class FixedGain:
    """Fixed state feedback u = K xbar + u0 on xbar = [chi, x1', x2', x1, x2].

    With the LMI gain K1 of Lemma 2 this is the paper's u_c with integral action through chi and
    no adaptation.

    Attributes:
        K: gain (5,) on [chi, x1', x2', x1, x2] [1/s, N s/m, N s/m, N/m, N/m].
        u0: constant feedforward [N].
    """

    K: NDArray[np.float64]
    u0: float = 0.0

    def __post_init__(self) -> None:
        _core.check_controller(self.to_core())
        object.__setattr__(self, "K", _stored(self.K))
        object.__setattr__(self, "u0", float(self.u0))

    @classmethod
    def from_design(cls, design: Any, u0: float = 0.0) -> FixedGain:
        """The LMI gain K1 of a design (``design.K1``)."""
        return cls(K=np.asarray(design.K1, float).reshape(5), u0=u0)

    @classmethod
    def lqr(cls, params: Any = None, Q: ArrayLike | None = None, R: float = 1e-4,
            u0: float = 0.0) -> FixedGain:
        """LQR with integral action on the nominal augmented plant (7): minimises the integral
        of xbar' Q xbar + R u^2 with u = -K_lqr xbar (so K = -K_lqr), K_lqr = B' X / R and X
        the stabilising solution of the continuous algebraic Riccati equation (scipy's
        ``solve_continuous_are``; python-control's ``lqr`` gives the same gain).

        Q defaults to the LMI's Bryson weights diag(1, 100, 100, 1e4, 1e4) (chi ~ 1 N s,
        velocities ~ 0.1 m/s, displacements ~ 1 cm); R [1/N^2] to 1e-4 (u ~ 100 N).
        """
        from scipy.linalg import solve_continuous_are

        from .params import PantographParams
        from .plant import plant_matrices

        m = plant_matrices(params if params is not None else PantographParams())
        q = np.diag([1.0, 100.0, 100.0, 1e4, 1e4]) if Q is None else check.finite_array(
            "Q", Q, (5, 5))
        r = check.positive("R", R)
        a = np.asarray(m["Abar"], dtype=np.float64)
        b = np.asarray(m["Bbar1"], dtype=np.float64).reshape(5, 1)
        try:
            x = solve_continuous_are(a, b, q, np.array([[r]]))
        except (ValueError, np.linalg.LinAlgError) as err:
            raise InputError("Q", q.tolist(), f"no stabilising LQR solution for Q, R={r}: "
                             f"{err}") from None
        k = (b.T @ x) / r
        return cls(K=-k.reshape(5), u0=u0)

    def to_core(self) -> FixedGainSpec:
        """The spec handed to the Rust core."""
        return {"kind": "fixed_gain", "K": self.K, "u0": self.u0}


@dataclass(frozen=True)
class PI:
    """PI on the contact force: u = u0 + kp e + ki chi, e = y_r - C x, chi = integral of e.

    Attributes:
        kp: proportional gain [N/N] (>= 0).
        ki: integral gain [1/s] (>= 0).
        u0: feedforward [N].
    """

    kp: float = 0.5
    ki: float = 5.0
    u0: float = 0.0

    def __post_init__(self) -> None:
        _core.check_controller(self.to_core())
        for name in ("kp", "ki", "u0"):
            object.__setattr__(self, name, float(getattr(self, name)))

    def to_core(self) -> PISpec:
        """The spec handed to the Rust core."""
        return {"kind": "pi", "kp": self.kp, "ki": self.ki, "u0": self.u0}


def _paper_gamma() -> NDArray[np.float64]:
    return 5.0 * np.eye(5)


@dataclass(frozen=True, eq=False)
class AdaptiveGains:
    """Gains of the adaptive laws (31), (33), (35) and of K2, K3 (32), (34).

    Attributes:
        Gamma: Gamma of (31), 5x5 symmetric positive definite (a scalar means scalar * I).
        gamma1: gamma_1 of (33), > 0.
        gamma2: gamma_2 of (35), > 0.
        eta: eta of (34)-(35), > 0.
        rho0: rho_0 of (31) (leakage; the bound of Assumption 2), >= 0.
        epsilon: epsilon of (32)-(35), > 0 (Section 4 prints "alpha = 2": read as epsilon).
        beta: beta of (32)-(35) [1/s], >= 0.
    """

    Gamma: NDArray[np.float64] = field(default_factory=_paper_gamma)
    gamma1: float = 1000.0
    gamma2: float = 1000.0
    eta: float = 500.0
    rho0: float = 3.0
    epsilon: float = 2.0
    beta: float = 0.01

    def __post_init__(self) -> None:
        g: ArrayLike = self.Gamma
        if np.isscalar(g) or np.ndim(g) == 0:
            # A scalar means scalar * I: the one conversion that is Python's own.
            g = check.finite("controller.gains.Gamma", g) * np.eye(5)
        object.__setattr__(self, "Gamma", g)
        _core.check_gains(self.to_core())
        object.__setattr__(self, "Gamma", _stored(g))
        for name in ("gamma1", "gamma2", "eta", "epsilon", "rho0", "beta"):
            object.__setattr__(self, name, float(getattr(self, name)))

    @classmethod
    def paper(cls) -> AdaptiveGains:
        """Section 4: Gamma = 5 I, gamma1 = gamma2 = 1000, eta = 500, rho0 = 3, epsilon = 2,
        beta = 0.01."""
        return cls()

    def replace(self, **changes: Any) -> AdaptiveGains:
        """A copy with some fields changed (validated again)."""
        return dataclasses.replace(self, **changes)

    def to_core(self) -> AdaptiveGainsSpec:
        """The spec handed to the Rust core."""
        return {"Gamma": self.Gamma, "gamma1": self.gamma1, "gamma2": self.gamma2,
                "eta": self.eta, "rho0": self.rho0, "epsilon": self.epsilon, "beta": self.beta}


PAPER_K1_HAT0 = (3.0, 2.0, 0.0, 1.0, 0.0)


class AdaptiveFtc:
    """The adaptive robust fault-tolerant controller (18), (25), (31)-(35).

    u = K1hat xbar + K2 + K3 with s = Bbar1^T P xbar, e_t = epsilon exp(-beta t):
    K2 = -s k4hat^2 / (|s| k4hat + e_t), K3 = -eta k5hat s / 2, and the adaptive laws
    K1hat' = -Gamma xbar s - rho0 K1hat, k4hat' = gamma1 |s| - gamma1 e_t k4hat / 2,
    k5hat' = -gamma2 e_t k5hat / 2 + gamma2 eta s^2 / 2, integrated with the plant.

    Args:
        design: an LmiDesign (or anything with ``.P``, 5x5 symmetric positive definite), or P.
        gains: the adaptive gains (Section 4's by default).
        k1_hat0: K1hat(0) (Section 4: [3, 2, 0, 1, 0]).
        k4_hat0: k4hat(0) [N] (Section 4: 1), >= 0.
        k5_hat0: k5hat(0) (Section 4: 2), >= 0.
    """

    def __init__(self, design: HasP | ArrayLike, gains: AdaptiveGains | None = None,
                 k1_hat0: ArrayLike = PAPER_K1_HAT0, k4_hat0: float = 1.0,
                 k5_hat0: float = 2.0) -> None:
        p = design.P if hasattr(design, "P") else design
        self.design = design if hasattr(design, "P") else None
        self.gains = gains if gains is not None else AdaptiveGains.paper()
        if not isinstance(self.gains, AdaptiveGains):
            raise InputError("controller.gains", self.gains, "controller.gains must be an "
                             f"AdaptiveGains, got {type(self.gains).__name__}")
        self.P: NDArray[np.float64] = p  # type: ignore[assignment] # checked just below
        self.k1_hat0: NDArray[np.float64] = k1_hat0  # type: ignore[assignment]
        self.k4_hat0 = k4_hat0
        self.k5_hat0 = k5_hat0
        # The core's rules: P symmetric positive definite, estimates finite, k4hat, k5hat >= 0.
        _core.check_controller(self.to_core())
        self.P = _stored(p)
        self.k1_hat0 = _stored(k1_hat0)
        self.k4_hat0 = float(k4_hat0)
        self.k5_hat0 = float(k5_hat0)

    def __repr__(self) -> str:
        return (f"AdaptiveFtc(P=<5x5>, gains={self.gains!r}, k1_hat0={self.k1_hat0.tolist()}, "
                f"k4_hat0={self.k4_hat0}, k5_hat0={self.k5_hat0})")

    def replace(self, **changes: Any) -> AdaptiveFtc:
        """A copy with some of design, gains, k1_hat0, k4_hat0, k5_hat0 changed."""
        args: dict[str, Any] = {"design": self.design if self.design is not None else self.P,
                                "gains": self.gains, "k1_hat0": self.k1_hat0,
                                "k4_hat0": self.k4_hat0, "k5_hat0": self.k5_hat0}
        args.update(changes)
        return AdaptiveFtc(**args)

    def stepper(self, params: Any = None) -> Any:
        """A fixed-rate stepper of this controller, as firmware runs it (Rust
        ``AdaptiveFtc::step``): ``u = stepper.step(t, xbar, dt)`` returns the command [N] for the
        measured xbar at time t [s] and advances the estimates over dt [s] with xbar held;
        ``stepper.k1_hat``, ``.k4_hat``, ``.k5_hat`` read them. Bbar1 comes from `params`
        (the paper's plant by default)."""
        from .params import PantographParams

        p = params if params is not None else PantographParams()
        if not isinstance(p, PantographParams):
            raise InputError("params", p, f"params must be a PantographParams, got "
                             f"{type(p).__name__}")
        return _core.AdaptiveStepper(self.to_core(), p.to_core())

    def to_core(self) -> AdaptiveFtcSpec:
        """The spec handed to the Rust core."""
        return {"kind": "adaptive", "P": self.P, "gains": self.gains.to_core(),
                "k1_hat0": self.k1_hat0, "k4_hat0": self.k4_hat0, "k5_hat0": self.k5_hat0}


Controller = Passive | FixedGain | PI | AdaptiveFtc
