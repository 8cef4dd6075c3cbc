"""Studies at scale: metrics-only batches in constant memory, sweeps and Monte Carlo.

``batch_metrics`` hands scenarios to the Rust core chunk by chunk; the core integrates each and
keeps, per window, only running sums (``panto_core::metrics::RunningMetrics``), so memory does
not grow with the runs' length, and a generator of scenarios is never materialised. Every
scenario carries its own seed, so a row does not depend on the worker count, the chunking, the
executor or the order.

Items are Scenarios, or (labels, Scenario) pairs as ``sweep`` and ``monte_carlo`` yield them; the
labels become the table's first columns.
"""

from __future__ import annotations

import hashlib
import itertools
import json
import math
import operator
import os
import re
from collections.abc import Iterable, Iterator, Mapping, Sequence
from concurrent.futures import Executor
from dataclasses import InitVar, dataclass
from pathlib import Path
from typing import Any

import numpy as np

from .. import _checks as check
from .. import _core
from .._schema import EffortFields, FeResultChannels, MetricsFields, SimResultChannels
from .._spec import ScenarioSpec
from ..errors import BatchInterrupted, InputError, batch_warnings, deprecated
from ..fe.provenance import Provenanced
from ..model.scenario import Scenario
from ..model.simulate import MAX_WORKERS, default_workers
from . import fe_batch
from .fe_batch import FE_METRIC_NAMES, Stretch

#: The metric columns of each window, as the core names them (its Metrics, then its Effort).
METRIC_NAMES = (*MetricsFields._kinds, *EffortFields._kinds)
#: Scenarios per chunk handed to the core (and per checkpoint line), per worker: four packs of
#: the core's lane kernel (its LANES scenarios step together in SIMD lanes).
CHUNK_PER_WORKER = 4 * _core.LANES
#: Scenarios per chunk sent to an executor (a process pool, a Dask cluster): large enough that
#: shipping a chunk costs little against integrating it.
EXECUTOR_CHUNK = 100

Labels = dict[str, Any]
Windows = tuple[float, float] | Stretch | Mapping[str, tuple[float, float] | Stretch]


def _controller_name(sc: Scenario) -> str:
    return type(sc.controller).__name__


def _labelled(item: object, index: int) -> tuple[Labels, Scenario]:
    if isinstance(item, Scenario):
        return {"controller": _controller_name(item), "seed": item.noise.seed}, item
    if (isinstance(item, tuple) and len(item) == 2 and isinstance(item[0], dict)
            and isinstance(item[1], Scenario)):
        return dict(item[0]), item[1]
    raise InputError(f"scenarios[{index}]", item, f"scenarios[{index}] must be a Scenario or a "
                     f"(labels dict, Scenario) pair, got {type(item).__name__}")


def _windows(window: Windows) -> tuple[list[str | None], list[tuple[float, float]],
                                        list[bool]]:
    """Window names (None for a single unnamed window), their (t_from, t_to) [s] or, for a
    ``Stretch``, (x_from, x_to) [m], and which are stretches."""
    if isinstance(window, Mapping):
        if not window:
            raise InputError("window", window, "window needs at least one named window")
        names: list[str | None] = []
        pairs = []
        for name, w in window.items():
            names.append(str(name))
            pairs.append(_pair(f"window[{name!r}]", w))
        return names, pairs, [isinstance(w, Stretch) for w in window.values()]
    return [None], [_pair("window", window)], [isinstance(window, Stretch)]


def _pair(field: str, w: object) -> tuple[float, float]:
    if isinstance(w, Stretch):
        return (w.x_from, w.x_to)
    return check.window_pair(field, w)


def _check_ends(names: list[str | None], pairs: list[tuple[float, float]], stretch: list[bool],
                specs: list[Any], first: int) -> None:
    """Every time window ends by the t_end of every scenario (``check.window``'s rule); a
    stretch is the FE pack's to check."""
    times = [(n, p) for n, p, s in zip(names, pairs, stretch, strict=True) if not s]
    if not times:
        return
    latest = max(b for _, (_, b) in times)
    for i, spec in enumerate(specs):
        if spec["t_end"] < latest:
            for name, (a, b) in times:
                check.window(a, b, field="window" if name is None else f"window[{name!r}]",
                             t_end=spec["t_end"], run=f"scenario {first + i}")


#: Reads a window's metrics in METRIC_NAMES order (lumped) or FE_METRIC_NAMES order (FE).
_METRICS_OF = {False: operator.itemgetter(*METRIC_NAMES),
               True: operator.itemgetter(*FE_METRIC_NAMES)}
_NO_METRICS = {False: (math.nan,) * len(METRIC_NAMES), True: (math.nan,) * len(FE_METRIC_NAMES)}


def _columns(names: list[str | None]) -> dict[bool, list[tuple[str, ...]]]:
    """Per window, its column names: ``mean`` for an unnamed window, ``after.mean`` for one
    named "after" (made once per batch, not once per row); for lumped scenarios (False) and
    those on an FE catenary (True)."""
    return {fe: [tuple(key if name is None else f"{name}.{key}" for key in keys)
                 for name in names]
            for fe, keys in ((False, METRIC_NAMES), (True, FE_METRIC_NAMES))}


def _row(labels: Labels, raw: dict[str, Any], columns: dict[bool, list[tuple[str, ...]]],
         names: list[str | None]) -> dict[str, Any]:
    row = dict(labels)
    row["diverged"] = raw["diverged_at"] is not None
    row["diverged_at"] = raw["diverged_at"]
    fe = bool(raw.get("fe"))
    get, none = _METRICS_OF[fe], _NO_METRICS[fe]
    for cols, w, name in zip(columns[fe], raw["windows"], names, strict=True):
        row.update(zip(cols, none if w is None else get(w), strict=True))
        if fe and w is not None:
            row.update(fe_batch.support_columns(name, w))
    # Trailing pantographs' figures (FE): a scenario with fewer leaves their columns empty.
    for k, windows in enumerate(raw.get("trailing", ()), start=1):
        for name, w in zip(names, windows, strict=True):
            row.update({fe_batch.trailing_column(name, k, key): value
                        for key, value in zip(FE_METRIC_NAMES, get(w), strict=True)})
    return row


def run_chunk(specs: list[Any], pairs: list[tuple[float, float]], workers: int,
              trace_thin: int | None = None) -> list[Any]:
    """One chunk in the core: what an executor's worker runs (plain data in and out, so it
    pickles to processes and Dask workers). Scenarios on FE catenaries (``fe_batch.spec``)
    run in packs of passages (``fe_batch.run_chunk``)."""
    if specs and "catenary" in specs[0]:
        return fe_batch.run_chunk(specs, workers, trace_thin)
    return _core.batch_metrics(specs, pairs, workers, trace_thin)


#: The channels a trace may hold (those of ``SimResult``, as the core returns them).
TRACE_CHANNELS = tuple(SimResultChannels.__annotations__)
#: A pantograph's channels in a trace of a scenario on an FE catenary (the core's
#: ``FeResult``); a trailing pantograph's own go to its ``trailing<k>`` group.
_FE_PANTOGRAPH_CHANNELS = tuple(FeResultChannels.__annotations__)
#: The channels a trace of a scenario on an FE catenary may hold (those of
#: ``pantors.fe.RunResult``): the pantograph's, then the catenary's, shared.
FE_TRACE_CHANNELS = (*_FE_PANTOGRAPH_CHANNELS, "support_uplift", "slack_droppers")


@dataclass(frozen=True)
class Traces:
    """Which traces a study writes to disk, as its chunks finish (HDF5 through h5py:
    ``pip install 'pantors[traces]'``).

    Attributes:
        path: the HDF5 file; scenario i goes to group ``runs/<i>`` (zero-padded to 9 digits),
            with one dataset per channel and the labels and ``diverged_at`` as attributes.
        channels: which of ``TRACE_CHANNELS`` (``u_applied``, the delivered force's old
            name, is read as ``delivered``, deprecated), or for scenarios on an FE catenary of
            ``FE_TRACE_CHANNELS`` (a trailing pantograph's own channels go to the run's
            ``trailing1``, ``trailing2`` ... sub-groups).
        thin: keep every this many of the scenario's recorded samples (a run records every
            ``record_every`` steps; its trace keeps every ``thin``-th of those).
        every: the old name of `thin` (constructor only; deprecated).
    """

    path: Path | str
    channels: tuple[str, ...] = ("time", "contact_force", "delivered")
    thin: int = 1
    every: InitVar[int | None] = None

    def __post_init__(self, every: int | None) -> None:
        channels = []
        for i, c in enumerate(self.channels):
            if c == "u_applied":
                deprecated("the trace channel u_applied", "delivered")
                c = "delivered"
            if c not in TRACE_CHANNELS and c not in FE_TRACE_CHANNELS:
                known = ", ".join(dict.fromkeys((*TRACE_CHANNELS, *FE_TRACE_CHANNELS)))
                raise InputError(f"record.channels[{i}]", c, f"record.channels[{i}] must be one "
                                 f"of {known}, got {c!r}")
            channels.append(c)
        object.__setattr__(self, "channels", tuple(channels))
        if every is not None:
            deprecated("Traces(every=...)", "Traces(thin=...)")
            object.__setattr__(self, "thin", every)
        object.__setattr__(self, "thin", check.integer("record.thin", self.thin, 1))


class _TraceWriter:
    """Writes each finished chunk's traces and lets them go: memory stays flat."""

    def __init__(self, traces: Traces) -> None:
        from ..errors import require

        self.h5py = require("h5py", "traces", "batch_metrics(record=...)")
        self.traces = traces
        self.file = self.h5py.File(traces.path, "a")

    def write(self, first: int, labels: list[Labels], raws: list[Any]) -> None:
        runs = self.file.require_group("runs")
        for j, (lab, raw) in enumerate(zip(labels, raws, strict=True)):
            name = f"{first + j:09d}"
            if name in runs:  # an earlier, unfinished attempt at this chunk
                del runs[name]
            g = runs.create_group(name)
            for c in self.traces.channels:
                g.create_dataset(c, data=raw["trace"][c])
            for k, back in enumerate(raw["trace"].get("trailing", ()), start=1):
                sub = g.create_group(f"trailing{k}")
                for c in self.traces.channels:
                    if c in _FE_PANTOGRAPH_CHANNELS:
                        sub.create_dataset(c, data=back[c])
            g.attrs["labels"] = json.dumps(lab, default=str)
            g.attrs["diverged_at"] = math.nan if raw["diverged_at"] is None else raw["diverged_at"]
        self.file.flush()

    def close(self) -> None:
        self.file.close()


def _digest(specs: list[Any], pairs: list[tuple[float, float]]) -> str:
    """A chunk's identity: the hash of its scenarios' specs and the windows."""
    def plain(x: Any) -> Any:
        if isinstance(x, np.ndarray):
            return x.tolist()
        if isinstance(x, dict):
            return {k: plain(v) for k, v in x.items()}
        if isinstance(x, (list, tuple)):
            return [plain(v) for v in x]
        return x

    blob = json.dumps([plain(specs), pairs], sort_keys=True, allow_nan=True)
    return hashlib.sha256(blob.encode()).hexdigest()


class _Checkpoint:
    """An append-only JSON-lines file: a header (windows, chunk size), then one line per
    finished chunk (its index, its hash, its rows), each flushed and fsynced before the next
    chunk starts. A torn last line (a kill mid-write) is ignored."""

    def __init__(self, path: Path, header: dict[str, Any]) -> None:
        header = json.loads(json.dumps(header))  # as it reads back (tuples become lists)
        self.path = path
        self.done: dict[int, tuple[str, list[dict[str, Any]]]] = {}
        if path.exists():
            lines = path.read_text().splitlines()
            entries = []
            for line in lines:
                try:
                    entries.append(json.loads(line))
                except json.JSONDecodeError:
                    break  # the torn tail of an interrupted write
            if not entries or entries[0].get("header") != header:
                raise InputError("checkpoint", str(path), f"checkpoint {path} belongs to another "
                                 "study (different windows or chunking); use another path")
            for e in entries[1:]:
                self.done[int(e["chunk"])] = (e["hash"], e["rows"])
            # Rewrite without a torn tail, so appends start on a line of their own.
            self._write_all(entries)
        else:
            self._write_all([{"header": header}])

    def _write_all(self, entries: list[dict[str, Any]]) -> None:
        tmp = self.path.with_suffix(self.path.suffix + ".tmp")
        with open(tmp, "w") as f:
            for e in entries:
                f.write(json.dumps(e) + "\n")
            f.flush()
            os.fsync(f.fileno())
        os.replace(tmp, self.path)

    def rows(self, index: int, digest: str) -> list[dict[str, Any]] | None:
        if index not in self.done:
            return None
        saved, rows = self.done[index]
        if saved != digest:
            raise InputError("checkpoint", str(self.path), f"checkpoint {self.path} belongs to "
                             f"another study: chunk {index} holds other scenarios")
        return rows

    def append(self, index: int, digest: str, rows: list[dict[str, Any]]) -> None:
        with open(self.path, "a") as f:
            f.write(json.dumps({"chunk": index, "hash": digest, "rows": rows}) + "\n")
            f.flush()
            os.fsync(f.fileno())


@dataclass(frozen=True)
class BatchMetrics:
    """One row per scenario, in input order: its labels, ``diverged``, ``diverged_at`` and the
    metrics of each window (columns ``mean``, ``std``, ... or ``<window>.mean`` for named
    windows; NaN where a window had no samples, e.g. after a divergence)."""

    rows: list[dict[str, Any]]
    windows: dict[str | None, tuple[float, float] | Stretch]

    def __len__(self) -> int:
        return len(self.rows)

    def to_pandas(self) -> Any:
        """The table as a pandas DataFrame (needs pandas)."""
        from ..errors import require

        pd = require("pandas", "pandas", "BatchMetrics.to_pandas")
        return pd.DataFrame(self.rows)

    def to_parquet(self, path: Path | str) -> Path:
        """Writes the table as Parquet (needs pyarrow: pip install 'pantors[parquet]')."""
        from ..errors import require

        require("pyarrow", "parquet", "BatchMetrics.to_parquet")
        self.to_pandas().to_parquet(path, index=False)
        return Path(path)

    def plot(self, out: Path | str, metrics: Sequence[str] = ("mean", "std",
                                                             "loss_of_contact_pct")) -> list[Path]:
        """The study's figures (PNG) into directory `out` (``reports.plots.plot_study``): each
        metric's distribution per controller, each against every numeric sweep axis with its
        5-95 % band over seeds, and a heatmap over two axes."""
        from ..reports import plots

        return plots.plot_study(self, out, tuple(metrics))

    def summary(self, by: Sequence[str] = ("controller",),
                metrics: Sequence[str] = ("mean", "std", "loss_of_contact_pct", "u_rms")
                ) -> Any:
        """Per group of `by` label columns: the median and the 5 % and 95 % quantiles of each
        metric (of every window), and the count of runs and of diverged runs."""
        df = self.to_pandas()
        cols = [c for c in df.columns if c.rsplit(".", 1)[-1] in metrics]
        grouped = df.groupby(list(by), sort=False)
        out = grouped[cols].quantile([0.05, 0.5, 0.95]).unstack()
        out.columns = [f"{c} p{int(round(100 * q))}" for c, q in out.columns]
        out.insert(0, "diverged", grouped["diverged"].sum())
        out.insert(0, "runs", grouped.size())
        return out


def _spec_of(sc: Scenario, position: int, fe: bool, pairs: list[tuple[float, float]],
             stretch: list[bool], traces: Traces | None) -> Any:
    """A scenario's plain-data spec for its chunk: the lumped core's, or an FE passage's
    (``fe_batch.spec``). A study runs on one kind of catenary (its columns differ), a
    Stretch window needs an FE one, and the traces' channels must be the kind's."""
    if (sc.catenary is not None) != fe:
        kind = "an FE" if sc.catenary is not None else "the lumped"
        raise InputError(f"scenarios[{position}].catenary", getattr(sc.catenary, "name", None), (
            f"scenarios[{position}] runs on {kind} catenary, the study's first scenario on "
            f"{'an FE' if fe else 'the lumped'} one: a study runs on one kind of catenary (its "
            "columns differ); run them as two studies"))
    if not fe:
        if any(stretch):
            raise InputError("window", pairs[stretch.index(True)], "a Stretch window (a "
                             "position [m]) needs scenarios on an FE catenary; the lumped "
                             "catenary has no position")
        for i, c in enumerate(() if traces is None else traces.channels):
            if c not in TRACE_CHANNELS:
                raise InputError(f"record.channels[{i}]", c, (
                    f"record.channels[{i}] = {c!r} is an FE passage's channel; a lumped "
                    f"scenario records {', '.join(TRACE_CHANNELS)}"))
        return sc.to_core()
    if traces is not None:
        for i, c in enumerate(traces.channels):
            if c not in FE_TRACE_CHANNELS:
                raise InputError(f"record.channels[{i}]", c, (
                    f"record.channels[{i}] = {c!r} is a lumped scenario's channel; one on an "
                    f"FE catenary records {', '.join(FE_TRACE_CHANNELS)}"))
    return fe_batch.spec(sc, pairs, stretch)


def batch_metrics(scenarios: Iterable[object], window: Windows, *, workers: int | None = None,
                  executor: Executor | None = None, progress: bool = True,
                  checkpoint: Path | str | None = None, chunk: int | None = None,
                  record: Traces | None = None) -> BatchMetrics:
    """The metrics of `window` (t_from, t_to) [s], or of each named window of a dict, for every
    scenario, computed in the core while it integrates; no trace is kept.

    Scenarios on an FE catenary (``Scenario.catenary``; a study runs on one kind) give each
    window's EN 50318 figures instead (``fe_batch.FE_METRIC_NAMES``: of the 20 Hz filtered
    contact force, and the largest uplift at a support of the window [mm]), streamed by the
    core's packs of passages; their windows may be time windows (the track the pantograph
    covers then) or ``Stretch`` (x_from, x_to) [m], the same track at every speed. A row equals
    ``en50318.statistics`` of the scenario's recorded passage over that stretch to 1e-9.

    Args:
        scenarios: any iterable of Scenarios or (labels, Scenario) pairs; consumed chunk by
            chunk, so a generator (``sweep``, ``monte_carlo``) is never materialised.
        window: (t_from, t_to) [s], or {name: (t_from, t_to)}.
        workers: threads per chunk in the core (default: all cores), or per executor task.
        executor: a ``concurrent.futures.Executor`` (a process pool, or Dask's
            ``Client.get_executor()``) to run the chunks on; None runs them here.
        progress: a tqdm bar over scenarios (with an ETA).
        checkpoint: an append-only file; finished chunks are written durably, and running the
            same study again skips them. A checkpoint of another study is refused.
        chunk: scenarios per chunk (default: 32 per worker, four lane packs; 100 with an
            executor).
        record: ``Traces`` to write to an HDF5 file as each chunk finishes (channels, a
            decimation); without it no trace is kept at all.

    Rows are bit-identical whatever the workers, chunking, executor or order of completion.
    Ctrl-C raises ``BatchInterrupted`` with the rows finished so far (None for the rest of the
    chunk; the chunks not started are absent).
    """
    names, pairs, stretch = _windows(window)
    columns = _columns(names)
    kind: list[bool] = []  # the study's catenary: FE (True) or lumped, set by its first
    n_workers = default_workers() if workers is None else check.integer(
        "workers", workers, 1, MAX_WORKERS)
    if chunk is not None:
        size = check.integer("chunk", chunk, 1)
    else:
        size = CHUNK_PER_WORKER * n_workers if executor is None else EXECUTOR_CHUNK
    if executor is not None and not isinstance(executor, Executor):
        raise InputError("executor", executor, "executor must be a concurrent.futures.Executor, "
                         f"got {type(executor).__name__}")
    if isinstance(scenarios, (Scenario, str, bytes)) or not isinstance(scenarios, Iterable):
        raise InputError("scenarios", scenarios, "scenarios must be an iterable of Scenarios or "
                         f"(labels, Scenario) pairs, got {type(scenarios).__name__}")
    if record is not None and not isinstance(record, Traces):
        raise InputError("record", record, f"record must be a Traces, got {type(record).__name__}")
    writer = None if record is None else _TraceWriter(record)
    trace_thin = None if record is None else record.thin
    ckpt = None if checkpoint is None else _Checkpoint(
        Path(checkpoint), {"windows": [names, pairs], "chunk": size,
                           **({"stretches": stretch} if any(stretch) else {})})
    total = len(scenarios) if hasattr(scenarios, "__len__") else None  # type: ignore[arg-type]
    bar = None
    if progress:
        from tqdm.auto import tqdm

        bar = tqdm(total=total, unit="scenario", desc="pantors study", smoothing=0.05)
    rows: list[dict[str, Any]] = []
    counter = itertools.count()
    pending: list[tuple[int, str, list[Labels], Any]] = []

    # A sweep over noise and parameter fields hands its specs over directly (Sweep.specs).
    fast = scenarios.specs() if isinstance(scenarios, Sweep) else None

    def chunks() -> Iterator[tuple[int, list[Labels], list[Any]]]:
        if fast is not None:
            for index in itertools.count():
                points = []
                for point in itertools.islice(fast, size):
                    points.append(point)
                    findings.next_scenario()
                if not points:
                    return
                yield index, [lab for lab, _ in points], [spec for _, spec in points]
        it = iter(scenarios)
        for index in itertools.count():
            items = []
            for x in itertools.islice(it, size):
                items.append(x)
                findings.next_scenario()  # the warnings of building x are x's
            if not items:
                return
            labelled = [_labelled(x, next(counter)) for x in items]
            if not kind:
                kind.append(labelled[0][1].catenary is not None)
            yield index, [lab for lab, _ in labelled], [
                _spec_of(sc, first + i, kind[0], pairs, stretch, record)
                for i, (_, sc) in enumerate(labelled)]

    def collect(labels: list[Labels], raws: list[Any]) -> list[dict[str, Any]]:
        return [_row(lab, raw, columns, names) for lab, raw in zip(labels, raws, strict=True)]

    def finish(index: int, digest: str, labels: list[Labels], raws: list[Any]) -> None:
        if writer is not None:
            writer.write(len(rows), labels, raws)
        done = collect(labels, raws)
        if ckpt is not None:
            ckpt.append(index, digest, done)
        rows.extend(done)
        if bar is not None:
            bar.update(len(done))

    first = 0
    try:
        with batch_warnings() as findings:  # one summary per kind of implausible value
            for index, labels, specs in chunks():
                _check_ends(names, pairs, stretch, specs, first)
                first += len(specs)
                # The chunk's identity matters only to a checkpoint (hashing: ~50 us a scenario).
                digest = "" if ckpt is None else _digest(specs, pairs)
                saved = None if ckpt is None else ckpt.rows(index, digest)
                if saved is not None:
                    rows.extend(saved)
                    if bar is not None:
                        bar.update(len(saved))
                    continue
                if executor is None:
                    try:
                        raws = run_chunk(specs, pairs, n_workers, trace_thin)
                    except KeyboardInterrupt as exc:
                        partial = getattr(exc, "partial_results", [])
                        done = [None if raw is None else _row(lab, raw, columns, names)
                                for lab, raw in zip(labels, partial, strict=False)]
                        raise BatchInterrupted([*rows, *done]) from exc
                    finish(index, digest, labels, raws)
                else:
                    # Keep a bounded number of chunks in flight: memory stays flat.
                    pending.append((index, digest, labels,
                                    executor.submit(run_chunk, specs, pairs, n_workers,
                                                    trace_thin)))
                    if len(pending) >= 2 * n_workers:
                        i, d, lab, fut = pending.pop(0)
                        finish(i, d, lab, fut.result())
            for i, d, lab, fut in pending:
                finish(i, d, lab, fut.result())
    except KeyboardInterrupt as exc:
        if isinstance(exc, BatchInterrupted):
            raise
        raise BatchInterrupted(list(rows)) from exc
    finally:
        if bar is not None:
            bar.close()
        if writer is not None:
            writer.close()
    return BatchMetrics(rows, {name: Stretch(*p) if s else p
                               for name, p, s in zip(names, pairs, stretch, strict=True)})


# --- scenario generators --------------------------------------------------------------------


#: A path's part that names an entry of a tuple field (``trailing[0]``).
_ENTRY = re.compile(r"([A-Za-z_]\w*)\[(\d+)\]")


def _set(sc: Scenario, path: str, value: Any) -> Scenario:
    """`sc` with the dotted field `path` (``params.speed``, ``noise.seed``, ``fault``,
    ``catenary.contact_wire.tension``, ``trailing[0].spacing``, ``pantographs[1].spacing``
    (the same), ``trailing[0].pantograph.m1``) set; an FE data set's value at any depth is marked as
    given by the sweep in its provenance."""
    path = _train_path(path, value)
    head, _, rest = path.partition(".")
    entry = _ENTRY.fullmatch(head)
    if entry is not None:
        return _set_entry(sc, path, entry[1], int(entry[2]), rest, value)
    if not hasattr(sc, head) or head.startswith("_"):
        raise InputError(path, value, f"{path}: Scenario has no field {head!r}")
    if not rest:
        return sc.replace(**{head: value})
    part = getattr(sc, head)
    if isinstance(part, Provenanced):
        try:
            return sc.replace(**{head: part.with_values({rest: value}, f"swept ({path})")})
        except InputError as err:
            raise InputError(path, value, f"{path}: {err}") from None
    if not hasattr(part, "replace") or not hasattr(part, rest.split(".")[0]):
        raise InputError(path, value, f"{path}: {type(part).__name__} has no field "
                         f"{rest.split('.')[0]!r}")
    if "." in rest:
        raise InputError(path, value, f"{path}: paths go at most two levels deep")
    return sc.replace(**{head: part.replace(**{rest: value})})


def _train_path(path: str, value: Any) -> str:
    """A path into the train by the pantographs' place in it, ``pantographs[k].spacing`` (k
    from 0, the leading one), as the field it names: ``trailing[k-1].spacing``. The leading
    pantograph is the scenario's own (``pantograph.m1``, ``params.m1``)."""
    head, dot, rest = path.partition(".")
    entry = _ENTRY.fullmatch(head)
    if entry is None or entry[1] != "pantographs":
        return path
    k = int(entry[2])
    if k == 0:
        raise InputError(path, value, f"{path}: pantographs[0] is the scenario's own "
                         "pantograph; sweep its fields as pantograph.<field> (a passive one) "
                         "or params.<field> (the paper's)")
    return f"trailing[{k - 1}]{dot}{rest}"


def _set_entry(sc: Scenario, path: str, field_name: str, i: int, rest: str,
               value: Any) -> Scenario:
    """`sc` with entry i of its tuple field `field_name` changed at `rest` (the entry itself
    when empty; a field of it, or of its Provenanced pantograph, otherwise)."""
    items = getattr(sc, field_name, None) if not field_name.startswith("_") else None
    if not isinstance(items, tuple) or i >= len(items):
        have = len(items) if isinstance(items, tuple) else "no"
        raise InputError(path, value, f"{path}: Scenario has {have} {field_name} entries")
    item: Any = items[i]
    if rest:
        name, _, deeper = rest.partition(".")
        part = getattr(item, name, None) if not name.startswith("_") else None
        if part is None or not hasattr(item, "replace"):
            raise InputError(path, value, f"{path}: {type(item).__name__} has no field "
                             f"{name!r}")
        if not deeper:
            item = item.replace(**{name: value})
        elif isinstance(part, Provenanced):
            try:
                item = item.replace(**{name: part.with_values({deeper: value},
                                                              f"swept ({path})")})
            except InputError as err:
                raise InputError(path, value, f"{path}: {err}") from None
        elif isinstance(part, Scenario):
            item = item.replace(**{name: _set(part, deeper, value)})
        else:
            raise InputError(path, value, f"{path}: {type(part).__name__} has no field "
                             f"{deeper!r}")
    else:
        item = value
    return sc.replace(**{field_name: (*items[:i], item, *items[i + 1:])})


def _get(sc: Scenario, path: str) -> Any:
    """The value at the dotted field `path` of `sc` (``params.speed``,
    ``catenary.contact_wire.tension``, ``trailing[0].spacing``), or None where there is
    none."""
    value: Any = sc
    try:
        path = _train_path(path, None)
    except InputError:
        return None
    for name in path.split("."):
        entry = _ENTRY.fullmatch(name)
        if entry is not None:
            items = getattr(value, entry[1], None)
            i = int(entry[2])
            value = items[i] if isinstance(items, tuple) and i < len(items) else None
        else:
            value = getattr(value, name, None) if not name.startswith("_") else None
    return value


def _label(value: Any, index: int) -> Any:
    """A readable label: numbers and text as they are, objects by their type and index."""
    if isinstance(value, (bool, int, float, str, np.integer, np.floating)):
        return value.item() if isinstance(value, np.generic) else value
    return f"{type(value).__name__}[{index}]"


#: The scenario fields a sweep can set spec by spec (Sweep.specs): their sub-objects check
#: themselves, and no Scenario-level warning depends on them.
_SPEC_HEADS = ("noise", "params")


@dataclass(frozen=True)
class Sweep:
    """The cartesian product of `axes` over `base`: lazy, with ``len()``; yields
    (labels, Scenario) pairs, the last axis varying fastest."""

    base: Scenario
    axes: tuple[tuple[str, tuple[tuple[Any, Any], ...]], ...]

    def __len__(self) -> int:
        return math.prod(len(values) for _, values in self.axes)

    def specs(self) -> Iterator[tuple[Labels, ScenarioSpec]] | None:
        """(labels, spec) pairs, the specs of ``iter(self)``'s scenarios, without building a
        Scenario per point, when every axis sets a field of ``noise`` or ``params``; else None.

        Each point's Noise or PantographParams is still built (and so checked, with its
        plausibility warnings); the rules that join fields (e.g. the noise hold against dt) are
        the core's, which checks every spec when the batch runs and refuses a bad one with the
        same InputError. Nothing a Scenario-level warning looks at (the controller, the fault,
        t_end) changes along such axes. ``batch_metrics`` uses this: building and checking a
        Scenario per point took most of a short-scenario study's time."""
        heads = [name.partition(".")[0] for name, _ in self.axes]
        if self.base.catenary is not None:
            return None
        if not all(h in _SPEC_HEADS and "." in n for h, (n, _) in zip(heads, self.axes,
                                                                        strict=True)):
            return None
        return self._specs(heads)

    def _specs(self, heads: list[str]) -> Iterator[tuple[Labels, ScenarioSpec]]:
        base_spec = self.base.to_core()
        axes = [(name, head, name.partition(".")[2])
                for (name, _), head in zip(self.axes, heads, strict=True)]
        start = {head: getattr(self.base, head) for head in heads}
        fixed: Labels = {"controller": _controller_name(self.base),
                         "noise.seed": self.base.noise.seed}
        for combo in itertools.product(*(values for _, values in self.axes)):
            parts = dict(start)
            labels: Labels = {}
            for (name, head, attr), (label, value) in zip(axes, combo, strict=True):
                parts[head] = parts[head].replace(**{attr: value})
                labels[name] = label
            if "noise" in parts:
                labels.setdefault("controller", fixed["controller"])
                labels.setdefault("noise.seed", parts["noise"].seed)
            else:
                for key, v in fixed.items():
                    labels.setdefault(key, v)
            spec: dict[str, Any] = dict(base_spec)
            for head, part in parts.items():
                spec[head] = part.to_core()
            yield labels, spec  # type: ignore[misc]

    def __iter__(self) -> Iterator[tuple[Labels, Scenario]]:
        names = [name for name, _ in self.axes]
        for combo in itertools.product(*(values for _, values in self.axes)):
            sc = self.base
            labels: Labels = {}
            for name, (label, value) in zip(names, combo, strict=True):
                sc = _set(sc, name, value)
                labels[name] = label
            labels.setdefault("controller", _controller_name(sc))
            labels.setdefault("noise.seed", sc.noise.seed)
            yield labels, sc


def sweep(base: Scenario, axes: Mapping[str, Iterable[Any] | Mapping[str, Any]]) -> Sweep:
    """The cartesian product over dotted field paths, e.g. ``{"params.speed": [50, 100],
    "fault": [FaultProfile.step(10.0, r) for r in (0.2, 0.5)], "noise.seed": range(100)}``.
    An axis may be a dict {label: value} to name its values; objects are otherwise labelled by
    type and index. Every scenario keeps its own explicit seed (``noise.seed``)."""
    if not isinstance(base, Scenario):
        raise InputError("base", base, f"base must be a Scenario, got {type(base).__name__}")
    out = []
    for name, values in axes.items():
        if isinstance(values, Mapping):
            pairs = tuple((label, v) for label, v in values.items())
        else:
            vals = tuple(values)
            pairs = tuple((_label(v, i), v) for i, v in enumerate(vals))
        if not pairs:
            raise InputError(f"axes[{name!r}]", values, f"axis {name!r} has no values")
        _set(base, name, pairs[0][1])  # a bad path is refused now, not mid-study
        out.append((name, pairs))
    return Sweep(base, tuple(out))


@dataclass(frozen=True)
class MonteCarlo:
    """`n` scenarios around `base` with relative spreads: lazy, with ``len()``. Scenario i draws
    from numpy's ``SeedSequence(seed, spawn_key=(i,))`` (the i-th child of
    ``SeedSequence(seed).spawn``): first its noise seed (64 bits), then, on an irregular FE
    catenary, the seed of its irregularity (so each run draws its own wires), then each
    spread's factor in the order given."""

    base: Scenario
    n: int
    seed: int
    spreads: tuple[tuple[str, float], ...]
    distribution: str

    def __len__(self) -> int:
        return self.n

    def __iter__(self) -> Iterator[tuple[Labels, Scenario]]:
        for i in range(self.n):
            yield self.draw(i)

    def draw(self, i: int) -> tuple[Labels, Scenario]:
        """Scenario i, alone (the same whatever else is drawn)."""
        rng = np.random.default_rng(np.random.SeedSequence(self.seed, spawn_key=(i,)))
        noise_seed = int(rng.integers(0, 2**63, dtype=np.int64))
        sc = self.base.replace(noise=self.base.noise.replace(seed=noise_seed))
        labels: Labels = {"run": i, "controller": _controller_name(sc), "noise.seed": noise_seed}
        cat = sc.catenary
        if cat is not None and not cat.irregularity.is_none:
            # An irregular catenary is drawn anew for each run, from the run's own stream.
            irr_seed = int(rng.integers(0, 2**63, dtype=np.int64))
            sc = _set(sc, "catenary.irregularity.seed", irr_seed)
            labels["catenary.irregularity.seed"] = irr_seed
        for path, spread in self.spreads:
            nominal = float(_get(self.base, path))
            factor = (rng.uniform(1.0 - spread, 1.0 + spread) if self.distribution == "uniform"
                      else rng.normal(1.0, spread))
            value = nominal * float(factor)
            sc = _set(sc, path, value)
            labels[path] = value
        return labels, sc


def monte_carlo(base: Scenario, n: int, *, seed: int = 0,
                spreads: Mapping[str, float] | None = None,
                distribution: str = "uniform") -> MonteCarlo:
    """`n` scenarios with their own noise seeds and, for each dotted path in `spreads`, the base
    value times U(1 - s, 1 + s) (``distribution="uniform"``) or N(1, s) (``"normal"``). The
    per-scenario seeds come from one master `seed` through numpy's SeedSequence (see
    ``MonteCarlo``)."""
    if not isinstance(base, Scenario):
        raise InputError("base", base, f"base must be a Scenario, got {type(base).__name__}")
    count = check.integer("n", n, 1)
    master = check.integer("seed", seed, 0)
    if distribution not in ("uniform", "normal"):
        raise InputError("distribution", distribution,
                         f"distribution must be 'uniform' or 'normal', got {distribution!r}")
    pairs = []
    for path, s in (spreads or {}).items():
        spread = check.non_negative(f"spreads[{path!r}]", s)
        if distribution == "uniform" and spread >= 1.0:
            raise InputError(f"spreads[{path!r}]", s, f"a uniform spread must be < 1, got {s!r}")
        if "." not in path or not isinstance(_get(base, path), (int, float)) or isinstance(
                _get(base, path), bool):
            raise InputError(f"spreads[{path!r}]", s, f"{path} is not a number of the scenario")
        pairs.append((path, spread))
    return MonteCarlo(base, count, master, tuple(pairs), distribution)


__all__ = ["BatchMetrics", "MonteCarlo", "Sweep", "Traces", "batch_metrics", "monte_carlo",
           "run_chunk", "sweep"]
