"""LMIs (22)-(23) of Lemma 2 as one convex problem: scaling, block assembly, one solve, and the
a posteriori check in NumPy.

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
  * With the jointly linear form (joint_tau) the (5,5) block is Schur-complemented, so one solve
    returns the optimal tau; (22) is then solved as printed at that tau (lmi.design).

cvxpy is imported by the functions that build and solve problems, not by this module.
"""

from __future__ import annotations

import math
import warnings
from dataclasses import dataclass
from typing import TYPE_CHECKING, Any

import numpy as np

from ..errors import InputError
from .types import N_STATE

if TYPE_CHECKING:
    import cvxpy as cp

#: Strictness margin of (22), (23) and X > 0 in the scaled coordinates (dimensionless).
LMI_EPS = 1e-6
# cvxpy's status strings (cvxpy.OPTIMAL, ...), spelled out so that importing needs no cvxpy.
OPTIMAL = "optimal"
OPTIMAL_INACCURATE = "optimal_inaccurate"
INFEASIBLE = "infeasible"
INFEASIBLE_INACCURATE = "infeasible_inaccurate"
OK_STATUSES = (OPTIMAL, OPTIMAL_INACCURATE)
INFEASIBLE_STATUSES = (INFEASIBLE, INFEASIBLE_INACCURATE)


def _psd_sqrt(name: str, Q: np.ndarray) -> np.ndarray:
    """Symmetric square root of a symmetric PSD matrix (eigenvalues clipped at 0)."""
    if not np.allclose(Q, Q.T, rtol=0.0, atol=1e-12 * max(1.0, float(np.max(np.abs(Q))))):
        raise InputError(name, Q, f"{name} must be symmetric, got {Q.tolist()!r}")
    lam, V = np.linalg.eigh(0.5 * (Q + Q.T))
    if lam[0] < -1e-12 * max(1.0, float(lam[-1])):
        raise InputError(name, Q,
                         f"{name} must be positive semi-definite, got eigenvalues {lam.tolist()!r}")
    out: np.ndarray = (V * np.sqrt(np.clip(lam, 0.0, None))) @ V.T
    return out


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
    """Left side of (22) for cvxpy (lib=cvxpy) or NumPy (lib=np).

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
    if lib is np:
        return np.block(rows)
    return lib.bmat(rows)


def _lmi23(T: Any, X: Any, lib: Any) -> Any:
    """Left side of (23), [[T, I], [I, X]], for cvxpy (lib=cvxpy) or NumPy (lib=np)."""
    eye = np.eye(T.shape[0])
    if lib is np:
        return np.block([[T, eye], [eye, X]])
    return lib.bmat([[T, eye], [eye, X]])


def _sym(M: Any) -> Any:
    return 0.5 * (M + M.T)


def _solve(prob: cp.Problem, solver: str) -> str:
    """Solve and return the status; a solver exception becomes status "solver_error: ..."."""
    import cvxpy as cp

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
    X_fixed: np.ndarray | None = None,
) -> _Solution:
    """One cvxpy solve of (22)-(23) in scaled coordinates; returns scaled X, W, T, gamma.

    With `X_fixed` (scaled X_z, symmetric) X is that constant instead of a variable, so the
    problem is in (W, T, gamma, tau) only; X > 0 is then the caller's to check.
    """
    import cvxpy as cp

    n, k = p.A.shape[0], p.H.shape[1]
    X: Any = cp.Variable((n, n), symmetric=True) if X_fixed is None else X_fixed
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
    ]
    if X_fixed is None:
        cons.append(X >> LMI_EPS * np.eye(n))
    # trace(N T) in SI equals trace((S^-1 N S^-1) T_z); gamma = gamma_z / sw^2.
    nz = trace_weight / p.s**2
    obj: Any = cp.sum(cp.multiply(nz, cp.diag(T)))
    if gamma is None:
        obj = obj + gamma_weight * g / p.sw**2
    prob = cp.Problem(cp.Minimize(obj), cons)
    status = _solve(prob, solver)
    if status not in OK_STATUSES or T.value is None:
        return _Solution(status=status)
    tau_val = float(t.value) if (k and joint_tau) else (float(t) if k else None)
    g_val = float(g.value) if gamma is None else float(g)
    return _Solution(
        status=status, X=np.array(X.value if X_fixed is None else X_fixed),
        W=np.array(W.value).reshape(n), T=np.array(T.value),
        gamma=g_val / p.sw**2, tau=tau_val, objective=float(prob.value),
    )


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
