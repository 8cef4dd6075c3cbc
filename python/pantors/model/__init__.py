"""The model: the pantograph's parameters, faults, noise, actuator and controllers, the
``Scenario`` that holds them with the run settings, the run itself (``simulate``) and its
``SimResult``, the paper's design, and scenario files. Each module holds one of these.

``pantors.model.plant_matrices`` and friends (the plant's matrices, ``plant.py``) are also
reachable here, where the old module ``pantors.model`` kept them."""

from .plant import AUGMENTED_STATE_NAMES, STATE_NAMES, plant_matrices, plant_statespace

__all__ = ["AUGMENTED_STATE_NAMES", "STATE_NAMES", "plant_matrices", "plant_statespace"]
