"""The `pantors` command on bad input and on a bare install: one line naming what the user
wrote, exit 2, before any work; a table that cannot be written says so; validate's exit status.

The command runs in-process (``pantors.cli.main``), so a module can be hidden with monkeypatch.
"""

from __future__ import annotations

import sys
import time
from pathlib import Path

import pytest

from pantors.cli import main

STUDY = """
[scenario]
t_end = 1.0
record_every = 10
[scenario.controller]
kind = "pi"
kp = 0.5
ki = 5.0
u0 = 100.0
[sweep]
"noise.seed" = [0, 1]
[windows]
{windows}
"""


def _study(tmp_path: Path, windows: str = "all = [0.5, 1.0]") -> Path:
    path = tmp_path / "study.toml"
    path.write_text(STUDY.format(windows=windows))
    return path


def _scenario(tmp_path: Path, **changes: object) -> Path:
    import pantors as pt

    path = tmp_path / "scenario.toml"
    path.write_text(pt.Scenario(t_end=2.0, controller=pt.PI(0.5, 5.0, 100.0),
                                **changes).to_toml())  # type: ignore[arg-type]
    return path


def _refused(capsys: pytest.CaptureFixture[str], argv: list[str], *shown: str) -> str:
    """main(argv) exits 2 with one error line that shows each of `shown`; returns it."""
    assert main(argv) == 2
    err = capsys.readouterr().err
    assert "Traceback" not in err
    lines = [line for line in err.splitlines() if line.startswith("pantors: error:")]
    assert len(lines) == 1, err
    for frag in shown:
        assert frag in lines[0], lines[0]
    return lines[0]


def test_parquet_without_pyarrow_is_refused_before_the_study_runs(
        tmp_path: Path, monkeypatch: pytest.MonkeyPatch,
        capsys: pytest.CaptureFixture[str]) -> None:
    monkeypatch.setitem(sys.modules, "pyarrow", None)  # import pyarrow raises ImportError
    out = tmp_path / "t.parquet"
    _refused(capsys, ["batch", str(_study(tmp_path)), "--out", str(out), "--no-progress"],
             "--out", "pyarrow", "t.csv")
    assert not out.exists() and not (tmp_path / "t.parquet.ckpt").exists()


def test_a_table_that_cannot_be_written_says_so_and_resume_writes_it(
        tmp_path: Path, monkeypatch: pytest.MonkeyPatch,
        capsys: pytest.CaptureFixture[str]) -> None:
    import pandas as pd

    study, out = _study(tmp_path), tmp_path / "t.csv"
    ckpt = tmp_path / "t.csv.ckpt"
    argv = ["batch", str(study), "--out", str(out), "--no-progress"]

    def full_disk(*args: object, **kwargs: object) -> None:
        raise OSError(28, "No space left on device")

    with monkeypatch.context() as m:
        m.setattr(pd.DataFrame, "to_csv", full_disk)
        assert main(argv) == 1
    err = capsys.readouterr().err
    assert "could not be written" in err and "No space left" in err and "--resume" in err
    assert "interrupted" not in err and "Traceback" not in err
    assert ckpt.exists() and not out.exists()
    line = _refused(capsys, argv, "--resume", str(ckpt))
    assert "interrupted" not in line
    assert main([*argv, "--resume"]) == 0
    assert out.exists() and not ckpt.exists()
    assert len(pd.read_csv(out)) == 2


def test_a_file_that_cannot_be_read_is_one_line(tmp_path: Path,
                                                capsys: pytest.CaptureFixture[str]) -> None:
    missing = tmp_path / "missing.toml"
    _refused(capsys, ["run", str(missing), "--out", str(tmp_path / "o")], str(missing),
             "No such file")
    _refused(capsys, ["batch", str(missing), "--out", str(tmp_path / "t.csv")], str(missing))
    _refused(capsys, ["batch", str(tmp_path), "--out", str(tmp_path / "t.csv")], str(tmp_path))
    binary = tmp_path / "binary.toml"
    binary.write_bytes(b"\xff\xfe\x00")
    _refused(capsys, ["run", str(binary)], str(binary))


def test_windows_in_a_study_file_are_named(tmp_path: Path,
                                           capsys: pytest.CaptureFixture[str]) -> None:
    out = str(tmp_path / "t.csv")
    _refused(capsys, ["batch", str(_study(tmp_path, "all = [0.5]")), "--out", out],
             "windows.all", "[0.5]")
    # Past the base scenario's t_end = 1 s: refused before any work, no checkpoint left.
    _refused(capsys, ["batch", str(_study(tmp_path, "late = [0.5, 20.0]")), "--out", out],
             "windows.late", "20", "t_end")
    assert not (tmp_path / "t.csv.ckpt").exists()


def test_the_window_option_is_named(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    sc = str(_scenario(tmp_path))
    _refused(capsys, ["run", sc, "--window", "8", "5"], "--window", "8", "5")
    _refused(capsys, ["run", sc, "--window", "1", "20"], "--window", "20", "t_end")


def test_an_unreachable_dask_scheduler_is_refused_within_10_s(
        tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    pytest.importorskip("distributed")
    start = time.monotonic()
    _refused(capsys, ["batch", str(_study(tmp_path)), "--out", str(tmp_path / "t.csv"),
                      "--dask", "tcp://127.0.0.1:9"], "--dask", "tcp://127.0.0.1:9")
    assert time.monotonic() - start < 10.0
    assert not (tmp_path / "t.csv.ckpt").exists()


def test_run_leaves_the_start_up_out_of_its_figure_and_says_so(
        tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> None:
    from pantors.reports import plots

    seen: dict[str, object] = {}
    draw = plots.plot_contact_force

    def spy(*args: object, **kwargs: object) -> object:
        seen.update(kwargs)
        return draw(*args, **kwargs)  # type: ignore[arg-type]

    monkeypatch.setattr(plots, "plot_contact_force", spy)
    out = tmp_path / "o"
    assert main(["run", str(_scenario(tmp_path)), "--out", str(out)]) == 0
    assert seen["t_min"] == 0.5
    assert "first 0.5 s" in str(seen["title"]) and "x0" in str(seen["title"])
    assert "first 0.5 s" in (out / "metrics.md").read_text()


def test_validate_exits_1_when_figures_are_out_of_range(
        capsys: pytest.CaptureFixture[str]) -> None:
    # A coarse mesh and a long step: quick, and far from the reference ranges.
    argv = ["validate", "en50318", "--element-length", "2.0", "--dt", "1e-3"]
    assert main(argv) == 1
    err = capsys.readouterr()
    assert "out of range" in err.err and "--report-only" in err.err
    assert "issue" not in (err.out + err.err).lower()
    assert main([*argv, "--report-only"]) == 0


def test_reproduce_refuses_a_sampling_it_cannot_run_naming_the_option(
        tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    out = tmp_path / "o"
    argv = ["reproduce", "--out", str(out), "--seeds", "0", "--no-progress"]
    # The firmware's settings mean nothing for a continuous controller.
    for option, value in (("--delay", "1"), ("--precision", "f32"), ("--adc-bits", "12")):
        _refused(capsys, [*argv, option, value], option, "--sample-rate")
    # The core's rule (a whole number of steps dt = 5e-5 s), said by the option.
    _refused(capsys, [*argv, "--sample-rate", "3000"], "--sample-rate 3000", "5e-5")
    _refused(capsys, [*argv, "--sample-rate", "40000"], "--sample-rate 40000")
    _refused(capsys, [*argv, "--sample-rate", "0"], "--sample-rate", "> 0")
    _refused(capsys, [*argv, "--sample-rate", "1000", "--delay", "0.01"], "--delay 0.01")
    _refused(capsys, [*argv, "--sample-rate", "1000", "--adc-bits", "40"], "--adc-bits 40")
    # On the FE catenary: its own step (2e-4 s), and no x0 to start from.
    _refused(capsys, [*argv, "--catenary", "fe", "--sample-rate", "10000"],
             "--sample-rate 10000", "FE")
    _refused(capsys, [*argv, "--catenary", "fe", "--start", "operating-point"], "--start",
             "--catenary fe")
    assert not out.exists()


def test_reproduce_runs_the_controllers_as_sampled_firmware_from_the_operating_point(
        tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    import json

    from pantors.studies.sampling import operating_point

    out = tmp_path / "o"
    assert main(["reproduce", "--sample-rate", "1000", "--start", "operating-point",
                 "--seeds", "0", "--out", str(out), "--no-progress"]) == 0
    payload = json.loads((out / "metrics.json").read_text())
    v = payload["variant"]
    assert (v["sample_rate_hz"], v["period_s"], v["delay_s"], v["precision"], v["adc_bits"],
            v["start"]) == (1000.0, 1e-3, 0.0, "f64", None, "operating-point")
    assert v["sampled_controllers"] == ["adaptive FTC", "fixed LMI gain K1", "PI"]
    from pantors.reports.reproduce import paper_runs

    assert v["x0"] == pytest.approx(list(operating_point(paper_runs()["adaptive FTC"])))
    for rows in (payload["rows"], payload["realistic_actuator"]["rows"]):
        ftc = [r for r in rows if r["controller"] == "adaptive FTC"]
        assert len(ftc) == 2 and all(r["diverged_at"] is None and r["std"] is not None
                                     for r in ftc)
    md = (out / "metrics.md").read_text()
    assert "Variant: sampled 1000 Hz, delay 0 ms, f64, exact readings, from the operating " \
        "point" in md
    assert "x0 = [0, 0, 0, 0, 1]" not in md


def test_the_sampled_adaptive_ftc_diverges_from_the_papers_start() -> None:
    import pantors as pt
    from pantors.model.sampling import Sampling
    from pantors.reports.reproduce import RunVariant, metrics_payload, paper_results

    variant = RunVariant(Sampling(1e-3))
    with pytest.warns(pt.DivergenceWarning):
        results, limited = paper_results(variant=variant)
    assert results["adaptive FTC"].scenario.sampling == Sampling(1e-3)
    assert results["passive 100 N"].scenario.sampling is None
    payload = metrics_payload(results, limited, seeds=0, variant=variant)
    assert payload["variant"]["start"] == "paper"
    assert payload["variant"]["x0"] == [0.0, 0.0, 0.0, 0.0, 1.0]
    ftc = [r for r in payload["rows"] if r["controller"] == "adaptive FTC"]
    # Within milliseconds (docs: pantors.studies.sampling).
    assert all(r["diverged_at"] is not None and r["diverged_at"] < 0.01 and r["std"] is None
               for r in ftc)
    others = [r for r in payload["rows"] if r["controller"] != "adaptive FTC"]
    assert all(r["diverged_at"] is None for r in others)
    # No variant, or one that changes nothing: the paper's runs, no "variant" in the payload.
    assert "variant" not in metrics_payload(results, limited, seeds=0, variant=RunVariant())
