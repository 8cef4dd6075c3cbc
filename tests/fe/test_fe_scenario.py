"""One scenario for both catenaries (issue 18): a Scenario whose catenary is an FE catenary runs
through simulate, simulate_batch and scenario files, into the one SimResult, with the same bits
as the FE functions it stands for; the typed FE pantographs."""

from __future__ import annotations

import dataclasses
import os
import subprocess
import warnings
from collections.abc import Callable
from concurrent.futures import ProcessPoolExecutor
from pathlib import Path

import numpy as np
import pytest

import pantors as pt
from pantors import fe
from pantors.errors import InputError
from pantors.fe.reproduce import fe_fault
from pantors.model.faults import FaultProfile
from pantors.model.noise import Noise
from pantors.studies.study import batch_metrics

SPEED = 300.0 / 3.6  # m/s


def _line(n_spans: int = 2) -> fe.FeCatenary:
    return fe.catenary("simple_55m").replace(n_spans=n_spans, why="a short line for tests")


def _params() -> pt.PantographParams:
    return pt.PantographParams.paper().replace(speed=SPEED)


def _adaptive(**changes: object) -> pt.Scenario:
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", pt.PlausibilityWarning)
        return pt.Scenario.paper(catenary=_line(), params=_params(), dt=2e-4, record_every=1,
                                 t_end=1.0, fault=fe_fault(0.5),
                                 **changes)


def _passive(**changes: object) -> pt.Scenario:
    return pt.Scenario(catenary=_line(), pantograph=fe.pantograph("en50318_2002"),
                       params=_params(), dt=2e-4, record_every=1, t_end=1.0, **changes)


def test_a_scenario_on_an_fe_catenary_is_the_passage_of_its_pantograph_bit_for_bit() -> None:
    sc = _adaptive()
    res = pt.simulate(sc)
    alone = fe.simulate_scenario(sc.catenary, sc, sc.fe_run_spec())
    assert res.passage is not None and len(res) == len(alone) == sc.n_steps + 1
    for mine, theirs in ((res.contact_force, alone.contact_force), (res.states, alone.states),
                         (res.u, alone.command), (res.delivered, alone.delivered),
                         (res.rho, alone.rho), (res.bias, alone.bias), (res.omega, alone.omega),
                         (res.passage.support_uplift, alone.support_uplift)):
        assert np.array_equal(mine, theirs)
    assert res.scenario.fe_run_spec()["distance"] == pytest.approx(SPEED * 1.0)
    assert res.passage.position[-1] == pytest.approx(SPEED * 1.0)
    assert res.metrics(0.2, 1.0, filtered=True) == alone.metrics(
        0.2, 1.0, reference=sc.reference, filtered=True)
    # chi, x1', x2', x1, x2 of the firmware; the fault's rho after 0.5 s.
    assert res.x1[0] == pytest.approx(alone.head[0]) and res.rho[-1] != 1.0


def test_a_passive_pantograph_of_its_own_is_the_fe_run_of_that_pantograph() -> None:
    sc = _passive(start=10.0)
    res = pt.simulate(sc)
    run = {**sc.fe_run_spec()}
    alone = fe.simulate(sc.catenary, fe.pantograph("en50318_2002"), run)
    assert run["start"] == 10.0 and np.array_equal(res.contact_force, alone.contact_force)
    assert res.passage is not None and res.passage.position[0] == 10.0
    # No firmware: xbar is NaN but for the head, no command, no fault, no noise.
    assert np.array_equal(res.x1, alone.head) and np.isnan(res.states[:, [0, 1, 2, 4]]).all()
    assert np.isnan(res.u).all() and (res.rho == 1.0).all() and not res.omega.any()
    m = res.metrics(0.2, 1.0)
    assert m.mean > 0 and np.isnan(m.u_rms)


def test_fe_scenarios_are_refused_in_the_scenario_s_own_fields() -> None:
    with pytest.raises(InputError, match="must be at most 1.32 s at this speed") as info:
        _adaptive().replace(t_end=1.5)
    assert info.value.field == "t_end"
    with pytest.raises(InputError) as info:
        _adaptive().replace(contact_stiffness=-1.0)
    assert info.value.field == "contact_stiffness"
    with pytest.raises(InputError, match="FE catenary only") as info:
        pt.Scenario(start=1.0)
    assert info.value.field == "start"
    with pytest.raises(InputError, match="FE catenary only") as info:
        pt.Scenario(pantograph=fe.pantograph("en50318_2002"))
    assert info.value.field == "pantograph"
    with pytest.raises(InputError, match="takes no controller") as info:
        _passive(controller=pt.PI(kp=0.1, ki=1.0))
    assert info.value.field == "controller"
    for name, value in (("fault", FaultProfile.paper()), ("noise", Noise(power=100.0))):
        with pytest.raises(InputError, match=f"takes no {name}") as info:
            _passive(**{name: value})
        assert info.value.field == name
    with pytest.raises(InputError, match="must be an FeCatenary") as info:
        pt.Scenario(catenary="simple_55m")  # type: ignore[arg-type]
    assert info.value.field == "catenary"


def test_simulate_batch_runs_lumped_and_fe_scenarios_in_their_order() -> None:
    lumped = pt.Scenario(t_end=0.5)
    other = _line(3)
    items = [_passive(), lumped, _adaptive(), _passive().replace(catenary=other),
             _passive(start=5.0)]
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", pt.PlausibilityWarning)
        batch = pt.simulate_batch(items, workers=2, progress=False)
        alone = [pt.simulate(sc) for sc in items]
    for b, a, sc in zip(batch, alone, items, strict=True):
        assert b.scenario is sc and (b.passage is None) == (sc.catenary is None)
        assert np.array_equal(b.contact_force, a.contact_force)


def test_scenario_files_name_the_catenary_and_its_changes(tmp_path: Path) -> None:
    sc = _adaptive(start=5.0)
    text = sc.to_toml()
    assert 'base = "simple_55m"' in text and "n_spans = 2" in text and "start = 5.0" in text
    back = pt.Scenario.from_toml(text)
    assert back.catenary == sc.catenary and back.start == 5.0 and back.to_toml() == text
    assert back.catenary is not None and back.catenary.source["n_spans"].startswith("given:")
    plain = _passive().replace(catenary=fe.catenary("simple_55m"))
    assert 'catenary = "simple_55m"' in plain.to_toml()
    assert 'pantograph = "en50318_2002"' in plain.to_toml()
    assert pt.Scenario.from_toml(plain.to_toml()).pantograph == plain.pantograph
    # A data file of yours, relative to the scenario file.
    (tmp_path / "line.toml").write_text(Path(fe.catenary("simple_55m").where).read_text()
                                        .replace("n_spans = 10", "n_spans = 3"))
    (tmp_path / "run.toml").write_text('catenary = "line.toml"\nt_end = 1.0\ndt = 2e-4\n')
    mine = pt.Scenario.from_toml(tmp_path / "run.toml")
    assert mine.catenary is not None and mine.catenary.n_spans == 3
    assert pt.Scenario.from_toml(mine.to_toml()).catenary == mine.catenary
    # Every value without a base.
    given = _passive().replace(catenary=fe.catenary(_line().values))
    assert given.catenary is not None and given.catenary.path is None
    assert "base" not in given.to_toml() and "[catenary.contact_wire]" in given.to_toml()
    assert pt.Scenario.from_toml(given.to_toml()).catenary == given.catenary


@pytest.mark.parametrize(("text", "field"), [
    ('catenary = "simple_55"\n', "catenary"),
    ('[catenary]\nbase = "simple_55m"\nn_spams = 3\n', "catenary.n_spams"),
    ('[catenary]\nbase = "simple_55m"\n[catenary.contact_wire]\ntensio = 3.0\n',
     "catenary.contact_wire.tensio"),
    ('[catenary]\nbase = "simple_55m"\nn_spans = 0\n', "catenary.n_spans"),
    ('catenary = "simple_55m"\n[pantograph]\nbase = "en50318_2002"\nm1 = -1.0\n',
     "pantograph.m1"),
])
def test_bad_fe_parts_of_scenario_files_are_refused_naming_the_key(text: str,
                                                                   field: str) -> None:
    with pytest.raises(InputError) as info:
        pt.Scenario.from_toml(text)
    assert info.value.field == field


def test_fe_pantographs_are_typed_and_checked_by_the_core() -> None:
    two = fe.pantograph("en50318_2002")
    assert isinstance(two, fe.ChainPantograph) and two.kind == "two_mass"
    assert two.values == {"kind": "two_mass", "m1": 7.2, "k1": 4200.0, "c1": 10.0,
                          "m2": 15.0, "k2": 50.0, "c2": 90.0, "static_force": 120.0}
    assert two.replace(m1=8.0, why="heavier").source["m1"] == "given: heavier"
    three = fe.ChainPantograph(m1=6.0, k1=7000.0, c1=0.0, m2=9.0, k2=15000.0, c2=0.0,
                               static_force=120.0, m3=17.0, k3=80.0, c3=70.0)
    assert three.kind == "three_mass" and three.to_core()["c3"] == 70.0
    assert fe.pantograph({"kind": "force", "force": 100.0}) == fe.MovingForce(100.0)
    with pytest.raises(InputError) as info:
        dataclasses.replace(three, m3=None)
    assert info.value.field == "pantograph.m3"
    for bad, field in (({"kind": "two_mass", "m1": 7.0}, "pantograph.k1"),
                       ({**two.values, "m1": -7.0}, "pantograph.m1"),
                       ({**two.values, "k2": -1.0}, "pantograph.k2"),
                       ({**two.values, "m4": 1.0}, "pantograph.m4"),
                       ({"kind": "paper"}, "pantograph.kind")):
        with pytest.raises(InputError) as info:
            fe.pantograph(bad)
        assert info.value.field == field, bad


def test_pantors_run_takes_a_scenario_file_on_an_fe_catenary(tmp_path: Path,
                                                             capsys: pytest.CaptureFixture[str]
                                                             ) -> None:
    from pantors.cli.main import main

    example = Path(__file__).parents[2] / "examples" / "files" / "adaptive_fe.toml"
    # The example on a short line for 1 s: its catenary as a table of changes, at the end.
    short = tmp_path / "short.toml"
    short.write_text(example.read_text().replace('catenary = "simple_55m"\n', "")
                     .replace("t_end = 6.0", "t_end = 1.0")
                     + '\n[catenary]\nbase = "simple_55m"\nn_spans = 2\n')
    assert pt.Scenario.from_toml(example).catenary == fe.catenary("simple_55m")
    out = tmp_path / "out"
    assert main(["run", str(short), "--out", str(out), "--window", "0.2", "1"]) == 0
    said = capsys.readouterr().out
    assert "EN 50367 assessment at 300 km/h" in said and "x0" not in said
    assert (out / "contact_force.png").stat().st_size > 0


def test_the_en50318_evaluation_is_a_function_of_the_one_result() -> None:
    from pantors.fe import en50318

    res = pt.simulate(_passive())
    assert res.passage is not None
    stretch = (0.0, 55.0)
    assert en50318.statistics(res, stretch) == en50318.statistics(res.passage, stretch)
    assert en50318.evaluate(res, 300.0, (0, 1)).statistics == en50318.statistics(res, stretch)
    with pytest.raises(InputError, match="needs an FE passage") as info:
        en50318.statistics(pt.simulate(pt.Scenario(t_end=0.1)), stretch)
    assert info.value.field == "result"


def _sweep_base() -> pt.Scenario:
    return _passive().replace(catenary=_line(3), t_end=1.8)


def test_batch_metrics_streams_fe_rows_equal_to_the_en50318_evaluation() -> None:
    from pantors.fe import en50318

    sweep = pt.sweep(_sweep_base(), {"params.speed_kmh": [250.0, 300.0],
                                     "catenary.contact_wire.tension": [20000.0, 22000.0]})
    windows = {"span2": pt.Stretch(55.0, 110.0), "early": (0.2, 1.0)}
    table = batch_metrics(sweep, windows, workers=2, progress=False, chunk=3)
    assert len(table) == 4 and table.windows["span2"] == pt.Stretch(55.0, 110.0)
    for (_, sc), row in zip(sweep, table.rows, strict=True):
        assert sc.catenary is not None and row["catenary.contact_wire.tension"] == (
            sc.catenary.contact_wire.tension)
        if sc.catenary.contact_wire.tension != _line(3).contact_wire.tension:
            assert sc.catenary.source["contact_wire.tension"].startswith("given: swept")
        res = pt.simulate(sc)
        v = sc.params.speed
        for name, stretch in (("span2", (55.0, 110.0)), ("early", (0.2 * v, 1.0 * v))):
            want = en50318.statistics(res, stretch)
            assert row[f"{name}.samples"] == want.samples
            for m in en50318.METRICS:
                assert row[f"{name}.{m}"] == pytest.approx(getattr(want, m), rel=1e-9,
                                                           abs=1e-9), (name, m)
    # Bit for bit the pack of the scenario alone (the chunk ran it beside other catenaries).
    _, last = list(sweep)[-1]
    assert last.catenary is not None
    alone = fe.pack_statistics(last.catenary, [(last.fe_pantograph_spec(), last.fe_run_spec())],
                               [(55.0, 110.0)])[0].stretches[0]
    assert table.rows[-1]["span2.std"] == alone.std and table.rows[-1]["span2.max"] == alone.max
    # The same rows on one worker, in other chunks, and through a process pool.
    again = batch_metrics(sweep, windows, workers=1, progress=False)
    assert again.rows == table.rows
    with ProcessPoolExecutor(2) as ex:
        pooled = batch_metrics(sweep, windows, workers=1, chunk=2, executor=ex, progress=False)
    assert pooled.rows == table.rows


def test_monte_carlo_spreads_an_fe_data_set_s_values() -> None:
    mc = pt.monte_carlo(_sweep_base(), 3, seed=7, spreads={"catenary.contact_wire.tension": 0.05,
                                                           "pantograph.m1": 0.1})
    table = batch_metrics(mc, pt.Stretch(55.0, 110.0), progress=False)
    tensions = [row["catenary.contact_wire.tension"] for row in table.rows]
    assert len(set(tensions)) == 3 and all(abs(t / 22000.0 - 1) <= 0.05 for t in tensions)
    from pantors.fe import en50318

    for (labels, sc), row in zip(mc, table.rows, strict=True):
        assert sc.pantograph is not None and sc.pantograph.m1 == labels["pantograph.m1"]
        assert row["pantograph.m1"] == labels["pantograph.m1"]
    labels, first = mc.draw(0)
    want = en50318.statistics(pt.simulate(first), (55.0, 110.0))
    assert table.rows[0]["std"] == pytest.approx(want.std, rel=1e-9)
    with pytest.raises(InputError, match="not a number of the scenario"):
        pt.monte_carlo(_sweep_base(), 3, spreads={"catenary.contact_wire": 0.05})


def test_fe_studies_resume_from_their_checkpoint_and_read_from_files(tmp_path: Path) -> None:
    from pantors.model.files import study_from_toml

    text = _sweep_base().to_toml()
    study_file = tmp_path / "study.toml"
    lines = ["[scenario]"]
    for line in text.splitlines():  # the scenario's tables nest under [scenario]
        lines.append(line.replace("[", "[scenario.", 1) if line.startswith("[") else line)
    study_file.write_text("\n".join(lines) + '\n[sweep]\n"params.speed_kmh" = [250.0, 300.0]\n'
                          '\n[stretches]\nspan2 = [55.0, 110.0]\n\n[windows]\nall = [0.0, 1.8]\n')
    study = study_from_toml(study_file)
    assert study.windows == {"all": (0.0, 1.8), "span2": pt.Stretch(55.0, 110.0)}
    ckpt = tmp_path / "study.ckpt"
    first = batch_metrics(study.scenarios, study.windows, progress=False, chunk=1,
                          checkpoint=ckpt)
    resumed = batch_metrics(study_from_toml(study_file).scenarios, study.windows,
                            progress=False, chunk=1, checkpoint=ckpt)
    assert resumed.rows == first.rows and len(ckpt.read_text().splitlines()) == 3


def test_fe_studies_refuse_what_they_cannot_run(tmp_path: Path) -> None:
    with pytest.raises(InputError, match="one kind of catenary") as info:
        batch_metrics([pt.Scenario(t_end=0.5), _passive()], (0.0, 0.5), progress=False)
    assert info.value.field == "scenarios[1].catenary"
    with pytest.raises(InputError, match="Stretch window") as info:
        batch_metrics([pt.Scenario(t_end=0.5)], pt.Stretch(0.0, 10.0), progress=False)
    assert info.value.field == "window"
    # Traces of FE scenarios hold an FE passage's channels (tests/fe/test_fe_train.py writes
    # them); a lumped run's channel is refused by name, and a lumped scenario's FE channel.
    with pytest.raises(InputError, match="lumped scenario's channel") as info:
        batch_metrics([_passive()], (0.0, 0.5), progress=False, record=pt.Traces(
            tmp_path / "traces.h5", channels=("time", "contact_force_raw")))
    assert info.value.field == "record.channels[1]"
    with pytest.raises(InputError, match="FE passage's channel") as info:
        batch_metrics([pt.Scenario(t_end=0.5)], (0.0, 0.5), progress=False, record=pt.Traces(
            tmp_path / "traces.h5", channels=("position",)))
    assert info.value.field == "record.channels[0]"
    with pytest.raises(InputError, match="no record") as info:
        batch_metrics([_passive()], pt.Stretch(100.0, 105.0), progress=False)
    assert info.value.field == "window[0]"
    with pytest.raises(InputError, match="must end after") as info:
        pt.Stretch(10.0, 5.0)
    assert info.value.field == "x_to"


def test_pantors_batch_runs_the_fe_study_example(tmp_path: Path,
                                                 capsys: pytest.CaptureFixture[str]) -> None:
    import pandas as pd

    from pantors.cli.main import main

    example = Path(__file__).parents[2] / "examples" / "files" / "fe_speed_sweep.toml"
    out = tmp_path / "fe.csv"
    assert main(["batch", str(example), "--out", str(out), "--no-progress"]) == 0
    assert "spans_2_3 55-165 m" in capsys.readouterr().out
    table = pd.read_csv(out)
    assert len(table) == 8 and set(table["controller"]) == {"passive", "adaptive"}
    assert (table["spans_2_3.samples"] > 0).all() and table["spans_2_3.uplift_mm"].notna().all()


def test_pantors_batch_runs_the_two_pantograph_example(tmp_path: Path) -> None:
    import pandas as pd

    from pantors.cli.main import main

    example = Path(__file__).parents[2] / "examples" / "files" / "fe_pair_spacing.toml"
    out = tmp_path / "pair.csv"
    assert main(["batch", str(example), "--out", str(out), "--no-progress"]) == 0
    table = pd.read_csv(out)
    assert list(table["pantographs[1].spacing"]) == [30.0, 60.0, 90.0]
    assert table["span_3.trailing1.std"].notna().all()
    assert (table["span_3.trailing1.samples"] == table["span_3.samples"]).all()
    assert table["span_3.uplift_mm@110m"].notna().all()


def test_irregular_wires_are_typed_seeded_and_refused_naming_their_fields() -> None:
    irr = fe.Irregularity(height_rms=0.002, dropper_length_std=0.002, seed=4)
    line = _line(3).replace(irregularity=irr, why="an installed line")
    assert line.source["irregularity.height_rms"] == "given: an installed line"
    design, built = fe.static(_line(3)), fe.static(line)
    lengths = built.dropper_length - design.dropper_length
    assert 0.0005 < np.std(lengths) < 0.02 and np.abs(lengths).max() < 0.05
    assert not np.array_equal(built.contact_wire, design.contact_wire)
    assert np.array_equal(fe.static(line).contact_wire, built.contact_wire)  # seeded
    other = fe.static(line.replace(irregularity=dataclasses.replace(irr, seed=5)))
    assert not np.array_equal(other.contact_wire, built.contact_wire)
    # None changes nothing, bit for bit.
    none = _line(3).replace(irregularity=fe.Irregularity())
    assert np.array_equal(fe.static(none).contact_wire, design.contact_wire)
    for bad, field in ((fe.Irregularity(height_rms=-1.0), "height_rms"),
                       (fe.Irregularity(height_rms=0.002, wavelength_min=5.0), "wavelength_min"),
                       (fe.Irregularity(height_rms=0.002, wavelength_min=30.0,
                                        wavelength_max=20.0), "wavelength_max")):
        with pytest.raises(InputError) as info:
            _line(3).replace(irregularity=bad)
        assert info.value.field == f"catenary.irregularity.{field}"
    with pytest.raises(InputError, match="leaves it slack at rest") as info:
        fe.static(_line(3).replace(irregularity=fe.Irregularity(dropper_length_std=0.5)))
    assert info.value.field == "catenary.irregularity.dropper_length_std"
    with pytest.raises(InputError, match="would have to push") as info:
        fe.static(_line(3).replace(irregularity=fe.Irregularity(height_rms=0.05)))
    assert info.value.field == "catenary.irregularity.height_rms"


def test_monte_carlo_draws_each_run_its_own_irregular_wires_and_files_keep_them() -> None:
    irr = fe.Irregularity(height_rms=0.002, dropper_length_std=0.001, seed=0)
    base = _sweep_base().replace(catenary=_line(3).replace(irregularity=irr))
    mc = pt.monte_carlo(base, 3, seed=2)
    seeds = [sc.catenary.irregularity.seed for _, sc in mc if sc.catenary is not None]
    assert len(set(seeds)) == 3
    table = batch_metrics(mc, pt.Stretch(55.0, 110.0), progress=False, workers=2)
    assert len({row["std"] for row in table.rows}) == 3
    assert [row["catenary.irregularity.seed"] for row in table.rows] == seeds
    # Recorded: each run over its own catenary, the packs sharing the workers, each as alone.
    drawn = [sc for _, sc in mc]
    both = pt.simulate_batch(drawn, workers=2, progress=False)
    for res, sc in zip(both, drawn, strict=True):
        assert np.array_equal(res.contact_force, pt.simulate(sc).contact_force)
    _, first = mc.draw(0)
    text = first.to_toml()
    assert "[catenary.irregularity]" in text and f"seed = {seeds[0]}" in text
    assert pt.Scenario.from_toml(text).catenary == first.catenary


FE_STUDY = """
import sys, pantors as pt
from pantors import fe
base = pt.Scenario(catenary=fe.catenary("simple_55m").replace(n_spans=3, why="short"),
                   pantograph=fe.pantograph("en50318_2002"), t_end=1.5, dt=2e-4,
                   params=pt.PantographParams.paper().replace(speed_kmh=300))
study = pt.sweep(base, {"catenary.contact_wire.tension": [19e3 + 250 * i for i in range(16)]})
bm = pt.batch_metrics(study, pt.Stretch(55.0, 110.0), workers=2, chunk=2,
                      checkpoint=sys.argv[1], progress=False)
print("rows", len(bm.rows), flush=True)
"""


@pytest.mark.skipif(os.name != "posix", reason="SIGKILL")
def test_a_killed_fe_study_resumes_to_the_same_table(
        tmp_path: Path, killed_at_checkpoint: Callable[[str, Path, int], int],
        run_study: Callable[[str, Path], subprocess.CompletedProcess[str]]) -> None:
    ckpt = tmp_path / "study.ckpt"
    lines = killed_at_checkpoint(FE_STUDY, ckpt, 3)  # a few finished chunks, then killed hard
    assert 2 <= lines < 9, "the study finished before the kill: make it longer"
    resumed = run_study(FE_STUDY, ckpt)
    assert "rows 16" in resumed.stdout, resumed.stderr
    fresh = run_study(FE_STUDY, tmp_path / "fresh.ckpt")
    assert "rows 16" in fresh.stdout, fresh.stderr
    # The finished table is the checkpoint's rows: the same whether or not it was killed.
    def rows(path: Path) -> list[str]:
        return [line for line in path.read_text().splitlines() if '"header"' not in line]

    assert rows(ckpt) == rows(tmp_path / "fresh.ckpt")
