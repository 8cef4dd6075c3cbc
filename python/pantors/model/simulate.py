"""Running scenarios: one, or many in parallel with a progress bar."""

from __future__ import annotations

import os
import warnings
from collections.abc import Iterable, Sequence

from .. import _checks as check
from .. import _core
from ..errors import BatchInterrupted, InputError, batch_warnings
from .results import SimResult
from .scenario import Scenario

#: Most worker threads simulate_batch starts (each costs a thread stack), the core's.
MAX_WORKERS: int = _core.MAX_WORKERS


class DivergenceWarning(RuntimeWarning):
    """A run stopped because its state became non-finite or left its bounds."""


#: A run that diverges within this many steps is most likely RK4 going unstable at the start.
EARLY_DIVERGENCE_STEPS = 100


def _warn_if_diverged(res: SimResult, label: str = "") -> SimResult:
    if res.diverged and res.diverged_at is not None:
        sc = res.scenario
        steps = round(res.diverged_at / sc.dt)
        hint = ""
        if steps <= EARLY_DIVERGENCE_STEPS:
            hint = (f". It blew up within {steps} steps: RK4 at dt = {sc.dt:g} s is most likely "
                    "unstable for this start (a stiff controller, e.g. adaptive laws on a design "
                    "near its LMI's feasibility limit, or a start far from the operating "
                    "point): try a smaller dt or an x0 near the operating point")
        warnings.warn(f"simulation{label} diverged at t = {res.diverged_at:.6g} s (state not "
                      f"finite or |x1|, |x2| > {sc.divergence_bound} m); the result stops there"
                      f"{hint}", DivergenceWarning, stacklevel=3)
    return res


def simulate(scenario: Scenario) -> SimResult:
    """Runs one scenario in the Rust core (GIL released) and returns its recorded result."""
    if not isinstance(scenario, Scenario):
        raise InputError("scenario", scenario,
                         f"scenario must be a Scenario, got {type(scenario).__name__}")
    return _warn_if_diverged(SimResult.from_core(_core.simulate(scenario.to_core()), scenario))


def default_workers() -> int:
    """One worker per core this process may use."""
    try:
        return max(1, len(os.sched_getaffinity(0)))
    except AttributeError:  # pragma: no cover - not on Linux
        return max(1, os.cpu_count() or 1)


def simulate_batch(scenarios: Sequence[Scenario], *, workers: int | None = None,
                   progress: bool = True, chunk: int | None = None) -> list[SimResult]:
    """Runs many scenarios on `workers` threads (default: all cores) in the Rust core.

    Results are in input order and do not depend on `workers` (each scenario carries its own
    seed). A diverged scenario is marked (``diverged``) and the rest go on. `progress` shows a
    tqdm bar over chunks of `chunk` scenarios (default: 4 per worker).

    Ctrl-C stops the batch within about 0.1 s and raises ``BatchInterrupted`` (a
    KeyboardInterrupt) whose ``.results`` holds every run that had finished (None for the rest).
    """
    if isinstance(scenarios, Scenario):
        raise InputError("scenarios", scenarios, "scenarios must be a sequence of Scenario, got "
                         "one Scenario (use simulate, or pass [scenario])")
    if isinstance(scenarios, (str, bytes, dict)) or not isinstance(scenarios, Iterable):
        raise InputError("scenarios", scenarios,
                         f"scenarios must be a sequence of Scenario, got {scenarios!r}")
    items: list[Scenario] = []
    with batch_warnings() as findings:  # scenarios built lazily: one summary per kind
        for i, sc in enumerate(scenarios):
            if not isinstance(sc, Scenario):
                raise InputError(f"scenarios[{i}]", sc,
                                 f"scenarios[{i}] must be a Scenario, got {type(sc).__name__}")
            items.append(sc)
            findings.next_scenario()
    n_workers = default_workers() if workers is None else check.integer(
        "workers", workers, 1, MAX_WORKERS)
    size = 4 * n_workers if chunk is None else check.integer("chunk", chunk, 1)
    specs = [sc.to_core() for sc in items]
    results: list[SimResult] = []
    bar = None
    if progress and len(items) > size:
        from tqdm.auto import tqdm

        bar = tqdm(total=len(items), unit="scenario", desc="pantors batch")
    try:
        for start in range(0, len(items), size):
            try:
                raws = _core.simulate_batch(specs[start:start + size], n_workers)
            except KeyboardInterrupt as exc:
                partial = getattr(exc, "partial_results", [])
                done = [None if raw is None else SimResult.from_core(raw, items[start + j])
                        for j, raw in enumerate(partial)]
                finished: list[SimResult | None] = [*results, *done]
                finished += [None] * (len(items) - len(finished))
                raise BatchInterrupted(finished) from exc
            results.extend(SimResult.from_core(raw, items[start + j])
                           for j, raw in enumerate(raws))
            if bar is not None:
                bar.update(len(raws))
    except KeyboardInterrupt as exc:
        if isinstance(exc, BatchInterrupted):
            raise
        # Ctrl-C between two chunks, in Python: the finished chunks are kept all the same.
        raise BatchInterrupted([*results, *[None] * (len(items) - len(results))]) from exc
    finally:
        if bar is not None:
            bar.close()
    diverged = [i for i, r in enumerate(results) if r.diverged]
    if diverged:
        warnings.warn(f"{len(diverged)} of {len(results)} scenarios diverged (indices "
                      f"{diverged[:10]}{'...' if len(diverged) > 10 else ''})", DivergenceWarning,
                      stacklevel=2)
    return results
