"""A custom fault: the actuator loses 70 % at 4 s, recovers half of it at 8 s, with a bias
that ramps in; compared with the paper's fault."""

import pantors as pt

fault = pt.FaultProfile.from_breakpoints(
    times=[0.0, 4.0, 4.5, 8.0, 8.5], values=[1.0, 1.0, 0.3, 0.3, 0.65],
    bias_constant=-5.0,                      # N
    bias_sinusoids=((10.0, 2.0, 0.0),),      # 10 N at 2 rad/s
    bias_times=(0.0, 6.0, 7.0), bias_values=(0.0, 0.0, 15.0),  # a 15 N ramp over 6-7 s
)
print("rho at 0, 4.25, 6, 8.25, 10 s:", fault.rho_at([0.0, 4.25, 6.0, 8.25, 10.0]))

base = pt.Scenario.paper(t_end=12.0)
for name, f in (("custom", fault), ("paper", pt.FaultProfile.paper())):
    res = pt.simulate(base.replace(fault=f))
    m = res.metrics(9.0, 12.0)
    print(f"{name:7s} fault: mean {m.mean:6.1f} N, std {m.std:5.1f} N over 9-12 s, "
          f"loss of contact {m.loss_of_contact_pct:.1f} %")
