"""Shared fixtures: the paper's plant, design and scenario, a short passive scenario, and a
study killed mid-run or run to its end.

Everything here is immutable (frozen dataclasses, read-only design arrays), so the fixtures are
built once per session and shared; a test that needs a variant uses ``.replace(...)``.
"""

from __future__ import annotations

import signal
import subprocess
import sys
import time
from collections.abc import Callable
from pathlib import Path

import pytest

import pantors as pt
from pantors.model.paper import paper_design as _paper_design


@pytest.fixture(scope="session")
def paper_params() -> pt.PantographParams:
    """Table 1 with Section 4's values (``PantographParams.paper()``)."""
    return pt.PantographParams.paper()


@pytest.fixture(scope="session")
def paper_design() -> pt.LmiDesign:
    """The cached default LMI design behind ``Scenario.paper()`` (scale 0.3, Q = I, R = 1e-4)."""
    return _paper_design()


@pytest.fixture(scope="session")
def paper_scenario() -> pt.Scenario:
    """Section 4's scenario (``Scenario.paper()``): adaptive FTC, 20 s at dt = 5e-5 s."""
    return pt.Scenario.paper()


@pytest.fixture(scope="session")
def short_scenario() -> pt.Scenario:
    """A short valid run: passive 100 N uplift, no fault, no noise, 0.05 s at dt = 1e-4 s,
    recorded every 10 steps, from the paper's x0 (the Scenario defaults otherwise)."""
    return pt.Scenario(controller=pt.Passive(), t_end=0.05, dt=1e-4)


def _study_command(script: str, ckpt: Path) -> list[str]:
    """The command that runs `script`, a study that takes its checkpoint path as argv[1]."""
    return [sys.executable, "-c", script, str(ckpt)]


@pytest.fixture
def run_study() -> Callable[[str, Path], subprocess.CompletedProcess[str]]:
    """Runs `script` (a study that takes its checkpoint path as argv[1]) to its end, resuming
    from what `ckpt` holds; returns the finished process, its output captured as text."""
    def run(script: str, ckpt: Path) -> subprocess.CompletedProcess[str]:
        return subprocess.run(_study_command(script, ckpt), capture_output=True, text=True,
                              timeout=300)

    return run


@pytest.fixture
def killed_at_checkpoint() -> Callable[[str, Path, int], int]:
    """Runs `script` (a study that takes its checkpoint path as argv[1]) and kills it with
    SIGKILL once `ckpt` holds `lines` lines (its header and finished chunks); returns how many
    it held then."""
    def run(script: str, ckpt: Path, lines: int) -> int:
        proc = subprocess.Popen(_study_command(script, ckpt))
        deadline = time.monotonic() + 120
        while time.monotonic() < deadline:
            if ckpt.exists() and ckpt.read_text().count("\n") >= lines:
                break
            time.sleep(0.05)
        proc.send_signal(signal.SIGKILL)
        proc.wait()
        return ckpt.read_text().count("\n")

    return run
