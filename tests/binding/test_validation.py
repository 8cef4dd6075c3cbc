"""Every public entry point refuses bad input with an InputError naming the field and the value.

The tests match the error's ``field`` exactly (the same dotted path from the dataclasses and from
the core) and check that the message shows the value; they do not match the wording. Two entry
layers are tested: the Python dataclasses and functions, and the Rust core directly
(``pantors._core``) with hand-corrupted ``Scenario(...).to_core()`` dicts. A pyo3 PanicException
derives from BaseException, not ValueError: ``refused`` fails the test on it (and on any other
exception type), so a Rust panic can never pass for a refusal. Divergence handling (a run that
blows up stops cleanly and is flagged) is tested at the end.
"""

from __future__ import annotations

import copy
import math
import warnings
from collections.abc import Callable, Iterator
from typing import Any

import numpy as np
import pytest

import pantors as pt
from pantors import _core

NAN = float("nan")
INF = float("inf")


def refused(fn: Callable[[], object], field: str, *shown: str) -> str:
    """Runs fn, which must raise InputError about exactly `field`, with each of `shown` (the
    value, or a count) in its message; returns the message."""
    try:
        fn()
    except pt.InputError as err:
        msg = str(err)
        assert err.field == field, f"field {err.field!r}, expected {field!r} ({msg!r})"
        for frag in shown:  # nan or NaN: the value matters, not how it is spelt
            assert frag.lower() in msg.lower(), f"{frag!r} not in the message {msg!r}"
        return msg
    except BaseException as err:  # noqa: BLE001 - a PanicException (BaseException) must fail
        if isinstance(err, (KeyboardInterrupt, SystemExit)):
            raise
        pytest.fail(f"expected ValueError, got {type(err).__module__}.{type(err).__name__}: {err}")
    pytest.fail(f"accepted, but should have been refused (expected {field})")


def refused_within(fn: Callable[[], object], path: str) -> None:
    """Refused about `path` itself or one of its entries (a vector's bad item: `x0[1]`)."""
    try:
        fn()
    except pt.InputError as err:
        assert err.field == path or err.field.startswith((path + "[", path + ".")), (
            f"field {err.field!r}, expected {path!r} or an entry of it ({err})")
        return
    pytest.fail(f"accepted, but should have been refused ({path})")


# --- Python layer: the dataclasses --------------------------------------------------------------

PARAMS_CASES = [
    ({"m1": 0.0}, "params.m1", "0.0"),
    ({"m1": -12.0}, "params.m1", "-12.0"),
    ({"m2": 0}, "params.m2", "0"),
    ({"m1": NAN}, "params.m1", "nan"),
    ({"m2": INF}, "params.m2", "inf"),
    ({"k1": -1.0}, "params.k1", "-1.0"),
    ({"b1": -0.5}, "params.b1", "-0.5"),
    ({"b2": -70.0}, "params.b2", "-70.0"),
    ({"kc0": -7000.0}, "params.kc0", "-7000.0"),
    ({"kc1": NAN}, "params.kc1", "nan"),
    ({"bc0": -1.0}, "params.bc0", "-1.0"),
    ({"bc1": -INF}, "params.bc1", "-inf"),
    ({"speed": -100.0}, "params.speed", "-100.0"),
    ({"span_length": 0.0}, "params.span_length", "0.0"),
    ({"m1": "heavy"}, "params.m1", "'heavy'"),
    ({"m1": True}, "params.m1", "True"),
    ({"m1": None}, "params.m1", "None"),
    ({"deltas": (1.0,) * 7}, "params.deltas", "7"),
    ({"deltas": (1.0, 1.0, 1.0, NAN, 1.0, 1.0, 1.0, 1.0)}, "params.deltas[3]", "nan"),
    ({"deltas": None}, "params.deltas", "None"),
    ({"deltas": "abcdefgh"}, "params.deltas", "'abcdefgh'"),
    ({"nominal": 1}, "params.nominal", "1"),
    ({"speed": 1e300, "span_length": 1e-10}, "params.speed / params.span_length", "inf"),
]


@pytest.mark.parametrize(("changes", "field", "value"), PARAMS_CASES)
def test_params_refused(changes: dict[str, Any], field: str, value: str) -> None:
    refused(lambda: pt.PantographParams(**changes), field, value)


FAULT_CASES = [
    ({"rho_values": (1.5,)}, "fault.rho_values[0]", "1.5"),
    ({"rho_values": (0.0,)}, "fault.rho_values[0]", "0.0"),
    ({"rho_values": (-0.2,)}, "fault.rho_values[0]", "-0.2"),
    ({"rho_values": (NAN,)}, "fault.rho_values[0]", "NaN"),
    ({"rho_times": (INF,)}, "fault.rho_times[0]", "inf"),
    ({"rho_times": (0.0, 1.0, 1.0, 1.0), "rho_values": (1.0, 0.5, 0.4, 0.3)},
     "fault.rho_times[3]", "third"),
    ({"rho_times": (0.0, 2.0, 1.0), "rho_values": (1.0, 0.5, 0.4)}, "fault.rho_times[2]",
     "1.0 after 2.0"),
    ({"rho_times": (0.0, 1.0), "rho_values": (1.0,)}, "fault.rho_values", "(2), got 1"),
    ({"rho_times": (), "rho_values": ()}, "fault.rho_times", "got 0"),
    ({"rho_times": None}, "fault.rho_times", "None"),
    ({"bias_constant": NAN}, "fault.bias_constant", "NaN"),
    ({"bias_constant": "x"}, "fault.bias_constant", "'x'"),
    ({"bias_sinusoids": ((20.0, 3.0),)}, "fault.bias_sinusoids[0]", "3 entries, got 2"),
    ({"bias_sinusoids": ((20.0, INF, 0.0),)}, "fault.bias_sinusoids[0].omega", "inf"),
    ({"bias_sinusoids": (5,)}, "fault.bias_sinusoids[0]", "5"),
    ({"bias_times": (0.0, 0.0, 0.0), "bias_values": (1.0, 2.0, 3.0)}, "fault.bias_times[2]",
     "third"),
    ({"bias_times": (0.0,), "bias_values": (-INF,)}, "fault.bias_values[0]", "-inf"),
    ({"bias_times": (0.0, 1.0), "bias_values": (1.0,)}, "fault.bias_values", "(2), got 1"),
    ({"bias_values": (1.0,)}, "fault.bias_times", "got 0"),
    ({"rho_interp": "cubic"}, "fault.rho_interp", "'cubic'"),
    ({"bias_interp": None}, "fault.bias_interp", "None"),
]


@pytest.mark.parametrize(("changes", "field", "value"), FAULT_CASES)
def test_fault_refused(changes: dict[str, Any], field: str, value: str) -> None:
    refused(lambda: pt.FaultProfile(**changes), field, value)


def test_fault_constructors_refused() -> None:
    refused(lambda: pt.FaultProfile.step(-1.0, 0.5), "fault.t_fault", "-1.0")
    refused(lambda: pt.FaultProfile.step(1.0, 2.0), "fault.rho_values[1]", "2.0")
    refused(lambda: pt.FaultProfile.constant(0.0), "fault.rho_values[0]", "0.0")
    refused(lambda: pt.FaultProfile.from_breakpoints([0.0, 1.0, 0.5], [1.0, 0.5, 0.5]),
            "fault.rho_times[2]", "must not decrease")


NOISE_CASES = [
    ({"power": -1.0}, "noise.power", "-1.0"),
    ({"power": NAN}, "noise.power", "NaN"),
    ({"sample_time": 0.0}, "noise.sample_time", "0.0"),
    ({"sample_time": -0.01}, "noise.sample_time", "-0.01"),
    ({"sample_time": INF}, "noise.sample_time", "inf"),
    ({"seed": -1}, "noise.seed", "-1"),
    ({"seed": 1.5}, "noise.seed", "1.5"),
    ({"seed": 2**64}, "noise.seed", str(2**64)),
    ({"seed": True}, "noise.seed", "True"),
    ({"power": 1e300, "sample_time": 1e-10}, "noise.power / noise.sample_time", "inf"),
]


@pytest.mark.parametrize(("changes", "field", "value"), NOISE_CASES)
def test_noise_refused(changes: dict[str, Any], field: str, value: str) -> None:
    refused(lambda: pt.Noise(**changes), field, value)


def test_noise_samples_refused() -> None:
    noise = pt.Noise()
    refused(lambda: noise.samples(-1), "n", "-1")
    refused(lambda: noise.samples(2.0), "n", "2.0")  # type: ignore[arg-type]
    # 10**12 pairs would be 16 TB: refused before any allocation (one would abort the process).
    refused(lambda: noise.samples(10**12), "n", str(10**12))


def _asym() -> np.ndarray:
    m = np.eye(5)
    m[0, 1] = 0.5
    return m


def _indefinite() -> np.ndarray:
    return np.diag([1.0, 1.0, -1.0, 1.0, 1.0])


CONTROLLER_CASES: list[tuple[Callable[[], object], str, str]] = [
    (lambda: pt.Actuator(300.0, -300.0), "actuator.u_max", "-300.0"),
    (lambda: pt.Actuator(-300.0, INF), "actuator.u_max", "inf"),
    (lambda: pt.Actuator(-300.0, 300.0, rate_max=-1.0), "actuator.rate_max", "-1.0"),
    (lambda: pt.Actuator(-300.0, 300.0, time_constant=0.0), "actuator.time_constant", "0.0"),
    (lambda: pt.Actuator(-300.0, 300.0, rate_max="fast"), "actuator.rate_max", "'fast'"),
    (lambda: _small(actuator=pt.Actuator(-1.0, 1.0, time_constant=1e-5)),
     "actuator.time_constant", ">= 0.0001"),
    (lambda: _small(actuator="300 N"), "actuator", "str"),
    (lambda: pt.Passive(uplift=NAN), "controller.uplift", "nan"),
    (lambda: pt.Passive(uplift="x"), "controller.uplift", "'x'"),
    (lambda: pt.FixedGain(K=np.zeros(4)), "controller.K", "got 4"),
    (lambda: pt.FixedGain(K=np.zeros((5, 1))), "controller.K", "[5, 1]"),
    (lambda: pt.FixedGain(K=[0, 0, INF, 0, 0]), "controller.K[2]", "inf"),
    (lambda: pt.FixedGain(K=None), "controller.K", "None"),
    (lambda: pt.FixedGain(K="abcde"), "controller.K", "'abcde'"),
    (lambda: pt.FixedGain(K=np.zeros(5), u0=NAN), "controller.u0", "nan"),
    (lambda: pt.PI(kp=-0.5), "controller.kp", "-0.5"),
    (lambda: pt.PI(ki=-5.0), "controller.ki", "-5.0"),
    (lambda: pt.PI(kp=NAN), "controller.kp", "nan"),
    (lambda: pt.PI(u0=-INF), "controller.u0", "-inf"),
    (lambda: pt.AdaptiveGains(gamma1=0.0), "controller.gains.gamma1", "0.0"),
    (lambda: pt.AdaptiveGains(gamma2=-1000.0), "controller.gains.gamma2", "-1000.0"),
    (lambda: pt.AdaptiveGains(eta=0.0), "controller.gains.eta", "0.0"),
    (lambda: pt.AdaptiveGains(epsilon=-2.0), "controller.gains.epsilon", "-2.0"),
    (lambda: pt.AdaptiveGains(rho0=-3.0), "controller.gains.rho0", "-3.0"),
    (lambda: pt.AdaptiveGains(beta=-0.01), "controller.gains.beta", "-0.01"),
    (lambda: pt.AdaptiveGains(beta=NAN), "controller.gains.beta", "nan"),
    (lambda: pt.AdaptiveGains(Gamma=-5.0), "controller.gains.Gamma", "positive definite"),
    (lambda: pt.AdaptiveGains(Gamma="abc"), "controller.gains.Gamma", "'abc'"),
    (lambda: pt.AdaptiveGains(Gamma=np.eye(4)), "controller.gains.Gamma", "[4, 4]"),
    (lambda: pt.AdaptiveGains(Gamma=_asym()), "controller.gains.Gamma", "symmetric"),
    (lambda: pt.AdaptiveGains(Gamma=_indefinite()), "controller.gains.Gamma", "positive definite"),
    (lambda: pt.AdaptiveGains(Gamma=np.full((5, 5), NAN)), "controller.gains.Gamma", "nan"),
    (lambda: pt.AdaptiveFtc(_asym()), "controller.P", "symmetric"),
    (lambda: pt.AdaptiveFtc(_indefinite()), "controller.P", "positive definite"),
    (lambda: pt.AdaptiveFtc(np.zeros((5, 5))), "controller.P", "positive definite"),
    (lambda: pt.AdaptiveFtc(np.eye(5)[:, :4]), "controller.P", "[5, 4]"),
    (lambda: pt.AdaptiveFtc(np.diag([1.0, 1.0, INF, 1.0, 1.0])), "controller.P", "inf"),
    (lambda: pt.AdaptiveFtc(None), "controller.P", "None"),
    (lambda: pt.AdaptiveFtc(np.eye(5), k1_hat0=(1.0, 2.0)), "controller.k1_hat0", "got 2"),
    (lambda: pt.AdaptiveFtc(np.eye(5), k1_hat0=(NAN, 0, 0, 0, 0)), "controller.k1_hat0[0]", "nan"),
    (lambda: pt.AdaptiveFtc(np.eye(5), k4_hat0=-1.0), "controller.k4_hat0", "-1.0"),
    (lambda: pt.AdaptiveFtc(np.eye(5), k5_hat0=NAN), "controller.k5_hat0", "nan"),
    (lambda: pt.AdaptiveFtc(np.eye(5), k5_hat0=-2.0), "controller.k5_hat0", "-2.0"),
    (lambda: pt.AdaptiveFtc(np.eye(5), gains="paper"), "controller.gains", "str"),
]


@pytest.mark.parametrize(("build", "field", "value"), CONTROLLER_CASES)
def test_controller_refused(build: Callable[[], object], field: str, value: str) -> None:
    refused(build, field, value)


def _small(**changes: Any) -> pt.Scenario:
    """A short valid scenario (0.05 s at dt = 1e-4 s) with some fields changed."""
    base: dict[str, Any] = {"t_end": 0.05, "dt": 1e-4, "record_every": 10}
    base.update(changes)
    return pt.Scenario(**base)


SCENARIO_CASES = [
    ({"reference": NAN}, "reference", "nan"),
    ({"reference": "100"}, "reference", "'100'"),
    ({"x0": (0.0, 0.0, 0.0, 0.0)}, "x0", "got 4"),
    ({"x0": (0.0, 0.0, 0.0, 0.0, INF)}, "x0[4]", "inf"),
    ({"x0": np.zeros((5, 1))}, "x0", "[5, 1]"),
    ({"t_end": 0.0}, "t_end", "0.0"),
    ({"t_end": -1.0}, "t_end", "-1.0"),
    ({"t_end": NAN}, "t_end", "nan"),
    ({"dt": 0.0}, "dt", "0.0"),
    ({"dt": -1e-4}, "dt", "-0.0001"),
    ({"dt": INF}, "dt", "inf"),
    ({"dt": 0.1}, "dt", "0.1"),  # dt > t_end = 0.05
    ({"t_end": 0.05005}, "t_end", "0.05005"),  # not a whole number of steps
    ({"record_every": 0}, "record_every", "0"),
    ({"record_every": -10}, "record_every", "-10"),
    ({"record_every": 1.5}, "record_every", "1.5"),
    ({"record_every": 10.0}, "record_every", "10.0"),
    ({"record_every": "10"}, "record_every", "'10'"),
    ({"record_every": True}, "record_every", "True"),
    ({"noise": pt.Noise(sample_time=1.5e-4)}, "noise.sample_time", "0.00015"),
    ({"noise": pt.Noise(sample_time=5e-5)}, "noise.sample_time", "5e-5"),
    ({"divergence_bound": 0.0}, "divergence_bound", "0.0"),
    ({"divergence_bound": NAN}, "divergence_bound", "nan"),
    ({"max_output_bytes": 0}, "max_output_bytes", "0"),
    ({"max_output_bytes": 1.5e9}, "max_output_bytes", "1500000000.0"),
    ({"params": {"m1": 12.0}}, "params", "dict"),
    ({"fault": None}, "fault", "NoneType"),
    ({"noise": 100.0}, "noise", "float"),
    ({"controller": "adaptive"}, "controller", "str"),
]


@pytest.mark.parametrize(("changes", "field", "value"), SCENARIO_CASES)
def test_scenario_refused(changes: dict[str, Any], field: str, value: str) -> None:
    refused(lambda: _small(**changes), field, value)


def test_memory_budget_refused_with_size_and_hint() -> None:
    # 20 s at 1e-4 s recorded every step: 200001 samples of 21 float64 and a flag = 33800169 bytes.
    msg = refused(lambda: _small(t_end=20.0, record_every=1, max_output_bytes=10**6),
                  "record_every", "33800169 bytes", "1000000")
    assert "raise record_every" in msg
    # The default budget is 2 GiB: 1e9 steps recorded every step is 168 GB.
    refused(lambda: _small(t_end=1e4, dt=1e-5, record_every=1), "record_every",
            str(2 * 2**30))
    # The same run recorded every 1000 steps fits.
    assert _small(t_end=1e4, dt=1e-5, record_every=1000).output_bytes < 2 * 2**30


def test_step_count_overflow_refused() -> None:
    """t_end / dt = inf once made round() raise OverflowError; now a ValueError, as is a finite
    count beyond the cap (1e11 steps)."""
    refused(lambda: _small(t_end=1e300, dt=1e-300), "t_end / dt", "inf")
    refused(lambda: _small(t_end=1e8, dt=1e-4, record_every=10**9), "t_end / dt",
            "1000000000000.0")


def test_simulate_entry_points_refused() -> None:
    sc = _small()
    refused(lambda: pt.simulate("scenario"), "scenario", "str")  # type: ignore[arg-type]
    refused(lambda: pt.simulate(sc.to_core()), "scenario", "dict")  # type: ignore[arg-type]
    refused(lambda: pt.simulate_batch(5), "scenarios", "5")  # type: ignore[arg-type]
    refused(lambda: pt.simulate_batch(sc), "scenarios", "one Scenario")  # type: ignore[arg-type]
    refused(lambda: pt.simulate_batch([sc, "x"]), "scenarios[1]", "str")  # type: ignore[list-item]
    refused(lambda: pt.simulate_batch([sc], workers=0), "workers", "0")
    refused(lambda: pt.simulate_batch([sc], workers=1.5), "workers", "1.5")  # type: ignore[arg-type]
    refused(lambda: pt.simulate_batch([sc], workers=True), "workers", "True")
    refused(lambda: pt.simulate_batch([sc], workers=10**6), "workers", str(10**6))
    refused(lambda: pt.simulate_batch([sc], chunk=0), "chunk", "0")
    refused(lambda: pt.simulate_batch([sc], chunk=2.0), "chunk", "2.0")  # type: ignore[arg-type]


def test_metrics_refused() -> None:
    res = pt.simulate(_small())
    refused(lambda: res.metrics(NAN), "t_from", "nan")
    refused(lambda: res.metrics(0.0, "end"), "t_to", "'end'")  # type: ignore[arg-type]
    refused(lambda: res.metrics(0.04, 0.01), "t_to", ">= 0.04")
    refused(lambda: res.metrics(1.0, 2.0), "t_to", "t_end = 0.05")  # past the run's end


def test_plant_matrices_refused() -> None:
    """Once an AttributeError from params.to_core()."""
    refused(lambda: pt.plant_matrices("params"), "params", "str")  # type: ignore[arg-type]
    refused(lambda: pt.plant_matrices({"m1": 1.0}), "params", "dict")  # type: ignore[arg-type]


def test_input_error_carries_field_and_value_and_pickles() -> None:
    """One error type from every layer; .value is what was given (an object the binding could
    not read) or the number the core refused; it survives pickling (process pools, Dask)."""
    import pickle

    cases: list[tuple[Callable[[], object], str, object]] = [
        (lambda: pt.PantographParams(m1=-1.0), "params.m1", -1.0),
        (lambda: pt.PantographParams(m1="heavy"), "params.m1", "heavy"),
        (lambda: pt.FaultProfile(rho_values=(1.0, 2.0), rho_times=(0.0, 1.0)),
         "fault.rho_values[1]", 2.0),
        (lambda: _core.check_noise({"power": 1.0, "sample_time": 0.01}), "noise.seed", None),
        (lambda: pt.simulate_batch([], workers=0), "workers", 0),
    ]
    for fn, field, value in cases:
        with pytest.raises(pt.InputError) as info:
            fn()
        err = info.value
        assert isinstance(err, ValueError)
        assert (err.field, err.value) == (field, value)
        back = pickle.loads(pickle.dumps(err))
        assert (type(back), back.field, back.value, str(back)) == (
            pt.InputError, err.field, err.value, str(err))


def test_frozen_dataclasses_hold_read_only_arrays() -> None:
    k = np.array([0.0, -50.0, -500.0, 0.0, -1000.0])
    fixed = pt.FixedGain(K=k)
    k[0] = 99.0  # the caller's array is copied, not shared
    assert fixed.K[0] == 0.0
    ftc = pt.AdaptiveFtc(np.eye(5))
    for arr in (fixed.K, pt.AdaptiveGains().Gamma, ftc.P, ftc.k1_hat0):
        assert not arr.flags.writeable
        with pytest.raises(ValueError, match="read-only"):
            arr[0] = 1.0


def test_valid_inputs_still_accepted() -> None:
    """The refusals above are not blanket: the nearest valid values pass."""
    pt.PantographParams(kc0=0.0, kc1=0.0, bc0=0.0, bc1=0.0, b1=0.0, b2=0.0, speed=0.0)
    pt.FaultProfile(rho_times=(0.0, 1.0), rho_values=(1.0, 1e-9))
    pt.Noise(power=0.0, seed=2**64 - 1)
    pt.AdaptiveFtc(np.eye(5), k4_hat0=0.0, k5_hat0=0.0)
    pt.PI(kp=0.0, ki=0.0)
    sc = _small(dt=0.05, record_every=1, noise=pt.Noise(sample_time=0.05))
    assert sc.n_steps == 1
    # Without noise its hold time is never used, so any sample time passes.
    _small(noise=pt.Noise(power=0.0, sample_time=1.5e-4))


# --- Rust layer: pantors._core with hand-corrupted dicts ----------------------------------------

CORE_RUNNERS = [
    pytest.param(_core.check_scenario, id="check_scenario"),
    pytest.param(_core.simulate, id="simulate"),
    pytest.param(lambda spec: _core.simulate_batch([spec], 1), id="simulate_batch"),
]


def _spec(controller: str = "passive") -> dict[str, Any]:
    """A valid core dict of a short scenario with the given controller kind."""
    ctrl: Any = {
        "passive": pt.Passive(),
        "fixed_gain": pt.FixedGain(K=np.array([0.0, -50.0, -500.0, 0.0, -1000.0]), u0=100.0),
        "pi": pt.PI(),
        "adaptive": pt.AdaptiveFtc(np.eye(5) * 1e-3),
    }[controller]
    # The PI's scenario runs it as sampled firmware, so the sampling's fields are walked too.
    sensor = pt.Sensor(bandwidth=500.0, noise=0.1, quantisation=0.01, bias=0.5)
    sampling = (pt.Sampling(1e-3, delay=1e-3, precision="f32", seed=3,
                            sensors=pt.Sensors(**dict.fromkeys(pt.model.sampling.MEASURED_SIGNALS,
                                                               sensor)))
                if controller == "pi" else None)
    sc = _small(controller=ctrl, noise=pt.Noise(power=100.0, sample_time=0.01), sampling=sampling,
                actuator=pt.Actuator(-300.0, 300.0, rate_max=2000.0, time_constant=0.01),
                fault=pt.FaultProfile.paper().replace(bias_times=(0.0, 0.02),
                                                      bias_values=(0.0, 5.0)))
    return sc.to_core()


def _set(spec: dict[str, Any], path: str, value: Any) -> dict[str, Any]:
    """A deep copy of spec with the dotted `path` set to value (bypassing every Python check)."""
    out = copy.deepcopy(spec)
    *parents, last = path.split(".")
    d = out
    for key in parents:
        d = d[key]
    d[last] = value
    return out


def _asym_list() -> list[list[float]]:
    return _asym().tolist()


CORE_CASES: list[tuple[str, str, Any, tuple[str, ...]]] = [
    ("passive", "params.m1", 0.0, ("params.m1", "0.0")),
    ("passive", "params.m1", NAN, ("params.m1", "NaN")),
    ("passive", "params.m2", -13.0, ("params.m2", "-13.0")),
    ("passive", "params.k1", -1.0, ("params.k1", "-1.0")),
    ("passive", "params.b1", -1.0, ("params.b1", "-1.0")),
    ("passive", "params.b2", INF, ("params.b2", "inf")),
    ("passive", "params.kc0", -7000.0, ("params.kc0", "-7000.0")),
    ("passive", "params.kc1", -1.0, ("params.kc1", "-1.0")),
    ("passive", "params.bc0", -INF, ("params.bc0", "-inf")),
    ("passive", "params.bc1", -240.0, ("params.bc1", "-240.0")),
    ("passive", "params.speed", NAN, ("params.speed", "NaN")),
    ("passive", "params.span_length", 0.0, ("params.span_length", "0.0")),
    ("passive", "params.deltas", [1.0] * 7, ("params.deltas", "8", "7")),
    ("passive", "params.deltas", [1.0, 1.0, NAN, 1.0, 1.0, 1.0, 1.0, 1.0],
     ("params.deltas[2]", "NaN")),
    ("passive", "params.span_length", 1e-307, ("params.speed / params.span_length", "inf")),
    ("passive", "params.nominal", 1, ("params.nominal", "1")),
    ("passive", "fault.rho_values", [1.0, 1.0, 1.5], ("fault.rho_values[2]", "1.5")),
    ("passive", "fault.rho_values", [1.0, 1.0, 0.0], ("fault.rho_values[2]", "0.0")),
    ("passive", "fault.rho_values", [1.0, NAN, 0.2], ("fault.rho_values[1]", "NaN")),
    ("passive", "fault.rho_times", [10.0, 10.0, 10.0], ("fault.rho_times[2]", "third")),
    ("passive", "fault.rho_times", [0.0, 10.2, 10.0], ("fault.rho_times[2]", "10.0 after 10.2")),
    ("passive", "fault.rho_times", [0.0, INF, 10.2], ("fault.rho_times[1]", "inf")),
    ("passive", "fault.rho_times", [0.0, 10.0], ("fault.rho_values", "(2), got 3")),
    ("passive", "fault.rho_times", [], ("fault.rho_times", "at least one")),
    ("passive", "fault.bias_constant", NAN, ("fault.bias_constant", "NaN")),
    ("passive", "fault.bias_sinusoids", [(NAN, 3.0, 0.0)],
     ("fault.bias_sinusoids[0].amplitude", "NaN")),
    ("passive", "fault.bias_sinusoids", [(20.0, 3.0, INF)],
     ("fault.bias_sinusoids[0].phase", "inf")),
    ("passive", "fault.bias_sinusoids", [(20.0, 3.0)], ("fault.bias_sinusoids[0]", "3 entries")),
    ("passive", "fault.bias_sinusoids", [(20.0, True, 0.0)],
     ("fault.bias_sinusoids[0][1]", "True")),
    ("passive", "x0", b"bytes", ("x0", "b'bytes'")),
    ("passive", "x0", [0.0, 0.0, 0.0, 0.0, True], ("x0[4]", "True")),
    ("passive", "controller.uplift", "100", ("controller.uplift", "'100'")),
    ("passive", "fault.bias_times", [0.02, 0.0], ("fault.bias_times[1]", "0.0 after 0.02")),
    ("passive", "fault.bias_values", [0.0, -INF], ("fault.bias_values[1]", "-inf")),
    ("passive", "fault.bias_values", [0.0], ("fault.bias_values", "(2), got 1")),
    ("passive", "fault.rho_interp", "cubic", ("fault.rho_interp", "cubic")),
    ("passive", "noise.power", -100.0, ("noise.power", "-100.0")),
    ("passive", "noise.power", NAN, ("noise.power", "NaN")),
    ("passive", "noise.sample_time", 0.0, ("noise.sample_time", "0.0")),
    ("passive", "noise.sample_time", 1.5e-4, ("noise.sample_time", "whole number", "0.00015")),
    ("passive", "noise.seed", -1, ("noise.seed", "-1")),
    ("passive", "noise.seed", 2**64, ("noise.seed", str(2**64))),
    ("passive", "noise.power", 1e308, ("noise.power / noise.sample_time", "inf")),
    ("passive", "reference", NAN, ("reference", "NaN")),
    ("passive", "x0", [0.0] * 4, ("x0", "5", "4")),
    ("passive", "x0", [0.0, 0.0, 0.0, 0.0, INF], ("x0[4]", "inf")),
    ("passive", "t_end", 0.0, ("t_end", "0.0")),
    ("passive", "t_end", -1.0, ("t_end", "-1.0")),
    ("passive", "t_end", NAN, ("t_end", "NaN")),
    ("passive", "t_end", 0.05005, ("t_end", "whole number", "0.05005")),
    ("passive", "dt", 0.0, ("dt", "0.0")),
    ("passive", "dt", -1e-4, ("dt", "-0.0001")),
    ("passive", "dt", INF, ("dt", "inf")),
    ("passive", "dt", 0.1, ("dt", "<= 0.05", "0.1")),
    ("passive", "dt", 1e-300, ("t_end / dt", "5e298")),
    ("passive", "t_end", 1e300, ("t_end / dt", "1e304")),
    ("passive", "t_end", 2e7, ("t_end / dt", "200000000000.0")),
    ("passive", "record_every", 0, ("record_every", "0")),
    ("passive", "record_every", -5, ("record_every", "-5")),
    ("passive", "record_every", 1.5, ("record_every", "1.5")),
    ("passive", "record_every", True, ("record_every", "True")),
    ("passive", "record_every", 2**70, ("record_every", str(2**70))),
    ("passive", "divergence_bound", 0.0, ("divergence_bound", "0.0")),
    ("passive", "divergence_bound", INF, ("divergence_bound", "inf")),
    ("passive", "max_output_bytes", 100, ("record_every", "bytes", "100")),
    ("passive", "max_output_bytes", -1, ("max_output_bytes", "-1")),
    ("passive", "controller.kind", "lqr", ("controller.kind", "lqr")),
    ("passive", "actuator.u_max", -300.0, ("actuator.u_max", ">= -300.0")),
    ("passive", "actuator.u_min", NAN, ("actuator.u_min", "NaN")),
    ("passive", "actuator.rate_max", 0.0, ("actuator.rate_max", "0.0")),
    ("passive", "actuator.time_constant", -0.01, ("actuator.time_constant", "-0.01")),
    ("passive", "actuator.time_constant", 1e-5, ("actuator.time_constant", ">= 0.0001")),
    ("passive", "actuator.anti_windup", 1, ("actuator.anti_windup", "1")),
    ("passive", "controller.uplift", NAN, ("controller.uplift", "NaN")),
    ("fixed_gain", "controller.K", [0.0] * 4, ("controller.K", "5", "4")),
    ("fixed_gain", "controller.K", [0.0, NAN, 0.0, 0.0, 0.0], ("controller.K[1]", "NaN")),
    ("fixed_gain", "controller.u0", INF, ("controller.u0", "inf")),
    ("pi", "controller.kp", -0.5, ("controller.kp", "-0.5")),
    ("pi", "controller.ki", -5.0, ("controller.ki", "-5.0")),
    ("pi", "controller.ki", NAN, ("controller.ki", "NaN")),
    ("adaptive", "controller.P", _asym_list(), ("controller.P", "symmetric")),
    ("adaptive", "controller.P", _indefinite().tolist(), ("controller.P", "positive definite")),
    ("adaptive", "controller.P", np.eye(5)[:4].tolist(), ("controller.P", "(5, 5)")),
    ("adaptive", "controller.P", np.diag([1.0, NAN, 1.0, 1.0, 1.0]).tolist(),
     ("controller.P", "NaN")),
    ("adaptive", "controller.gains.gamma1", 0.0, ("controller.gains.gamma1", "0.0")),
    ("adaptive", "controller.gains.gamma2", -1.0, ("controller.gains.gamma2", "-1.0")),
    ("adaptive", "controller.gains.eta", NAN, ("controller.gains.eta", "NaN")),
    ("adaptive", "controller.gains.epsilon", 0.0, ("controller.gains.epsilon", "0.0")),
    ("adaptive", "controller.gains.rho0", -3.0, ("controller.gains.rho0", "-3.0")),
    ("adaptive", "controller.gains.beta", -INF, ("controller.gains.beta", "-inf")),
    ("adaptive", "controller.gains.Gamma", _asym_list(), ("controller.gains.Gamma", "symmetric")),
    ("adaptive", "controller.gains.Gamma", (-np.eye(5)).tolist(),
     ("controller.gains.Gamma", "positive definite")),
    ("adaptive", "controller.k1_hat0", [0.0] * 6, ("controller.k1_hat0", "5", "6")),
    ("adaptive", "controller.k1_hat0", [NAN, 0.0, 0.0, 0.0, 0.0],
     ("controller.k1_hat0[0]", "NaN")),
    ("adaptive", "controller.k4_hat0", -1.0, ("controller.k4_hat0", "-1.0")),
    ("adaptive", "controller.k5_hat0", INF, ("controller.k5_hat0", "inf")),
    ("adaptive", "controller.k5_hat0", -2.0, ("controller.k5_hat0", "-2.0")),
]


@pytest.mark.parametrize("run", CORE_RUNNERS)
@pytest.mark.parametrize(("kind", "path", "value", "fragments"), CORE_CASES,
                         ids=[f"{c[1]}={c[2]!r}"[:60] for c in CORE_CASES])
def test_core_refuses_corrupted_spec(run: Callable[[Any], object], kind: str, path: str,
                                     value: Any, fragments: tuple[str, ...]) -> None:
    spec = _spec(kind)
    run(spec)  # the uncorrupted spec is accepted, so the refusal below is the corruption's
    refused(lambda: run(_set(spec, path, value)), *fragments)


def _leaf_paths(d: dict[str, Any], prefix: str = "") -> Iterator[str]:
    for key, value in d.items():
        path = f"{prefix}{key}"
        yield path
        if isinstance(value, dict):
            yield from _leaf_paths(value, f"{path}.")


def _all_paths() -> list[tuple[str, str]]:
    return [(kind, path) for kind in ("passive", "fixed_gain", "pi", "adaptive")
            for path in _leaf_paths(_spec(kind))]


def _delete(spec: dict[str, Any], path: str) -> dict[str, Any]:
    out = copy.deepcopy(spec)
    *parents, last = path.split(".")
    d = out
    for key in parents:
        d = d[key]
    del d[last]
    return out


@pytest.mark.parametrize(("kind", "path"), _all_paths())
def test_core_missing_key_refused(kind: str, path: str) -> None:
    spec = _spec(kind)
    refused(lambda: _core.check_scenario(_delete(spec, path)), path, "missing")
    refused(lambda: _core.simulate(_delete(spec, path)), path, "missing")


WRONG_TYPES = [None, "x", {"a": 1}, [1.0, "x"], object(), b"bytes", 1j]


@pytest.mark.parametrize(("kind", "path"), _all_paths())
def test_core_wrong_type_refused(kind: str, path: str) -> None:
    key = path.split(".")[-1]
    spec = _spec(kind)
    for bad in WRONG_TYPES:
        if key in ("kind", "rho_interp", "bias_interp", "precision") and isinstance(bad, str):
            bad = 5  # a string is the right type there; a wrong string is a wrong value
        if key in ("actuator", "rate_max", "time_constant", "sampling", "bandwidth",
                   "quantisation") and bad is None:
            continue  # optional: None is a valid value (no actuator, no limit)
        for run in (_core.check_scenario, _core.simulate):
            refused_within(lambda b=bad, r=run: r(_set(spec, path, b)), path)


@pytest.mark.parametrize("bad", [5, "spec", [1, 2], None, pt.Scenario])
def test_core_top_level_not_a_dict(bad: Any) -> None:
    refused(lambda: _core.check_scenario(bad), "scenario", "must be a dict")
    refused(lambda: _core.simulate(bad), "scenario", "must be a dict")
    refused(lambda: _core.check_params(bad), "params", "must be a dict")
    refused(lambda: _core.plant_matrices(bad), "params", "must be a dict")
    refused(lambda: _core.noise_samples(bad, 3), "noise", "must be a dict")


def test_core_batch_and_helpers_refused() -> None:
    good = _spec()
    refused(lambda: _core.simulate_batch("abc", 1), "specs")
    refused(lambda: _core.simulate_batch(5, 1), "specs", "5")
    refused(lambda: _core.simulate_batch([good, 5], 1), "specs[1]", "dict")
    refused(lambda: _core.simulate_batch([good, _set(good, "dt", 0.0)], 1), "dt", "specs[1]")
    refused(lambda: _core.simulate_batch([good], -1), "workers", "-1")
    refused(lambda: _core.simulate_batch([good], 10**6), "workers", str(10**6))
    refused(lambda: _core.simulate_batch([good], True), "workers", "True")
    refused(lambda: _core.simulate_batch([good], 1.5), "workers", "1.5")
    noise = pt.Noise().to_core()
    refused(lambda: _core.noise_samples(noise, -1), "n", "-1")
    refused(lambda: _core.noise_samples(noise, 10**12), "n", str(10**12))
    refused(lambda: _core.noise_samples(noise, "3"), "n", "'3'")
    refused(lambda: _core.noise_samples(_set(noise, "sample_time", -1.0), 3),
            "noise.sample_time", "-1.0")
    params = pt.PantographParams().to_core()
    refused(lambda: _core.check_params(_set(params, "m1", -1.0)), "params.m1", "-1.0")
    refused(lambda: _core.plant_matrices(_set(params, "k1", NAN)), "params.k1", "NaN")
    refused(lambda: _core.plant_matrices({}), "params.m1", "missing")
    t = [0.0, 0.1, 0.2]
    f = [1.0, 2.0, 3.0]
    refused(lambda: _core.metrics(t, f, f, NAN, 0.0, 0.2), "reference", "NaN")
    refused(lambda: _core.metrics(t, f, f, 100.0, 0.0, INF), "t_to", "inf")
    refused(lambda: _core.metrics(t, [1.0, NAN, 3.0], f, 100.0, 0.0, 0.2),
            "contact_force[1]", "NaN")
    refused(lambda: _core.metrics([0.0, INF, 0.2], f, f, 100.0, 0.0, 0.2), "time[1]", "inf")
    refused(lambda: _core.metrics(t, f[:2], f, 100.0, 0.0, 0.2), "contact_force", "(3), got 2")
    refused(lambda: _core.metrics("abc", f, f, 100.0, 0.0, 0.2), "time", "'abc'")
    refused(lambda: _core.metrics(t, f, f, "100", 0.0, 0.2), "reference", "'100'")
    refused(lambda: _core.metrics(t, f, f, 100.0, 0.2, 0.1), "t_to", ">= 0.2")


def test_core_agrees_with_python_on_every_python_refusal() -> None:
    """Corruptions that the dataclasses refuse are refused by the core too (no gap behind)."""
    base = pt.Scenario(t_end=0.05).to_core()
    pairs = [("params.m1", -1.0), ("params.kc0", -1.0), ("fault.rho_values", [2.0]),
             ("noise.power", -1.0), ("reference", INF), ("dt", 0.1), ("record_every", 0),
             ("divergence_bound", -1.0), ("controller.uplift", NAN)]
    for path, value in pairs:
        refused_within(lambda p=path, v=value: _core.check_scenario(_set(base, p, v)), path)


# --- Divergence --------------------------------------------------------------------------------


def _bryson_p() -> np.ndarray:
    from pantors.model.paper import bryson_design

    return bryson_design().P


def test_adaptive_paper_x0_at_1e4_diverges_at_2e4() -> None:
    """The paper's x0 makes the adaptive laws of the Bryson design at 0.9 too stiff for RK4 at
    dt = 1e-4 s: it stops at the first non-finite step and keeps what came before."""
    sc = pt.Scenario(controller=pt.AdaptiveFtc(_bryson_p()), t_end=0.1, dt=1e-4, record_every=1)
    with pytest.warns(pt.DivergenceWarning, match=r"diverged at t = 0\.0002 s"):
        res = pt.simulate(sc)
    assert res.diverged is True
    assert res.diverged_at == pytest.approx(2e-4, rel=1e-12)
    # Stopped there: only the samples before the bad step, all finite.
    assert res.time.tolist() == [0.0, 1e-4]
    for arr in (res.states, res.u, res.contact_force, res.k1_hat, res.k4_hat, res.k5_hat):
        assert np.all(np.isfinite(arr))
    m = res.metrics()
    assert math.isfinite(m.mean) and m.samples == 2


def test_destabilising_fixed_gain_stops_at_the_bound() -> None:
    bound = 10.0
    sc = _small(t_end=1.0, record_every=1, divergence_bound=bound,
                controller=pt.FixedGain(K=np.array([0.0, 0.0, 0.0, 0.0, 1e6])))
    with pytest.warns(pt.DivergenceWarning):
        res = pt.simulate(sc)
    assert res.diverged and res.diverged_at is not None
    steps = res.diverged_at / sc.dt
    assert steps == pytest.approx(round(steps), abs=1e-6)  # a step time
    assert 0.0 < res.diverged_at < sc.t_end
    assert res.time[-1] == pytest.approx(res.diverged_at - sc.dt)
    assert np.all(np.isfinite(res.states))
    assert np.max(np.abs(res.states[:, 3:])) <= bound
    assert len(res) < sc.n_records


def test_divergence_bound_is_honoured() -> None:
    """A passive run settles at x2 ~ 0.035 m: a 0.02 m bound stops it, a 10 m bound does not."""
    with pytest.warns(pt.DivergenceWarning, match="0.02 m"):
        tight = pt.simulate(_small(t_end=0.5, divergence_bound=0.02, x0=(0.0,) * 5))
    assert tight.diverged and np.max(np.abs(tight.x2)) <= 0.02
    with warnings.catch_warnings():
        warnings.simplefilter("error", pt.DivergenceWarning)
        loose = pt.simulate(_small(t_end=0.5, x0=(0.0,) * 5))
    assert not loose.diverged and loose.diverged_at is None
    assert len(loose) == loose.scenario.n_records


def test_non_finite_state_is_caught() -> None:
    """K = 1e300 overflows the state to inf/NaN in the first step: flagged, nothing recorded
    beyond t = 0."""
    sc = _small(controller=pt.FixedGain(K=np.full(5, 1e300)), x0=(1.0,) * 5, record_every=1)
    with pytest.warns(pt.DivergenceWarning):
        res = pt.simulate(sc)
    assert res.diverged and res.diverged_at == pytest.approx(sc.dt)
    assert res.time.tolist() == [0.0]
    assert np.all(np.isfinite(res.states))


def test_batch_marks_the_diverged_and_finishes_the_rest() -> None:
    good = [_small(t_end=0.2, noise=pt.Noise(seed=s)) for s in range(3)]
    bad = _small(t_end=0.2, controller=pt.FixedGain(K=np.array([0.0, 0.0, 0.0, 0.0, 1e6])))
    batch = [good[0], bad, good[1], good[2]]
    with pytest.warns(pt.DivergenceWarning, match=r"1 of 4 scenarios diverged \(indices \[1\]\)"):
        results = pt.simulate_batch(batch, workers=2, progress=False)
    assert [r.diverged for r in results] == [False, True, False, False]
    assert results[1].diverged_at is not None and len(results[1]) < bad.n_records
    for sc, res in zip(batch, results, strict=True):
        assert res.scenario is sc
    for sc, res in zip(good, [results[0], results[2], results[3]], strict=True):
        assert len(res) == sc.n_records and res.diverged_at is None
        alone = pt.simulate(sc)
        assert res.states.tobytes() == alone.states.tobytes()
