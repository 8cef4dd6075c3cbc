"""The adaptive FTC and the fixed LMI gain written by hand in a file (`design = "paper"` or a
recipe), and the file-format reference generated from the dataclasses."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

import pantors as pt
from pantors.cli import main
from pantors.model.file_reference import reference_markdown
from pantors.model.paper import paper_design

DOCS = Path(__file__).resolve().parents[2] / "docs" / "files.md"
SHORT = "t_end = 0.5\ndt = 5e-5\nrecord_every = 20\n"


def test_adaptive_ftc_from_a_hand_written_file_runs_the_shipped_design(tmp_path: Path) -> None:
    text = SHORT + '[noise]\npower = 100.0\n[controller]\nkind = "adaptive"\ndesign = "paper"\n'
    sc = pt.Scenario.from_toml(text)
    assert isinstance(sc.controller, pt.AdaptiveFtc)
    np.testing.assert_array_equal(sc.controller.P, paper_design().P)
    ref = pt.Scenario.paper(t_end=0.5, fault=pt.FaultProfile.none())
    assert pt.simulate(sc).states.tobytes() == pt.simulate(ref).states.tobytes()
    path = tmp_path / "adaptive.toml"
    path.write_text(text)
    assert main(["run", str(path), "--out", str(tmp_path / "out")]) == 0
    # Written back, the file holds P, and reads to the same scenario.
    assert pt.Scenario.from_toml(sc.to_toml()).to_toml() == sc.to_toml()


def test_a_design_recipe_is_solved_for_the_files_plant() -> None:
    text = (SHORT + "[params]\nkc0 = 8000.0\n[controller]\nkind = \"adaptive\"\n"
            "design = { uncertainty_scale = 0.5, Q = \"identity\", R = 1e-4 }\n")
    sc = pt.Scenario.from_toml(text)
    assert isinstance(sc.controller, pt.AdaptiveFtc)
    expect = pt.design_lmi(pt.PantographParams(kc0=8000.0), uncertainty_scale=0.5,
                           Q=np.eye(5), R=1e-4)
    np.testing.assert_allclose(sc.controller.P, expect.P, rtol=1e-9)
    fixed = pt.Scenario.from_toml(SHORT + '[controller]\nkind = "fixed_gain"\ndesign = "paper"\n')
    assert isinstance(fixed.controller, pt.FixedGain)
    np.testing.assert_array_equal(fixed.controller.K, paper_design().K1)


def test_a_sweep_axis_can_hold_designed_controllers() -> None:
    from pantors.model.files import study_from_toml

    study = study_from_toml(
        "[scenario]\nt_end = 0.5\ndt = 5e-5\nrecord_every = 20\n[windows]\nall = [0.1, 0.5]\n"
        "[sweep.controller]\nadaptive = { kind = \"adaptive\", design = \"paper\" }\n"
        "fixed = { kind = \"fixed_gain\", design = \"paper\" }\n")
    kinds = [type(sc.controller).__name__ for _, sc in study.scenarios]
    assert kinds == ["AdaptiveFtc", "FixedGain"]


@pytest.mark.parametrize(("controller", "field"), [
    ('kind = "adaptive"', "controller.design"),
    ('kind = "adaptive"\ndesign = "papr"', "controller.design"),
    ('kind = "adaptive"\ndesign = "paper"\nP = [[1.0]]', "controller.design"),
    ('kind = "adaptive"\ndesign = { Q = "eye" }', "controller.design.Q"),
    ('kind = "adaptive"\ndesign = { q = 1.0 }', "controller.design.q"),
    ('kind = "fixed_gain"\ndesign = { R = -1.0 }', "controller.design.R"),
    ('kind = "adaptive"\ndesign = { uncertainty_scale = 2.0 }', "controller.design"),
])
def test_a_bad_design_is_refused_naming_the_key(controller: str, field: str) -> None:
    with pytest.raises(pt.InputError) as info:
        pt.Scenario.from_toml(SHORT + "[controller]\n" + controller + "\n")
    assert info.value.field == field
    assert "\n" not in str(info.value)


def test_the_file_reference_is_current_and_names_every_key() -> None:
    text = reference_markdown()
    assert DOCS.read_text() == text, "run: python -m pantors.file_reference > docs/files.md"
    import dataclasses

    for cls in (pt.Scenario, pt.PantographParams, pt.FaultProfile, pt.Noise, pt.Actuator,
                pt.AdaptiveGains, pt.PI, pt.Passive, pt.FixedGain):
        for f in dataclasses.fields(cls):
            if f.name in ("params", "fault", "noise", "controller", "actuator"):
                continue
            line = next(ln for ln in text.splitlines() if ln.startswith(f"| `{f.name}` |"))
            assert line.count("|") - line.count("\\|") == 4 and not line.endswith("|  |"), line


def test_the_hand_written_example_file_is_the_paper_scenario() -> None:
    path = Path(__file__).resolve().parents[2] / "examples" / "files" / "adaptive_paper.toml"
    assert pt.Scenario.from_toml(path).to_toml() == pt.Scenario.paper().to_toml()


def test_a_metrics_batch_of_10000_scenarios_stays_small_and_loads_no_solver() -> None:
    """Memory stays flat: 10,000 metrics-only scenarios peak well under 200 MB, and neither
    cvxpy nor (through it) JAX is imported on the way (the paper design is data)."""
    import subprocess
    import sys

    code = (
        "import sys, pantors as pt\n"
        "short = pt.Scenario.paper(t_end=0.05, fault=pt.FaultProfile.step(0.02, 0.5))\n"
        "pt.batch_metrics(pt.sweep(short, {'noise.seed': range(10_000)}), (0.01, 0.05),\n"
        "                 progress=False)\n"
        "assert not [m for m in ('cvxpy', 'jax') if m in sys.modules]\n"
        # VmHWM, not getrusage: ru_maxrss keeps the forking parent's (pytest's) peak.
        "hwm = next(ln for ln in open('/proc/self/status') if ln.startswith('VmHWM'))\n"
        "print(int(hwm.split()[1]) / 1024)\n")
    out = subprocess.run([sys.executable, "-c", code], check=True, capture_output=True,
                         text=True)
    assert float(out.stdout.split()[-1]) <= 200.0
