"""The modules that moved into model/, studies/, reports/, cli/ and fe/ are still importable by
their old names for one release: the same module object, with a DeprecationWarning."""

import importlib
import sys

import pytest

import pantors
import pantors.model.scenario
import pantors.studies.study


@pytest.mark.parametrize("old", sorted(pantors._MOVED))
def test_an_old_name_is_the_new_module_with_a_warning(old):
    new = importlib.import_module(f"pantors.{pantors._MOVED[old]}")
    sys.modules.pop(f"pantors.{old}", None)
    with pytest.warns(DeprecationWarning, match=f"pantors.{old} moved to {new.__name__}"):
        module = importlib.import_module(f"pantors.{old}")
    assert module is new
    assert module.__spec__.name == new.__name__, "the new module keeps its own spec"


def test_from_old_import_gives_the_same_objects():
    sys.modules.pop("pantors.study", None)
    with pytest.warns(DeprecationWarning):
        from pantors.study import batch_metrics
    assert batch_metrics is pantors.studies.study.batch_metrics


def test_the_public_names_and_the_old_model_module_still_resolve():
    assert pantors.Scenario is pantors.model.scenario.Scenario
    from pantors.model import plant_matrices

    assert plant_matrices is pantors.plant_matrices
    assert callable(pantors.simulate), "pantors.simulate is the function, not its module"
