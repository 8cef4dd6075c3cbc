"""The plant's matrices, eqs. (4) and (7), as numpy arrays and python-control systems."""

from __future__ import annotations

from typing import Any

import numpy as np
from numpy.typing import NDArray

from .. import _core
from ..errors import InputError, require
from .params import PantographParams

STATE_NAMES = ("x1_dot", "x2_dot", "x1", "x2")
AUGMENTED_STATE_NAMES = ("chi",) + STATE_NAMES


def plant_matrices(params: PantographParams | None = None) -> dict[str, NDArray[np.float64]]:
    """A (4,4), B1 (4,1), B2 (4,1), C (1,4) of the nominal plant (4), derived from eq. (2),
    and Abar (5,5), Bbar1 (5,1), Bbar2 (5,2) of the augmented system (7).

    State x = [x1', x2', x1, x2] [m/s, m/s, m, m]; xbar = [chi, x] with chi [N s].
    """
    p = params if params is not None else PantographParams()
    if not isinstance(p, PantographParams):
        raise InputError("params", p, f"params must be a PantographParams, got "
                         f"{type(p).__name__}")
    m = _core.plant_matrices(p.to_core())
    return {name: m[name] for name in ("A", "B1", "B2", "C", "Abar", "Bbar1", "Bbar2")}


def plant_statespace(params: PantographParams | None = None) -> dict[str, Any]:
    """The nominal plant (4) and the augmented plant (7) as ``control.StateSpace``.

    Returns {"plant": inputs [u, w1, w2] -> output F_c = C x, "augmented": inputs
    [u, w1, y_r, w2] -> outputs [F_c, chi]}. Needs the optional ``control`` package.
    """
    control = require("control", "control", "plant_statespace")
    m = plant_matrices(params)
    b = np.hstack([m["B1"], m["B1"], m["B2"]])
    plant = control.ss(m["A"], b, m["C"], np.zeros((1, 3)), inputs=["u", "w1", "w2"],
                       outputs=["F_c"], states=list(STATE_NAMES), name="pantograph")
    bbar = np.hstack([m["Bbar1"], m["Bbar1"], m["Bbar2"]])
    cbar = np.vstack([np.hstack([[0.0], m["C"][0]]), np.eye(5)[0]])
    aug = control.ss(m["Abar"], bbar, cbar, np.zeros((2, 4)), inputs=["u", "w1", "y_r", "w2"],
                     outputs=["F_c", "chi"], states=list(AUGMENTED_STATE_NAMES),
                     name="pantograph_augmented")
    return {"plant": plant, "augmented": aug}
