"""LQG design of an ``ObserverFeedback`` on the two-mass pantograph on a reduced catenary.

The reduced model, in deviations from the rest state at y_r, has the state
q = [x1', x2', x1, x2, F, d] [m/s, m/s, m, m, N, N]:
- the pantograph of eq. (2) on a spring ``params.kc0`` and damper ``params.bc0`` (the
  catenary's mean stiffness at the contact, no variation: ``plant_matrices`` with kc1 = 0);
- F, the force the actuator delivers to the frame, its first-order lag F' = (u - F) / tau
  (dropped with an ideal actuator, or one without a lag: F = u);
- d, the contact force the reduced catenary misses (the waves, the stiffness's variation
  along the span), a first-order Gauss-Markov process d' = -d / tau_d + w of std sigma_d,
  pressing on the head: x1'' gains -d / m1, the contact force is kc0 x1 + bc0 x1' + d.

The LQR (scipy's ``solve_continuous_are``) minimises the integral of
(chi / chi_scale)^2 + x' diag(state_weights) x + R u^2 on the pantograph's states x (by default
``FixedGain.lqr``'s cost, so the two differ only by the estimate), optionally plus
(F_c / force_scale)^2 on the reduced model's contact force and a small regularising weight on
each state, with chi' = -(C x) the integral of the suspension force's error; d cannot be
controlled but is stable, so the Riccati equation has its stabilising solution and the gain
on d is the best compensation of an estimated disturbance. The Kalman filter (the dual
equation) assumes white process noise of PSD ``acceleration_psd`` on each mass's force and
2 sigma_d^2 / tau_d on d (none on F: it follows the command's lag), and white measurement
noise of PSD ``position_psd`` on x1, x2 and ``force_psd`` on C x (Anderson and Moore,
"Optimal Control: Linear Quadratic Methods", 1990, sec. 8.2).
"""

from __future__ import annotations

from typing import Any

import numpy as np
from numpy.typing import ArrayLike
from scipy.linalg import solve_continuous_are

from .. import _checks as check
from ..errors import InputError

#: Defaults of the weights and noises (each chosen, not sourced: a design's knobs).
#: chi's scale [N s] in the LQR cost (chosen: Bryson's rule, as ``FixedGain.lqr``'s 1 N s).
CHI_SCALE = 1.0
#: The weights on the pantograph's states [x1', x2', x1, x2] [s^2/m^2, s^2/m^2, 1/m^2, 1/m^2]
#: (chosen: ``FixedGain.lqr``'s Bryson weights, 0.1 m/s and 1 cm, so that LQG and that LQR
#: weigh the same cost and differ by the estimate).
STATE_WEIGHTS = (100.0, 100.0, 1e4, 1e4)
#: The LQR's control weight R [1/N^2] (chosen: ``FixedGain.lqr``'s default).
CONTROL_WEIGHT = 1e-4
#: The disturbance's std [N] and correlation time [s] (chosen: the passive pantograph's
#: contact force on the FE lines varies by some 50 N, with most of its variance under 10 Hz:
#: tau_d = 1 / (2 pi 8 Hz)).
DISTURBANCE_STD = 50.0
DISTURBANCE_TIME = 0.02
#: Process noise on each mass's force [N^2 s] (chosen: 1 N^2/Hz, the order of the paper's
#: aerodynamic noise), the sensors' noise [m^2 s] and [N^2 s] (chosen: 0.1 mm and 2 N rms
#: over a 1 kHz band, a laser displacement sensor's and a load cell's resolution).
ACCELERATION_PSD = 1.0
POSITION_PSD = (1e-4) ** 2 / 1e3
FORCE_PSD = 2.0**2 / 1e3
#: The regularising state weight, relative to the others (chosen: small enough not to shape
#: the gain, large enough for the Riccati solver's detectability).
REGULARISE = 1e-6


def reduced_model(params: Any, actuator: Any = None,
                  disturbance_time: float = DISTURBANCE_TIME) -> dict[str, np.ndarray]:
    """The reduced model's matrices, with the disturbance's correlation time
    `disturbance_time` [s]: A (n, n), B (n,) from the command, Bd (n,) from w, Cy (3, n) of
    y = [x1, x2, C x], Cf (n,) of the contact force, Cs (n,) of C x; n = 6 with an actuator
    lag, 5 without (module docs)."""
    from .actuator import Actuator
    from .params import PantographParams
    from .plant import plant_matrices

    if not isinstance(params, PantographParams):
        raise InputError("params", params, f"params must be a PantographParams, got "
                         f"{type(params).__name__}")
    if actuator is not None and not isinstance(actuator, Actuator):
        raise InputError("actuator", actuator, f"actuator must be an Actuator or None, got "
                         f"{type(actuator).__name__}")
    p = params.replace(kc1=0.0, bc1=0.0)
    m = plant_matrices(p)
    a4, b4, c4 = (np.asarray(m[k], dtype=np.float64) for k in ("A", "B1", "C"))
    tau = None if actuator is None else actuator.time_constant
    n = 5 if tau is None else 6
    i_d = n - 1
    a = np.zeros((n, n))
    a[:4, :4] = a4
    b = np.zeros(n)
    if tau is not None:
        a[:4, 4] = b4[:, 0]
        a[4, 4] = -1.0 / tau
        b[4] = 1.0 / tau
    else:
        b[:4] = b4[:, 0]
    a[0, i_d] = -1.0 / p.m1
    a[i_d, i_d] = -1.0 / check.positive("disturbance_time", disturbance_time)
    bd = np.zeros(n)
    bd[i_d] = 1.0
    cs = np.zeros(n)
    cs[:4] = c4[0]
    cy = np.zeros((3, n))
    cy[0, 2] = 1.0
    cy[1, 3] = 1.0
    cy[2] = cs
    cf = np.zeros(n)
    cf[0], cf[2], cf[i_d] = p.bc0, p.kc0, 1.0
    return {"A": a, "B": b, "Bd": bd, "Cy": cy, "Cf": cf, "Cs": cs}


def design(params: Any, *, reference: float, static_state: ArrayLike, actuator: Any = None,
           control_weight: float = CONTROL_WEIGHT, force_scale: float | None = None,
           state_weights: ArrayLike = STATE_WEIGHTS,
           chi_scale: float = CHI_SCALE, disturbance_std: float = DISTURBANCE_STD,
           disturbance_time: float = DISTURBANCE_TIME,
           acceleration_psd: float = ACCELERATION_PSD, position_psd: float = POSITION_PSD,
           force_psd: float = FORCE_PSD) -> Any:
    """The LQG ``ObserverFeedback`` (module docs) around `static_state` (xbar at rest at
    y_r = `reference` [N]): its command there is y_r (u0 = y_r - k_chi chi_rest), the observer
    starts at q = 0, and its copy of the command is clipped to the `actuator`'s limits."""
    from .controllers import UNCLIPPED, ObserverFeedback

    r = check.positive("control_weight", control_weight)
    fs = None if force_scale is None else check.positive("force_scale", force_scale)
    qx = check.finite_array("state_weights", state_weights, (4,))
    cs_ = check.positive("chi_scale", chi_scale)
    sd = check.positive("disturbance_std", disturbance_std)
    td = check.positive("disturbance_time", disturbance_time)
    qa = check.positive("acceleration_psd", acceleration_psd)
    qp = check.positive("position_psd", position_psd)
    qf = check.positive("force_psd", force_psd)
    yr = check.finite("reference", reference)
    xs = check.finite_array("static_state", static_state, (5,))
    model = reduced_model(params, actuator, td)
    a, b, cy, cf, cs = model["A"], model["B"], model["Cy"], model["Cf"], model["Cs"]
    n = a.shape[0]
    i_d = n - 1
    # LQR on [chi, q] with chi' = -(C x).
    az = np.zeros((n + 1, n + 1))
    az[0, 1:] = -cs
    az[1:, 1:] = a
    bz = np.concatenate([[0.0], b]).reshape(-1, 1)
    cfz = np.concatenate([[0.0], cf])
    qz = np.zeros((n + 1, n + 1)) if fs is None else np.outer(cfz, cfz) / fs**2
    qz[0, 0] += 1.0 / cs_**2
    qz[1:5, 1:5] += np.diag(qx)
    qz += REGULARISE * np.trace(qz) * np.eye(n + 1)
    try:
        x = solve_continuous_are(az, bz, qz, np.array([[r]]))
    except (ValueError, np.linalg.LinAlgError) as err:
        raise InputError("control_weight", r, f"no stabilising LQR solution: {err}") from None
    k = -(bz.T @ x)[0] / r
    # Kalman filter: process noise on the masses' forces and on d, sensor noise on y.
    w = np.zeros((n, n))
    w[0, 0] = qa / params.m1**2
    w[1, 1] = qa / params.m2**2
    w[i_d, i_d] = 2.0 * sd**2 / td
    v = np.diag([qp, qp, qf])
    try:
        pk = solve_continuous_are(a.T, cy.T, w, v)
    except (ValueError, np.linalg.LinAlgError) as err:
        raise InputError("disturbance_std", sd, f"no stabilising Kalman solution: {err}") \
            from None
    gain = pk @ cy.T @ np.linalg.inv(v)
    c4 = cs[:4]
    y0 = np.array([xs[3], xs[4], float(c4 @ xs[1:])])
    lo, hi = -UNCLIPPED, UNCLIPPED
    if actuator is not None:
        lo = actuator.u_min if actuator.u_min is not None else lo
        hi = actuator.u_max if actuator.u_max is not None else hi
    return ObserverFeedback(A=a, B=b, C=cy, L=gain, K=k[1:], k_chi=float(k[0]),
                            u0=yr - float(k[0]) * float(xs[0]), y0=y0, u_op=yr,
                            u_min=lo, u_max=hi)


def poles(c: Any) -> dict[str, np.ndarray]:
    """The eigenvalues [1/s] of a designed ObserverFeedback's observer (A - L C) and of its
    model closed by its gain (A + B K, chi left out): what the integration step must
    resolve (RK4 is stable to |lambda| dt of about 2.8)."""
    a, b, cm, lg, k = c.A, c.B, c.C, c.L, c.K
    used = np.flatnonzero(np.any(a != 0.0, axis=0) | np.any(a != 0.0, axis=1))
    sub = np.ix_(used, used)
    return {"observer": np.linalg.eigvals((a - lg @ cm)[sub]),
            "regulator": np.linalg.eigvals((a + np.outer(b, k))[sub])}
