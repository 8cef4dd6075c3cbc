"""How `batch_metrics` scales from 1 to 2 workers on 64 paper scenarios x 2 s (issue 24's
workload: dt 5e-5 s, noise on, speeds 300-380 km/h, seeds 0-63), from Python, the scenarios
built once. Prints the medians of `--repeats` alternated runs and their ratio, with the CPU.

Run: python benches/batch_workers.py [--repeats 5]
"""

from __future__ import annotations

import argparse
import statistics
import time
import warnings

from compare_peers import cpu_model

import pantors as pt
from pantors.studies.study import batch_metrics


def scenarios(n: int = 64) -> list[pt.Scenario]:
    """The paper scenario cut to 2 s, at n speeds over 300-380 km/h, seed i each."""
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")  # the paper's fault starts at 10 s, after the 2 s
        base = pt.Scenario.paper(t_end=2.0)
        return [base.replace(params=base.params.replace(speed=83.3 + 22.2 * i / n),
                             noise=base.noise.replace(seed=i)) for i in range(n)]


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--repeats", type=int, default=5)
    args = ap.parse_args()
    scs = scenarios()

    def run(workers: int) -> float:
        t = time.perf_counter()
        batch_metrics(scs, (1.0, 2.0), workers=workers, progress=False)
        return time.perf_counter() - t

    run(2)  # warm-up
    times: dict[int, list[float]] = {1: [], 2: []}
    for _ in range(args.repeats):
        for w in (1, 2):
            times[w].append(run(w))
    one, two = statistics.median(times[1]), statistics.median(times[2])
    print(f"{cpu_model()}: 1 worker {one:.3f} s, 2 workers {two:.3f} s, speed-up {one / two:.2f}x")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
