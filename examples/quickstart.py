"""Quick start: the paper's Section 4 scenario, its metrics before and after the fault, a plot."""

import sys
from pathlib import Path

import pantors as pt
from pantors.reports import plots

out = Path(sys.argv[1]) if len(sys.argv) > 1 else Path("quickstart-out")
out.mkdir(exist_ok=True)

scenario = pt.Scenario.paper()  # adaptive FTC, P from the LMI design (cached), 20 s
result = pt.simulate(scenario)
print("before the fault:", result.metrics(5.0, 10.0))
print("after the fault: ", result.metrics(15.0, 20.0))
fig = plots.plot_contact_force({"adaptive FTC": result}, out / "contact_force.png", t_min=0.5)
fig.axes[0].set_ylim(0, 400)  # every plot returns its Figure, for restyling
plots.save(fig, out / "contact_force.png")
print("wrote", out / "contact_force.png")
