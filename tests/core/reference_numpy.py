"""Independent, slow, pure-NumPy reference of the pantograph-catenary simulation.

Written from the paper (Zhang, Mao, Jiang, Yan, "Adaptive and Robust Fault-Tolerant Tracking
Control of Contact force of Pantograph-Catenary for High-Speed Trains") and from
docs/api-contract.md, *not* from the Rust core. It favours clarity over speed: one Python loop
over classic RK4 steps, the plant written directly as the two force balances of eq. (2).

Units: SI throughout (m, m/s, N, s, kg).
State order: xbar = [chi, x1', x2', x1, x2], chi = integral of (y_r - C x) [N s].
Noise is not modelled (omega1 = omega2 = 0): the Rust random stream cannot be reproduced.

Printed typos of the paper that are corrected here (derived from eq. (2)):
  * A rows 3-4 are [1 0 0 0] and [0 1 0 0] (d/dt x1 = x1', d/dt x2 = x2');
  * B1 = [0, 1/m2, 0, 0]^T (the uplift accelerates the frame, mass m2);
  * a23 = k1/m2, a24 = -k1/m2 (there is no m3);
  * eq. (31) is read with K1hat as a 5-vector: K1hat' = -Gamma xbar s - rho0 K1hat.
"""

from __future__ import annotations

import math
from collections.abc import Callable, Sequence
from dataclasses import dataclass
from typing import Any

import numpy as np

# --------------------------------------------------------------------------------------------
# Parameters
# --------------------------------------------------------------------------------------------


@dataclass(frozen=True)
class RefParams:
    """Pantograph/catenary parameters (Table 1 defaults, Section 4 uncertainties), SI units."""

    m1: float = 12.0  # head mass [kg]
    b1: float = 70.0  # head suspension damping [N s/m]
    k1: float = 4740.0  # head suspension stiffness [N/m]
    m2: float = 13.0  # frame mass [kg]
    b2: float = 70.0  # frame-to-vehicle damping [N s/m]
    kc0: float = 7000.0  # mean catenary stiffness [N/m]
    kc1: float = 7000.0  # catenary stiffness variation amplitude [N/m]
    bc0: float = 240.0  # mean catenary damping [N s/m]
    bc1: float = 240.0  # catenary damping variation amplitude [N s/m]
    deltas: tuple[float, ...] = (1.0,) * 8  # delta_1..delta_8 [1/s or 1/s^2]
    speed: float = 100.0  # train speed v [m/s]
    span_length: float = 65.0  # span length L [m]
    nominal: bool = False  # True: drop kc1, bc1 and the deltas


def ref_params(obj: Any) -> RefParams:
    """Copy the fields of any parameter object (e.g. pantors.PantographParams) into RefParams."""
    names = [f for f in RefParams.__dataclass_fields__]
    values = {name: getattr(obj, name) for name in names}
    values["deltas"] = tuple(float(d) for d in values["deltas"])
    return RefParams(**values)


# --------------------------------------------------------------------------------------------
# Catenary (1) and plant (2)/(4)
# --------------------------------------------------------------------------------------------


def catenary(p: RefParams, t: float) -> tuple[float, float]:
    """Eq. (1): catenary stiffness kc(t) [N/m] and damping bc(t) [N s/m] at time t [s]."""
    if p.nominal:
        return p.kc0, p.bc0
    phase = math.sin(2.0 * math.pi * p.speed * t / p.span_length)
    return p.kc0 + p.kc1 * phase, p.bc0 + p.bc1 * phase


def plant_rhs(
    p: RefParams, t: float, x: np.ndarray, u_frame: float, omega2: float = 0.0
) -> np.ndarray:
    """Eq. (2) with the uncertainties of (4): dx/dt for x = [x1', x2', x1, x2].

    u_frame [N] is the total force on the frame besides the suspension (rho u + f + omega1);
    omega2 [N] is the force on the head.
    """
    v1, v2, x1, x2 = (float(xi) for xi in x)
    kc, bc = catenary(p, t)
    d = (0.0,) * 8 if p.nominal else p.deltas
    # head: m1 x1'' + bc x1' + kc x1 + b1 (x1' - x2') + k1 (x1 - x2) = omega2 (+ uncertainty)
    head_force = -bc * v1 - kc * x1 - p.b1 * (v1 - v2) - p.k1 * (x1 - x2) + omega2
    head_force += p.m1 * (d[0] * v1 + d[1] * v2 + d[2] * x1 + d[3] * x2)
    # frame: m2 x2'' + b2 x2' + k1 (x2 - x1) + b1 (x2' - x1') = u (+ uncertainty)
    frame_force = -p.b2 * v2 - p.k1 * (x2 - x1) - p.b1 * (v2 - v1) + u_frame
    frame_force += p.m2 * (d[4] * v1 + d[5] * v2 + d[6] * x1 + d[7] * x2)
    return np.array([head_force / p.m1, frame_force / p.m2, v1, v2])


def plant_matrices(p: RefParams) -> dict[str, np.ndarray]:
    """Nominal matrices of (4) and (7): A, B1 (4,1), B2 (4,1), C (1,4), Abar, Bbar1, Bbar2."""
    m1, m2, b1, b2, k1 = p.m1, p.m2, p.b1, p.b2, p.k1
    a = np.array(
        [
            [-(b1 + p.bc0) / m1, b1 / m1, -(k1 + p.kc0) / m1, k1 / m1],
            [b1 / m2, -(b1 + b2) / m2, k1 / m2, -k1 / m2],
            [1.0, 0.0, 0.0, 0.0],
            [0.0, 1.0, 0.0, 0.0],
        ]
    )
    b1v = np.array([[0.0], [1.0 / m2], [0.0], [0.0]])
    b2v = np.array([[1.0 / m1], [0.0], [0.0], [0.0]])
    c = np.array([[-b1, b1, -k1, k1]])
    abar = np.zeros((5, 5))
    abar[0, 1:] = -c[0]  # S = 1
    abar[1:, 1:] = a
    bbar1 = np.vstack([np.zeros((1, 1)), b1v])
    bbar2 = np.zeros((5, 2))
    bbar2[0, 0] = 1.0
    bbar2[1:, 1:] = b2v
    return {"A": a, "B1": b1v, "B2": b2v, "C": c, "Abar": abar, "Bbar1": bbar1, "Bbar2": bbar2}


def delta_a1(p: RefParams, t: float) -> np.ndarray:
    """Delta A1(t) (4x4) of (4): catenary variation and delta_1..4 in the x1'' row [1/s, 1/s^2]."""
    out = np.zeros((4, 4))
    if p.nominal:
        return out
    phase = math.sin(2.0 * math.pi * p.speed * t / p.span_length)
    big_delta1 = -p.bc1 / p.m1 * phase
    big_delta2 = -p.kc1 / p.m1 * phase
    d = p.deltas
    out[0] = [big_delta1 + d[0], d[1], big_delta2 + d[2], d[3]]
    return out


def delta_a2(p: RefParams) -> np.ndarray:
    """Delta A2 (4x4) of (4): delta_5..8 in the x2'' row [1/s, 1/s^2]."""
    out = np.zeros((4, 4))
    if not p.nominal:
        out[1] = list(p.deltas[4:8])
    return out


def contact_force_raw(p: RefParams, x: np.ndarray) -> float:
    """Eq. (3) before clipping: C x = k1 (x2 - x1) + b1 (x2' - x1') [N]."""
    v1, v2, x1, x2 = (float(xi) for xi in x)
    return p.k1 * (x2 - x1) + p.b1 * (v2 - v1)


def contact_force(p: RefParams, x: np.ndarray) -> float:
    """Eq. (3): max(C x, 0) [N]."""
    return max(contact_force_raw(p, x), 0.0)


# --------------------------------------------------------------------------------------------
# Fault (5)
# --------------------------------------------------------------------------------------------


def piecewise(t: float, times: Sequence[float], values: Sequence[float], mode: str) -> float:
    """Breakpoint interpolation: 'linear' or 'hold' (zero-order), first value before the first
    time, last value after the last time."""
    if mode == "hold":
        out = values[0]
        for ti, vi in zip(times, values, strict=True):
            if ti <= t:
                out = vi
        return float(out)
    if mode != "linear":
        raise ValueError(f"unknown interpolation {mode!r}")
    if t <= times[0]:
        return float(values[0])
    if t >= times[-1]:
        return float(values[-1])
    for i in range(len(times) - 1):
        t0, t1 = times[i], times[i + 1]
        if t0 <= t <= t1:
            w = (t - t0) / (t1 - t0)
            return float(values[i] + w * (values[i + 1] - values[i]))
    raise AssertionError("unreachable")


@dataclass(frozen=True)
class RefFault:
    """Actuator fault (5): u^F = rho(t) u + f(t)."""

    rho_times: tuple[float, ...] = (0.0,)
    rho_values: tuple[float, ...] = (1.0,)
    rho_interp: str = "linear"
    bias_constant: float = 0.0  # [N]
    bias_sinusoids: tuple[tuple[float, float, float], ...] = ()  # (amp [N], omega [rad/s], phase)
    bias_times: tuple[float, ...] = ()
    bias_values: tuple[float, ...] = ()  # [N]
    bias_interp: str = "linear"

    def rho(self, t: float) -> float:
        """Effectiveness factor rho(t) [-]."""
        return piecewise(t, self.rho_times, self.rho_values, self.rho_interp)

    def bias(self, t: float) -> float:
        """Bias f(t) [N]."""
        out = self.bias_constant
        for amp, omega, phase in self.bias_sinusoids:
            out += amp * math.sin(omega * t + phase)
        if self.bias_times:
            out += piecewise(t, self.bias_times, self.bias_values, self.bias_interp)
        return float(out)


# --------------------------------------------------------------------------------------------
# Controllers
# --------------------------------------------------------------------------------------------


@dataclass(frozen=True)
class Context:
    """What a controller may use: the nominal matrices and the reference y_r [N]."""

    mats: dict[str, np.ndarray]
    y_r: float


@dataclass(frozen=True)
class RefPassive:
    """u = uplift [N]."""

    uplift: float = 100.0

    def initial(self) -> np.ndarray:
        """Controller state at t = 0 (none)."""
        return np.zeros(0)

    def output(self, t: float, xbar: np.ndarray, z: np.ndarray, ctx: Context) -> float:
        """Commanded uplift u [N]."""
        return float(self.uplift)

    def derivative(self, t: float, xbar: np.ndarray, z: np.ndarray, ctx: Context) -> np.ndarray:
        """Controller state derivative (none)."""
        return np.zeros(0)


@dataclass(frozen=True)
class RefFixedGain:
    """u = K xbar + u0 [N], K a 5-vector."""

    K: tuple[float, ...]
    u0: float = 0.0

    def initial(self) -> np.ndarray:
        """Controller state at t = 0 (none)."""
        return np.zeros(0)

    def output(self, t: float, xbar: np.ndarray, z: np.ndarray, ctx: Context) -> float:
        """Commanded uplift u [N]."""
        return float(np.dot(np.asarray(self.K, dtype=float), xbar) + self.u0)

    def derivative(self, t: float, xbar: np.ndarray, z: np.ndarray, ctx: Context) -> np.ndarray:
        """Controller state derivative (none)."""
        return np.zeros(0)


@dataclass(frozen=True)
class RefPI:
    """u = u0 + kp e + ki chi [N], e = y_r - C x (unclipped)."""

    kp: float
    ki: float
    u0: float = 0.0

    def initial(self) -> np.ndarray:
        """Controller state at t = 0 (chi lives in xbar)."""
        return np.zeros(0)

    def output(self, t: float, xbar: np.ndarray, z: np.ndarray, ctx: Context) -> float:
        """Commanded uplift u [N]."""
        e = ctx.y_r - float(ctx.mats["C"][0] @ xbar[1:])
        return self.u0 + self.kp * e + self.ki * float(xbar[0])

    def derivative(self, t: float, xbar: np.ndarray, z: np.ndarray, ctx: Context) -> np.ndarray:
        """Controller state derivative (none)."""
        return np.zeros(0)


@dataclass(frozen=True)
class RefSpanFeedforward:
    """u = K xbar + u0 + sum_j a_j cos(n_j th) + b_j sin(n_j th), th = omega t + phase; state
    z = [a_0, b_0, a_1, b_1, a_2, b_2]. With e_j = y_r - C x - m_h (n_j omega)^2 x1 and the
    learning g = gamma_j e_j (cos(n_j th - phi_j), sin(n_j th - phi_j)), the rate of (a_j, b_j)
    is g minus its outward part where |(a_j, b_j)| >= A_j and g points out, minus sigma (a, b);
    a slot past A_j is applied scaled back to A_j.
    """

    K: tuple[float, ...]
    u0: float
    omega: float
    phase: float
    harmonics: tuple[float, ...]
    gains: tuple[float, ...]
    lags: tuple[float, ...]
    amplitudes: tuple[float, ...]
    leakage: float
    head_mass: float

    def initial(self) -> np.ndarray:
        """Coefficients at t = 0: zero."""
        return np.zeros(2 * len(self.harmonics))

    def output(self, t: float, xbar: np.ndarray, z: np.ndarray, ctx: Context) -> float:
        """Commanded uplift u [N]."""
        th = self.omega * t + self.phase
        u = float(np.dot(np.asarray(self.K, dtype=float), xbar) + self.u0)
        for j, n in enumerate(self.harmonics):
            r = math.hypot(z[2 * j], z[2 * j + 1])
            shrink = self.amplitudes[j] / r if r > self.amplitudes[j] else 1.0
            u += shrink * (z[2 * j] * math.cos(n * th) + z[2 * j + 1] * math.sin(n * th))
        return u

    def derivative(self, t: float, xbar: np.ndarray, z: np.ndarray, ctx: Context) -> np.ndarray:
        """The coefficients' rates."""
        th = self.omega * t + self.phase
        e = ctx.y_r - float(ctx.mats["C"][0] @ xbar[1:])
        out = np.zeros_like(z)
        for j, n in enumerate(self.harmonics):
            w = n * self.omega
            ej = e - self.head_mass * w * w * xbar[3]
            g = self.gains[j] * ej * np.array([math.cos(n * th - self.lags[j]),
                                               math.sin(n * th - self.lags[j])])
            ab = z[2 * j:2 * j + 2]
            if ab @ ab >= self.amplitudes[j] ** 2 and ab @ g > 0.0:
                g = g - (ab @ g) / (ab @ ab) * ab
            out[2 * j:2 * j + 2] = g - self.leakage * ab
        return out


@dataclass(frozen=True)
class RefObserverFeedback:
    """u = u0 + k_chi chi + K q; q' = A q + B (clip(u, u_min, u_max) - u_op) + L (y - y0 - C q),
    y = [x1, x2, C x] (the unclipped suspension force); state z = q."""

    A: np.ndarray
    B: np.ndarray
    C: np.ndarray
    L: np.ndarray
    K: np.ndarray
    k_chi: float
    u0: float
    y0: np.ndarray
    u_op: float
    u_min: float
    u_max: float

    def initial(self) -> np.ndarray:
        """The estimate at t = 0: zero."""
        return np.zeros(len(self.B))

    def output(self, t: float, xbar: np.ndarray, z: np.ndarray, ctx: Context) -> float:
        """Commanded uplift u [N]."""
        return float(self.u0 + self.k_chi * xbar[0] + np.dot(self.K, z))

    def derivative(self, t: float, xbar: np.ndarray, z: np.ndarray, ctx: Context) -> np.ndarray:
        """The estimate's rate."""
        y = np.array([xbar[3], xbar[4], float(ctx.mats["C"][0] @ xbar[1:])])
        u = min(max(self.output(t, xbar, z, ctx), self.u_min), self.u_max)
        return self.A @ z + self.B * (u - self.u_op) + self.L @ (y - self.y0 - self.C @ z)


@dataclass(frozen=True)
class RefAdaptive:
    """Adaptive robust FTC (18), (25), (31)-(35); controller state z = [K1hat (5), k4hat, k5hat].

    With s = Bbar1^T P xbar and e_t = epsilon exp(-beta t):
      u = K1hat . xbar + K2 + K3,  K2 = -s k4^2 / (|s| k4 + e_t),  K3 = -eta k5 s / 2,
      K1hat' = -Gamma xbar s - rho0 K1hat,  k4' = gamma1 |s| - gamma1 e_t k4 / 2,
      k5' = -gamma2 e_t k5 / 2 + gamma2 eta s^2 / 2.

    Every field is required: the caller passes the gains and initial estimates it means
    (Section 4's, typed in, or a controller's own through ref_adaptive), so the reference
    carries no copy of the package's defaults.
    """

    P: np.ndarray  # 5x5 SPD, in s = Bbar1^T P xbar
    # (31): K1hat' = -Gamma xbar s - rho0 K1hat, from K1hat(0)
    Gamma: np.ndarray | float  # 5x5 or scalar
    rho0: float
    k1_hat0: tuple[float, ...]
    # (32)-(33): K2 and k4' through e_t = epsilon exp(-beta t), from k4hat(0)
    epsilon: float
    beta: float
    gamma1: float
    k4_hat0: float
    # (34)-(35): K3 and k5', from k5hat(0)
    eta: float
    gamma2: float
    k5_hat0: float

    def gamma_matrix(self) -> np.ndarray:
        """Gamma as a 5x5 matrix."""
        g = np.asarray(self.Gamma, dtype=float)
        return g * np.eye(5) if g.ndim == 0 else g

    def initial(self) -> np.ndarray:
        """[K1hat(0), k4hat(0), k5hat(0)]."""
        return np.concatenate([np.asarray(self.k1_hat0, float), [self.k4_hat0, self.k5_hat0]])

    def _s(self, xbar: np.ndarray, ctx: Context) -> float:
        return float(ctx.mats["Bbar1"][:, 0] @ np.asarray(self.P, float) @ xbar)

    def output(self, t: float, xbar: np.ndarray, z: np.ndarray, ctx: Context) -> float:
        """Commanded uplift u [N], eqs. (18), (25), (32), (34)."""
        k1_hat, k4, k5 = z[:5], float(z[5]), float(z[6])
        s = self._s(xbar, ctx)
        e_t = self.epsilon * math.exp(-self.beta * t)
        k2 = -s * k4 * k4 / (abs(s) * k4 + e_t)
        k3 = -0.5 * self.eta * k5 * s
        return float(k1_hat @ xbar) + k2 + k3

    def derivative(self, t: float, xbar: np.ndarray, z: np.ndarray, ctx: Context) -> np.ndarray:
        """Adaptive laws (31), (33), (35)."""
        k1_hat, k4, k5 = z[:5], float(z[5]), float(z[6])
        s = self._s(xbar, ctx)
        e_t = self.epsilon * math.exp(-self.beta * t)
        dk1 = -(self.gamma_matrix() @ xbar) * s - self.rho0 * k1_hat
        dk4 = self.gamma1 * abs(s) - 0.5 * self.gamma1 * e_t * k4
        dk5 = -0.5 * self.gamma2 * e_t * k5 + 0.5 * self.gamma2 * self.eta * s * s
        return np.concatenate([dk1, [dk4, dk5]])


#: The gains of RefAdaptive, by the names an adaptive controller's gains object gives them.
_ADAPTIVE_GAINS = ("Gamma", "gamma1", "gamma2", "eta", "rho0", "epsilon", "beta")


def ref_adaptive(ctrl: Any) -> RefAdaptive:
    """Copy P, the gains and the initial estimates of any adaptive controller object (e.g.
    pantors.AdaptiveFtc: P, gains.Gamma ... gains.beta, k1_hat0, k4_hat0, k5_hat0) into
    RefAdaptive."""
    gains = {name: getattr(ctrl.gains, name) for name in _ADAPTIVE_GAINS}
    return RefAdaptive(P=np.asarray(ctrl.P, dtype=float), **gains,
                       k1_hat0=tuple(float(k) for k in ctrl.k1_hat0),
                       k4_hat0=float(ctrl.k4_hat0), k5_hat0=float(ctrl.k5_hat0))


# --------------------------------------------------------------------------------------------
# Closed loop and integration
# --------------------------------------------------------------------------------------------


def closed_loop_rhs(
    p: RefParams, fault: RefFault, controller: Any, ctx: Context, t: float, y: np.ndarray
) -> np.ndarray:
    """d/dt of the joined state y = [xbar (5), controller state] at time t [s] (noise off)."""
    xbar, z = y[:5], y[5:]
    x = xbar[1:]
    u = controller.output(t, xbar, z, ctx)
    u_frame = fault.rho(t) * u + fault.bias(t)  # + omega1 = 0
    xdot = plant_rhs(p, t, x, u_frame, omega2=0.0)
    chidot = ctx.y_r - contact_force_raw(p, x)
    zdot = controller.derivative(t, xbar, z, ctx)
    return np.concatenate([[chidot], xdot, zdot])


def rk4_step(
    f: Callable[[float, np.ndarray], np.ndarray], t: float, y: np.ndarray, dt: float
) -> np.ndarray:
    """One classic RK4 step of size dt [s]; stage times t, t + dt/2, t + dt/2, t + dt."""
    k1 = f(t, y)
    k2 = f(t + 0.5 * dt, y + 0.5 * dt * k1)
    k3 = f(t + 0.5 * dt, y + 0.5 * dt * k2)
    k4 = f(t + dt, y + dt * k3)
    return y + (dt / 6.0) * (k1 + 2.0 * k2 + 2.0 * k3 + k4)


RECORDED = (
    "time", "states", "contact_force", "contact_force_raw", "u", "delivered",
    "rho", "bias", "k1_hat", "k4_hat", "k5_hat",
)  # fmt: skip


def simulate(
    p: RefParams,
    fault: RefFault,
    controller: Any,
    reference: float = 100.0,
    x0: Sequence[float] = (0.0, 0.0, 0.0, 0.0, 1.0),
    t_end: float = 2.0,
    dt: float = 1e-4,
    record_every: int = 10,
    divergence_bound: float = 10.0,
) -> dict[str, Any]:
    """Fixed-step RK4 from t = 0 to n dt, n = round(t_end / dt); records at steps 0, r, 2r, ...

    Returns arrays as pantors.SimResult names them: time [s], states (N,5), contact_force [N],
    contact_force_raw [N], u [N], delivered = rho u + f [N], rho, bias [N], omega (N,2) [N]
    (zeros), k1_hat (N,5), k4_hat, k5_hat (zeros for controllers without them), and
    diverged_at [s]: None, or the end time of the first step whose state is not finite or has
    |x1| or |x2| > divergence_bound [m]; the run and the recording stop before that state.
    """
    ctx = Context(mats=plant_matrices(p), y_r=float(reference))
    n = int(round(t_end / dt))
    y = np.concatenate([np.asarray(x0, dtype=float), controller.initial()])

    def rhs(t: float, yy: np.ndarray) -> np.ndarray:
        return closed_loop_rhs(p, fault, controller, ctx, t, yy)

    rows: dict[str, list[Any]] = {k: [] for k in RECORDED}
    diverged_at: float | None = None
    for k in range(n + 1):
        t = k * dt
        if k % record_every == 0:
            xbar, z = y[:5].copy(), y[5:]
            u = controller.output(t, xbar, z, ctx)
            rho, bias = fault.rho(t), fault.bias(t)
            rows["time"].append(t)
            rows["states"].append(xbar)
            rows["contact_force"].append(contact_force(p, xbar[1:]))
            rows["contact_force_raw"].append(contact_force_raw(p, xbar[1:]))
            rows["u"].append(u)
            rows["delivered"].append(rho * u + bias)
            rows["rho"].append(rho)
            rows["bias"].append(bias)
            # The controller's own states in the core's seven slots (zeros past its own).
            slots = np.zeros(7)
            slots[:z.size] = z
            rows["k1_hat"].append(slots[:5])
            rows["k4_hat"].append(slots[5])
            rows["k5_hat"].append(slots[6])
        if k == n:
            break
        with np.errstate(over="ignore", invalid="ignore"):
            y = rk4_step(rhs, t, y, dt)
        if not (np.all(np.isfinite(y)) and max(abs(y[3]), abs(y[4])) <= divergence_bound):
            diverged_at = (k + 1) * dt
            break
    out: dict[str, Any] = {key: np.array(val, dtype=float) for key, val in rows.items()}
    out["omega"] = np.zeros((len(out["time"]), 2))
    out["diverged_at"] = diverged_at
    return out
