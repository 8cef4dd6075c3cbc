"""Robust guaranteed-cost state feedback of Lemma 2, LMIs (22)-(23), solved with cvxpy + Clarabel.

The closed loop (20) is  xbar' = (Abar + H F(t) E + Bbar1 K1) xbar + Bbar2 omega_bar2  with
xbar = [chi, x1', x2', x1, x2] (chi [N s], velocities [m/s], displacements [m]),
omega_bar2 = [y_r, omega_2] [N], u = K1 xbar [N] and F(t)^T F(t) <= I.  Lemma 2 gives, for the
cost (21)  J = int chi' Q1 chi + x' Q2 x + u' R u dt,  the bound (24)
J <= gamma int |omega_bar2|^2 dt + xbar(0)' T xbar(0)  whenever X, W, T solve (22)-(23); then
P = X^-1 and K1 = W X^-1.

Departures from the printed Lemma (see docs/lmi.md):
  * Xi15 = H (the printed X H is a typo: the S-procedure bound of He(H F E X) is
    tau H H' + tau^-1 X E' E X, whose Schur complement needs H, not X H).
  * The LMIs are solved in scaled coordinates xbar = S z, u = s_u v, omega_bar2 = s_w w (S from
    typical magnitudes) and mapped back; the a posteriori check runs in NumPy on both forms.
  * tau=None does not grid tau: Schur-complementing the (5,5) block gives an LMI jointly linear in
    (X, W, T, gamma, tau), so one solve returns the optimal tau; (22) is then solved as printed at
    that tau.
"""

from __future__ import annotations

import itertools
import math
import time
import warnings
from collections.abc import Sequence
from dataclasses import dataclass, field
from typing import Any

import cvxpy as cp
import numpy as np

from .model import plant_matrices
from .params import PantographParams

__all__ = [
    "DEFAULT_DISTURBANCE_SCALE",
    "DEFAULT_INPUT_SCALE",
    "DEFAULT_STATE_SCALE",
    "LmiDesign",
    "LmiInfeasibleError",
    "RobustnessReport",
    "default_weights",
    "design_lmi",
    "design_lmi_matrices",
    "max_feasible_uncertainty_scale",
    "robustness_report",
    "stabilizability_margin",
    "uncertainty_structure",
]

N_STATE = 5
#: Typical magnitudes of xbar = [chi, x1', x2', x1, x2]: [N s, m/s, m/s, m, m].
DEFAULT_STATE_SCALE: tuple[float, ...] = (1.0, 0.1, 0.1, 0.01, 0.01)
#: Typical uplift-force magnitude [N].
DEFAULT_INPUT_SCALE = 100.0
#: Typical magnitude of y_r and omega_2 [N].
DEFAULT_DISTURBANCE_SCALE = 100.0
#: Strictness margin of (22), (23) and X > 0 in the scaled coordinates (dimensionless).
LMI_EPS = 1e-6
#: A stabilizability margin below this (scaled, X <= I normalised) counts as infeasible.
MARGIN_FEASIBLE = 1e-6
_OK_STATUSES = (cp.OPTIMAL, cp.OPTIMAL_INACCURATE)
_INFEASIBLE_STATUSES = (cp.INFEASIBLE, cp.INFEASIBLE_INACCURATE)
_SPLITS = ("balanced", "uniform")


# --------------------------------------------------------------------------------------------
# Errors and result types
# --------------------------------------------------------------------------------------------


class LmiInfeasibleError(ValueError):
    """LMIs (22)-(23) have no solution, or the solver could not find one (see `solver_failed`).

    Attributes:
        status: solver status string (cvxpy's, or "solver_error: ..." when the solver raised).
        scale: uncertainty_scale that was tried (None for a matrix-level design).
        max_feasible_scale: largest feasible uncertainty_scale found by bisection, or None.
        solver_failed: True when the problem is (or may be) feasible but the solver failed, so the
            error is NOT a proof of infeasibility.
    """

    def __init__(
        self,
        message: str,
        *,
        status: str,
        scale: float | None = None,
        max_feasible_scale: float | None = None,
        solver_failed: bool = False,
    ) -> None:
        super().__init__(message)
        self.status = status
        self.scale = scale
        self.max_feasible_scale = max_feasible_scale
        self.solver_failed = solver_failed


def _as_matrix(name: str, value: Any, shape: tuple[int, ...]) -> np.ndarray:
    """A float64 array of exactly `shape` with finite entries (ValueError naming the field)."""
    try:
        arr = np.array(value, dtype=np.float64)
    except (TypeError, ValueError):
        raise ValueError(
            f"{name} must be a numeric array of shape {shape}, got {value!r}"
        ) from None
    if arr.shape != shape:
        raise ValueError(f"{name} must have shape {shape}, got shape {arr.shape}")
    if not np.all(np.isfinite(arr)):
        raise ValueError(f"{name} must be finite, got {arr.tolist()!r}")
    return arr


def _spd(name: str, value: Any) -> np.ndarray:
    """A symmetric positive definite 5x5 float array (symmetrised after the check)."""
    arr = _as_matrix(name, value, (N_STATE, N_STATE))
    scale = max(float(np.max(np.abs(arr))), np.finfo(float).tiny)
    asym = float(np.max(np.abs(arr - arr.T)))
    if asym > 1e-9 * scale:
        raise ValueError(
            f"{name} must be symmetric, got max |{name} - {name}^T| = {asym:.3e} "
            f"(max |{name}| = {scale:.3e}): {arr.tolist()!r}"
        )
    arr = 0.5 * (arr + arr.T)
    lam_min = float(np.linalg.eigvalsh(arr)[0])
    if not lam_min > 0.0:
        raise ValueError(
            f"{name} must be positive definite, got smallest eigenvalue {lam_min:.3e}: "
            f"{arr.tolist()!r}"
        )
    return arr


def _opt_array(name: str, value: Any, shape: tuple[int, ...]) -> np.ndarray | None:
    return None if value is None else _as_matrix(name, value, shape)


def _opt_float(name: str, value: Any, *, positive: bool = False) -> float | None:
    if value is None:
        return None
    try:
        v = float(value)
    except (TypeError, ValueError):
        raise ValueError(f"{name} must be a real number, got {value!r}") from None
    if not math.isfinite(v) or (positive and v <= 0.0):
        need = "finite and > 0" if positive else "finite"
        raise ValueError(f"{name} must be {need}, got {value!r}")
    return v


@dataclass(frozen=True)
class LmiDesign:
    """A state-feedback design u = K1 xbar with Lyapunov matrix P (from Lemma 2 or user-supplied).

    Only `K1` and `P` are required (a design made elsewhere); the rest is filled by `design_lmi`.
    All arrays are in the original SI coordinates xbar = [chi, x1', x2', x1, x2].

    Attributes:
        K1: gain (5,) [N per unit of each state]; u = K1 @ xbar.
        P: Lyapunov matrix (5, 5), symmetric positive definite, P = X^-1.
        X: LMI variable X (5, 5) = P^-1.
        W: LMI variable W (5,) = K1 @ X.
        T: cost-bound matrix of (23)-(24) (5, 5), T > X^-1.
        gamma: disturbance attenuation level of (24) [cost units per N^2 s].
        tau: S-procedure multiplier of (22) (None when there is no uncertainty).
        uncertainty_scale: multiplier of the catenary periodic part used in H, E.
        H: (5, k) and E: (k, 5) of Delta Abar1 = H F E.
        lmi22_max_eig: largest eigenvalue of the left side of (22), SI coordinates (< 0).
        lmi22_max_eig_scaled: the same after the congruence to the scaled coordinates (< 0).
        lmi23_min_eig: smallest eigenvalue of the left side of (23), SI coordinates (> 0).
        lmi23_min_eig_scaled: the same in the scaled coordinates (> 0).
        P_min_eig: smallest eigenvalue of P (> 0), computed from P.
        objective: value of the minimised objective (gamma_weight*gamma + trace(N T)).
        solver_status: cvxpy status of the final solve.
        solve_time: wall time of the whole design [s].
        state_scale: the diagonal of S used for the solve.
    """

    K1: np.ndarray
    P: np.ndarray
    X: np.ndarray | None = None
    W: np.ndarray | None = None
    T: np.ndarray | None = None
    gamma: float | None = None
    tau: float | None = None
    uncertainty_scale: float | None = None
    H: np.ndarray | None = None
    E: np.ndarray | None = None
    lmi22_max_eig: float | None = None
    lmi22_max_eig_scaled: float | None = None
    lmi23_min_eig: float | None = None
    lmi23_min_eig_scaled: float | None = None
    P_min_eig: float = field(default=float("nan"))
    objective: float | None = None
    solver_status: str | None = None
    solve_time: float | None = None
    state_scale: np.ndarray | None = None

    def __post_init__(self) -> None:
        object.__setattr__(self, "K1", _vector("K1", self.K1))
        p = _spd("P", self.P)
        object.__setattr__(self, "P", p)
        object.__setattr__(self, "P_min_eig", float(np.linalg.eigvalsh(p)[0]))
        for name in ("X", "T"):
            val = getattr(self, name)
            object.__setattr__(self, name, None if val is None else _spd(name, val))
        object.__setattr__(self, "W", _opt_array("W", self.W, (N_STATE,)))
        h = _opt_array("H", self.H, np.shape(self.H)) if self.H is not None else None
        e = _opt_array("E", self.E, np.shape(self.E)) if self.E is not None else None
        if (h is None) != (e is None):
            raise ValueError(f"H and E go together, got H={self.H!r} and E={self.E!r}")
        if h is not None and e is not None:
            if h.ndim != 2 or e.ndim != 2 or h.shape[0] != N_STATE or e.shape != (h.shape[1], 5):
                raise ValueError(
                    f"H must be (5, k) and E (k, 5), got H {h.shape} and E {e.shape}"
                )
        object.__setattr__(self, "H", h)
        object.__setattr__(self, "E", e)
        object.__setattr__(self, "gamma", _opt_float("gamma", self.gamma, positive=True))
        object.__setattr__(self, "tau", _opt_float("tau", self.tau, positive=True))
        scale = _opt_float("uncertainty_scale", self.uncertainty_scale)
        if scale is not None and scale < 0.0:
            raise ValueError(f"uncertainty_scale must be >= 0, got {self.uncertainty_scale!r}")
        object.__setattr__(self, "uncertainty_scale", scale)
        if self.state_scale is not None:
            object.__setattr__(self, "state_scale", _vector("state_scale", self.state_scale))

    @property
    def verified(self) -> bool | None:
        """True if the a posteriori check (scaled margins of (22), (23), and P > 0) passed.

        None for a user design without the LMI data to check.
        """
        if self.lmi22_max_eig_scaled is None or self.lmi23_min_eig_scaled is None:
            return None
        return bool(
            self.lmi22_max_eig_scaled < 0.0
            and self.lmi23_min_eig_scaled > 0.0
            and self.P_min_eig > 0.0
        )

    def cost_bound(self, x0: Sequence[float] | np.ndarray) -> float:
        """The initial-state term xbar0' T xbar0 of the guaranteed-cost bound (24) [cost units]."""
        if self.T is None:
            raise ValueError("cost_bound needs T, which this design (built from user arrays) lacks")
        x = _vector("x0", x0)
        return float(x @ self.T @ x)


def _ncols(name: str, value: Any) -> int:
    shape = np.shape(value)
    if len(shape) != 2:
        raise ValueError(f"{name} must be a 2-D array with 5 rows, got shape {shape}")
    return int(shape[1])


def _vector(name: str, value: Any) -> np.ndarray:
    return _as_matrix(name, value, (N_STATE,))


@dataclass(frozen=True)
class RobustnessReport:
    """Robustness of the fixed gain K1 against the structured uncertainty H F E.

    Attributes:
        vertices: (2^k, k) sign patterns; F = diag(row) at each vertex of the box |F_ii| <= 1.
        eigenvalues: (2^k, 5) closed-loop eigenvalues of Abar + H F E + Bbar1 K1 [1/s].
        max_real_part: the largest real part over all vertices [1/s] (< 0: Hurwitz everywhere).
        all_hurwitz: whether every vertex matrix is Hurwitz (frozen-time check only; the
            time-varying guarantee comes from the common P of the LMI).
        nominal_eigenvalues: (5,) eigenvalues of Abar + Bbar1 K1 [1/s].
        x0: the initial augmented state used for the bounds.
        cost_bound: x0' T x0, the initial-state term of (24) (None without T).
        lyapunov_value: x0' P x0 = V(0).
        gamma: attenuation level of (24) (None without it).
    """

    vertices: np.ndarray
    eigenvalues: np.ndarray
    max_real_part: float
    all_hurwitz: bool
    nominal_eigenvalues: np.ndarray
    x0: np.ndarray
    cost_bound: float | None
    lyapunov_value: float
    gamma: float | None


# --------------------------------------------------------------------------------------------
# Problem data
# --------------------------------------------------------------------------------------------


def default_weights() -> tuple[np.ndarray, float]:
    """Bryson's-rule weights of (21): Q = diag(Q1, Q2) (5, 5) and R (scalar).

    Each state/input is divided by its typical magnitude (DEFAULT_STATE_SCALE, 100 N), so J is
    dimensionless: Q1 = 1 /(N s)^2, Q2 = diag(100, 100) /(m/s)^2 and diag(1e4, 1e4) /m^2,
    R = 1e-4 /N^2.
    """
    s = np.asarray(DEFAULT_STATE_SCALE)
    return np.diag(1.0 / s**2), 1.0 / DEFAULT_INPUT_SCALE**2


def uncertainty_structure(
    params: PantographParams, scale: float = 1.0, *, split: str = "balanced"
) -> tuple[np.ndarray, np.ndarray]:
    """H (5, k) and E (k, 5) of Delta Abar1(t) = H F(t) E, eq. (11), for the x1'' row.

    Delta Abar1 has only row 1 (x1'') non-zero; its entries over (chi, x1', x2', x1, x2) are
    (0, -bc1/m1 s + delta_1, delta_2, -kc1/m1 s + delta_3, delta_4) with s = sin(2 pi v t / L).
    One rank-one term per independent parameter, F = diag(s, f_1, .., f_4) with |f_i| <= 1:
        term 0: scale * [0, -bc1/m1, 0, -kc1/m1, 0]   (F_00 = sin(2 pi v t / L))
        term i: |delta_i| on column i                   (F_ii = sign(delta_i), or any |.| <= 1)
    `scale` multiplies only the catenary periodic part (kc1, bc1); the deltas keep the values in
    `params`. Zero terms are dropped (k may be 0). Each term is split as (h_i e2)(row_i / h_i):
    "uniform" uses h_i = 1; "balanced" (default) picks h_i so that both factors have the same
    norm in the default scaled coordinates, which with a single tau acts like a per-term
    multiplier tau_i and is much less conservative (docs/lmi.md). The product H F E is the same.

    Args:
        params: plant parameters (m1 [kg], bc1 [N s/m], kc1 [N/m], deltas).
        scale: uncertainty_scale >= 0 (dimensionless).
        split: "balanced" or "uniform".
    """
    if split not in _SPLITS:
        raise ValueError(f"split must be one of {_SPLITS}, got {split!r}")
    sc = _opt_float("uncertainty_scale", scale)
    if sc is None or sc < 0.0:
        raise ValueError(f"uncertainty_scale must be >= 0, got {scale!r}")
    rows: list[np.ndarray] = [sc * np.array([0.0, -params.bc1 / params.m1, 0.0,
                                             -params.kc1 / params.m1, 0.0])]
    for i, d in enumerate(params.deltas[:4]):
        r = np.zeros(N_STATE)
        r[i + 1] = abs(d)
        rows.append(r)
    rows = [r for r in rows if np.any(r != 0.0)]
    k = len(rows)
    s = np.asarray(DEFAULT_STATE_SCALE)
    if split == "balanced":
        # |S^-1 h e2| = |row S| / h  <=>  h^2 = s[1] |row S|
        h = np.array([math.sqrt(s[1] * float(np.linalg.norm(r * s))) for r in rows])
    else:
        h = np.ones(k)
    H = np.zeros((N_STATE, k))
    H[1, :] = h
    E = np.array([r / hi for r, hi in zip(rows, h, strict=True)]).reshape(k, N_STATE)
    return H, E


def _psd_sqrt(name: str, Q: np.ndarray) -> np.ndarray:
    """Symmetric square root of a symmetric PSD matrix (eigenvalues clipped at 0)."""
    if not np.allclose(Q, Q.T, rtol=0.0, atol=1e-12 * max(1.0, float(np.max(np.abs(Q))))):
        raise ValueError(f"{name} must be symmetric, got {Q.tolist()!r}")
    lam, V = np.linalg.eigh(0.5 * (Q + Q.T))
    if lam[0] < -1e-12 * max(1.0, float(lam[-1])):
        raise ValueError(f"{name} must be positive semi-definite, got eigenvalues {lam.tolist()!r}")
    out: np.ndarray = (V * np.sqrt(np.clip(lam, 0.0, None))) @ V.T
    return out


def _weights(Q: Any, R: Any) -> tuple[np.ndarray, float]:
    q_default, r_default = default_weights()
    if Q is None:
        q = q_default
    else:
        q = np.array(Q, dtype=np.float64)
        if q.shape == (N_STATE,):
            q = np.diag(q)
        q = _as_matrix("Q", q, (N_STATE, N_STATE))
        _psd_sqrt("Q", q)
    if R is None:
        r = r_default
    else:
        r_arr = np.array(R, dtype=np.float64).reshape(-1)
        if r_arr.shape != (1,) or not math.isfinite(float(r_arr[0])) or float(r_arr[0]) <= 0.0:
            raise ValueError(f"R must be a positive scalar (one input), got {R!r}")
        r = float(r_arr[0])
    return q, r


# --------------------------------------------------------------------------------------------
# LMI assembly
# --------------------------------------------------------------------------------------------


@dataclass(frozen=True)
class _Scaled:
    """The problem in scaled coordinates xbar = S z, u = su v, omega_bar2 = sw w."""

    A: np.ndarray
    B1: np.ndarray
    B2: np.ndarray
    H: np.ndarray
    E: np.ndarray
    L: np.ndarray  # factor with L L' = S Q S
    r_half: float  # sqrt(su^2 R)
    s: np.ndarray
    su: float
    sw: float


def _scale(
    Abar: np.ndarray, B1: np.ndarray, B2: np.ndarray, H: np.ndarray, E: np.ndarray,
    Q: np.ndarray, R: float, s: np.ndarray, su: float, sw: float,
) -> _Scaled:
    si = 1.0 / s
    return _Scaled(
        A=si[:, None] * Abar * s[None, :],
        B1=si[:, None] * B1 * su,
        B2=si[:, None] * B2 * sw,
        H=si[:, None] * H,
        E=E * s[None, :],
        L=s[:, None] * _psd_sqrt("Q", Q),
        r_half=su * math.sqrt(R),
        s=s, su=su, sw=sw,
    )


def _lmi22(
    A: Any, B1: Any, B2: Any, H: Any, E: Any, L: Any, r_half: float,
    X: Any, W: Any, gamma: Any, tau: Any, *, joint_tau: bool, lib: Any,
) -> Any:
    """Left side of (22) for cvxpy (lib=cp) or NumPy (lib=np).

    Block order (5, 2, 1, 5, k, k): xbar, omega_bar2, R^1/2 term, Q^1/2 term, H term, E term.
    With joint_tau the (5,5) block -tau^-1 I is Schur-complemented into Xi11 as tau H H' (exact
    for tau > 0), which keeps the matrix linear in tau; the blocks are otherwise as printed.
    """
    n, m2, k = A.shape[0], B2.shape[1], H.shape[1]
    z = np.zeros
    Xi11 = A @ X + X @ A.T + B1 @ W + W.T @ B1.T
    if joint_tau and k:
        Xi11 = Xi11 + tau * (H @ H.T)
    row0 = [Xi11, B2, W.T * r_half, X @ L]
    diag = [-gamma * np.eye(m2), -np.eye(1), -np.eye(n)]
    sizes = [m2, 1, n]
    if k:
        if not joint_tau:
            row0.append(H)
            diag.append(-(1.0 / tau) * np.eye(k))
            sizes.append(k)
        row0.append(X @ E.T)
        diag.append(-tau * np.eye(k))
        sizes.append(k)
    rows = [row0]
    for i, (d, si) in enumerate(zip(diag, sizes, strict=True)):
        row = [row0[i + 1].T]
        for j, sj in enumerate(sizes):
            row.append(d if i == j else z((si, sj)))
        rows.append(row)
    if lib is cp:
        return cp.bmat(rows)
    return np.block(rows)


def _lmi23(T: Any, X: Any, lib: Any) -> Any:
    eye = np.eye(T.shape[0])
    if lib is cp:
        return cp.bmat([[T, eye], [eye, X]])
    return np.block([[T, eye], [eye, X]])


def _sym(M: Any) -> Any:
    return 0.5 * (M + M.T)


def _solve(prob: cp.Problem, solver: str) -> str:
    """Solve and return the status; a solver exception becomes status "solver_error: ..."."""
    try:
        with warnings.catch_warnings():
            # "may be inaccurate" is reported through the status and the a posteriori check
            warnings.simplefilter("ignore", UserWarning)
            prob.solve(solver=solver)
    except cp.error.SolverError as exc:
        # keep the first sentence; cvxpy's generic advice does not help the reader
        return f"solver_error: {str(exc).split('.')[0]}"
    return str(prob.status)


@dataclass(frozen=True)
class _Solution:
    status: str
    X: np.ndarray | None = None
    W: np.ndarray | None = None
    T: np.ndarray | None = None
    gamma: float | None = None
    tau: float | None = None
    objective: float | None = None


def _solve_design(
    p: _Scaled, *, gamma: float | None, tau: float | None, joint_tau: bool,
    gamma_weight: float, trace_weight: np.ndarray, solver: str,
) -> _Solution:
    """One cvxpy solve of (22)-(23) in scaled coordinates; returns scaled X, W, T, gamma."""
    n, k = p.A.shape[0], p.H.shape[1]
    X = cp.Variable((n, n), symmetric=True)
    W = cp.Variable((1, n))
    T = cp.Variable((n, n), symmetric=True)
    g: Any = cp.Variable(nonneg=True) if gamma is None else gamma * p.sw**2
    t: Any
    if k == 0:
        t = 1.0  # unused: no uncertainty blocks
    elif joint_tau:
        t = cp.Variable(nonneg=True)
    else:
        assert tau is not None
        t = tau
    M = _lmi22(p.A, p.B1, p.B2, p.H, p.E, p.L, p.r_half, X, W, g, t,
               joint_tau=joint_tau, lib=cp)
    L23 = _lmi23(T, X, cp)
    cons = [
        _sym(M) << -LMI_EPS * np.eye(M.shape[0]),
        _sym(L23) >> LMI_EPS * np.eye(2 * n),
        X >> LMI_EPS * np.eye(n),
    ]
    # trace(N T) in SI equals trace((S^-1 N S^-1) T_z); gamma = gamma_z / sw^2.
    nz = trace_weight / p.s**2
    obj: Any = cp.sum(cp.multiply(nz, cp.diag(T)))
    if gamma is None:
        obj = obj + gamma_weight * g / p.sw**2
    prob = cp.Problem(cp.Minimize(obj), cons)
    status = _solve(prob, solver)
    if status not in _OK_STATUSES or X.value is None:
        return _Solution(status=status)
    tau_val = float(t.value) if (k and joint_tau) else (float(t) if k else None)
    g_val = float(g.value) if gamma is None else float(g)
    return _Solution(
        status=status, X=np.array(X.value), W=np.array(W.value).reshape(n), T=np.array(T.value),
        gamma=g_val / p.sw**2, tau=tau_val, objective=float(prob.value),
    )


def stabilizability_margin(
    Abar: np.ndarray, Bbar1: np.ndarray, H: np.ndarray, E: np.ndarray, *,
    state_scale: Sequence[float] | np.ndarray | None = None,
    input_scale: float = 1.0, solver: str = "CLARABEL",
) -> float:
    """Largest t with [[He(A X + B W) + tau H H', X E'], [E X, -tau I]] <= -t I, t I <= X <= I.

    Computed in the scaled coordinates (dimensionless). (22)-(23) are feasible for SOME gamma,
    tau, T (any Q, R) exactly when this homogeneous LMI is strictly feasible: scaling X, W, tau
    by a -> 0 and gamma -> inf removes the Bbar2, Q and R terms. The normalised problem is always
    solvable, so unlike the design problem it separates "infeasible" (t <= 1e-6) from a solver
    failure. Also |W| <= 1e4 (scaled) to keep the problem bounded.
    """
    s = np.ones(N_STATE) if state_scale is None else _vector("state_scale", state_scale)
    si = 1.0 / s
    A = si[:, None] * Abar * s[None, :]
    B = si[:, None] * Bbar1 * input_scale
    Hz = si[:, None] * H
    Ez = E * s[None, :]
    n, k = A.shape[0], Hz.shape[1]
    X = cp.Variable((n, n), symmetric=True)
    W = cp.Variable((1, n))
    t = cp.Variable()
    Xi11 = A @ X + X @ A.T + B @ W + W.T @ B.T
    if k:
        tau = cp.Variable()
        M = cp.bmat([[Xi11 + tau * (Hz @ Hz.T), X @ Ez.T], [Ez @ X, -tau * np.eye(k)]])
    else:
        M = Xi11
    cons = [_sym(M) << -t * np.eye(n + k), X >> t * np.eye(n), X << np.eye(n),
            cp.norm(W, 2) <= 1e4]
    prob = cp.Problem(cp.Maximize(t), cons)
    status = _solve(prob, solver)
    if status not in _OK_STATUSES or t.value is None:
        raise LmiInfeasibleError(
            f"the stabilizability-margin problem (always feasible by construction) ended with "
            f"solver status {status!r}: solver failure, not infeasibility",
            status=status, solver_failed=True,
        )
    return float(t.value)


def _check(
    Abar: np.ndarray, B1: np.ndarray, B2: np.ndarray, H: np.ndarray, E: np.ndarray,
    Q: np.ndarray, R: float, X: np.ndarray, W: np.ndarray, T: np.ndarray,
    gamma: float, tau: float | None, p: _Scaled,
) -> tuple[float, float, float, float]:
    """A posteriori margins: max eig of (22) (SI, scaled), min eig of (23) (SI, scaled).

    The scaled matrices are the congruences D M D' with D = blockdiag(S^-1, sw I, 1, I, I, I)
    for (22) and blockdiag(S, S^-1) for (23), i.e. exactly the matrices the solver saw.
    """
    k = H.shape[1]
    t = tau if tau is not None else 1.0
    M = _lmi22(Abar, B1, B2, H, E, _psd_sqrt("Q", Q), math.sqrt(R), X, W.reshape(1, -1),
               gamma, t, joint_tau=False, lib=np)
    d = np.concatenate([1.0 / p.s, np.full(B2.shape[1], p.sw), np.ones(1 + N_STATE + 2 * k)])
    Mz = d[:, None] * M * d[None, :]
    L23 = _lmi23(T, X, np)
    d23 = np.concatenate([p.s, 1.0 / p.s])
    L23z = d23[:, None] * L23 * d23[None, :]
    return (
        float(np.linalg.eigvalsh(_sym(M))[-1]),
        float(np.linalg.eigvalsh(_sym(Mz))[-1]),
        float(np.linalg.eigvalsh(_sym(L23))[0]),
        float(np.linalg.eigvalsh(_sym(L23z))[0]),
    )


def design_lmi_matrices(
    Abar: Any, Bbar1: Any, Bbar2: Any, H: Any, E: Any, Q: Any = None, R: Any = None, *,
    gamma: float | None = None, tau: float | None = None, solver: str = "CLARABEL",
    state_scale: Sequence[float] | np.ndarray | None = None, input_scale: float = 1.0,
    disturbance_scale: float = 1.0, gamma_weight: float = 1.0,
    trace_weight: Sequence[float] | np.ndarray | None = None,
    uncertainty_scale: float | None = None,
) -> LmiDesign:
    """Lemma 2 on given matrices (SI or any consistent units); returns a checked LmiDesign.

    Args:
        Abar: (5, 5), Bbar1: (5, 1), Bbar2: (5, m2) of the augmented plant (7).
        H: (5, k), E: (k, 5) of Delta Abar1 = H F E (k may be 0).
        Q: (5, 5) PSD (or its diagonal, (5,)); R: positive scalar. None: default_weights().
        gamma: fixed attenuation level, or None to minimise it.
        tau: fixed S-procedure multiplier > 0, or None to optimise it (joint solve, then (22) as
            printed at the optimal tau).
        solver: cvxpy solver name.
        state_scale: typical magnitudes s (5,) with xbar = diag(s) z; None: ones (no scaling).
        input_scale: typical |u| (scaled input v = u / input_scale).
        disturbance_scale: typical |omega_bar2| entries.
        gamma_weight, trace_weight: the objective is gamma_weight * gamma + sum_i trace_weight_i
            T_ii (SI); trace_weight None: ones. Independent of the scaling, so scaling changes
            only the conditioning, not the answer.
        uncertainty_scale: recorded in the result only.

    Raises:
        LmiInfeasibleError: infeasible, or the solver failed (then `solver_failed` is True).
    """
    t_start = time.perf_counter()
    A = _as_matrix("Abar", Abar, (N_STATE, N_STATE))
    B1 = _as_matrix("Bbar1", Bbar1, (N_STATE, 1))
    B2 = _as_matrix("Bbar2", Bbar2, (N_STATE, _ncols("Bbar2", Bbar2)))
    Hm = _as_matrix("H", H, (N_STATE, _ncols("H", H)))
    k = Hm.shape[1]
    Em = _as_matrix("E", np.reshape(np.asarray(E, dtype=np.float64), (-1, N_STATE)) if k == 0
                    else E, (k, N_STATE))
    q, r = _weights(Q, R)
    g_fix = _opt_float("gamma", gamma, positive=True)
    tau_fix = _opt_float("tau", tau, positive=True)
    s = np.ones(N_STATE) if state_scale is None else _vector("state_scale", state_scale)
    if np.any(s <= 0.0):
        raise ValueError(f"state_scale must be > 0, got {s.tolist()!r}")
    su = _opt_float("input_scale", input_scale, positive=True)
    sw = _opt_float("disturbance_scale", disturbance_scale, positive=True)
    gw = _opt_float("gamma_weight", gamma_weight)
    assert su is not None and sw is not None and gw is not None
    if gw < 0.0:
        raise ValueError(f"gamma_weight must be >= 0, got {gamma_weight!r}")
    tw = np.ones(N_STATE) if trace_weight is None else _vector("trace_weight", trace_weight)
    if np.any(tw < 0.0):
        raise ValueError(f"trace_weight must be >= 0, got {tw.tolist()!r}")

    p = _scale(A, B1, B2, Hm, Em, q, r, s, su, sw)

    def run(tau_: float | None, joint: bool) -> _Solution:
        return _solve_design(p, gamma=g_fix, tau=tau_, joint_tau=joint, gamma_weight=gw,
                             trace_weight=tw, solver=solver)

    if k and tau_fix is None:
        # Optimal tau from the jointly linear form, then (22) exactly as printed at that tau.
        joint = run(None, True)
        if joint.status not in _OK_STATUSES or joint.tau is None:
            _raise_failure(p, joint.status, g_fix, tau_fix, uncertainty_scale, solver)
        tau_used = joint.tau
        sol = run(tau_used, False)
        if sol.status not in _OK_STATUSES:
            sol = joint  # equivalent LMI; the a posteriori check below is on (22) as printed
    else:
        sol = run(tau_fix, False)
        if sol.status not in _OK_STATUSES:
            _raise_failure(p, sol.status, g_fix, tau_fix, uncertainty_scale, solver)
    assert sol.X is not None and sol.W is not None and sol.T is not None
    assert sol.gamma is not None

    # Map back: X = S Xz S, W = su Wz S, T = S^-1 Tz S^-1, P = S^-1 Xz^-1 S^-1, K1 = su Kz S^-1.
    Xz, Wz, Tz = _sym(sol.X), sol.W, _sym(sol.T)
    Pz = _sym(np.linalg.inv(Xz))
    Kz = Wz @ Pz
    X_si = s[:, None] * Xz * s[None, :]
    W_si = su * Wz * s
    T_si = Tz / s[:, None] / s[None, :]
    P_si = Pz / s[:, None] / s[None, :]
    K_si = su * Kz / s
    m22, m22z, m23, m23z = _check(A, B1, B2, Hm, Em, q, r, X_si, W_si, T_si, sol.gamma,
                                  sol.tau, p)
    design = LmiDesign(
        K1=K_si, P=_sym(P_si), X=_sym(X_si), W=W_si, T=_sym(T_si), gamma=sol.gamma,
        tau=sol.tau if k else None, uncertainty_scale=uncertainty_scale, H=Hm, E=Em,
        lmi22_max_eig=m22, lmi22_max_eig_scaled=m22z, lmi23_min_eig=m23,
        lmi23_min_eig_scaled=m23z, objective=sol.objective, solver_status=sol.status,
        solve_time=time.perf_counter() - t_start, state_scale=s,
    )
    if not design.verified:
        raise LmiInfeasibleError(
            f"solver status {sol.status!r} but the a posteriori check failed "
            f"(max eig (22) scaled = {m22z:.3e}, min eig (23) scaled = {m23z:.3e}, "
            f"min eig P = {design.P_min_eig:.3e}) at uncertainty_scale={uncertainty_scale}: "
            "numerical failure, not a proof of infeasibility",
            status=sol.status, scale=uncertainty_scale, solver_failed=True,
        )
    return design


def _raise_failure(
    p: _Scaled, status: str, gamma: float | None, tau: float | None,
    scale: float | None, solver: str,
) -> None:
    """Classify a failed design solve with the stabilizability margin, and raise."""
    try:
        margin: float | None = stabilizability_margin(
            p.A, p.B1, p.H, p.E, state_scale=None, input_scale=1.0, solver=solver)
    except LmiInfeasibleError:
        margin = None
    where = f"uncertainty_scale={scale}" if scale is not None else "the given matrices"
    if margin is not None and margin <= MARGIN_FEASIBLE:
        msg = (f"LMIs (22)-(23) are infeasible at {where} for every gamma and tau: solver status "
               f"{status!r}, robust stabilizability margin {margin:.2e} <= {MARGIN_FEASIBLE:g}")
        failed = False
    elif margin is None:
        msg = (f"solver failure at {where} (status {status!r}); the feasibility test failed too, "
               "so this is NOT a proof of infeasibility")
        failed = True
    elif gamma is not None or tau is not None:
        msg = (f"no solution at {where} with the fixed gamma={gamma}, tau={tau} (solver status "
               f"{status!r}), although (22)-(23) are feasible for other gamma/tau (margin "
               f"{margin:.2e}): the fixed values may be too small, or the solver failed")
        failed = True
    else:
        msg = (f"solver failure at {where} (status {status!r}) although (22)-(23) are feasible "
               f"(robust stabilizability margin {margin:.2e}): NOT infeasibility; the optimal "
               "cost is probably huge near the feasibility limit")
        failed = True
    raise LmiInfeasibleError(msg, status=status, scale=scale, solver_failed=failed)


# --------------------------------------------------------------------------------------------
# Plant-level API
# --------------------------------------------------------------------------------------------


def _plant(params: PantographParams) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    if not isinstance(params, PantographParams):
        raise ValueError(f"params must be a PantographParams, got {params!r}")
    m = plant_matrices(params)
    return (np.asarray(m["Abar"], dtype=np.float64), np.asarray(m["Bbar1"], dtype=np.float64),
            np.asarray(m["Bbar2"], dtype=np.float64))


def _feasible(
    params: PantographParams, scale: float, Q: Any, R: Any, gamma: float | None,
    tau: float | None, split: str, solver: str,
) -> bool:
    """Feasibility at one scale: the margin test when gamma, tau are free, else a full design."""
    Abar, B1, B2 = _plant(params)
    H, E = uncertainty_structure(params, scale, split=split)
    if gamma is None and tau is None:
        m = stabilizability_margin(Abar, B1, H, E, state_scale=DEFAULT_STATE_SCALE,
                                   input_scale=DEFAULT_INPUT_SCALE, solver=solver)
        return m > MARGIN_FEASIBLE
    try:
        _design(params, scale, Q, R, gamma, tau, split, solver)
    except LmiInfeasibleError:
        return False
    return True


def max_feasible_uncertainty_scale(
    params: PantographParams, *, Q: Any = None, R: Any = None, gamma: float | None = None,
    tau: float | None = None, split: str = "balanced", solver: str = "CLARABEL",
    tol: float = 0.01, max_scale: float = 64.0,
) -> float:
    """Largest uncertainty_scale for which (22)-(23) are feasible, by bisection to `tol`.

    With gamma and tau free (default), feasibility does not depend on Q, R and is decided by
    `stabilizability_margin` (one solve per step); with a fixed gamma or tau each step is a
    full design. The returned scale is feasible (the lower end of the final bracket). The upper
    bracket starts at 1 and doubles up to `max_scale` (returned if still feasible there).

    Raises:
        LmiInfeasibleError: not feasible even at scale 0.
    """
    t = _opt_float("tol", tol, positive=True)
    top = _opt_float("max_scale", max_scale, positive=True)
    assert t is not None and top is not None

    def ok(x: float) -> bool:
        return _feasible(params, x, Q, R, gamma, tau, split, solver)

    if not ok(0.0):
        raise LmiInfeasibleError(
            "LMIs (22)-(23) are infeasible even without uncertainty (scale 0): the nominal "
            "augmented plant is not stabilizable with these settings",
            status="infeasible", scale=0.0, max_feasible_scale=None)
    lo, hi = 0.0, 1.0
    while ok(hi):
        lo = hi
        if hi >= top:
            return top
        hi = min(2.0 * hi, top)
    while hi - lo > t:
        mid = 0.5 * (lo + hi)
        if ok(mid):
            lo = mid
        else:
            hi = mid
    return lo


def _design(
    params: PantographParams, scale: float, Q: Any, R: Any, gamma: float | None,
    tau: float | None, split: str, solver: str,
) -> LmiDesign:
    Abar, B1, B2 = _plant(params)
    H, E = uncertainty_structure(params, scale, split=split)
    return design_lmi_matrices(
        Abar, B1, B2, H, E, Q, R, gamma=gamma, tau=tau, solver=solver,
        state_scale=DEFAULT_STATE_SCALE, input_scale=DEFAULT_INPUT_SCALE,
        disturbance_scale=DEFAULT_DISTURBANCE_SCALE,
        gamma_weight=DEFAULT_DISTURBANCE_SCALE**2,
        trace_weight=np.asarray(DEFAULT_STATE_SCALE) ** 2,
        uncertainty_scale=scale,
    )


def design_lmi(
    params: PantographParams, *, uncertainty_scale: float = 1.0, Q: Any = None, R: Any = None,
    gamma: float | None = None, tau: float | None = None, solver: str = "CLARABEL",
    split: str = "balanced",
) -> LmiDesign:
    """Lemma 2 for the pantograph plant: K1 (5,), P (5, 5) and the certificate data.

    The LMIs are solved in the coordinates scaled by DEFAULT_STATE_SCALE (chi 1 N s, velocities
    0.1 m/s, displacements 0.01 m), u by 100 N and omega_bar2 by 100 N. With gamma=None the
    objective is the dimensionless  gamma (100 N)^2 + sum_i s_i^2 T_ii , i.e. gamma + trace(T)
    in the scaled coordinates (the cost per unit disturbance plus the cost bound summed over
    typical-size initial deviations of each state).

    Args:
        params: the plant (Abar from plant_matrices; kc1, bc1, deltas define H, E).
        uncertainty_scale: multiplier >= 0 of the catenary periodic part (kc1, bc1).
        Q: (5, 5) PSD weight diag(Q1, Q2) of (21) (or its diagonal); None: Bryson defaults.
        R: positive scalar input weight [1/N^2]; None: 1e-4.
        gamma: fixed attenuation level, or None to minimise it.
        tau: fixed S-procedure multiplier, or None for the optimal one.
        solver: cvxpy solver name ("CLARABEL").
        split: how H, E share each uncertainty term (see uncertainty_structure).

    Raises:
        LmiInfeasibleError: with the status, the scale tried and the largest feasible scale.
    """
    sc = _opt_float("uncertainty_scale", uncertainty_scale)
    if sc is None or sc < 0.0:
        raise ValueError(f"uncertainty_scale must be >= 0, got {uncertainty_scale!r}")
    try:
        return _design(params, sc, Q, R, gamma, tau, split, solver)
    except LmiInfeasibleError as exc:
        try:
            best: float | None = max_feasible_uncertainty_scale(
                params, Q=Q, R=R, gamma=gamma, tau=tau, split=split, solver=solver)
            best_txt = f"{best:.6g}"
        except LmiInfeasibleError:
            best, best_txt = None, "none (infeasible even at scale 0)"
        raise LmiInfeasibleError(
            f"{exc} [uncertainty_scale tried: {sc}; largest feasible uncertainty_scale: "
            f"{best_txt}]",
            status=exc.status, scale=sc, max_feasible_scale=best,
            solver_failed=exc.solver_failed,
        ) from exc


def robustness_report(
    design: LmiDesign, params: PantographParams,
    x0: Sequence[float] | np.ndarray | None = None,
) -> RobustnessReport:
    """Closed-loop eigenvalues of Abar + H F E + Bbar1 K1 at the 2^k vertices of F, and (24).

    H, E are the design's own, or uncertainty_structure(params, design.uncertainty_scale or 1)
    for a user design. x0 defaults to the paper's xbar(0) = [0, 0, 0, 0, 1].
    """
    Abar, B1, _ = _plant(params)
    if design.H is not None and design.E is not None:
        H, E = design.H, design.E
    else:
        scale = design.uncertainty_scale if design.uncertainty_scale is not None else 1.0
        H, E = uncertainty_structure(params, scale)
    x = np.array([0.0, 0.0, 0.0, 0.0, 1.0]) if x0 is None else _vector("x0", x0)
    Acl = Abar + B1 @ design.K1.reshape(1, -1)
    k = H.shape[1]
    verts = np.array(list(itertools.product((-1.0, 1.0), repeat=k))).reshape(-1, k)
    eigs = np.array([np.linalg.eigvals(Acl + (H * v[None, :]) @ E) for v in verts])
    mre = float(np.max(eigs.real))
    return RobustnessReport(
        vertices=verts, eigenvalues=eigs, max_real_part=mre, all_hurwitz=mre < 0.0,
        nominal_eigenvalues=np.linalg.eigvals(Acl), x0=x,
        cost_bound=None if design.T is None else float(x @ design.T @ x),
        lyapunov_value=float(x @ design.P @ x), gamma=design.gamma,
    )
