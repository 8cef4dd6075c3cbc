"""Robust guaranteed-cost state feedback of Lemma 2, LMIs (22)-(23), solved with cvxpy + Clarabel.

Split by job (docs/lmi.md): ``types`` (LmiDesign, RobustnessReport, LmiInfeasibleError),
``problem`` (scaling, the blocks of (22)-(23), one solve, the a posteriori NumPy check),
``design`` (the designs, the feasibility margin and bisection, the robustness report) and
``pantograph`` (typical magnitudes, Bryson weights, H F E of eq. 11). cvxpy is imported only
when a problem is built, so ``import pantors.lmi`` does not load it.
"""

from .design import (
    design_lmi,
    design_lmi_matrices,
    max_feasible_uncertainty_scale,
    robustness_report,
    stabilizability_margin,
)
from .pantograph import (
    DEFAULT_DISTURBANCE_SCALE,
    DEFAULT_INPUT_SCALE,
    DEFAULT_STATE_SCALE,
    default_weights,
    uncertainty_structure,
)
from .types import LmiDesign, LmiInfeasibleError, RobustnessReport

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
