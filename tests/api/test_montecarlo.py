"""Monte Carlo over seeds and plants: shapes, reproducibility, the CLI."""

from __future__ import annotations

import json
from pathlib import Path

import pytest

import pantors as pt
from pantors.cli import main
from pantors.studies.montecarlo import run_monte_carlo


def _base() -> pt.Scenario:
    return pt.Scenario(fault=pt.FaultProfile.step(1.0, 0.5), noise=pt.Noise(seed=3), t_end=2.0,
                       x0=(0, 0, 0, 0.0143, 0.0354))


def test_monte_carlo_is_reproducible_and_summarised() -> None:
    ctrls = {"passive": pt.Passive(100.0), "pi": pt.PI(0.5, 5.0, 100.0)}
    a = run_monte_carlo(_base(), ctrls, 4, window=(1.5, 2.0), seed=5, params_spread=0.1,
                        progress=False)
    b = run_monte_carlo(_base(), ctrls, 4, window=(1.5, 2.0), seed=5, params_spread=0.1,
                        workers=1, progress=False)
    # The one Monte Carlo of the package: the draws of pantors.monte_carlo, the same for every
    # controller.
    spreads = {f"params.{f}": 0.1 for f in ("m1", "b1", "k1", "m2", "b2", "kc0", "bc0")}
    draws = list(pt.monte_carlo(_base(), 4, seed=5, spreads=spreads))
    assert a.metrics == b.metrics and a.seeds == [sc.noise.seed for _, sc in draws]
    one = pt.batch_metrics([sc.replace(controller=ctrls["pi"]) for _, sc in draws], (1.5, 2.0),
                           progress=False)
    assert [r["std"] for r in one.rows] == [m.std for m in a.metrics["pi"] if m is not None]
    s = a.summary()
    assert s["passive"]["runs"] == 4 and s["passive"]["diverged"] == 0
    spread = s["passive"]["mean"]
    assert spread["p5"] <= spread["median"] <= spread["p95"]
    # Different seeds give different runs.
    means = {m.mean for m in a.metrics["passive"] if m is not None}
    assert len(means) == 4


def test_monte_carlo_rejects_bad_settings() -> None:
    with pytest.raises(ValueError, match="runs"):
        run_monte_carlo(_base(), {"p": pt.Passive()}, 0, window=(0.0, 1.0))
    with pytest.raises(ValueError, match="params_spread"):
        run_monte_carlo(_base(), {"p": pt.Passive()}, 2, window=(0.0, 1.0), params_spread=1.5)


def test_montecarlo_cli(tmp_path: Path) -> None:
    assert main(["montecarlo", "--runs", "2", "--t-end", "2", "--out", str(tmp_path),
                 "--no-progress"]) == 0
    data = json.loads((tmp_path / "montecarlo.json").read_text())
    assert set(data["summary"]) == {"adaptive FTC", "passive 100 N", "fixed LMI gain K1", "PI"}
    assert (tmp_path / "montecarlo.png").stat().st_size > 1000


def test_montecarlo_cli_states_its_window_and_warns_when_it_straddles_the_fault(
        tmp_path, capsys) -> None:  # type: ignore[no-untyped-def]
    from pantors.cli import main

    assert main(["montecarlo", "--runs", "1", "--t-end", "12", "--no-progress", "--out",
                 str(tmp_path)]) == 0
    out = capsys.readouterr()
    assert "straddles the fault at 10 s" in out.err
    assert "metrics over 7-12 s" in out.out


def test_cli_usage_errors_have_no_traceback(capsys) -> None:  # type: ignore[no-untyped-def]
    from pantors.cli import main

    assert main(["montecarlo", "--runs", "0"]) == 2
    err = capsys.readouterr().err
    assert "runs must be >= 1" in err and "Traceback" not in err
