"""How the FE catenary's run time scales with the number of elements (issue 12): one passage
of the bundled 55 m catenary, 10 spans, at 300 km/h, for several element lengths, timed in one
run; writes its table into BENCHMARKS.md.

    python benches/fe_scaling.py
"""

from __future__ import annotations

import os
import sys
import time
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parent))
from compare_peers import machine, write_section  # noqa: E402

from pantors import fe  # noqa: E402

ELEMENT_LENGTHS = (1.0, 0.5, 0.25, 0.125)
SPEED = 300 / 3.6  # m/s
REPEATS = 3


def main() -> None:
    load_before = os.getloadavg()
    settings = fe.run_settings("en50318").to_core()
    rows = []
    for h in ELEMENT_LENGTHS:
        cat = fe.catenary("simple_55m").with_values({"element_length": h}, "fe_scaling.py")
        nodes = fe.static(cat).x.shape[0]
        length = float(fe.static(cat).support_x[-1])
        run = {**settings, "speed": SPEED, "start": 0.0, "distance": length - 27.5}
        times = []
        for _ in range(REPEATS):
            t = time.perf_counter()
            res = fe.simulate(cat, fe.pantograph("en50318_2002"), run)
            times.append(time.perf_counter() - t)
        best = sorted(times)[len(times) // 2]
        dofs = 4 * nodes - 4
        rows.append(f"| {h:g} | {nodes} | {dofs} | {res.steps} | {res.slack_changes} | "
                    f"{best:.2f} | {1e6 * best / res.steps:.0f} | "
                    f"{1e9 * best / (res.steps * dofs):.1f} |")
        print(rows[-1], flush=True)
    load_after = os.getloadavg()
    text = "\n".join([
        "## The FE catenary: run time against the number of elements (issue 12)",
        "",
        f"Measured {time.strftime('%Y-%m-%d %H:%M UTC', time.gmtime())}, `python "
        f"benches/fe_scaling.py`; median of {REPEATS} runs, one core. Load average (1, 5, "
        f"15 min) before {', '.join(f'{v:.2f}' for v in load_before)}, after "
        f"{', '.join(f'{v:.2f}' for v in load_after)}; {machine()}.",
        "",
        "One passage of the two-mass EN 50318 pantograph over the bundled `simple_55m` "
        "catenary, 10 spans (522.5 m), at 300 km/h, dt = "
        f"{settings['dt']:g} s, every step recorded; the Python call included.",
        "",
        "| element length [m] | nodes | unknowns | steps | slack-set changes | time [s] | "
        "µs per step | ns per unknown-step |",
        "|---|---|---|---|---|---|---|---|",
        *rows,
    ])
    write_section(text, "<!-- fescaling:begin -->", "<!-- fescaling:end -->")


if __name__ == "__main__":
    main()
