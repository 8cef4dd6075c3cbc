"""Wall-clock comparison of pantors.simulate with the tools a user would pick instead.

Peers, each on the same scenario as pantors and checked against it (max |F_c| difference at the
shared 1 kHz recording times):

* a hand-rolled fixed-step RK4 in Python, NumPy arrays per step (the obvious baseline);
* scipy.integrate.solve_ivp, RK45 and DOP853 (noise off, so the right-hand side is smooth);
* python-control forced_response / input_output_response and scipy.signal.lsim on the LTI case
  (nominal plant: constant catenary, no deltas; passive uplift, so the loop is open and linear);
* a batch of 64 paper scenarios: simulate_batch on 1 and 2 workers and a Python loop.

Times are medians of ``--repeats`` runs (time.perf_counter) after one warm-up run. Run as
``python benches/compare_peers.py [--write] [--repeats N]``; ``--write`` also writes
BENCHMARKS.md's peer section (between the ``peers:begin``/``peers:end`` markers).
"""

from __future__ import annotations

import argparse
import datetime as dt_mod
import functools
import math
import os
import platform
import statistics
import time
import warnings
from collections.abc import Callable
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np
from numpy.typing import NDArray
from scipy.integrate import solve_ivp

import pantors
from pantors.model.paper import paper_design
from pantors.model.simulate import DivergenceWarning

Array = NDArray[np.float64]
ROOT = Path(__file__).resolve().parent.parent
BEGIN, END = "<!-- peers:begin -->", "<!-- peers:end -->"
RTOL = 1e-8
#: atol per state: chi [N s], velocities [m/s], displacements [m]; 1e-10 m of x2 - x1 is
#: 5e-7 N of contact force. Adaptive estimates get 1e-8.
ATOL_PLANT = np.array([1e-8, 1e-9, 1e-9, 1e-10, 1e-10])
ATOL_CTRL = np.full(7, 1e-8)


# ------------------------------------------------------------------------------------------
# Timing
# ------------------------------------------------------------------------------------------


def measure(fn: Callable[[], Any], repeats: int) -> tuple[float, Any]:
    """Median wall time [s] of `repeats` calls after one warm-up call, and the last result."""
    out = fn()
    times = []
    for _ in range(repeats):
        t0 = time.perf_counter()
        out = fn()
        times.append(time.perf_counter() - t0)
    return statistics.median(times), out


def round_robin(variants: dict[str, Callable[[], Any]], repeats: int
                ) -> tuple[dict[str, float], dict[str, float], dict[str, Any]]:
    """One warm-up round, then `repeats` rounds of every variant: median wall time, median
    process CPU time / wall time and the last result of each."""
    wall: dict[str, list[float]] = {k: [] for k in variants}
    cpu: dict[str, list[float]] = {k: [] for k in variants}
    outs: dict[str, Any] = {}
    for rep in range(repeats + 1):
        for key, fn in variants.items():
            c0, t0 = time.process_time(), time.perf_counter()
            outs[key] = fn()
            t1, c1 = time.perf_counter(), time.process_time()
            if rep > 0:
                wall[key].append(t1 - t0)
                cpu[key].append((c1 - c0) / (t1 - t0))
    return ({k: statistics.median(v) for k, v in wall.items()},
            {k: statistics.median(v) for k, v in cpu.items()}, outs)


@dataclass
class Row:
    """One line of the peer table."""

    case: str
    tool: str
    seconds: float
    steps: int | None
    ref_seconds: float
    max_diff: float | None
    note: str = ""

    def cells(self) -> list[str]:
        """Markdown cells: case, tool, median, steps/s, time vs pantors, agreement, note."""
        rate = f"{self.steps / self.seconds / 1e6:.3g} M" if self.steps else "-"
        ratio = self.seconds / self.ref_seconds
        rel = "1 (ref)" if self.tool.startswith("**pantors") else f"{ratio:.3g}x"
        diff = "-" if self.max_diff is None else f"{self.max_diff:.2g}"
        ms = self.seconds * 1e3
        return [self.case, self.tool, f"{ms:.4g}", rate, rel, diff, self.note]


# ------------------------------------------------------------------------------------------
# The model, written out in NumPy (shared by the RK4 baseline and solve_ivp)
# ------------------------------------------------------------------------------------------


class NumpyModel:
    """Right-hand side of the joined state [xbar, controller states], NumPy per call."""

    def __init__(self, sc: pantors.Scenario) -> None:
        p = sc.params
        mats = pantors.plant_matrices(p)
        d = np.zeros(8) if p.nominal else np.asarray(p.deltas, float)
        kc1, bc1 = (0.0, 0.0) if p.nominal else (p.kc1, p.bc1)
        self.a0 = mats["A"].copy()
        self.a0[0, :] += d[:4]
        self.a0[1, :] += d[4:]
        self.a_sin = np.zeros((4, 4))
        self.a_sin[0, 0] = -bc1 / p.m1
        self.a_sin[0, 2] = -kc1 / p.m1
        self.b1 = mats["B1"].ravel()
        self.c = mats["C"].ravel()
        self.w_span = 2.0 * math.pi * p.speed / p.span_length
        self.fault = sc.fault
        self.sins = np.array(sc.fault.bias_sinusoids, float).reshape(-1, 3)
        self.ref = sc.reference
        self.ctrl = sc.controller
        if isinstance(self.ctrl, pantors.AdaptiveFtc):
            g = self.ctrl.gains
            self.pb1 = self.ctrl.P @ np.array([0.0, 0.0, 1.0 / p.m2, 0.0, 0.0])
            self.gamma, self.g1, self.g2, self.eta = g.Gamma, g.gamma1, g.gamma2, g.eta
            self.rho0, self.eps, self.beta = g.rho0, g.epsilon, g.beta
            ctrl0 = np.r_[self.ctrl.k1_hat0, self.ctrl.k4_hat0, self.ctrl.k5_hat0]
            self.y0 = np.r_[np.asarray(sc.x0, float), ctrl0]
        else:
            self.y0 = np.asarray(sc.x0, float)
        self.atol = ATOL_PLANT if len(self.y0) == 5 else np.r_[ATOL_PLANT, ATOL_CTRL]

    def control(self, t: float, y: Array) -> tuple[float, Array | None]:
        """Commanded u [N] and the controller-state rate."""
        c = self.ctrl
        if isinstance(c, pantors.Passive):
            return c.uplift, None
        if isinstance(c, pantors.FixedGain):
            return float(c.K @ y[:5]) + c.u0, None
        xbar, k1h, k4, k5 = y[:5], y[5:10], y[10], y[11]
        s = float(self.pb1 @ xbar)
        e_t = self.eps * math.exp(-self.beta * t)
        u = float(k1h @ xbar) - s * k4 * k4 / (abs(s) * k4 + e_t) - 0.5 * self.eta * k5 * s
        dz = np.empty(7)
        dz[:5] = -(self.gamma @ xbar) * s - self.rho0 * k1h
        dz[5] = self.g1 * abs(s) - 0.5 * self.g1 * e_t * k4
        dz[6] = -0.5 * self.g2 * e_t * k5 + 0.5 * self.g2 * self.eta * s * s
        return u, dz

    def rhs(self, t: float, y: Array) -> Array:
        """d/dt of the joined state (noise off)."""
        x = y[1:5]
        fl = self.fault
        rho = float(np.interp(t, fl.rho_times, fl.rho_values))
        f = fl.bias_constant + float(np.sum(self.sins[:, 0] * np.sin(self.sins[:, 1] * t
                                                                   + self.sins[:, 2])))
        u, dz = self.control(t, y)
        dx = (self.a0 + math.sin(self.w_span * t) * self.a_sin) @ x + self.b1 * (rho * u + f)
        dy = np.empty_like(y)
        dy[0] = self.ref - self.c @ x
        dy[1:5] = dx
        if dz is not None:
            dy[5:] = dz
        return dy

    def force(self, ys: Array) -> Array:
        """Contact force max(C x, 0) [N] of states (n, >=5)."""
        return np.maximum(ys[:, 1:5] @ self.c, 0.0)


def numpy_rk4(sc: pantors.Scenario) -> tuple[Array, Array]:
    """Classic fixed-step RK4 in a Python loop; returns (recorded times, contact force)."""
    m = NumpyModel(sc)
    f, h, n, every = m.rhs, sc.dt, sc.n_steps, sc.record_every
    y = m.y0.copy()
    rec = [y]
    for k in range(n):
        t = k * h
        k1 = f(t, y)
        k2 = f(t + 0.5 * h, y + 0.5 * h * k1)
        k3 = f(t + 0.5 * h, y + 0.5 * h * k2)
        k4 = f(t + h, y + h * k3)
        y = y + (h / 6.0) * (k1 + 2.0 * k2 + 2.0 * k3 + k4)
        if (k + 1) % every == 0:
            rec.append(y)
    return sc.time_grid(), m.force(np.array(rec))


def scipy_ivp(sc: pantors.Scenario, method: str) -> tuple[Array, Array, int]:
    """solve_ivp at rtol 1e-8 and the per-state atol above; (times, force, RHS evaluations)."""
    m = NumpyModel(sc)
    t_eval = sc.time_grid()
    sol = solve_ivp(m.rhs, (0.0, sc.t_end), m.y0, method=method, t_eval=t_eval, rtol=RTOL,
                    atol=m.atol)
    if not sol.success:
        raise RuntimeError(f"solve_ivp {method}: {sol.message}")
    return sol.t, m.force(sol.y.T), int(sol.nfev)


def pantors_force(sc: pantors.Scenario) -> tuple[Array, Array]:
    """pantors.simulate; (times, contact force)."""
    r = pantors.simulate(sc)
    return r.time, r.contact_force


def max_diff(ref: tuple[Array, Array], other: tuple[Array, ...]) -> float:
    """Max |F_c| difference at shared times [N]."""
    t_ref, f_ref = ref
    t_o, f_o = other[0], other[1]
    if len(t_o) != len(t_ref) or not np.allclose(t_o, t_ref, rtol=0, atol=1e-9):
        raise ValueError("time grids differ")
    return float(np.max(np.abs(f_o - f_ref)))


# ------------------------------------------------------------------------------------------
# LTI peers (nominal plant, passive uplift: xbar' = Abar xbar + Bbar1 (u + f) + e0 y_r)
# ------------------------------------------------------------------------------------------


def lti_system(sc: pantors.Scenario) -> tuple[Array, Array, Array, Array]:
    """(A, B, C, D) with inputs [rho u + f, y_r] and output C x (unclipped contact force)."""
    mats = pantors.plant_matrices(sc.params)
    a = mats["Abar"]
    b = np.column_stack([mats["Bbar1"].ravel(), np.eye(5)[0]])
    c = np.r_[0.0, mats["C"].ravel()].reshape(1, 5)
    return a, b, c, np.zeros((1, 2))


def lti_inputs(sc: pantors.Scenario, t: Array) -> Array:
    """Inputs (2, n) on the grid t."""
    assert isinstance(sc.controller, pantors.Passive)
    u = sc.fault.rho_at(t) * sc.controller.uplift + sc.fault.bias_at(t)
    return np.vstack([u, np.full_like(t, sc.reference)])


def control_forced(sc: pantors.Scenario, grid_dt: float) -> tuple[Array, Array]:
    """control.forced_response (exact discretisation, inputs linear between grid points)."""
    import control

    sys = control.ss(*lti_system(sc))
    t: Array = np.arange(int(round(sc.t_end / grid_dt)) + 1, dtype=float) * grid_dt
    r = control.forced_response(sys, t, lti_inputs(sc, t), X0=np.asarray(sc.x0))
    y: Array = np.maximum(np.asarray(r.outputs, dtype=float).ravel(), 0.0)
    step = int(round(sc.record_every * sc.dt / grid_dt))
    return t[::step], y[::step]


def control_ioresp(sc: pantors.Scenario) -> tuple[Array, Array]:
    """control.input_output_response (solve_ivp RK45 underneath), inputs on the 1 kHz grid."""
    import control

    sys = control.ss(*lti_system(sc))
    t = sc.time_grid()
    r = control.input_output_response(sys, t, lti_inputs(sc, t), X0=np.asarray(sc.x0),
                                      solve_ivp_method="RK45",
                                      solve_ivp_kwargs={"rtol": RTOL, "atol": ATOL_PLANT})
    return t, np.maximum(np.asarray(r.outputs).ravel(), 0.0)


def scipy_lsim(sc: pantors.Scenario) -> tuple[Array, Array]:
    """scipy.signal.lsim on the 1 kHz grid (inputs linear between points)."""
    from scipy.signal import lsim

    a, b, c, d = lti_system(sc)
    t = sc.time_grid()
    _, y, _ = lsim((a, b, c, d), lti_inputs(sc, t).T, t, X0=np.asarray(sc.x0))
    return t, np.maximum(np.asarray(y).ravel(), 0.0)


# ------------------------------------------------------------------------------------------
# The comparison
# ------------------------------------------------------------------------------------------


def single_case(name: str, sc: pantors.Scenario, repeats: int, rows: list[Row]) -> None:
    """pantors, the NumPy RK4 loop and solve_ivp (RK45, DOP853) on one scenario."""
    n = sc.n_steps
    t_ref, ref = measure(lambda: pantors_force(sc), repeats)
    rows.append(Row(name, "**pantors.simulate** (RK4)", t_ref, n, t_ref, None))
    t_np, out = measure(lambda: numpy_rk4(sc), repeats)
    rows.append(Row(name, "NumPy RK4, Python loop", t_np, n, t_ref, max_diff(ref, out)))
    for method in ("RK45", "DOP853"):
        t_s, out = measure(functools.partial(scipy_ivp, sc, method), repeats)
        rows.append(Row(name, f"solve_ivp {method}", t_s, None, t_ref, max_diff(ref, out),
                        f"{out[2]} RHS evals"))


def lti_case(sc: pantors.Scenario, repeats: int, rows: list[Row]) -> None:
    """pantors on the nominal plant against the LTI tools."""
    name = "LTI: nominal plant, passive"
    n = sc.n_steps
    t_ref, ref = measure(lambda: pantors_force(sc), repeats)
    rows.append(Row(name, "**pantors.simulate** (RK4)", t_ref, n, t_ref, None))
    t_c, out = measure(lambda: control_forced(sc, sc.dt), repeats)
    rows.append(Row(name, "control.forced_response, dt grid", t_c, None, t_ref,
                    max_diff(ref, out), "exact (matrix exponential)"))
    t_c, out = measure(lambda: control_forced(sc, sc.dt * sc.record_every), repeats)
    rows.append(Row(name, "control.forced_response, 1 kHz grid", t_c, None, t_ref,
                    max_diff(ref, out), "input linear between points"))
    t_l, out = measure(lambda: scipy_lsim(sc), repeats)
    rows.append(Row(name, "scipy.signal.lsim, 1 kHz grid", t_l, None, t_ref, max_diff(ref, out),
                    "input linear between points"))
    t_i, out = measure(lambda: control_ioresp(sc), repeats)
    rows.append(Row(name, "control.input_output_response", t_i, None, t_ref,
                    max_diff(ref, out), "solve_ivp RK45, input interpolated at 1 kHz"))


def batch_case(n: int, repeats: int, rows: list[Row]) -> None:
    """n paper scenarios (noise seeds 0..n-1): simulate_batch on 1 and 2 workers, a loop.

    The three variants are timed round-robin (one warm-up round, then `repeats` rounds) so that
    load from other jobs drifts over all of them alike; the note gives process CPU time / wall
    time (about 2 when two cores were really used)."""
    # dt pinned at 1e-5 s (PAPER_DT until 0.1.0) so the workload stays the published one.
    base = pantors.Scenario.paper(t_end=2.0, dt=1e-5, record_every=100)
    scs = [base.replace(noise=pantors.Noise(base.noise.power, base.noise.sample_time, seed=i))
           for i in range(n)]
    steps = sum(s.n_steps for s in scs)
    name = f"batch: {n} paper scenarios x 2 s (adaptive, dt 1e-5, noise on)"
    variants: dict[str, Callable[[], list[pantors.SimResult]]] = {
        "**pantors.simulate_batch, workers=1**":
            lambda: pantors.simulate_batch(scs, workers=1, progress=False),
        "pantors.simulate_batch, workers=2":
            lambda: pantors.simulate_batch(scs, workers=2, progress=False),
        "Python loop of pantors.simulate": lambda: [pantors.simulate(s) for s in scs],
    }
    wall, cpu, outs = round_robin(variants, repeats)
    loop = outs["Python loop of pantors.simulate"]
    ref = wall["**pantors.simulate_batch, workers=1**"]
    for key in variants:
        diff = max(float(np.max(np.abs(a.contact_force - b.contact_force)))
                   for a, b in zip(outs[key], loop, strict=True))
        rows.append(Row(name, key, wall[key], steps, ref, diff, f"CPU/wall {cpu[key]:.2f}"))


def cpu_model() -> str:
    """The CPU's model name from /proc/cpuinfo ("unknown" elsewhere)."""
    try:
        for line in Path("/proc/cpuinfo").read_text().splitlines():
            if line.startswith("model name"):
                return line.split(":", 1)[1].strip()
    except OSError:
        pass
    return "unknown"


def machine() -> str:
    """nproc, CPU model, Python and library versions."""
    cpu = cpu_model()
    import control
    import scipy

    load = ", ".join(f"{v:.2f}" for v in os.getloadavg())
    return (f"{os.cpu_count()} logical CPUs ({cpu}), shared with other jobs (load average at "
            f"the end {load}); Python "
            f"{platform.python_version()}, NumPy {np.__version__}, SciPy {scipy.__version__}, "
            f"python-control {control.__version__}")


def table(rows: list[Row]) -> str:
    """The markdown table."""
    head = ["case", "tool", "median [ms]", "steps/s", "time vs ref", "max abs dF_c [N]", "note"]
    lines = ["| " + " | ".join(head) + " |", "|" + "---|" * len(head)]
    lines += ["| " + " | ".join(r.cells()) + " |" for r in rows]
    return "\n".join(lines)


def write_section(text: str, begin: str = BEGIN, end: str = END) -> None:
    """Replaces the section between the markers `begin` and `end` of BENCHMARKS.md (appends it
    when absent)."""
    path = ROOT / "BENCHMARKS.md"
    block = f"{begin}\n{text}\n{end}"
    old = path.read_text() if path.exists() else "# Benchmarks\n"
    if begin in old and end in old:
        new = old[:old.index(begin)] + block + old[old.index(end) + len(end):]
    else:
        new = old.rstrip("\n") + "\n\n" + block + "\n"
    path.write_text(new)


def main() -> None:
    """Runs every case, prints the table, optionally writes it to BENCHMARKS.md."""
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--write", action="store_true", help="write the table to BENCHMARKS.md")
    ap.add_argument("--repeats", type=int, default=5, help="timed runs per measurement")
    ap.add_argument("--batch", type=int, default=64, help="scenarios in the batch case")
    ap.add_argument("--only-batch", action="store_true", help="run only the batch case")
    args = ap.parse_args()
    warnings.simplefilter("ignore", DivergenceWarning)
    t_start = time.perf_counter()

    paper = pantors.PantographParams.paper()
    base = pantors.Scenario(params=paper, fault=pantors.FaultProfile.paper(),
                            noise=pantors.Noise.off(), t_end=2.0, dt=1e-4, record_every=10)
    design = paper_design()
    rows: list[Row] = []
    if args.only_batch:
        batch_case(args.batch, args.repeats, rows)
        print(table(rows))
        print(machine())
        return
    single_case("paper plant, fault, passive, 2 s @ 1e-4", base, args.repeats, rows)
    single_case("paper plant, fault, LMI fixed gain, 2 s @ 1e-4",
                base.replace(controller=pantors.FixedGain.from_design(design)), args.repeats,
                rows)
    # The paper's adaptive run cannot take dt = 1e-4 (RK4 diverges in the first 0.4 ms); dt is
    # pinned at 1e-5 s (PAPER_DT until 0.1.0) so the workload stays the published one, and
    # 0.2 s keeps the Python loop at 20000 steps and includes the stiff start.
    adaptive = pantors.Scenario.paper(noise=pantors.Noise.off(), t_end=0.2, dt=1e-5,
                                      record_every=100)
    single_case("paper adaptive FTC, fault, 0.2 s @ 1e-5", adaptive, args.repeats, rows)
    lti_case(base.replace(params=paper.replace(nominal=True)), args.repeats, rows)
    batch_case(args.batch, args.repeats, rows)

    stamp = dt_mod.datetime.now(dt_mod.UTC).strftime("%Y-%m-%d %H:%M UTC")
    text = (f"Peer comparison ({stamp}; `python benches/compare_peers.py`, median of "
            f"{args.repeats} runs after a warm-up; {machine()}).\n"
            f"All single-trajectory cases record at 1 kHz; noise off except in the batch. "
            f"'time vs ref' = median time / median time of the bold row of its case (> 1: "
            f"slower). solve_ivp: rtol {RTOL:g}, atol 1e-8 (chi), 1e-9 (velocities), "
            f"1e-10 (displacements), 1e-8 (adaptive estimates).\n\n{table(rows)}\n")
    print(text)
    print(f"total runtime {time.perf_counter() - t_start:.1f} s")
    if args.write:
        write_section(text)
        print(f"wrote {ROOT / 'BENCHMARKS.md'}")


if __name__ == "__main__":
    main()
