"""Studies: metrics-only batches (bit-identical however they are run), sweeps and Monte Carlo
that are never materialised, and checkpoints that resume to the same table."""

from __future__ import annotations

import itertools
import json
import math
import os
import time
from concurrent.futures import ProcessPoolExecutor, ThreadPoolExecutor

import numpy as np
import pytest

import pantors as pt


def _base() -> pt.Scenario:
    return pt.Scenario.paper(t_end=1.0, fault=pt.FaultProfile.step(0.5, 0.4, bias=5.0))


def _study() -> pt.studies.study.Sweep:
    return pt.sweep(_base(), {"params.speed": [50.0, 100.0],
                              "controller": {"PI": pt.PI(), "passive": pt.Passive()},
                              "noise.seed": range(3)})


WINDOWS = {"before": (0.2, 0.5), "after": (0.6, 1.0)}


def test_streamed_metrics_are_those_of_the_recorded_run() -> None:
    labels, sc = next(iter(_study()))
    row = pt.batch_metrics([(labels, sc)], WINDOWS, progress=False).rows[0]
    res = pt.simulate(sc)
    # batch_metrics runs in the core's lane kernel, whose time-only terms come from
    # recurrences: it agrees with the scalar loop to rounding (the bound: 1e-9).
    for name, (a, b) in WINDOWS.items():
        m = res.metrics(a, b)
        assert row[f"{name}.samples"] == m.samples
        for key in ("mean", "std", "min", "max", "loss_of_contact_pct", "rms_error", "iae",
                    "u_rms", "delivered_peak", "limited_pct"):
            assert row[f"{name}.{key}"] == pytest.approx(getattr(m, key), rel=1e-9, abs=1e-9), key
    assert row["params.speed"] == 50.0 and row["controller"] == "PI" and row["noise.seed"] == 0


def test_rows_do_not_depend_on_workers_chunks_executor_or_order() -> None:
    def table(**kw: object) -> list[dict]:
        return pt.batch_metrics(_study(), WINDOWS, progress=False, **kw).rows  # type: ignore[arg-type]

    ref = table(workers=1, chunk=100)
    assert len(ref) == 12
    assert table(workers=2) == ref
    assert table(workers=2, chunk=1) == ref
    assert table(workers=1, chunk=5) == ref
    with ThreadPoolExecutor(2) as ex:
        assert table(workers=1, chunk=3, executor=ex) == ref
    with ProcessPoolExecutor(2) as ex:
        assert table(workers=1, chunk=4, executor=ex) == ref
    # Order: the same scenarios reversed give the same rows reversed.
    rev = pt.batch_metrics(list(_study())[::-1], WINDOWS, progress=False, workers=2).rows
    assert rev == ref[::-1]


def test_a_million_scenario_sweep_is_never_materialised() -> None:
    big = pt.sweep(_base(), {"noise.seed": range(1000), "params.speed": np.linspace(50, 100,
                                                                                    1000)})
    assert len(big) == 10**6
    start = time.perf_counter()
    first = list(itertools.islice(big, 3))
    assert time.perf_counter() - start < 1.0
    assert [lab["params.speed"] for lab, _ in first][:2] == [50.0, pytest.approx(50.05005)]
    # batch_metrics takes it chunk by chunk: a slice of it runs without building the rest.
    rows = pt.batch_metrics(itertools.islice(big, 4), (0.5, 1.0), progress=False).rows
    assert len(rows) == 4


def test_monte_carlo_draws_each_scenario_from_its_own_seed() -> None:
    mc = pt.monte_carlo(_base(), 50, seed=7, spreads={"params.k1": 0.1, "params.kc0": 0.05})
    assert len(mc) == 50
    labels = [lab for lab, _ in mc]
    # Scenario i does not depend on how many are drawn, and differs from scenario j.
    assert pt.monte_carlo(_base(), 3, seed=7, spreads={"params.k1": 0.1,
                                                      "params.kc0": 0.05}).draw(2) [0] == labels[2]
    assert len({lab["noise.seed"] for lab in labels}) == 50
    k1 = np.array([lab["params.k1"] for lab in labels])
    assert np.all(np.abs(k1 / 4740.0 - 1.0) <= 0.1) and k1.std() > 50.0
    normal = pt.monte_carlo(_base(), 200, seed=1, spreads={"params.m1": 0.02},
                            distribution="normal")
    m1 = np.array([lab["params.m1"] for lab, _ in normal])
    assert abs(m1.std() / 12.0 - 0.02) < 0.005


def test_refusals_name_the_field() -> None:
    for fn, field in [
        (lambda: pt.sweep(_base(), {"params.sped": [1.0]}), "params.sped"),
        (lambda: pt.sweep(_base(), {"noise.seed": []}), "axes['noise.seed']"),
        (lambda: pt.monte_carlo(_base(), 0), "n"),
        (lambda: pt.monte_carlo(_base(), 5, spreads={"params.k1": 1.5}), "spreads['params.k1']"),
        (lambda: pt.batch_metrics([_base()], (1.0, 0.5), progress=False), "window.t_to"),
        (lambda: pt.batch_metrics([_base(), 5], (0.5, 1.0), progress=False), "scenarios[1]"),
    ]:
        with pytest.raises(pt.InputError) as info:
            fn()
        assert info.value.field == field


def test_summary_gives_median_and_5_95_per_group() -> None:
    bm = pt.batch_metrics(_study(), (0.6, 1.0), progress=False)
    s = bm.summary(by=("controller",))
    assert list(s.index) == ["PI", "passive"]
    assert (s["runs"] == 6).all() and "mean p50" in s.columns and "std p95" in s.columns
    pi = [r["mean"] for r in bm.rows if r["controller"] == "PI"]
    assert s.loc["PI", "mean p50"] == pytest.approx(float(np.median(pi)))


def test_a_mismatched_checkpoint_is_refused(tmp_path) -> None:  # type: ignore[no-untyped-def]
    path = tmp_path / "study.ckpt"
    pt.batch_metrics(_study(), WINDOWS, progress=False, checkpoint=path, chunk=4)
    with pytest.raises(pt.InputError, match="another study"):
        pt.batch_metrics(_study(), {"after": (0.6, 1.0)}, progress=False, checkpoint=path,
                         chunk=4)
    other = pt.sweep(_base(), {"noise.seed": range(10, 22)})
    with pytest.raises(pt.InputError, match="chunk 0 holds other scenarios"):
        pt.batch_metrics(other, WINDOWS, progress=False, checkpoint=path, chunk=4)


STUDY = """
import sys, pantors as pt
base = pt.Scenario.paper(t_end=4.0, fault=pt.FaultProfile.step(2.0, 0.4))
study = pt.sweep(base, {"noise.seed": range(24)})
bm = pt.batch_metrics(study, (1.0, 4.0), workers=2, chunk=2, checkpoint=sys.argv[1],
                      progress=False)
print("rows", len(bm.rows), flush=True)
"""


@pytest.mark.skipif(os.name != "posix", reason="SIGKILL")
def test_a_killed_study_resumes_to_the_same_table(  # type: ignore[no-untyped-def]
        tmp_path, killed_at_checkpoint, run_study) -> None:
    ckpt = tmp_path / "study.ckpt"
    lines = killed_at_checkpoint(STUDY, ckpt, 4)  # a few finished chunks, then killed hard
    assert 2 <= lines < 13, "the study finished before the kill: make it longer"
    resumed = run_study(STUDY, ckpt)
    assert "rows 24" in resumed.stdout, resumed.stderr
    base = pt.Scenario.paper(t_end=4.0, fault=pt.FaultProfile.step(2.0, 0.4))
    fresh = pt.batch_metrics(pt.sweep(base, {"noise.seed": range(24)}), (1.0, 4.0),
                             progress=False)
    again = pt.batch_metrics(pt.sweep(base, {"noise.seed": range(24)}), (1.0, 4.0),
                             checkpoint=ckpt, chunk=2, progress=False)
    assert again.rows == fresh.rows
    assert not any(math.isnan(r["mean"]) for r in again.rows)


def test_parquet_round_trip(tmp_path) -> None:  # type: ignore[no-untyped-def]
    import pandas as pd

    bm = pt.batch_metrics(_study(), WINDOWS, progress=False)
    path = bm.to_parquet(tmp_path / "study.parquet")
    back = pd.read_parquet(path)
    pd.testing.assert_frame_equal(back, bm.to_pandas())
    assert list(back.columns[:3]) == ["params.speed", "controller", "noise.seed"]


def test_a_real_dask_cluster_gives_the_same_table() -> None:
    distributed = pytest.importorskip("distributed")
    ref = pt.batch_metrics(_study(), WINDOWS, progress=False, workers=1).rows
    with distributed.LocalCluster(n_workers=2, threads_per_worker=1, processes=True,
                                  dashboard_address=None) as cluster, \
            distributed.Client(cluster) as client:
        rows = pt.batch_metrics(_study(), WINDOWS, progress=False, workers=1, chunk=3,
                                executor=client.get_executor()).rows
    assert rows == ref


def test_traces_are_written_to_hdf5_as_chunks_finish(tmp_path) -> None:  # type: ignore[no-untyped-def]
    h5py = pytest.importorskip("h5py")
    path = tmp_path / "traces.h5"
    study = list(_study())
    rec = pt.Traces(path, channels=("time", "contact_force", "states"), thin=5)
    with_traces = pt.batch_metrics(study, WINDOWS, progress=False, chunk=5, record=rec)
    assert with_traces.rows == pt.batch_metrics(study, WINDOWS, progress=False).rows
    with h5py.File(path, "r") as f:
        assert sorted(f["runs"]) == [f"{i:09d}" for i in range(12)]
        g = f["runs/000000003"]
        res = pt.simulate(study[3][1])
        np.testing.assert_array_equal(g["time"][()], res.time[::5])
        # The lane kernel against the scalar loop: equal to rounding (see above).
        np.testing.assert_allclose(g["contact_force"][()], res.contact_force[::5], rtol=1e-9,
                                   atol=1e-9)
        np.testing.assert_allclose(g["states"][()], res.states[::5], rtol=1e-9, atol=1e-12)
        assert "u" not in g
        assert json.loads(g.attrs["labels"])["noise.seed"] == study[3][0]["noise.seed"]
    with pytest.raises(pt.InputError) as info:
        pt.Traces(path, channels=("force",))
    assert info.value.field == "record.channels[0]"


def test_a_sweep_over_noise_and_params_hands_its_specs_over_with_the_same_rows() -> None:
    base = pt.Scenario.paper(t_end=1.0)
    study = pt.sweep(base, {"params.speed": [80.0, 95.0], "noise.seed": range(5)})
    assert study.specs() is not None
    fast = pt.batch_metrics(study, WINDOWS, progress=False).rows
    slow = pt.batch_metrics(list(study), WINDOWS, progress=False).rows
    assert fast == slow and not math.isnan(fast[0]["after.mean"])
    assert [r["params.speed"] for r in fast[:6]] == [80.0] * 5 + [95.0]
    # Axes a Scenario-level rule looks at go through whole Scenarios.
    assert pt.sweep(base, {"fault": [pt.FaultProfile.none()]}).specs() is None


def test_a_bad_point_of_a_spec_sweep_is_refused_with_its_field() -> None:
    base = pt.Scenario.paper(t_end=1.0)  # WINDOWS end at 1 s
    study = pt.sweep(base, {"noise.sample_time": [0.01, 0.01234]})  # not whole steps of dt
    with pytest.raises(pt.InputError) as fast:
        pt.batch_metrics(study, WINDOWS, progress=False)
    with pytest.raises(pt.InputError) as slow:
        list(study)
    assert fast.value.field == slow.value.field == "noise.sample_time"
