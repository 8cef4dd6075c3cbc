"""Studies at scale: peak memory of 10,000 metrics-only scenarios, the share of a batch of
short scenarios spent outside the Rust core, and 2 workers against 1 (BENCHMARKS.md).

Run: python benches/study_scale.py
"""

import resource
import time

import pantors as pt
from pantors.studies import study as st

inside = 0.0
core_chunk = st.run_chunk


def timed(*args):  # type: ignore[no-untyped-def]
    global inside
    t = time.perf_counter()
    out = core_chunk(*args)
    inside += time.perf_counter() - t
    return out


st.run_chunk = timed
short = pt.Scenario.paper(t_end=0.05, fault=pt.FaultProfile.step(0.02, 0.5))
t = time.perf_counter()
bm = pt.batch_metrics(pt.sweep(short, {"noise.seed": range(10_000)}), (0.01, 0.05),
                      progress=False)
total = time.perf_counter() - t
rss = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024
print(f"10,000 scenarios of 0.05 s, metrics only: {total:.2f} s, peak RSS {rss:.0f} MB, "
      f"{100 * (total - inside) / total:.1f} % outside _core.batch_metrics")

# The same batch with the scenarios built first: what is left outside the core is the
# conversion (specs in, rows out), apart from the generator's cost of building each Scenario.
points = list(pt.sweep(short, {"noise.seed": range(10_000)}))
inside = 0.0
t = time.perf_counter()
pt.batch_metrics(points, (0.01, 0.05), progress=False)
total = time.perf_counter() - t
print(f"the same, scenarios built first: {total:.2f} s, "
      f"{100 * (total - inside) / total:.1f} % outside _core.batch_metrics")
st.run_chunk = core_chunk

runs = list(pt.sweep(pt.Scenario.paper(t_end=2.0), {"noise.seed": range(64)}))
for workers in (1, 2, 1, 2):
    t = time.perf_counter()
    pt.batch_metrics(runs, (1.0, 2.0), workers=workers, progress=False)
    print(f"64 paper runs of 2 s, workers={workers}: {time.perf_counter() - t:.2f} s")
