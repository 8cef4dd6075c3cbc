"""Lemma 2 designs: on given matrices, on the pantograph plant, with a given P; the feasibility
margin and the bisection for the largest feasible uncertainty; the vertex robustness report."""

from __future__ import annotations

import itertools
import time
from collections.abc import Sequence
from typing import Any, NoReturn

import numpy as np

from .. import _checks as check
from ..errors import InputError
from ..model.params import PantographParams
from .pantograph import (
    DEFAULT_DISTURBANCE_SCALE,
    DEFAULT_INPUT_SCALE,
    DEFAULT_STATE_SCALE,
    _plant,
    default_weights,
    uncertainty_structure,
)
from .problem import (
    INFEASIBLE_STATUSES,
    OK_STATUSES,
    _check,
    _psd_sqrt,
    _scale,
    _Scaled,
    _Solution,
    _solve,
    _solve_design,
    _sym,
)
from .types import (
    N_STATE,
    LmiDesign,
    LmiInfeasibleError,
    RobustnessReport,
    _ncols,
    _shape,
    _sym_spd,
)

#: A stabilizability margin below this (scaled, X <= I normalised) counts as infeasible.
MARGIN_FEASIBLE = 1e-6


def _weights(Q: Any, R: Any) -> tuple[np.ndarray, float]:
    """Q (5, 5) PSD (or its diagonal) and R (a positive scalar, or a one-element array)."""
    q_default, r_default = default_weights()
    if Q is None:
        q = q_default
    elif _shape("Q", Q) == (N_STATE,):
        q = np.diag(check.finite_array("Q", Q, (N_STATE,)))
    else:
        q = check.finite_array("Q", Q, (N_STATE, N_STATE))
    if Q is not None:
        _psd_sqrt("Q", q)
    if R is None:
        r = r_default
    else:
        value = R
        if _shape("R", R) != ():
            arr = check.finite_array("R", R, _shape("R", R))
            if arr.size != 1:
                raise InputError("R", R, f"R must be a positive scalar (one input), got {R!r}")
            value = float(arr.reshape(-1)[0])
        r = check.positive("R", value)
    return q, r


def _positive_vector(name: str, value: Any) -> np.ndarray:
    """(5,) finite entries, all > 0."""
    arr = check.finite_array(name, value, (N_STATE,))
    if np.any(arr <= 0.0):
        raise InputError(name, value, f"{name} must be > 0, got {arr.tolist()!r}")
    return arr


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
    return _design_matrices(
        Abar, Bbar1, Bbar2, H, E, Q, R, gamma=gamma, tau=tau, solver=solver,
        state_scale=state_scale, input_scale=input_scale, disturbance_scale=disturbance_scale,
        gamma_weight=gamma_weight, trace_weight=trace_weight,
        uncertainty_scale=uncertainty_scale, P_fixed=None,
    )


def _design_matrices(
    Abar: Any, Bbar1: Any, Bbar2: Any, H: Any, E: Any, Q: Any, R: Any, *,
    gamma: float | None, tau: float | None, solver: str,
    state_scale: Sequence[float] | np.ndarray | None, input_scale: float,
    disturbance_scale: float, gamma_weight: float,
    trace_weight: Sequence[float] | np.ndarray | None,
    uncertainty_scale: float | None, P_fixed: np.ndarray | None,
) -> LmiDesign:
    """design_lmi_matrices; with `P_fixed` (checked SPD) X = P_fixed^-1 is held fixed."""
    t_start = time.perf_counter()
    A = check.finite_array("Abar", Abar, (N_STATE, N_STATE))
    B1 = check.finite_array("Bbar1", Bbar1, (N_STATE, 1))
    B2 = check.finite_array("Bbar2", Bbar2, (N_STATE, _ncols("Bbar2", Bbar2)))
    Hm = check.finite_array("H", H, (N_STATE, _ncols("H", H)))
    k = Hm.shape[1]
    Em = check.finite_array("E", np.reshape(np.asarray(E, dtype=np.float64), (-1, N_STATE))
                            if k == 0 else E, (k, N_STATE))
    q, r = _weights(Q, R)
    g_fix = check.optional_finite("gamma", gamma, positive_only=True)
    tau_fix = check.optional_finite("tau", tau, positive_only=True)
    s = np.ones(N_STATE) if state_scale is None else _positive_vector("state_scale", state_scale)
    su = check.positive("input_scale", input_scale)
    sw = check.positive("disturbance_scale", disturbance_scale)
    gw = check.non_negative("gamma_weight", gamma_weight)
    if trace_weight is None:
        tw = np.ones(N_STATE)
    else:
        tw = check.finite_array("trace_weight", trace_weight, (N_STATE,))
        if np.any(tw < 0.0):
            raise InputError("trace_weight", trace_weight,
                             f"trace_weight must be >= 0, got {tw.tolist()!r}")

    p = _scale(A, B1, B2, Hm, Em, q, r, s, su, sw)
    X_given = None if P_fixed is None else _sym(np.linalg.inv(P_fixed))
    Xz_given = None if X_given is None else X_given / s[:, None] / s[None, :]

    def run(tau_: float | None, joint: bool) -> _Solution:
        return _solve_design(p, gamma=g_fix, tau=tau_, joint_tau=joint, gamma_weight=gw,
                             trace_weight=tw, solver=solver, X_fixed=Xz_given)

    def fail(status: str) -> NoReturn:
        if P_fixed is None:
            _raise_failure(p, status, g_fix, tau_fix, uncertainty_scale, solver)
        where = (f"uncertainty_scale={uncertainty_scale}" if uncertainty_scale is not None
                 else "the given matrices")
        proven = status in INFEASIBLE_STATUSES
        raise LmiInfeasibleError(
            f"no W, T, gamma, tau satisfy (22)-(23) with X = P^-1 at {where} (solver status "
            f"{status!r})" + ("" if proven else ": solver failure, not a proof"),
            status=status, scale=uncertainty_scale, solver_failed=not proven,
        )

    if k and tau_fix is None:
        # Optimal tau from the jointly linear form, then (22) exactly as printed at that tau.
        joint = run(None, True)
        if joint.status not in OK_STATUSES or joint.tau is None:
            fail(joint.status)
        tau_used = joint.tau
        sol = run(tau_used, False)
        if sol.status not in OK_STATUSES:
            sol = joint  # equivalent LMI; the a posteriori check below is on (22) as printed
    else:
        sol = run(tau_fix, False)
        if sol.status not in OK_STATUSES:
            fail(sol.status)
    assert sol.X is not None and sol.W is not None and sol.T is not None
    assert sol.gamma is not None

    # Map back: X = S Xz S, W = su Wz S, T = S^-1 Tz S^-1, P = S^-1 Xz^-1 S^-1, K1 = su Kz S^-1.
    Xz, Wz, Tz = _sym(sol.X), sol.W, _sym(sol.T)
    W_si = su * Wz * s
    T_si = Tz / s[:, None] / s[None, :]
    if P_fixed is None or X_given is None:
        Pz = _sym(np.linalg.inv(Xz))
        Kz = Wz @ Pz
        X_si = s[:, None] * Xz * s[None, :]
        P_si = Pz / s[:, None] / s[None, :]
        K_si = su * Kz / s
    else:
        X_si, P_si = X_given, P_fixed
        K_si = W_si @ P_si
    design = _checked_design(A, B1, B2, Hm, Em, q, r, p, K1=K_si, P=P_si, X=X_si, W=W_si,
                             T=T_si, gamma=sol.gamma, tau=sol.tau, objective=sol.objective,
                             status=sol.status, uncertainty_scale=uncertainty_scale,
                             t_start=t_start)
    if not design.verified:
        raise LmiInfeasibleError(
            f"solver status {sol.status!r} but the a posteriori check failed "
            f"(max eig (22) scaled = {design.lmi22_max_eig_scaled:.3e}, min eig (23) scaled = "
            f"{design.lmi23_min_eig_scaled:.3e}, "
            f"min eig P = {design.P_min_eig:.3e}) at uncertainty_scale={uncertainty_scale}: "
            "numerical failure, not a proof of infeasibility",
            status=sol.status, scale=uncertainty_scale, solver_failed=True,
        )
    return design


def _checked_design(
    A: np.ndarray, B1: np.ndarray, B2: np.ndarray, H: np.ndarray, E: np.ndarray,
    q: np.ndarray, r: float, p: _Scaled, *, K1: np.ndarray, P: np.ndarray, X: np.ndarray,
    W: np.ndarray, T: np.ndarray, gamma: float, tau: float | None, objective: float | None,
    status: str, uncertainty_scale: float | None, t_start: float,
) -> LmiDesign:
    """An LmiDesign (SI) with the a posteriori NumPy check of (22)-(23) filled in."""
    k = H.shape[1]
    m22, m22z, m23, m23z = _check(A, B1, B2, H, E, q, r, X, W, T, gamma, tau, p)
    return LmiDesign(
        K1=K1, P=_sym(P), X=_sym(X), W=W, T=_sym(T), gamma=gamma,
        tau=tau if k else None, uncertainty_scale=uncertainty_scale, H=H, E=E,
        lmi22_max_eig=m22, lmi22_max_eig_scaled=m22z, lmi23_min_eig=m23,
        lmi23_min_eig_scaled=m23z, objective=objective, solver_status=status,
        solve_time=time.perf_counter() - t_start, state_scale=p.s,
    )


def certify_design(
    params: PantographParams, *, K1: Any, P: Any, T: Any, gamma: float, tau: float | None,
    uncertainty_scale: float, Q: Any = None, R: Any = None, split: str = "balanced",
    status: str = "given",
) -> LmiDesign:
    """A design solved before (K1, P, T, gamma, tau), checked against (22)-(23) in NumPy alone.

    The same plant, uncertainty structure, scaling and objective as `design_lmi`, with
    X = P^-1 and W = K1 X; no solver runs, so cvxpy is not imported. The result's `verified`
    says whether the LMIs hold (the check `design_lmi` applies to its own solutions).

    Args:
        params: the plant the design is for.
        K1: (5,) gain [N per unit of each state]; P: (5, 5) SPD; T: (5, 5) of (23).
        gamma: attenuation level of (24); tau: S-procedure multiplier (None without
            uncertainty).
        uncertainty_scale: the scale of the catenary periodic part it was designed for.
        Q, R: the weights of (21) it was designed with (None: design_lmi's defaults).
        split: how H, E share each uncertainty term (see uncertainty_structure).
        status: recorded as `solver_status` (where the design came from).
    """
    t_start = time.perf_counter()
    sc = check.non_negative("uncertainty_scale", uncertainty_scale)
    A, B1, B2 = _plant(params)
    H, E = uncertainty_structure(params, sc, split=split)
    q, r = _weights(Q, R)
    k1 = check.finite_array("K1", K1, (N_STATE,))
    p_si = _sym_spd("P", P)
    t_si = check.finite_array("T", T, (N_STATE, N_STATE))
    g = check.positive("gamma", gamma)
    t = check.optional_finite("tau", tau, positive_only=True)
    s = np.asarray(DEFAULT_STATE_SCALE)
    p = _scale(A, B1, B2, H, E, q, r, s, DEFAULT_INPUT_SCALE, DEFAULT_DISTURBANCE_SCALE)
    X = _sym(np.linalg.inv(p_si))
    objective = DEFAULT_DISTURBANCE_SCALE**2 * g + float(np.sum(s**2 * np.diag(t_si)))
    return _checked_design(A, B1, B2, H, E, q, r, p, K1=k1, P=p_si, X=X, W=k1 @ X, T=t_si,
                           gamma=g, tau=t, objective=objective, status=status,
                           uncertainty_scale=sc, t_start=t_start)


def _raise_failure(
    p: _Scaled, status: str, gamma: float | None, tau: float | None,
    scale: float | None, solver: str,
) -> NoReturn:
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
    import cvxpy as cp

    s = (np.ones(N_STATE) if state_scale is None
         else check.finite_array("state_scale", state_scale, (N_STATE,)))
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
    if status not in OK_STATUSES or t.value is None:
        raise LmiInfeasibleError(
            f"the stabilizability-margin problem (always feasible by construction) ended with "
            f"solver status {status!r}: solver failure, not infeasibility",
            status=status, solver_failed=True,
        )
    return float(t.value)


# --------------------------------------------------------------------------------------------
# Plant-level API
# --------------------------------------------------------------------------------------------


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
    t = check.positive("tol", tol)
    top = check.positive("max_scale", max_scale)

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
    tau: float | None, split: str, solver: str, P_fixed: np.ndarray | None = None,
) -> LmiDesign:
    Abar, B1, B2 = _plant(params)
    H, E = uncertainty_structure(params, scale, split=split)
    return _design_matrices(
        Abar, B1, B2, H, E, Q, R, gamma=gamma, tau=tau, solver=solver,
        state_scale=DEFAULT_STATE_SCALE, input_scale=DEFAULT_INPUT_SCALE,
        disturbance_scale=DEFAULT_DISTURBANCE_SCALE,
        gamma_weight=DEFAULT_DISTURBANCE_SCALE**2,
        trace_weight=np.asarray(DEFAULT_STATE_SCALE) ** 2,
        uncertainty_scale=scale, P_fixed=P_fixed,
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
    sc = check.non_negative("uncertainty_scale", uncertainty_scale)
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


def design_lmi_fixed_p(
    params: PantographParams, P: Any, *, uncertainty_scale: float = 1.0, Q: Any = None,
    R: Any = None, gamma: float | None = None, tau: float | None = None,
    solver: str = "CLARABEL", split: str = "balanced",
) -> LmiDesign:
    """Lemma 2 for the pantograph plant with X = P^-1 given: does P certify the design?

    The same problem as `design_lmi` (scaling, weights, objective, tau from the jointly linear
    form, then (22) as printed), with X held at P^-1 so that only W, T, gamma, tau are solved
    for. Returns the checked design (P as given, symmetrised; K1 = W P); the a posteriori NumPy
    check of (22)-(23) must pass, as for any design.

    Raises:
        InputError: P is not a symmetric positive definite 5x5 matrix.
        LmiInfeasibleError: no W, T, gamma, tau with this X (solver_failed tells whether that
            is proven), or the a posteriori check failed.
    """
    sc = check.non_negative("uncertainty_scale", uncertainty_scale)
    return _design(params, sc, Q, R, gamma, tau, split, solver, P_fixed=_sym_spd("P", P))


def robustness_report(
    design: LmiDesign, params: PantographParams,
    x0: Sequence[float] | np.ndarray | None = None,
) -> RobustnessReport:
    """Closed-loop eigenvalues of Abar + H F E + Bbar1 K1 at the 2^k vertices of F, and (24).

    H, E are the design's own, or uncertainty_structure(params, design.uncertainty_scale or 1)
    for a user design. x0 defaults to the paper's xbar(0) = [0, 0, 0, 0, 1]. The report's arrays
    are read-only.
    """
    Abar, B1, _ = _plant(params)
    if design.H is not None and design.E is not None:
        H, E = design.H, design.E
    else:
        scale = design.uncertainty_scale if design.uncertainty_scale is not None else 1.0
        H, E = uncertainty_structure(params, scale)
    x = (check.read_only(np.array([0.0, 0.0, 0.0, 0.0, 1.0])) if x0 is None
         else check.finite_array("x0", x0, (N_STATE,)))
    Acl = Abar + B1 @ design.K1.reshape(1, -1)
    k = H.shape[1]
    verts = np.array(list(itertools.product((-1.0, 1.0), repeat=k))).reshape(-1, k)
    eigs = np.array([np.linalg.eigvals(Acl + (H * v[None, :]) @ E) for v in verts])
    mre = float(np.max(eigs.real))
    nominal = np.linalg.eigvals(Acl)
    for arr in (verts, eigs, nominal):
        arr.flags.writeable = False
    return RobustnessReport(
        vertices=verts, eigenvalues=eigs, max_real_part=mre, all_hurwitz=mre < 0.0,
        nominal_eigenvalues=nominal, x0=x,
        cost_bound=None if design.T is None else float(x @ design.T @ x),
        lyapunov_value=float(x @ design.P @ x), gamma=design.gamma,
    )
