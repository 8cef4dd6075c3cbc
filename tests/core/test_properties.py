"""Property tests (hypothesis): random valid scenarios run cleanly, random invalid ones are
refused on both layers, and the metrics are self-consistent.

Valid scenarios are short (0.05-0.5 s), with random plant parameters in sane ranges, random rho
breakpoints and bias, noise on or off, and a passive, fixed-gain or PI controller. A run must
never raise; it returns finite arrays on the full time grid, or stops early with a clean
divergence flag (and then still only finite samples). Invalid scenarios are a valid one with
one field corrupted; the Python constructor and the Rust core (fed the corrupted
``to_core()`` dict, bypassing Python) must each raise ValueError, never anything else.
"""

from __future__ import annotations

import dataclasses
import math
import warnings
from collections.abc import Callable
from typing import Any

import numpy as np
import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

import pantors as pt
from pantors import _core

SETTINGS = settings(max_examples=40, deadline=None,
                    suppress_health_check=[HealthCheck.too_slow, HealthCheck.data_too_large])
NAN = float("nan")
INF = float("inf")
ARRAYS = ("time", "states", "contact_force", "contact_force_raw", "u", "delivered", "rho", "bias",
          "omega", "k1_hat", "k4_hat", "k5_hat")


def real(lo: float, hi: float) -> st.SearchStrategy[float]:
    return st.floats(lo, hi, allow_nan=False, allow_infinity=False)


@st.composite
def params(draw: st.DrawFn) -> pt.PantographParams:
    kc0 = draw(real(0.0, 1e4))
    bc0 = draw(real(0.0, 500.0))
    return pt.PantographParams(
        m1=draw(real(1.0, 50.0)), b1=draw(real(0.0, 200.0)), k1=draw(real(100.0, 1e4)),
        m2=draw(real(1.0, 50.0)), b2=draw(real(0.0, 200.0)), kc0=kc0, kc1=draw(real(0.0, kc0)),
        bc0=bc0, bc1=draw(real(0.0, bc0)),
        deltas=tuple(draw(st.lists(real(-2.0, 2.0), min_size=8, max_size=8))),
        speed=draw(real(0.0, 120.0)), span_length=draw(real(20.0, 100.0)),
        nominal=draw(st.booleans()))


def breakpoint_times(n: int) -> st.SearchStrategy[list[float]]:
    return st.lists(real(0.0, 0.5), min_size=n, max_size=n, unique=True).map(sorted)


@st.composite
def faults(draw: st.DrawFn) -> pt.FaultProfile:
    n = draw(st.integers(1, 4))
    bias: dict[str, Any] = {}
    if draw(st.booleans()):
        m = draw(st.integers(1, 3))
        bias = {"bias_times": tuple(draw(breakpoint_times(m))),
                "bias_values": tuple(draw(st.lists(real(-50.0, 50.0), min_size=m, max_size=m))),
                "bias_interp": draw(st.sampled_from(["linear", "hold"]))}
    return pt.FaultProfile(
        rho_times=tuple(draw(breakpoint_times(n))),
        rho_values=tuple(draw(st.lists(real(0.05, 1.0), min_size=n, max_size=n))),
        rho_interp=draw(st.sampled_from(["linear", "hold"])),
        bias_constant=draw(real(-50.0, 50.0)),
        bias_sinusoids=tuple(draw(st.lists(st.tuples(real(-30.0, 30.0), real(0.0, 60.0),
                                                     real(-4.0, 4.0)), max_size=2))),
        **bias)


def controllers() -> st.SearchStrategy[Any]:
    gains = st.tuples(real(-10.0, 10.0), real(-200.0, 200.0), real(-2000.0, 2000.0),
                      real(-1e4, 1e4), real(-1e4, 1e4))
    return st.one_of(
        st.builds(pt.Passive, uplift=real(0.0, 300.0)),
        st.builds(pt.FixedGain, K=gains.map(np.array), u0=real(0.0, 200.0)),
        st.builds(pt.PI, kp=real(0.0, 3.0), ki=real(0.0, 30.0), u0=real(0.0, 200.0)),
    )


@st.composite
def scenarios(draw: st.DrawFn) -> pt.Scenario:
    dt = draw(st.sampled_from([1e-4, 2e-4, 5e-4, 1e-3]))
    steps = draw(st.integers(math.ceil(0.05 / dt), math.floor(0.5 / dt)))
    noise = pt.Noise.off()
    if draw(st.booleans()):
        noise = pt.Noise(power=draw(real(0.0, 200.0)), sample_time=dt * draw(st.integers(1, 100)),
                         seed=draw(st.integers(0, 2**64 - 1)))
    x0 = (draw(real(-1.0, 1.0)), draw(real(-1.0, 1.0)), draw(real(-1.0, 1.0)),
          draw(real(-0.1, 0.1)), draw(real(-0.1, 0.1)))
    return pt.Scenario(params=draw(params()), fault=draw(faults()), noise=noise,
                       controller=draw(controllers()), reference=draw(real(0.0, 200.0)), x0=x0,
                       t_end=steps * dt, dt=dt, record_every=draw(st.integers(1, 50)))


def check_metrics(m: pt.Metrics) -> None:
    assert m.min <= m.mean <= m.max
    assert m.stat_min <= m.mean <= m.stat_max
    assert 0.0 <= m.loss_of_contact_pct <= 100.0
    assert m.rms_error >= 0.0 and m.std >= 0.0 and m.iae >= 0.0
    assert all(math.isfinite(v) for v in (m.mean, m.std, m.min, m.max, m.rms_error, m.iae))


@SETTINGS
@given(sc=scenarios(), t_frac=real(0.0, 1.0))
def test_valid_scenarios_run_cleanly(sc: pt.Scenario, t_frac: float) -> None:
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        res = pt.simulate(sc)
    n = len(res)
    assert 1 <= n <= sc.n_records
    for name in ARRAYS:
        arr = getattr(res, name)
        assert arr.shape[0] == n, name
        assert np.all(np.isfinite(arr)), f"{name} has non-finite values"
    assert res.states.shape == (n, 5) and res.omega.shape == (n, 2) and res.k1_hat.shape == (n, 5)
    assert np.all((res.rho > 0.0) & (res.rho <= 1.0))
    np.testing.assert_allclose(res.delivered, res.rho * res.u + res.bias, rtol=1e-12, atol=1e-9)
    diverged = [w for w in caught if issubclass(w.category, pt.DivergenceWarning)]
    if res.diverged:
        assert res.diverged_at is not None and len(diverged) == 1
        assert 0.0 < res.diverged_at <= sc.t_end * (1 + 1e-12)
        k = res.diverged_at / sc.dt
        assert k == pytest.approx(round(k), abs=1e-6)
        assert res.time[-1] < res.diverged_at
        assert np.max(np.abs(res.states[:, 3:])) <= sc.divergence_bound
    else:
        assert res.diverged_at is None and not diverged
        assert n == sc.n_records
        assert res.time.tobytes() == sc.time_grid().tobytes()
    check_metrics(res.metrics())
    t_from = float(res.time[-1]) * t_frac
    sub = res.metrics(t_from)
    check_metrics(sub)
    assert sub.samples == int(np.count_nonzero(res.time >= t_from))


@SETTINGS
@given(force=st.one_of(
    st.lists(real(0.0, 1e6), min_size=1, max_size=200),
    st.tuples(real(0.0, 1e6), st.integers(1, 200)).map(lambda c: [c[0]] * c[1]),
), reference=real(-1e3, 1e3))
def test_metrics_consistent_on_any_finite_force(force: list[float], reference: float) -> None:
    """Constant arrays included: a naive sum / n can leave [min, max] by an ulp."""
    time = [0.001 * i for i in range(len(force))]
    raw = [f - 1.0 for f in force]
    zeros = [0.0] * len(force)
    m = pt.Metrics(t_from=0.0, t_to=time[-1],
                   **_core.metrics(time, force, raw, reference, 0.0, time[-1]),
                   **_core.effort(time, zeros, zeros, [False] * len(force), 0.0, time[-1]))
    check_metrics(m)
    assert m.samples == len(force)
    assert m.loss_of_contact_pct == pytest.approx(100.0 * np.mean(np.array(raw) <= 0.0))
    np.testing.assert_allclose(m.std, np.std(force), rtol=1e-9, atol=1e-9 * max(force))


# --- Invalid scenarios ---------------------------------------------------------------------------

BAD = st.sampled_from([NAN, INF, -INF])
NON_POSITIVE = st.floats(max_value=0.0) | BAD
NEGATIVE = st.floats(max_value=-1e-300) | BAD

Corruption = tuple[Callable[[pt.Scenario, Any], object], Callable[[dict[str, Any], Any], None]]


def _params_field(name: str) -> Corruption:
    return (lambda sc, v: sc.replace(params=dataclasses.replace(sc.params, **{name: v})),
            lambda d, v: d["params"].__setitem__(name, v))


def _top_field(name: str) -> Corruption:
    return (lambda sc, v: sc.replace(**{name: v}), lambda d, v: d.__setitem__(name, v))


def _rho_value(sc: pt.Scenario, v: float) -> tuple[float, ...]:
    vals = list(sc.fault.rho_values)
    vals[-1] = v
    return tuple(vals)


def _dup_times(times: tuple[float, ...]) -> tuple[float, ...]:
    # The last time given three times: twice is an exact step, three times is refused.
    return (*times, times[-1], times[-1])


def _noise_core(d: dict[str, Any], v: float) -> None:
    d["noise"].update(power=100.0, sample_time=v)


CORRUPTIONS: dict[str, tuple[Corruption, Callable[[pt.Scenario], st.SearchStrategy[Any]]]] = {
    **{f"params.{n}": (_params_field(n), lambda sc: NON_POSITIVE)
       for n in ("m1", "m2", "span_length")},
    **{f"params.{n}": (_params_field(n), lambda sc: NEGATIVE)
       for n in ("b1", "k1", "b2", "kc0", "kc1", "bc0", "bc1", "speed")},
    "params.deltas": (_params_field("deltas"),
                      lambda sc: st.lists(BAD, min_size=8, max_size=8)
                      | st.lists(real(-1, 1), max_size=12).filter(lambda x: len(x) != 8)),
    "dt": (_top_field("dt"), lambda sc: NON_POSITIVE | real(sc.t_end * 1.001, sc.t_end * 100)),
    "t_end": (_top_field("t_end"), lambda sc: NON_POSITIVE),
    "t_end.fraction": (_top_field("t_end"),
                       lambda sc: real(0.1, 0.9).map(lambda f: (sc.n_steps + f) * sc.dt)),
    "record_every": (_top_field("record_every"),
                     lambda sc: st.integers(max_value=0) | st.floats(1.0, 100.0)),
    "reference": (_top_field("reference"), lambda sc: BAD),
    "divergence_bound": (_top_field("divergence_bound"), lambda sc: NON_POSITIVE),
    "x0": (_top_field("x0"), lambda sc: st.lists(real(-1, 1), max_size=9).filter(
        lambda x: len(x) != 5) | st.lists(BAD, min_size=5, max_size=5)),
    "max_output_bytes": (_top_field("max_output_bytes"),
                         lambda sc: st.integers(1, sc.output_bytes - 1)),
    "noise.power": ((lambda sc, v: pt.Noise(power=v), lambda d, v: d["noise"].__setitem__(
        "power", v)), lambda sc: NEGATIVE),
    "noise.sample_time": ((lambda sc, v: sc.replace(noise=pt.Noise(sample_time=v)), _noise_core),
                          lambda sc: NON_POSITIVE | st.tuples(st.integers(1, 50), real(
                              0.01, 0.99)).map(lambda c: (c[0] + c[1]) * sc.dt)),
    "fault.rho_values": ((lambda sc, v: sc.fault.replace(rho_values=_rho_value(sc, v)),
                          lambda d, v: d["fault"].__setitem__(
                              "rho_values", (*d["fault"]["rho_values"][:-1], v))),
                         lambda sc: st.floats(max_value=0.0) | st.floats(min_value=1.0,
                                                                         exclude_min=True)),
    "fault.rho_times": ((lambda sc, v: sc.fault.replace(rho_times=v, rho_values=(1.0,) * len(v)),
                         lambda d, v: d["fault"].update(rho_times=list(v),
                                                        rho_values=[1.0] * len(v))),
                        lambda sc: st.just(_dup_times(sc.fault.rho_times))
                        | st.just(tuple(reversed(sc.fault.rho_times + (1.0,))))
                        | st.lists(BAD, min_size=1, max_size=3).map(tuple)),
    "fault.bias_constant": ((lambda sc, v: sc.fault.replace(bias_constant=v),
                             lambda d, v: d["fault"].__setitem__("bias_constant", v)),
                            lambda sc: BAD),
    "controller.pi": ((lambda sc, v: pt.PI(kp=v[0], ki=v[1]),
                       lambda d, v: d.__setitem__("controller", {"kind": "pi", "kp": v[0],
                                                                 "ki": v[1], "u0": 0.0})),
                      lambda sc: st.tuples(NEGATIVE, real(0, 1)) | st.tuples(real(0, 1), NEGATIVE)),
    "controller.K": ((lambda sc, v: pt.FixedGain(K=v),
                      lambda d, v: d.__setitem__("controller", {"kind": "fixed_gain", "K": v,
                                                                "u0": 0.0})),
                     lambda sc: st.lists(real(-1, 1), max_size=9).filter(lambda x: len(x) != 5)
                     | st.lists(BAD, min_size=5, max_size=5)),
}


def _raises_value_error(fn: Callable[[], object]) -> str:
    try:
        fn()
    except ValueError as err:
        return str(err)
    except BaseException as err:  # noqa: BLE001 - a PanicException (BaseException) must fail
        if isinstance(err, (KeyboardInterrupt, SystemExit)):
            raise
        pytest.fail(f"expected ValueError, got {type(err).__name__}: {err}")
    pytest.fail("accepted, but should have been refused")


@SETTINGS
@given(sc=scenarios(), data=st.data())
def test_invalid_scenarios_always_refused(sc: pt.Scenario, data: st.DataObject) -> None:
    name = data.draw(st.sampled_from(sorted(CORRUPTIONS)), label="corruption")
    (py, core), values = CORRUPTIONS[name]
    value = data.draw(values(sc), label="value")
    assert _raises_value_error(lambda: py(sc, value))
    spec = sc.to_core()
    _core.check_scenario(spec)  # valid before the corruption
    core(spec, value)
    assert _raises_value_error(lambda: _core.check_scenario(spec))
