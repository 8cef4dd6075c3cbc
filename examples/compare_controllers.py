"""Compare the adaptive FTC with the passive pantograph, the fixed LMI gain and a PI, over a
small Monte Carlo of noise seeds, in parallel on all cores."""

import numpy as np

import pantors as pt
from pantors.model.paper import paper_design

design = paper_design()
controllers = {
    "adaptive FTC": pt.AdaptiveFtc(design),
    "passive 100 N": pt.Passive(100.0),
    "fixed LMI gain": pt.FixedGain.from_design(design),
    "PI": pt.PI(kp=0.5, ki=5.0, u0=100.0),
}
seeds = range(4)
base = pt.Scenario.paper(t_end=16.0)
scenarios = [base.replace(controller=c, noise=base.noise.replace(seed=s))
             for c in controllers.values() for s in seeds]
results = pt.simulate_batch(scenarios)
print(f"{'controller':16s} {'mean after fault [N]':>22s} {'std [N]':>9s}")
for i, name in enumerate(controllers):
    ms = [r.metrics(12.0, 16.0) for r in results[i * len(seeds):(i + 1) * len(seeds)]]
    print(f"{name:16s} {np.mean([m.mean for m in ms]):22.1f} {np.mean([m.std for m in ms]):9.1f}")
