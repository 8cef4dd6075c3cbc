"""_core.pyi, generated from the binding (scripts/core_stub.py; CI checks it is current),
describes exactly what the extension module exports: names, signatures and constants, checked
by mypy's stubtest against the built module, with a type for every argument and result."""

from __future__ import annotations

import importlib
import subprocess
import sys
from pathlib import Path

import pantors


def test_stub_matches_the_module() -> None:
    run = subprocess.run([sys.executable, "-m", "mypy.stubtest", "pantors._core"],
                         capture_output=True, text=True, timeout=600)
    assert run.returncode == 0, run.stdout + run.stderr


def test_stub_types_every_name() -> None:
    """A binding function or property without a type pyo3 can write gets `Incomplete`; an
    init that pyo3 cannot read makes the whole module incomplete (`__getattr__`)."""
    stub = (Path(pantors.__file__).parent / "_core.pyi").read_text()
    assert "Incomplete" not in stub
    assert "__getattr__" not in stub
    assert "__all__ = [" in stub


def test_py_typed_is_shipped() -> None:
    assert (Path(pantors.__file__).parent / "py.typed").exists()


def test_constants_come_from_the_core() -> None:
    """One rule in one place: the Python constants are the core's, not copies."""
    simulate = importlib.import_module("pantors.model.simulate")
    from pantors import _core
    from pantors.model import noise, paper, scenario

    assert scenario.VALUES_PER_SAMPLE == _core.RECORDED_VALUES_PER_SAMPLE == 21
    assert scenario.MAX_STEPS == _core.MAX_STEPS
    assert scenario.DEFAULT_MAX_OUTPUT_BYTES == _core.DEFAULT_MAX_OUTPUT_BYTES == 2 * 2**30
    assert simulate.MAX_WORKERS == _core.MAX_WORKERS
    assert noise.MAX_NOISE_SAMPLES == _core.MAX_NOISE_SAMPLES
    assert (paper.PAPER_DT, paper.PAPER_RECORD_EVERY) == (_core.PAPER_DT, _core.PAPER_RECORD_EVERY)
    assert pantors.__version__ == _core.__version__
