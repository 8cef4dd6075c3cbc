"""Determinism: the same scenario and seed give bit-identical arrays across runs, across
``simulate`` vs ``simulate_batch`` with 1 or 2 workers (and any chunking), and across
record_every at the sample times the recordings share.

Arrays are compared through ``tobytes()``: bit for bit, so -0.0 vs 0.0 or a last-ulp difference
fails. The paper-length noise (power 100, Ts = 0.01 s) makes every channel seed-dependent, and
a different seed is checked to give different arrays, so the comparisons can fail.
"""

from __future__ import annotations

import os

import numpy as np
import pytest

import pantors as pt

ARRAYS = ("time", "states", "contact_force", "contact_force_raw", "u", "delivered", "rho", "bias",
          "omega", "k1_hat", "k4_hat", "k5_hat")
EQUILIBRIUM_X0 = (0.0, 0.0, 0.0, 0.0143, 0.0354)


def _adaptive() -> pt.AdaptiveFtc:
    from pantors.model.paper import paper_design

    return pt.AdaptiveFtc(paper_design())


def _scenarios(record_every: int = 10) -> list[pt.Scenario]:
    """Six 0.5 s scenarios at dt = 1e-4 s: every controller, faults, noise with distinct seeds."""
    fault = pt.FaultProfile(rho_times=(0.0, 0.2, 0.25), rho_values=(1.0, 1.0, 0.3),
                            bias_sinusoids=((20.0, 3.0, 0.0),), bias_times=(0.0, 0.3),
                            bias_values=(0.0, 10.0), bias_interp="hold")
    controllers = [pt.Passive(), pt.PI(),
                   pt.FixedGain(K=np.array([5.0, -50.0, -500.0, 0.0, -1000.0]), u0=100.0),
                   _adaptive(), pt.Passive(uplift=120.0), pt.PI(kp=1.0, ki=10.0)]
    return [pt.Scenario(controller=c, fault=fault,
                        noise=pt.Noise(power=100.0, sample_time=0.01, seed=1000 + i),
                        x0=EQUILIBRIUM_X0, t_end=0.5, dt=1e-4, record_every=record_every)
            for i, c in enumerate(controllers)]


def _assert_identical(a: pt.SimResult, b: pt.SimResult) -> None:
    for name in ARRAYS:
        x, y = getattr(a, name), getattr(b, name)
        assert x.shape == y.shape, name
        assert x.dtype == y.dtype == np.float64, name
        assert x.tobytes() == y.tobytes(), f"{name} differs"
    assert a.diverged == b.diverged and a.diverged_at == b.diverged_at


@pytest.mark.parametrize("index", range(6))
def test_same_scenario_same_bits(index: int) -> None:
    sc = _scenarios()[index]
    first = pt.simulate(sc)
    assert not first.diverged
    _assert_identical(first, pt.simulate(sc))
    # A fresh but equal scenario (rebuilt from scratch) gives the same bits too.
    _assert_identical(first, pt.simulate(_scenarios()[index]))


def test_different_seed_gives_different_arrays() -> None:
    """The comparisons above can fail: the seed reaches every channel."""
    sc = _scenarios()[0]
    a = pt.simulate(sc)
    b = pt.simulate(sc.replace(noise=sc.noise.replace(seed=sc.noise.seed + 1)))
    for name in ("omega", "states", "contact_force"):
        assert getattr(a, name).tobytes() != getattr(b, name).tobytes(), name
    assert a.time.tobytes() == b.time.tobytes()


def test_batch_matches_simulate_for_any_worker_count_and_chunk() -> None:
    scs = _scenarios()
    alone = [pt.simulate(sc) for sc in scs]
    for kwargs in ({"workers": 1}, {"workers": 2}, {"workers": 2, "chunk": 1},
                   {"workers": 1, "chunk": 4}):
        batch = pt.simulate_batch(scs, progress=False, **kwargs)
        assert len(batch) == len(scs)
        for sc, a, b in zip(scs, alone, batch, strict=True):
            assert b.scenario is sc
            _assert_identical(a, b)


def test_batch_of_repeats_is_identical() -> None:
    """The same scenario many times on 2 threads: no shared state between runs."""
    sc = _scenarios()[3]
    ref = pt.simulate(sc)
    for res in pt.simulate_batch([sc] * 8, workers=2, progress=False):
        _assert_identical(ref, res)


@pytest.mark.parametrize("every", [10, 7, 1000])
def test_record_every_agrees_at_shared_times(every: int) -> None:
    fine = [pt.simulate(sc) for sc in _scenarios(record_every=1)]
    coarse = [pt.simulate(sc) for sc in _scenarios(record_every=every)]
    for f, c in zip(fine, coarse, strict=True):
        assert len(c) == c.scenario.n_records
        assert len(c) == len(f.time[::every])
        for name in ARRAYS:
            assert getattr(f, name)[::every].tobytes() == getattr(c, name).tobytes(), name


def test_divergence_is_deterministic_across_record_every_and_workers(
    short_scenario: pt.Scenario, paper_design: pt.LmiDesign,
) -> None:
    """A diverging run stops at the same step however it is recorded or scheduled."""
    base = short_scenario.replace(controller=pt.AdaptiveFtc(paper_design),
                                  noise=pt.Noise(seed=7), record_every=1)
    with pytest.warns(pt.DivergenceWarning):
        runs = [pt.simulate(base), pt.simulate(base.replace(record_every=10)),
                *pt.simulate_batch([base, base], workers=2, progress=False)]
    assert all(r.diverged for r in runs)
    assert len({r.diverged_at for r in runs}) == 1
    _assert_identical(runs[0], runs[2])
    _assert_identical(runs[2], runs[3])
    assert runs[1].time.tobytes() == runs[0].time[::10].tobytes()


def test_recorded_noise_is_the_documented_stream() -> None:
    """omega at step k is held sample k // (Ts / dt) of Noise.samples, bit for bit."""
    sc = _scenarios(record_every=1)[1]
    res = pt.simulate(sc)
    per_sample = round(sc.noise.sample_time / sc.dt)
    held = sc.noise.samples(sc.n_steps // per_sample + 1)
    k = np.arange(len(res))
    assert res.omega.tobytes() == held[k // per_sample].tobytes()


def test_the_same_bits_whatever_maths_variant_the_cpu_picks() -> None:
    """glibc picks its exp (and sin, log) by CPU: FMA/AVX2 variants or plain SSE2. The core's
    loop takes its transcendental terms from libm (the plant's and the faults' sines, and the
    adaptive law's exp through ``Decay::at``), so a run is the same on every x86-64 machine:
    here the glibc variants are switched off for a subprocess, and the saturated, chaotic
    realistic-actuator run must not move by one bit."""
    import subprocess
    import sys

    code = ("import sys, hashlib, pantors as pt\n"
            "sc = pt.Scenario.paper(actuator=pt.Actuator.realistic())\n"
            "r = pt.simulate(sc)\n"
            "print(hashlib.sha256(r.states.tobytes() + r.contact_force.tobytes()).hexdigest())\n")
    env = dict(os.environ, GLIBC_TUNABLES="glibc.cpu.hwcaps=-AVX2,-FMA,-AVX,-AVX512F,-FMA4")
    plain = subprocess.run([sys.executable, "-c", code], check=True, capture_output=True,
                           text=True, env=env).stdout
    here = subprocess.run([sys.executable, "-c", code], check=True, capture_output=True,
                          text=True).stdout
    assert plain == here
