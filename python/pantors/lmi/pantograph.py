"""The pantograph's side of Lemma 2: typical magnitudes, Bryson weights, H F E of eq. (11), and
the augmented plant (7) as float arrays."""

from __future__ import annotations

import math

import numpy as np

from .. import _checks as check
from ..errors import InputError
from ..model.params import PantographParams
from ..model.plant import plant_matrices
from .types import N_STATE

#: Typical magnitudes of xbar = [chi, x1', x2', x1, x2]: [N s, m/s, m/s, m, m].
DEFAULT_STATE_SCALE: tuple[float, ...] = (1.0, 0.1, 0.1, 0.01, 0.01)
#: Typical uplift-force magnitude [N].
DEFAULT_INPUT_SCALE = 100.0
#: Typical magnitude of y_r and omega_2 [N].
DEFAULT_DISTURBANCE_SCALE = 100.0
_SPLITS = ("balanced", "uniform")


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
        raise InputError("split", split, f"split must be one of {_SPLITS}, got {split!r}")
    sc = check.non_negative("uncertainty_scale", scale)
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


def _plant(params: PantographParams) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Abar (5, 5), Bbar1 (5, 1), Bbar2 (5, 2) of the augmented plant (7) as float64 arrays."""
    if not isinstance(params, PantographParams):
        raise InputError("params", params, f"params must be a PantographParams, got {params!r}")
    m = plant_matrices(params)
    return (np.asarray(m["Abar"], dtype=np.float64), np.asarray(m["Bbar1"], dtype=np.float64),
            np.asarray(m["Bbar2"], dtype=np.float64))
