"""What the LMI design returns and raises: LmiDesign, RobustnessReport, LmiInfeasibleError.

Inputs are checked by the shared rules of ``pantors._checks`` (``InputError`` naming the field);
every array a result holds is a read-only copy, so a frozen result cannot be written into.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from .. import _checks as check
from ..errors import InputError

#: Size of the augmented state xbar = [chi, x1', x2', x1, x2].
N_STATE = 5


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


def _shape(name: str, value: Any) -> tuple[int, ...]:
    """np.shape(value), refusing ragged or non-array input with an InputError naming `name`."""
    if isinstance(value, (str, bytes)):
        raise InputError(name, value, f"{name} must be a numeric array, got {value!r}")
    try:
        return tuple(int(n) for n in np.shape(value))
    except (TypeError, ValueError):
        raise InputError(name, value, f"{name} must be a numeric array, got {value!r}") from None


def _ncols(name: str, value: Any) -> int:
    """Number of columns of a 2-D array with 5 rows (InputError naming `name` otherwise)."""
    shape = _shape(name, value)
    if len(shape) != 2:
        raise InputError(name, value,
                         f"{name} must be a 2-D array with 5 rows, got shape {shape}")
    return shape[1]


def _sym_spd(name: str, value: Any) -> np.ndarray:
    """A symmetric positive definite 5x5 matrix by the core's rule, symmetrised, read-only."""
    arr = check.spd(name, value)
    return check.read_only(0.5 * (arr + arr.T))


@dataclass(frozen=True)
class LmiDesign:
    """A state-feedback design u = K1 xbar with Lyapunov matrix P (from Lemma 2 or user-supplied).

    Only `K1` and `P` are required (a design made elsewhere); the rest is filled by `design_lmi`.
    All arrays are in the original SI coordinates xbar = [chi, x1', x2', x1, x2], and all are
    read-only copies of what was passed.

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
        object.__setattr__(self, "K1", check.finite_array("K1", self.K1, (N_STATE,)))
        p = _sym_spd("P", self.P)
        object.__setattr__(self, "P", p)
        object.__setattr__(self, "P_min_eig", float(np.linalg.eigvalsh(p)[0]))
        for name in ("X", "T"):
            val = getattr(self, name)
            object.__setattr__(self, name, None if val is None else _sym_spd(name, val))
        if self.W is not None:
            object.__setattr__(self, "W", check.finite_array("W", self.W, (N_STATE,)))
        h = None if self.H is None else check.finite_array("H", self.H, _shape("H", self.H))
        e = None if self.E is None else check.finite_array("E", self.E, _shape("E", self.E))
        if (h is None) != (e is None):
            raise InputError("H" if h is None else "E", None,
                             f"H and E go together, got H={self.H!r} and E={self.E!r}")
        if h is not None and e is not None:
            h_ok = h.ndim == 2 and h.shape[0] == N_STATE
            if not h_ok or e.shape != (h.shape[1], N_STATE):
                raise InputError("E" if h_ok else "H", self.E if h_ok else self.H,
                                 f"H must be (5, k) and E (k, 5), got H {h.shape} and E {e.shape}")
        object.__setattr__(self, "H", h)
        object.__setattr__(self, "E", e)
        object.__setattr__(self, "gamma",
                           check.optional_finite("gamma", self.gamma, positive_only=True))
        object.__setattr__(self, "tau", check.optional_finite("tau", self.tau, positive_only=True))
        if self.uncertainty_scale is not None:
            object.__setattr__(self, "uncertainty_scale",
                               check.non_negative("uncertainty_scale", self.uncertainty_scale))
        if self.state_scale is not None:
            object.__setattr__(self, "state_scale",
                               check.finite_array("state_scale", self.state_scale, (N_STATE,)))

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
        x = check.finite_array("x0", x0, (N_STATE,))
        return float(x @ self.T @ x)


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
