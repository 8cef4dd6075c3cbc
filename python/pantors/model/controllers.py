"""Controllers of the uplift u [N]: the paper's adaptive robust FTC and the baselines."""

from __future__ import annotations

import dataclasses
from dataclasses import dataclass, field
from typing import Any, Protocol

import numpy as np
from numpy.typing import ArrayLike, NDArray

from .. import _checks as check
from .. import _core
from .._spec import (
    AdaptiveFtcSpec,
    AdaptiveGainsSpec,
    FixedGainSpec,
    ObserverFeedbackSpec,
    PassiveSpec,
    PISpec,
    SpanFeedforwardSpec,
)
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


# Section 4's gains and initial estimates live in the core (AdaptiveGains::paper,
# AdaptiveState::paper); the defaults below read them.
_PAPER_LAW = _core.paper_adaptive_law()
_PAPER_GAINS = _PAPER_LAW["gains"]


def _paper_gamma() -> NDArray[np.float64]:
    return np.array(_PAPER_GAINS["Gamma"], dtype=np.float64)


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
    gamma1: float = _PAPER_GAINS["gamma1"]
    gamma2: float = _PAPER_GAINS["gamma2"]
    eta: float = _PAPER_GAINS["eta"]
    rho0: float = _PAPER_GAINS["rho0"]
    epsilon: float = _PAPER_GAINS["epsilon"]
    beta: float = _PAPER_GAINS["beta"]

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


PAPER_K1_HAT0 = tuple(float(v) for v in _PAPER_LAW["k1_hat0"])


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
                 k1_hat0: ArrayLike = PAPER_K1_HAT0, k4_hat0: float = _PAPER_LAW["k4_hat0"],
                 k5_hat0: float = _PAPER_LAW["k5_hat0"]) -> None:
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


#: Harmonics a SpanFeedforward learns at once, and the largest harmonic number (the core's).
HARMONIC_SLOTS: int = _core.HARMONIC_SLOTS
MAX_HARMONIC: float = _core.MAX_HARMONIC
#: A SpanFeedforward's default amplitude bound [N] (chosen: ten times the largest uplift a
#: pantograph actuator delivers, +/-300 N in ``Actuator.realistic``, so it binds only as a
#: guard).
UNBOUNDED_AMPLITUDE = 3000.0
#: The share of the actuator's headroom and rate that ``SpanFeedforward.design`` lets each
#: learned harmonic take (chosen: half, the other half left to the feedback; the slots may
#: add up past the limits, where the actuator's anti-windup holds the learning).
ACTUATOR_SHARE = 0.5


def _slots(name: str, values: ArrayLike, fill: float = 0.0) -> tuple[float, ...]:
    """`values` as HARMONIC_SLOTS floats, fewer padded with `fill` (a slot off: no harmonic, no
    gain, no lag; an amplitude bound that only guards)."""
    v = np.atleast_1d(np.asarray(values, dtype=np.float64))
    if v.ndim != 1 or v.size > HARMONIC_SLOTS:
        raise InputError(f"controller.{name}", np.asarray(values).tolist(),
                         f"controller.{name} must hold at most {HARMONIC_SLOTS} values, got "
                         f"shape {np.shape(values)}")
    return tuple(float(x) for x in np.pad(v, (0, HARMONIC_SLOTS - v.size),
                                          constant_values=fill))


@dataclass(frozen=True, eq=False)
class SpanFeedforward:
    """Span-periodic adaptive feedforward on a fixed state feedback (core:
    ``panto_core::control::periodic``). The catenary repeats every span, so the force's error
    does too; the controller learns a correction at a few harmonics of the span frequency:

    u = K xbar + u0 + sum_j a_j cos(n_j theta) + b_j sin(n_j theta), theta = omega t + phase,
    a_j' = gamma_j e_j cos(n_j theta - phi_j) - sigma a_j, b_j' = gamma_j e_j sin(n_j theta -
    phi_j) - sigma b_j, with e_j = y_r - C x - m_h (n_j omega)^2 x1 (filtered-x LMS: phi_j is
    the loop's phase lag at the harmonic, sigma the leakage; the last term takes the head's
    inertia force off the suspension force C x, so that e_j is the contact force's error at
    harmonic j).

    Attributes:
        K: fixed gain (5,) on [chi, x1', x2', x1, x2] (the LMI gain K1, say).
        u0: constant feedforward [N].
        omega: span-passing angular frequency 2 pi v / L [rad/s] (speed v, span length L).
        phase: span phase at t = 0 [rad], 2 pi x0 / L for a start x0 [m] from a support.
        harmonics: each slot's harmonic number n_j (whole, 0 to MAX_HARMONIC; 0 = off), at
            most HARMONIC_SLOTS (fewer are padded with slots off).
        gains: each slot's learning gain gamma_j [1/s] (>= 0).
        lags: each slot's loop phase lag phi_j [rad].
        amplitudes: each slot's bound A_j on sqrt(a_j^2 + b_j^2) [N] (> 0): the learning's
            outward part is projected off at the bound, so what the actuator cannot deliver is
            not learned without end.
        leakage: sigma [1/s] (>= 0).
        head_mass: m_h [kg] (>= 0; 0 learns on C x itself).
    """

    K: NDArray[np.float64]
    omega: float
    u0: float = 0.0
    phase: float = 0.0
    harmonics: tuple[float, ...] = (1.0, 2.0, 3.0)
    gains: tuple[float, ...] = (0.0, 0.0, 0.0)
    lags: tuple[float, ...] = (0.0, 0.0, 0.0)
    amplitudes: tuple[float, ...] = (UNBOUNDED_AMPLITUDE,) * HARMONIC_SLOTS
    leakage: float = 0.0
    head_mass: float = 0.0

    def __post_init__(self) -> None:
        for name in ("harmonics", "gains", "lags", "amplitudes"):
            fill = UNBOUNDED_AMPLITUDE if name == "amplitudes" else 0.0
            object.__setattr__(self, name, _slots(name, getattr(self, name), fill))
        _core.check_controller(self.to_core())
        object.__setattr__(self, "K", _stored(self.K))
        for name in ("omega", "u0", "phase", "leakage", "head_mass"):
            object.__setattr__(self, name, float(getattr(self, name)))

    @classmethod
    def design(cls, base: FixedGain, params: Any, *, span_length: float | None = None,
               start: float = 0.0, harmonics: ArrayLike = (1, 2, 3),
               time_constant: float = 1.0, leakage: float = 0.0,
               actuator: Any = None, reference: float | None = None,
               on_contact_force: bool = True) -> SpanFeedforward:
        """The feedforward on `base` for a pantograph at `params.speed` [m/s] on spans of
        `span_length` [m] (``params.span_length`` by default), starting `start` [m] past a
        support. With `on_contact_force` it learns on the contact force at the head
        (head_mass = ``params.m1``: what the FE catenary's contact carries); without, on C x
        itself (head_mass = 0: the paper's lumped model calls C x the contact force). Each
        slot's lag phi_j and gain come from the loop's frequency response G(j w) at
        w = n_j omega, from the feedforward input to that force (C x + m_h w^2 x1), of the
        nominal augmented
        plant (7) of `params` closed by K (so ``params.kc0`` should be the catenary's mean
        stiffness at the contact [N/m]), times the `actuator`'s first-order lag
        1 / (1 + j w tau) (an ``Actuator``, or None: ideal): phi_j = -arg G, and gamma_j =
        2 / (|G| time_constant), so each harmonic's coefficients settle with `time_constant`
        [s] when the lag is right. With an actuator, each slot may take ACTUATOR_SHARE of its
        headroom above the static uplift (which equals the `reference` contact force y_r [N]
        on the paper's pantograph, whose frame has no spring) and of its rate:
        A_j = ACTUATOR_SHARE * min(u_max - y_r, rate_max / (n_j omega))."""
        from .actuator import Actuator
        from .params import PantographParams
        from .plant import plant_matrices

        if not isinstance(base, FixedGain):
            raise InputError("base", base, f"base must be a FixedGain, got "
                             f"{type(base).__name__}")
        if not isinstance(params, PantographParams):
            raise InputError("params", params, f"params must be a PantographParams, got "
                             f"{type(params).__name__}")
        length = params.span_length if span_length is None else check.positive(
            "span_length", span_length)
        tau = check.positive("time_constant", time_constant)
        if actuator is not None and not isinstance(actuator, Actuator):
            raise InputError("actuator", actuator, f"actuator must be an Actuator or None, got "
                             f"{type(actuator).__name__}")
        lag = 0.0 if actuator is None or actuator.time_constant is None else \
            actuator.time_constant
        n = _slots("harmonics", harmonics)
        head_mass = params.m1 if on_contact_force else 0.0
        omega = 2.0 * np.pi * params.speed / length
        m = plant_matrices(params)
        a = np.asarray(m["Abar"]) + np.asarray(m["Bbar1"]) @ base.K.reshape(1, 5)
        b = np.asarray(m["Bbar1"]).reshape(5, 1)
        c = np.hstack([[0.0], np.asarray(m["C"])[0]])
        lags, gains, bounds = [], [], []
        for nj in n:
            w = nj * omega
            # The contact force: C x plus the head's inertia term m_h w^2 x1 (x1 is xbar[3]).
            row = c + head_mass * w * w * np.eye(5)[3]
            g = complex((row @ np.linalg.solve(1j * w * np.eye(5) - a, b))[0]) / (1 + 1j * w * lag)
            lags.append(-float(np.angle(g)) if nj > 0 else 0.0)
            gains.append(2.0 / (abs(g) * tau) if nj > 0 and abs(g) > 0 else 0.0)
            reach = [UNBOUNDED_AMPLITUDE]
            if actuator is not None and actuator.u_max is not None:
                if reference is None:
                    raise InputError("reference", None, "reference (the contact force y_r "
                                     "[N]) is needed to share an actuator's headroom")
                reach.append(actuator.u_max - check.finite("reference", reference))
            if actuator is not None and actuator.rate_max is not None and nj > 0:
                reach.append(actuator.rate_max / w)
            share = ACTUATOR_SHARE if actuator is not None else 1.0
            bounds.append(max(share * min(reach), 1e-3))
        return cls(K=base.K, u0=base.u0, omega=omega, phase=2.0 * np.pi * start / length,
                   harmonics=n, gains=tuple(gains), lags=tuple(lags),
                   amplitudes=tuple(bounds), leakage=leakage, head_mass=head_mass)

    def to_core(self) -> SpanFeedforwardSpec:
        """The spec handed to the Rust core."""
        return {"kind": "span_feedforward", "K": self.K, "u0": self.u0, "omega": self.omega,
                "phase": self.phase, "harmonics": list(self.harmonics),
                "gains": list(self.gains), "lags": list(self.lags),
                "amplitudes": list(self.amplitudes), "leakage": self.leakage,
                "head_mass": self.head_mass}


#: Entries of an ObserverFeedback's estimate q, and the signals it measures: [x1 (m), x2 (m),
#: C x (N)] (the core's).
OBSERVER_STATES: int = _core.OBSERVER_STATES
OBSERVER_MEASUREMENTS: int = _core.OBSERVER_MEASUREMENTS
#: An ObserverFeedback's default clip of its copy of the command [N] (chosen: far past any
#: pantograph actuator's force, so it never binds).
UNCLIPPED = 1e6


def _padded(name: str, value: ArrayLike, shape: tuple[int, ...]) -> NDArray[np.float64]:
    """`value` zero-padded to `shape` (a smaller model leaves the observer's last entries
    unused: their rows and columns zero)."""
    v = np.asarray(value, dtype=np.float64)
    if v.ndim != len(shape) or any(a > b for a, b in zip(v.shape, shape, strict=True)):
        raise InputError(f"controller.{name}", np.asarray(value).tolist(),
                         f"controller.{name} must have at most shape {shape}, got {v.shape}")
    return np.pad(v, [(0, b - a) for a, b in zip(v.shape, shape, strict=True)])


@dataclass(frozen=True, eq=False)
class ObserverFeedback:
    """Observer-based output feedback (core: ``panto_core::control::observer``): an estimate q
    of a reduced model's state from the signals a pantograph measures, y = [x1, x2, C x] (the
    head's and frame's positions [m] and the head suspension's load cell [N]; no velocities),
    and state feedback on it with integral action:

    u = u0 + k_chi chi + K q,  q' = A q + B (clip(u) - u_op) + L (y - y0 - C q),

    clip holding the command in [u_min, u_max] (the actuator's limits: the observer is fed the
    force the actuator can deliver, so it does not wind up). With a Kalman gain L and an LQR
    gain K this is LQG; ``ObserverFeedback.lqg`` designs one on the two-mass pantograph on a
    reduced catenary. Matrices smaller than OBSERVER_STATES are zero-padded (entries unused).

    Attributes:
        A: model state matrix (n, n), n <= OBSERVER_STATES.
        B: model input column (n,) [per N].
        C: measurement matrix (OBSERVER_MEASUREMENTS, n): y - y0 = C q.
        L: observer gain (n, OBSERVER_MEASUREMENTS).
        K: feedback gain (n,) on q [N per unit of each entry].
        k_chi: gain on chi, the integral of y_r - C x [N/(N s)].
        u0: feedforward offset [N].
        y0: the measurements at the operating point (3,) [m, m, N].
        u_op: the command at the operating point [N].
        u_min: the lowest command the observer is fed [N] (< u_max).
        u_max: the highest command the observer is fed [N].
    """

    A: NDArray[np.float64]
    B: NDArray[np.float64]
    C: NDArray[np.float64]
    L: NDArray[np.float64]
    K: NDArray[np.float64]
    k_chi: float = 0.0
    u0: float = 0.0
    y0: NDArray[np.float64] = field(default_factory=lambda: np.zeros(OBSERVER_MEASUREMENTS))
    u_op: float = 0.0
    u_min: float = -UNCLIPPED
    u_max: float = UNCLIPPED

    def __post_init__(self) -> None:
        n, p = OBSERVER_STATES, OBSERVER_MEASUREMENTS
        for name, shape in (("A", (n, n)), ("B", (n,)), ("C", (p, n)), ("L", (n, p)),
                            ("K", (n,)), ("y0", (p,))):
            object.__setattr__(self, name, _padded(name, getattr(self, name), shape))
        _core.check_controller(self.to_core())
        for name in ("A", "B", "C", "L", "K", "y0"):
            object.__setattr__(self, name, _stored(getattr(self, name)))
        for name in ("k_chi", "u0", "u_op", "u_min", "u_max"):
            object.__setattr__(self, name, float(getattr(self, name)))

    @classmethod
    def lqg(cls, params: Any, *, reference: float, static_state: ArrayLike,
            actuator: Any = None, **weights: Any) -> ObserverFeedback:
        """LQG on the two-mass pantograph of `params` on its reduced catenary (``params.kc0``,
        no variation), around the rest state `static_state` (xbar [chi, x1', x2', x1, x2] the
        pantograph holds at y_r = `reference` [N]), with the `actuator`'s first-order lag as a
        state and a disturbance force on the head; `weights` are ``lqg.design``'s
        (``pantors.model.lqg``)."""
        from .lqg import design

        return design(params, reference=reference, static_state=static_state,
                      actuator=actuator, **weights)

    def to_core(self) -> ObserverFeedbackSpec:
        """The spec handed to the Rust core."""
        return {"kind": "observer_feedback", "A": self.A, "B": self.B, "C": self.C,
                "L": self.L, "K": self.K, "k_chi": self.k_chi, "u0": self.u0, "y0": self.y0,
                "u_op": self.u_op, "u_min": self.u_min, "u_max": self.u_max}


Controller = Passive | FixedGain | PI | AdaptiveFtc | SpanFeedforward | ObserverFeedback
