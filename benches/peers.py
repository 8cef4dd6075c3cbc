"""The peers a user would otherwise pick for the lane workload (issue 11), timed in one run.

The workload: the adaptive paper loop (``AdaptiveFtc(paper_design())``, P read at run time),
noise off, dt = 1e-4 s, the paper fault (``FaultProfile.paper()``: rho = 1 until 10 s, so in 2 s
only the bias 20 sin 3t acts; the peers still implement rho(t) piecewise and the bias sinusoids
as the core does), y_r = 100 N, 2 s, scenarios differing in train speed (``--scenarios``,
default 128, spread evenly over 300-380 km/h). x0 is the static operating point
[chi, x1', x2', x1, x2] = [0, 0, 0, y_r / kc0, y_r / kc0 + y_r / k1]: the paper's
[0, 0, 0, 0, 1] makes RK4 at 1e-4 s diverge in 0.2 ms (README), from the operating point
1e-4 s agrees with 1e-5 s to about 1e-3 N of contact force.

Peers, each written the way its own users would write it for speed, each checked against
pantors (the script exits 1 if one disagrees):

* numba: an ``@njit`` (fastmath off) RK4 of the 12-state joined loop (xbar, K1hat, k4hat,
  k5hat) in scalar loops over preallocated arrays (no allocation per step), the time-only terms
  (catenary sine, rho, bias) evaluated once per distinct stage time as the core does; one
  trajectory, and a ``prange`` batch (``parallel=True``) on 1 and 2 threads.
* JAX: ``jit(vmap(scenario))``, each scenario a ``lax.scan`` over the recording samples of an
  inner ``fori_loop`` of RK4 steps, the state a tuple of 12 scalars, float64
  (``jax_enable_x64``); timed after compilation, the compile time reported apart.
* scipy ``solve_ivp`` (RK45, DOP853, and LSODA, which switches to a stiff method) on one
  trajectory, the right-hand side in plain NumPy (``compare_peers.NumpyModel``), noise off so
  the RHS is smooth, rtol 1e-6 (chosen to match pantors' contact force to 1e-3 N).
* pantors itself: ``simulate`` (one), ``batch_metrics`` and ``simulate_batch`` on 1 and 2
  workers.

Agreement: numba and JAX run the same RK4 as pantors, so their final joined states must agree
to 1e-9 (each component's difference over the largest magnitude of that component in the
batch), the mean and std of the contact force over the run to 1e-9 relative and the recorded
contact force to 1e-6 N. solve_ivp must match the recorded contact force to 1e-3 N (the
solve_ivp rows also give their distance to pantors at dt = 1e-5 s, and pantors' own). The
numba kernel is also checked against the independent NumPy reference of the tests
(tests/core/reference_numpy.py) on a short run.

Environment: numba 0.68.1 and jax[cpu] 0.10.2 support NumPy 2.4, so they were installed with
pip into the project's own environment (``pip install -e '.[bench]'``; nothing else changed, no
separate venv). Times are medians of ``--repeats`` runs after a warm-up (``compare_peers.
measure``); the batch variants run round-robin so that load drift hits them alike.

Run: ``python benches/peers.py [--quick] [--write]``; ``--write`` replaces BENCHMARKS.md's
section between ``<!-- lanepeers:begin -->`` and ``<!-- lanepeers:end -->`` (appended when
absent).
"""

from __future__ import annotations

import argparse
import datetime as dt_mod
import importlib.util
import math
import os
import platform
import sys
import time
import warnings
from collections.abc import Callable
from dataclasses import dataclass, field
from pathlib import Path
from types import ModuleType
from typing import Any

import numpy as np
from numpy.typing import NDArray
from scipy.integrate import solve_ivp

import pantors
from pantors.model.paper import paper_design

Array = NDArray[np.float64]
ROOT = Path(__file__).resolve().parent.parent
BEGIN, END = "<!-- lanepeers:begin -->", "<!-- lanepeers:end -->"
HEADING = "## Peers on the lane workload (issue 11)"
SPEEDS_KMH = (300.0, 380.0)
REFERENCE = 100.0  # y_r [N]
N_JOINED = 12  # xbar (5), K1hat (5), k4hat, k5hat
UNROLL = 1  # JAX: RK4 steps per iteration of the inner loop

#: Tolerances of the agreement checks.
TOL_STATE = 1e-9  # final joined state, per component relative to its batch-wide magnitude
TOL_METRIC = 1e-9  # mean and std of F_c, relative
TOL_FORCE_RK4 = 1e-6  # recorded F_c [N] of the same RK4
TOL_FORCE_IVP = 1e-3  # recorded F_c [N], solve_ivp against pantors' RK4
#: solve_ivp: rtol, and compare_peers' per-state atol (set for rtol 1e-8) scaled alike. 1e-6
#: matches pantors to 1e-3 N at less than half the RHS evaluations of 1e-8; 1e-4 does not.
IVP_RTOL = 1e-6
IVP_METHODS = ("RK45", "DOP853", "LSODA")


def _load(name: str, path: Path) -> ModuleType:
    """Imports a file that is not in a package (benches/, tests/)."""
    spec = importlib.util.spec_from_file_location(name, path)
    assert spec is not None and spec.loader is not None
    mod = importlib.util.module_from_spec(spec)
    sys.modules[name] = mod
    spec.loader.exec_module(mod)
    return mod


cp = _load("compare_peers", ROOT / "benches" / "compare_peers.py")
measure = cp.measure
round_robin = cp.round_robin


# ------------------------------------------------------------------------------------------
# The workload, and its constants packed for the compiled peers
# ------------------------------------------------------------------------------------------


def operating_point(p: pantors.PantographParams, y_r: float) -> tuple[float, ...]:
    """Static xbar at contact force y_r with the mean catenary: kc0 x1 = k1 (x2 - x1) = y_r."""
    x1 = y_r / p.kc0
    return (0.0, 0.0, 0.0, x1, x1 + y_r / p.k1)


def lane(n: int, t_end: float, dt: float = 1e-4, record_every: int = 10
         ) -> list[pantors.Scenario]:
    """n scenarios of the lane workload, speeds evenly over SPEEDS_KMH."""
    paper = pantors.PantographParams.paper()
    ctrl = pantors.AdaptiveFtc(paper_design())
    speeds = np.linspace(*SPEEDS_KMH, n) if n > 1 else np.array([SPEEDS_KMH[0]])
    with warnings.catch_warnings():
        # The paper fault's rho starts at 10 s, after a 2 s run: known, and wanted here.
        warnings.simplefilter("ignore", pantors.PlausibilityWarning)
        base = pantors.Scenario(params=paper, fault=pantors.FaultProfile.paper(),
                                noise=pantors.Noise.off(), controller=ctrl,
                                reference=REFERENCE, x0=operating_point(paper, REFERENCE),
                                t_end=t_end, dt=dt, record_every=record_every)
        return [base.replace(params=paper.replace(speed_kmh=float(v))) for v in speeds]


# Layout of the per-scenario parameter row.
M1, B1, K1, M2, B2, KC0, KC1, BC0, BC1 = range(9)
D0 = 9  # delta_1..delta_8 at 9..16
OMEGA, YREF, G1, G2, ETA, RHO0, EPS, BETA, BIAS0, RHO_HOLD, BIAS_HOLD = range(17, 28)
N_PRM = 28


@dataclass
class Packed:
    """The scenarios as arrays: per-scenario rows and what they share."""

    prm: Array  # (n, N_PRM)
    y0: Array  # (n, 12)
    pb1: Array  # P Bbar1 (5)
    gamma: Array  # (5, 5)
    rho_tv: Array  # (2, k): rho's breakpoint times and values
    bias_tv: Array  # (2, k): the piecewise bias's, k = 0 without one
    sins: Array  # (k, 3): amplitude, omega, phase
    dt: float
    n_steps: int
    every: int


def pack(scs: list[pantors.Scenario]) -> Packed:
    """Packs scenarios that share the controller, fault and run settings."""
    first = scs[0]
    ctrl = first.controller
    assert isinstance(ctrl, pantors.AdaptiveFtc)
    for sc in scs:
        assert sc.controller is ctrl and sc.fault == first.fault and sc.noise.power == 0.0
        assert (sc.dt, sc.n_steps, sc.record_every) == (first.dt, first.n_steps,
                                                       first.record_every)
        assert sc.actuator is None
    fl, g = first.fault, ctrl.gains
    rows = []
    for sc in scs:
        p = sc.params
        kc1, bc1, deltas = (0.0, 0.0, (0.0,) * 8) if p.nominal else (p.kc1, p.bc1, p.deltas)
        rows.append([p.m1, p.b1, p.k1, p.m2, p.b2, p.kc0, kc1, p.bc0, bc1, *deltas,
                     2.0 * math.pi * p.speed / p.span_length, sc.reference, g.gamma1,
                     g.gamma2, g.eta, g.rho0, g.epsilon, g.beta, fl.bias_constant,
                     float(fl.rho_interp == "hold"), float(fl.bias_interp == "hold")])
    b_bar1 = np.array([0.0, 0.0, 1.0 / first.params.m2, 0.0, 0.0])
    assert all(sc.params.m2 == first.params.m2 for sc in scs)
    y0 = [[*sc.x0, *ctrl.k1_hat0, ctrl.k4_hat0, ctrl.k5_hat0] for sc in scs]
    return Packed(
        prm=np.array(rows, float), y0=np.array(y0, float), pb1=ctrl.P @ b_bar1,
        gamma=np.array(g.Gamma, float), rho_tv=np.array([fl.rho_times, fl.rho_values], float),
        bias_tv=np.array([fl.bias_times, fl.bias_values], float).reshape(2, -1),
        sins=np.array(fl.bias_sinusoids, float).reshape(-1, 3), dt=first.dt,
        n_steps=first.n_steps, every=first.record_every)


# ------------------------------------------------------------------------------------------
# numba
# ------------------------------------------------------------------------------------------


def numba_kernels() -> tuple[Callable[..., Any], Callable[..., Any]]:
    """(trajectory, batch): the jitted single run and the prange batch."""
    from numba import njit, prange

    jit = njit(fastmath=False, error_model="numpy", cache=False)

    @jit
    def piecewise(t: float, tv: Array, hold: float) -> float:
        """The core's Piecewise::at: held outside, linear (or held) between breakpoints."""
        n = tv.shape[1]
        if n == 0:
            return 0.0
        if math.isnan(t) or t <= tv[0, 0]:
            return tv[1, 0]
        if t >= tv[0, n - 1]:
            return tv[1, n - 1]
        i = 0
        while tv[0, i + 1] <= t:
            i += 1
        if hold != 0.0:
            return tv[1, i]
        w = (t - tv[0, i]) / (tv[0, i + 1] - tv[0, i])
        return tv[1, i] + w * (tv[1, i + 1] - tv[1, i])

    @jit
    def time_terms(t: float, prm: Array, rho_tv: Array, bias_tv: Array,
                   sins: Array) -> tuple[float, float, float, float]:
        """kc(t), bc(t), rho(t), f(t)."""
        sn = math.sin(prm[OMEGA] * t)
        f = prm[BIAS0]
        for j in range(sins.shape[0]):
            f += sins[j, 0] * math.sin(sins[j, 1] * t + sins[j, 2])
        f += piecewise(t, bias_tv, prm[BIAS_HOLD])
        return (prm[KC0] + prm[KC1] * sn, prm[BC0] + prm[BC1] * sn,
                piecewise(t, rho_tv, prm[RHO_HOLD]), f)

    @jit
    def deriv(t: float, y: Array, dy: Array, prm: Array, pb1: Array, gam: Array, kc: float,
              bc: float, rho: float, f: float) -> float:
        """dy = d/dt of the joined state; returns the raw contact force C x."""
        v1, v2, x1, x2 = y[1], y[2], y[3], y[4]
        raw = prm[K1] * (x2 - x1) + prm[B1] * (v2 - v1)
        s = 0.0
        k1x = 0.0
        for j in range(5):
            s += pb1[j] * y[j]
            k1x += y[5 + j] * y[j]
        k4, k5 = y[10], y[11]
        abs_s = abs(s)
        e_t = prm[EPS] * math.exp(-prm[BETA] * t)
        u = k1x + (-s * k4 * k4 / (abs_s * k4 + e_t)) + (-0.5 * prm[ETA] * k5 * s)
        demand = rho * u + f
        dy[0] = prm[YREF] - raw
        dy[1] = ((-bc * v1 - kc * x1 + raw) / prm[M1]
                 + (prm[D0] * v1 + prm[D0 + 1] * v2 + prm[D0 + 2] * x1 + prm[D0 + 3] * x2))
        dy[2] = ((-prm[B2] * v2 - raw + demand) / prm[M2]
                 + (prm[D0 + 4] * v1 + prm[D0 + 5] * v2 + prm[D0 + 6] * x1
                    + prm[D0 + 7] * x2))
        dy[3] = v1
        dy[4] = v2
        rho0 = prm[RHO0]
        for j in range(5):
            gx = 0.0
            for m in range(5):
                gx += gam[j, m] * y[m]
            dy[5 + j] = -gx * s - y[5 + j] * rho0
        g1, g2 = prm[G1], prm[G2]
        dy[10] = g1 * abs_s - 0.5 * g1 * e_t * k4
        dy[11] = -0.5 * g2 * e_t * k5 + 0.5 * g2 * prm[ETA] * s * s
        return raw

    @jit
    def trajectory(prm: Array, pb1: Array, gam: Array, rho_tv: Array, bias_tv: Array,
                   sins: Array, y0: Array, dt: float, n: int, every: int, rec: Array,
                   y: Array) -> tuple[float, float]:
        """RK4 from y0 over n steps into y; F_c every `every` steps into rec (if it has room);
        returns the mean and (population) std of the recorded F_c (Welford)."""
        nj = y0.shape[0]
        k1, k2, k3, k4, tmp = (np.empty(nj), np.empty(nj), np.empty(nj), np.empty(nj),
                               np.empty(nj))
        for i in range(nj):
            y[i] = y0[i]
        half, sixth = 0.5 * dt, dt / 6.0
        last_t = math.nan
        kc = bc = rho = f = 0.0
        count, mean, m2 = 0, 0.0, 0.0
        for k in range(n + 1):
            t = k * dt
            if t != last_t:
                kc, bc, rho, f = time_terms(t, prm, rho_tv, bias_tv, sins)
                last_t = t
            raw = deriv(t, y, k1, prm, pb1, gam, kc, bc, rho, f)
            if k % every == 0:
                fc = max(raw, 0.0)
                if rec.shape[0] > 0:
                    rec[k // every] = fc
                count += 1
                delta = fc - mean
                mean += delta / count
                m2 += delta * (fc - mean)
            if k == n:
                break
            th = t + half
            if th != last_t:
                kc, bc, rho, f = time_terms(th, prm, rho_tv, bias_tv, sins)
                last_t = th
            # The stages are written out, not a helper: a stage function (even with numba's
            # inline="always") made a step 7-13% slower, which would be the peer's cost, not
            # the method's.
            for i in range(nj):
                tmp[i] = y[i] + k1[i] * half
            deriv(th, tmp, k2, prm, pb1, gam, kc, bc, rho, f)
            for i in range(nj):
                tmp[i] = y[i] + k2[i] * half
            deriv(th, tmp, k3, prm, pb1, gam, kc, bc, rho, f)
            te = t + dt
            if te != last_t:
                kc, bc, rho, f = time_terms(te, prm, rho_tv, bias_tv, sins)
                last_t = te
            for i in range(nj):
                tmp[i] = y[i] + k3[i] * dt
            deriv(te, tmp, k4, prm, pb1, gam, kc, bc, rho, f)
            for i in range(nj):
                y[i] = y[i] + (k1[i] + (k2[i] + k3[i]) * 2.0 + k4[i]) * sixth
        return mean, math.sqrt(m2 / count)

    @njit(parallel=True, fastmath=False, error_model="numpy", cache=False)
    def batch(prm: Array, pb1: Array, gam: Array, rho_tv: Array, bias_tv: Array, sins: Array,
              y0: Array, dt: float, n: int, every: int, yout: Array, ms: Array) -> None:
        """trajectory() per scenario, scenarios spread over numba's threads."""
        for i in prange(prm.shape[0]):
            mean, std = trajectory(prm[i], pb1, gam, rho_tv, bias_tv, sins, y0[i], dt, n,
                                   every, np.empty(0), yout[i])
            ms[i, 0] = mean
            ms[i, 1] = std

    return trajectory, batch


@dataclass
class BatchOut:
    """What a batch peer returns: final joined states (n, 12), mean and std of F_c (n, 2)."""

    y: Array
    ms: Array


class NumbaPeer:
    """The numba kernels bound to one packed workload."""

    def __init__(self, pk: Packed) -> None:
        t0 = time.perf_counter()
        self.trajectory, self.batch = numba_kernels()
        self.pk = pk
        self.shared = (pk.pb1, pk.gamma, pk.rho_tv, pk.bias_tv, pk.sins)
        # Compile both (the first call compiles).
        self.single(0)
        t1 = time.perf_counter()
        self.run_batch(1)
        t2 = time.perf_counter()
        self.compile_single, self.compile_batch = t1 - t0, t2 - t1

    def single(self, i: int, pk: Packed | None = None) -> tuple[Array, Array, float, float]:
        """Scenario i of `pk` (default: the workload): (final state, recorded F_c, mean, std)."""
        pk = pk or self.pk
        rec = np.empty(pk.n_steps // pk.every + 1)
        y = np.empty(N_JOINED)
        mean, std = self.trajectory(pk.prm[i], pk.pb1, pk.gamma, pk.rho_tv, pk.bias_tv,
                                    pk.sins, pk.y0[i], pk.dt, pk.n_steps, pk.every, rec, y)
        return y, rec, mean, std

    def run_batch(self, threads: int) -> BatchOut:
        """Every scenario on `threads` numba threads."""
        from numba import set_num_threads

        set_num_threads(threads)
        pk = self.pk
        n = pk.prm.shape[0]
        y, ms = np.empty((n, N_JOINED)), np.empty((n, 2))
        self.batch(pk.prm, *self.shared, pk.y0, pk.dt, pk.n_steps, pk.every, y, ms)
        return BatchOut(y, ms)


# ------------------------------------------------------------------------------------------
# JAX
# ------------------------------------------------------------------------------------------


class JaxPeer:
    """jit(vmap(one scenario)), each a lax.scan over recording samples of fori_loop RK4 steps.

    The shared constants (P Bbar1, Gamma, the fault's breakpoints) are read from the packed
    workload when the function is traced; the per-scenario rows are arguments."""

    def __init__(self, pk: Packed) -> None:
        import jax

        jax.config.update("jax_enable_x64", True)
        import jax.numpy as jnp
        from jax import lax

        self.pk = pk
        pb1 = [float(v) for v in pk.pb1]
        gam = [[float(v) for v in row] for row in pk.gamma]
        rho_t, rho_v = (list(map(float, r)) for r in pk.rho_tv)
        bias_t, bias_v = (list(map(float, r)) for r in pk.bias_tv)
        sins = [tuple(map(float, s)) for s in pk.sins]
        rho_hold, bias_hold = bool(pk.prm[0, RHO_HOLD]), bool(pk.prm[0, BIAS_HOLD])
        dt, every = pk.dt, pk.every
        if pk.n_steps % every:
            raise ValueError("the JAX peer needs n_steps to be a multiple of record_every")
        n_rec = pk.n_steps // every
        half, sixth = 0.5 * dt, dt / 6.0

        def piecewise(t: Any, ts: list[float], vs: list[float], hold: bool) -> Any:
            """Piecewise::at: the segment of the last breakpoint <= t."""
            if not ts:
                return 0.0
            out = jnp.full_like(t, vs[0])
            for i in range(len(ts) - 1):
                if ts[i + 1] > ts[i]:
                    seg = vs[i] if hold else vs[i] + (t - ts[i]) / (ts[i + 1] - ts[i]) * (
                        vs[i + 1] - vs[i])
                    out = jnp.where(t >= ts[i], seg, out)
            out = jnp.where(t >= ts[-1], vs[-1], out)
            return jnp.where(t <= ts[0], vs[0], out)

        def terms(t: Any, p: Any) -> tuple[Any, Any, Any, Any]:
            sn = jnp.sin(p[OMEGA] * t)
            f = p[BIAS0]
            for amp, om, ph in sins:
                f = f + amp * jnp.sin(om * t + ph)
            if bias_t:
                f = f + piecewise(t, bias_t, bias_v, bias_hold)
            return (p[KC0] + p[KC1] * sn, p[BC0] + p[BC1] * sn,
                    piecewise(t, rho_t, rho_v, rho_hold), f)

        def raw_force(y: tuple[Any, ...], p: Any) -> Any:
            return p[K1] * (y[4] - y[3]) + p[B1] * (y[2] - y[1])

        def deriv(t: Any, y: tuple[Any, ...], p: Any, tt: tuple[Any, ...]) -> tuple[Any, ...]:
            kc, bc, rho, f = tt
            v1, v2, x1, x2 = y[1:5]
            raw = raw_force(y, p)
            s = pb1[0] * y[0]
            k1x = y[5] * y[0]
            for j in range(1, 5):
                s = s + pb1[j] * y[j]
                k1x = k1x + y[5 + j] * y[j]
            k4, k5 = y[10], y[11]
            abs_s = jnp.abs(s)
            e_t = p[EPS] * jnp.exp(-p[BETA] * t)
            u = k1x + (-s * k4 * k4 / (abs_s * k4 + e_t)) + (-0.5 * p[ETA] * k5 * s)
            demand = rho * u + f
            d = p[D0:D0 + 8]
            acc1 = ((-bc * v1 - kc * x1 + raw) / p[M1]
                    + (d[0] * v1 + d[1] * v2 + d[2] * x1 + d[3] * x2))
            acc2 = ((-p[B2] * v2 - raw + demand) / p[M2]
                    + (d[4] * v1 + d[5] * v2 + d[6] * x1 + d[7] * x2))
            dk1 = []
            for j in range(5):
                gx = gam[j][0] * y[0]
                for m in range(1, 5):
                    gx = gx + gam[j][m] * y[m]
                dk1.append(-gx * s - y[5 + j] * p[RHO0])
            dk4 = p[G1] * abs_s - 0.5 * p[G1] * e_t * k4
            dk5 = -0.5 * p[G2] * e_t * k5 + 0.5 * p[G2] * p[ETA] * s * s
            return (p[YREF] - raw, acc1, acc2, v1, v2, *dk1, dk4, dk5)

        def axpy(y: tuple[Any, ...], k: tuple[Any, ...], h: float) -> tuple[Any, ...]:
            return tuple(a + b * h for a, b in zip(y, k, strict=True))

        def step(k: Any, y: tuple[Any, ...], p: Any) -> tuple[Any, ...]:
            t = k.astype(jnp.float64) * dt
            th, te = t + half, t + dt
            mid = terms(th, p)
            k1 = deriv(t, y, p, terms(t, p))
            k2 = deriv(th, axpy(y, k1, half), p, mid)
            k3 = deriv(th, axpy(y, k2, half), p, mid)
            k4 = deriv(te, axpy(y, k3, dt), p, terms(te, p))
            return tuple(a + (b1 + (b2 + b3) * 2.0 + b4) * sixth
                         for a, b1, b2, b3, b4 in zip(y, k1, k2, k3, k4, strict=True))

        def scenario(p: Any, y0: Any) -> tuple[Any, Any, Any]:
            y = tuple(y0[i] for i in range(N_JOINED))
            mean = jnp.maximum(raw_force(y, p), 0.0)
            m2 = jnp.zeros_like(mean)

            def sample(carry: Any, r: Any) -> tuple[Any, None]:
                y, mean, m2 = carry
                y = lax.fori_loop(0, every, lambda j, yy: step(r * every + j, yy, p), y,
                                  unroll=UNROLL)
                fc = jnp.maximum(raw_force(y, p), 0.0)
                delta = fc - mean
                mean = mean + delta / (r + 2).astype(jnp.float64)
                return (y, mean, m2 + delta * (fc - mean)), None

            (y, mean, m2), _ = lax.scan(sample, (y, mean, m2), jnp.arange(n_rec))
            return jnp.stack(y), mean, jnp.sqrt(m2 / (n_rec + 1))

        self.jnp = jnp
        fn = jax.jit(jax.vmap(scenario))
        self.args = (jnp.asarray(pk.prm), jnp.asarray(pk.y0))
        t0 = time.perf_counter()
        self.compiled = fn.lower(*self.args).compile()
        self.compile_s = time.perf_counter() - t0

    def run_batch(self) -> BatchOut:
        """Every scenario (compiled function, results copied to NumPy)."""
        y, mean, std = self.compiled(*self.args)
        y.block_until_ready()
        return BatchOut(np.asarray(y), np.column_stack([np.asarray(mean), np.asarray(std)]))


# ------------------------------------------------------------------------------------------
# scipy.solve_ivp and pantors
# ------------------------------------------------------------------------------------------


def scipy_ivp(sc: pantors.Scenario, method: str) -> tuple[Array, Array, int]:
    """solve_ivp on compare_peers' NumPy RHS at IVP_RTOL and its per-state atol; (t, F_c,
    RHS evaluations) on the recording grid."""
    m = cp.NumpyModel(sc)
    t_eval = sc.time_grid()
    sol = solve_ivp(m.rhs, (0.0, sc.t_end), m.y0, method=method, t_eval=t_eval,
                    rtol=IVP_RTOL, atol=m.atol * (IVP_RTOL / cp.RTOL))
    if not sol.success:
        raise RuntimeError(f"solve_ivp {method}: {sol.message}")
    return sol.t, m.force(sol.y.T), int(sol.nfev)


def final_state(r: pantors.SimResult) -> Array:
    """The joined state [xbar, K1hat, k4hat, k5hat] at the last record."""
    return np.r_[r.states[-1], r.k1_hat[-1], r.k4_hat[-1], r.k5_hat[-1]]


def state_diff(a: Array, ref: Array) -> float:
    """max over entries of |a - ref| / (largest |ref| of that component over the rows)."""
    a, ref = np.atleast_2d(a), np.atleast_2d(ref)
    scale = np.max(np.abs(ref), axis=0)
    return float(np.max(np.abs(a - ref) / np.where(scale > 0, scale, 1.0)))


def rel_diff(a: Array, ref: Array) -> float:
    """max |a - ref| / |ref|."""
    return float(np.max(np.abs(np.asarray(a) - ref) / np.abs(ref)))


# ------------------------------------------------------------------------------------------
# The table
# ------------------------------------------------------------------------------------------


@dataclass
class Row:
    """One line of the table."""

    case: str
    tool: str
    cores: int | None  # threads asked for (None: not set by us)
    seconds: float
    steps: int  # scenario-steps
    ref_seconds: float
    agreement: str
    cpu_wall: float | None = None
    note: str = ""
    ok: bool = True

    def cells(self) -> list[str]:
        """Markdown cells."""
        ns = self.seconds / self.steps * 1e9
        if self.cores is not None:
            per_core = f"{ns * self.cores:.4g}"
        else:  # threads not ours to set: CPU time per step instead
            per_core = "-" if self.cpu_wall is None else f"{ns * self.cpu_wall:.4g} (CPU)"
        ratio = self.seconds / self.ref_seconds
        rel = "1 (ref)" if self.tool.startswith("**") else f"{ratio:.3g}x"
        cw = "-" if self.cpu_wall is None else f"{self.cpu_wall:.2f}"
        cores = "?" if self.cores is None else str(self.cores)
        agree = self.agreement if self.ok else f"**FAIL** {self.agreement}"
        return [self.case, self.tool, cores, f"{self.seconds * 1e3:.4g}", f"{ns:.4g}",
                per_core, cw, rel, agree, self.note]


def table(rows: list[Row]) -> str:
    """The markdown table."""
    head = ["case", "tool", "threads", "median [ms]", "ns / scenario-step (wall)",
            "x threads (per core)", "CPU/wall", "time vs pantors", "agreement with pantors",
            "note"]
    lines = ["| " + " | ".join(head) + " |", "|" + "---|" * len(head)]
    lines += ["| " + " | ".join(r.cells()) + " |" for r in rows]
    return "\n".join(lines)


@dataclass
class Checks:
    """The agreement checks that failed."""

    failures: list[str] = field(default_factory=list)

    def check(self, what: str, value: float, tol: float) -> bool:
        """Records a failure when value > tol (or is not finite)."""
        ok = bool(np.isfinite(value) and value <= tol)
        if not ok:
            self.failures.append(f"{what}: {value:.3g} > {tol:g}")
        return ok


def timed_cpu(fn: Callable[[], Any], repeats: int) -> tuple[float, float, Any]:
    """measure() with the median CPU/wall: (median wall [s], CPU/wall, last result)."""
    w, c, o = round_robin({"x": fn}, repeats)
    return w["x"], c["x"], o["x"]


# ------------------------------------------------------------------------------------------
# The cases
# ------------------------------------------------------------------------------------------


def single_case(sc: pantors.Scenario, nb: NumbaPeer, repeats: int, checks: Checks,
                rows: list[Row], with_ivp: bool) -> None:
    """One trajectory: pantors.simulate, numba, and (if with_ivp) solve_ivp."""
    n = sc.n_steps
    name = (f"single, {sc.params.speed_kmh:.0f} km/h, {sc.t_end:g} s @ {sc.dt:g} s "
            f"({n} steps)")
    pk = pack([sc])
    # pantors and numba round-robin, so that load drift hits both alike; single runs are
    # short, so three times the rounds.
    wall, cpu, outs = round_robin({"pt": lambda: pantors.simulate(sc),
                                   "nb": lambda: nb.single(0, pk)}, 3 * repeats)
    ref, t_ref = outs["pt"], wall["pt"]
    assert not ref.diverged, f"pantors diverged at {ref.diverged_at}"
    rows.append(Row(name, "**pantors.simulate**", 1, t_ref, n, t_ref, "-", cpu["pt"]))
    t_nb, c_nb = wall["nb"], cpu["nb"]
    y, rec, _, _ = outs["nb"]
    ds, df = state_diff(y, final_state(ref)), float(np.max(np.abs(rec - ref.contact_force)))
    ok = (checks.check(f"{name} numba final state", ds, TOL_STATE)
          & checks.check(f"{name} numba F_c", df, TOL_FORCE_RK4))
    rows.append(Row(name, "numba @njit RK4", 1, t_nb, n, t_ref,
                    f"state {ds:.1e} rel, F_c {df:.1e} N", c_nb,
                    f"compile {nb.compile_single:.1f} s", ok))
    if not with_ivp:
        return
    fine = pantors.simulate(sc.replace(dt=sc.dt / 10, record_every=sc.record_every * 10))
    own = float(np.max(np.abs(fine.contact_force - ref.contact_force)))
    for method in IVP_METHODS:
        t_s, c_s, (_, f_ivp, nfev) = timed_cpu(lambda m=method: scipy_ivp(sc, m), repeats)
        df = float(np.max(np.abs(f_ivp - ref.contact_force)))
        d_fine = float(np.max(np.abs(f_ivp - fine.contact_force)))
        ok = checks.check(f"{name} solve_ivp {method} F_c", df, TOL_FORCE_IVP)
        rows.append(Row(name, f"solve_ivp {method} (NumPy RHS)", 1, t_s, n, t_ref,
                        f"F_c {df:.1e} N", c_s,
                        f"{nfev} RHS evals; F_c {d_fine:.1e} N from pantors at dt "
                        f"{sc.dt / 10:g} (pantors' own: {own:.1e} N)", ok))


def batch_case(scs: list[pantors.Scenario], nb: NumbaPeer, jx: JaxPeer | None, repeats: int,
               checks: Checks, rows: list[Row]) -> None:
    """The lane: pantors batch_metrics / simulate_batch on 1 and 2 workers, numba prange on 1
    and 2 threads, JAX vmap + scan."""
    n, sc0 = len(scs), scs[0]
    steps = n * sc0.n_steps
    name = (f"batch: {n} speeds {SPEEDS_KMH[0]:.0f}-{SPEEDS_KMH[1]:.0f} km/h x "
            f"{sc0.t_end:g} s @ {sc0.dt:g} s")
    window = (0.0, sc0.t_end)
    variants: dict[str, Callable[[], Any]] = {}
    for w in (1, 2):
        variants[f"bm{w}"] = lambda w=w: pantors.batch_metrics(scs, window, workers=w,
                                                              progress=False)
        variants[f"sb{w}"] = lambda w=w: pantors.simulate_batch(scs, workers=w, progress=False)
        variants[f"nb{w}"] = lambda w=w: nb.run_batch(w)
    if jx is not None:
        variants["jax"] = jx.run_batch
    wall, cpu, outs = round_robin(variants, repeats)

    runs: list[pantors.SimResult] = outs["sb1"]
    assert not any(r.diverged for r in runs), "pantors diverged"
    y_ref = np.array([final_state(r) for r in runs])
    ms_ref = np.array([[row["mean"], row["std"]] for row in outs["bm1"].rows])
    samples = {row["samples"] for row in outs["bm1"].rows}
    assert samples == {sc0.n_records}, f"window holds {samples} samples, not {sc0.n_records}"
    for w in (1, 2):
        ref_t = wall[f"bm{w}"]
        ms = np.array([[row["mean"], row["std"]] for row in outs[f"bm{w}"].rows])
        d = rel_diff(ms, ms_ref)
        ok = checks.check(f"batch_metrics workers={w} vs workers=1", d, 0.0)
        rows.append(Row(name, f"**pantors.batch_metrics, workers={w}**", w, ref_t, steps,
                        ref_t, f"mean/std {d:.1e} rel vs workers=1", cpu[f"bm{w}"],
                        "metrics only (no trace)", ok))
        y = np.array([final_state(r) for r in outs[f"sb{w}"]])
        d = state_diff(y, y_ref)
        ok = checks.check(f"simulate_batch workers={w} vs workers=1", d, 0.0)
        rows.append(Row(name, f"pantors.simulate_batch, workers={w}", w, wall[f"sb{w}"],
                        steps, ref_t, f"state {d:.1e} rel vs workers=1", cpu[f"sb{w}"],
                        f"traces at 1 kHz; vs batch_metrics workers={w}", ok))
    peers = [(f"nb{w}", f"numba prange, {w} thread{'s' * (w > 1)}", w, f"bm{w}",
              f"compile {nb.compile_batch:.1f} s; vs batch_metrics workers={w}")
             for w in (1, 2)]
    if jx is not None:
        peers.append(("jax", "JAX jit(vmap(lax.scan))", None, "bm2",
                      f"compile {jx.compile_s:.1f} s; XLA picks its threads; vs "
                      "batch_metrics workers=2"))
    for key, label, cores, ref_key, note in peers:
        out: BatchOut = outs[key]
        ds, dm = state_diff(out.y, y_ref), rel_diff(out.ms, ms_ref)
        ok = (checks.check(f"{label} final states", ds, TOL_STATE)
              & checks.check(f"{label} mean/std", dm, TOL_METRIC))
        rows.append(Row(name, label, cores, wall[key], steps, wall[ref_key],
                        f"state {ds:.1e} rel, mean/std {dm:.1e} rel", cpu[key], note, ok))


def reference_check(sc: pantors.Scenario, nb: NumbaPeer, checks: Checks) -> str:
    """numba and pantors against the independent NumPy reference of the tests (0.05 s)."""
    ref = _load("reference_numpy", ROOT / "tests" / "core" / "reference_numpy.py")
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", pantors.PlausibilityWarning)
        short = sc.replace(t_end=0.05)
    ctrl = short.controller
    assert isinstance(ctrl, pantors.AdaptiveFtc)
    fl = short.fault
    out = ref.simulate(
        ref.ref_params(short.params),
        ref.RefFault(rho_times=fl.rho_times, rho_values=fl.rho_values,
                     rho_interp=fl.rho_interp, bias_constant=fl.bias_constant,
                     bias_sinusoids=fl.bias_sinusoids, bias_times=fl.bias_times,
                     bias_values=fl.bias_values, bias_interp=fl.bias_interp),
        ref.ref_adaptive(ctrl),
        reference=short.reference, x0=short.x0, t_end=short.t_end, dt=short.dt,
        record_every=short.record_every)
    y_ref = np.r_[out["states"][-1], out["k1_hat"][-1], out["k4_hat"][-1], out["k5_hat"][-1]]
    y_nb = nb.single(0, pack([short]))[0]
    y_pt = final_state(pantors.simulate(short))
    d_nb, d_pt = state_diff(y_nb, y_ref), state_diff(y_pt, y_ref)
    checks.check("numba vs tests/core/reference_numpy.py", d_nb, TOL_STATE)
    return (f"Independent check: after {short.n_steps} steps of the first scenario the final "
            f"joined state of numba differs from tests/core/reference_numpy.py by {d_nb:.1e} "
            f"(relative), pantors' by {d_pt:.1e}.")


def machine() -> str:
    """CPU model, cores and library versions."""
    import jax
    import numba
    import scipy

    cpu = cp.cpu_model()
    return (f"{os.cpu_count()} logical CPUs ({cpu}); Python {platform.python_version()}, "
            f"NumPy {np.__version__}, SciPy {scipy.__version__}, numba {numba.__version__} "
            f"(threading layer {numba.threading_layer()}), JAX {jax.__version__}, "
            f"pantors {pantors.__version__}")


def load() -> str:
    """The 1, 5 and 15 minute load averages."""
    return ", ".join(f"{v:.2f}" for v in os.getloadavg())


def summary(rows: list[Row]) -> str:
    """One paragraph of the headline numbers, from the rows."""
    # The first single case has the solve_ivp rows, the second is the long run.
    short_case, long_case = list(dict.fromkeys(r.case for r in rows
                                               if r.case.startswith("single")))

    def ns(case: str, prefix: str) -> float:
        r = next(r for r in rows if r.case == case and r.tool.strip("*").startswith(prefix))
        return r.seconds / r.steps * 1e9

    batch = next(r.case for r in rows if r.case.startswith("batch"))
    pt_l, nb_l = ns(long_case, "pantors.simulate"), ns(long_case, "numba")
    ivp = min((r for r in rows if r.case == short_case and r.tool.startswith("solve_ivp")),
              key=lambda r: r.seconds)
    parts = [f"Summary: on one trajectory ({long_case.split(', ', 2)[2]}) pantors takes "
             f"{pt_l:.0f} ns per RK4 step and the numba kernel {nb_l:.0f} ns "
             f"({nb_l / pt_l:.2f}x). The fastest solve_ivp ({ivp.tool.split()[1]}) is "
             f"{ivp.seconds / ivp.ref_seconds:.0f}x slower than pantors.simulate on "
             f"{short_case.split(', ', 2)[2]}. Batch, ns per scenario-step (wall): "
             f"pantors.batch_metrics {ns(batch, 'pantors.batch_metrics, workers=1'):.0f} "
             f"(1 worker) / {ns(batch, 'pantors.batch_metrics, workers=2'):.0f} (2), numba "
             f"prange {ns(batch, 'numba prange, 1'):.0f} / {ns(batch, 'numba prange, 2'):.0f}"]
    if any(r.tool.startswith("JAX") for r in rows):
        parts.append(f", JAX {ns(batch, 'JAX'):.0f}")
    return "".join(parts) + "."


def main() -> int:
    """Runs the cases, prints the table, optionally writes it; 1 if a peer disagrees."""
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--write", action="store_true", help="write the section to BENCHMARKS.md")
    ap.add_argument("--quick", action="store_true",
                    help="smoke run: 2 repeats, 16 scenarios, 5 s long run")
    ap.add_argument("--repeats", type=int, default=None, help="timed runs per measurement (5)")
    ap.add_argument("--scenarios", type=int, default=None, help="scenarios in the batch (128)")
    ap.add_argument("--t-end", type=float, default=2.0, help="scenario length [s] (2)")
    ap.add_argument("--long", type=float, default=None,
                    help="length of the long single run [s] (20)")
    ap.add_argument("--no-jax", action="store_true", help="skip the JAX peer")
    args = ap.parse_args()
    repeats = args.repeats or (2 if args.quick else 5)
    n_scen = args.scenarios or (16 if args.quick else 128)
    long_t = args.long or (5.0 if args.quick else 20.0)
    warnings.simplefilter("error", pantors.DivergenceWarning)
    warnings.simplefilter("ignore", pantors.PlausibilityWarning)  # rho's onset after 2 s
    load_before = load()
    t_start = time.perf_counter()
    stamp = dt_mod.datetime.now(dt_mod.UTC).strftime("%Y-%m-%d %H:%M UTC")

    scs = lane(n_scen, args.t_end)
    pk = pack(scs)
    nb = NumbaPeer(pk)
    jx = None if args.no_jax else JaxPeer(pk)
    checks = Checks()
    rows: list[Row] = []
    single_case(scs[0], nb, repeats, checks, rows, with_ivp=True)
    single_case(lane(1, long_t)[0], nb, repeats, checks, rows, with_ivp=False)
    batch_case(scs, nb, jx, repeats, checks, rows)
    ref_line = reference_check(scs[0], nb, checks)
    load_after = load()
    two = [r.cpu_wall for r in rows if r.cores == 2 and r.cpu_wall is not None]
    if two and min(two) < 1.6:
        ref_line += (f"\n\nCaution: the two-thread rows ran at CPU/wall {min(two):.2f}-"
                     f"{max(two):.2f}: other jobs held the second core for part of the run, "
                     f"so those rows do not measure what two cores give.")

    cmd = "python benches/peers.py" + (" --quick" if args.quick else "") + (
        f" --repeats {args.repeats}" if args.repeats else "") + (
        f" --scenarios {args.scenarios}" if args.scenarios else "") + (
        " --no-jax" if args.no_jax else "")
    p0 = scs[0].params
    x0 = ", ".join(f"{v:.6g}" for v in scs[0].x0)
    text = (
        f"{HEADING}\n\n"
        f"Measured {stamp}, `{cmd}`; median of {repeats} runs after a warm-up ({3 * repeats} "
        f"for pantors and numba on one trajectory; the pairs and the batch variants "
        f"round-robin). Load average (1, 5, 15 min) before {load_before}, after {load_after}; "
        f"{machine()}. The machine is shared: read ratios below ~1.5x as about equal.\n\n"
        f"Workload: the adaptive paper loop (`AdaptiveFtc(paper_design())`), paper fault, "
        f"noise off, y_r = {REFERENCE:g} N, x0 = [{x0}] (the static operating point), "
        f"dt = {scs[0].dt:g} s, F_c recorded every {scs[0].record_every} steps; the batch "
        f"has {n_scen} speeds evenly over {SPEEDS_KMH[0]:g}-{SPEEDS_KMH[1]:g} km/h; the single "
        f"runs are at {p0.speed_kmh:g} km/h. ns / scenario-step = median wall time / "
        f"(scenarios x RK4 steps); 'x threads' multiplies it by the threads asked for (the "
        f"cost per core); CPU/wall is process CPU time over wall time. 'time vs pantors' "
        f"divides by the bold pantors row of the same case and thread count. Agreement: "
        f"final joined state (12 values) per component relative to its largest magnitude, "
        f"mean/std of F_c over the run relative, F_c as max abs difference at the recorded "
        f"times; tolerances {TOL_STATE:g} (state), {TOL_METRIC:g} (mean/std), "
        f"{TOL_FORCE_RK4:g} N (F_c of the same RK4), {TOL_FORCE_IVP:g} N (solve_ivp at rtol "
        f"{IVP_RTOL:g}, atol = compare_peers' per-state atol x {IVP_RTOL / cp.RTOL:g}).\n\n"
        f"{table(rows)}\n\n{summary(rows)}\n\n{ref_line}\n")
    print(text)
    print(f"total runtime {time.perf_counter() - t_start:.1f} s")
    if checks.failures:
        print("DISAGREEMENT:\n  " + "\n  ".join(checks.failures), file=sys.stderr)
        return 1
    if args.write:
        cp.write_section(text, BEGIN, END)
        print(f"wrote {ROOT / 'BENCHMARKS.md'}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
