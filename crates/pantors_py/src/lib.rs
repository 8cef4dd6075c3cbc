//! Thin pyo3 layer over panto_core: converts plain Python dicts and lists into core types,
//! releases the GIL around every run, and maps core errors to ValueError.
//!
//! Every argument is taken as a plain Python object and converted here, so a wrong type, a
//! missing key or an out-of-range value is a ValueError naming the field, never a TypeError,
//! an OverflowError or a Rust panic.

use nalgebra::{Matrix5, Vector5};
use numpy::{IntoPyArray, PyArray1, PyArrayMethods};
use panto_core::augmented::{AugmentedMatrices, b_bar1};
use panto_core::control::adaptive::AdaptiveController;
use panto_core::metrics::contact_force_metrics;
use panto_core::sim::SimOutput;
use panto_core::{
    AdaptiveFtc, AdaptiveGains, AdaptiveState, BiasProfile, ControllerSpec, CoreError,
    FaultProfile, FixedGain, Interp, NoiseConfig, NoiseSource, PantographParams, Passive, Pi,
    Piecewise, PlantMatrices, Scenario, Sinusoid,
};
use pyo3::exceptions::PyValueError;
use pyo3::prelude::*;
use pyo3::types::{PyBool, PyByteArray, PyBytes, PyDict, PyString};

/// Budget of `noise_samples` [bytes], as for a run's recording.
const MAX_NOISE_BYTES: u64 = 2 << 30;

/// Most worker threads a batch starts (each costs a thread stack).
const MAX_WORKERS: usize = 1024;

fn core_err(e: CoreError) -> PyErr {
    PyValueError::new_err(e.to_string())
}

fn shown(v: &Bound<'_, PyAny>) -> String {
    v.repr()
        .map(|r| r.to_string())
        .unwrap_or_else(|_| "?".into())
}

/// Converts one argument; a mistyped value is a ValueError naming `field` and the value.
/// Bools are refused: Python would turn True into 1 or 1.0 without a word.
fn arg<'py, T>(v: &Bound<'py, PyAny>, field: &str) -> PyResult<T>
where
    T: for<'a> FromPyObject<'a, 'py>,
{
    if v.is_instance_of::<PyBool>() {
        return Err(PyValueError::new_err(format!(
            "{field} has the wrong type: {}",
            shown(v)
        )));
    }
    v.extract::<T>()
        .map_err(|_| PyValueError::new_err(format!("{field} has the wrong type: {}", shown(v))))
}

fn get<'py>(d: &Bound<'py, PyDict>, ctx: &str, key: &str) -> PyResult<Bound<'py, PyAny>> {
    d.get_item(key)?
        .ok_or_else(|| PyValueError::new_err(format!("{ctx}.{key} is missing")))
}

/// Reads `key` from a spec dict; a missing or mistyped entry is a ValueError naming `ctx.key`.
fn item<'py, T>(d: &Bound<'py, PyDict>, ctx: &str, key: &str) -> PyResult<T>
where
    T: for<'a> FromPyObject<'a, 'py>,
{
    arg(&get(d, ctx, key)?, &format!("{ctx}.{key}"))
}

/// Reads a bool flag (the one place a bool is the right type).
fn flag(d: &Bound<'_, PyDict>, ctx: &str, key: &str) -> PyResult<bool> {
    let v = get(d, ctx, key)?;
    v.cast::<PyBool>().map(|b| b.is_true()).map_err(|_| {
        PyValueError::new_err(format!("{ctx}.{key} must be a bool, got {}", shown(&v)))
    })
}

/// A dict argument, or a ValueError naming `field`.
fn as_dict<'py>(v: &Bound<'py, PyAny>, field: &str) -> PyResult<Bound<'py, PyDict>> {
    v.cast::<PyDict>()
        .cloned()
        .map_err(|_| PyValueError::new_err(format!("{field} must be a dict, got {}", shown(v))))
}

fn sub<'py>(d: &Bound<'py, PyDict>, ctx: &str, key: &str) -> PyResult<Bound<'py, PyDict>> {
    as_dict(&get(d, ctx, key)?, &format!("{ctx}.{key}"))
}

fn fixed<const N: usize>(v: Vec<f64>, field: &str) -> PyResult<[f64; N]> {
    let n = v.len();
    v.try_into()
        .map_err(|_| PyValueError::new_err(format!("{field} must have {N} entries, got {n}")))
}

/// A list of floats. Text, bytes and bools are refused (pyo3 alone would read b"abcde" as
/// [97.0, 98.0, ...] and True as 1.0), and a bad entry is named by its index.
fn float_list(v: &Bound<'_, PyAny>, field: &str) -> PyResult<Vec<f64>> {
    if v.is_instance_of::<PyString>()
        || v.is_instance_of::<PyBytes>()
        || v.is_instance_of::<PyByteArray>()
    {
        return Err(PyValueError::new_err(format!(
            "{field} must be a list of numbers, got {}",
            shown(v)
        )));
    }
    let items: Vec<Bound<'_, PyAny>> = arg(v, field)?;
    items
        .iter()
        .enumerate()
        .map(|(i, x)| arg::<f64>(x, &format!("{field}[{i}]")))
        .collect()
}

/// Reads a list of floats from a spec dict.
fn floats(d: &Bound<'_, PyDict>, ctx: &str, key: &str) -> PyResult<Vec<f64>> {
    float_list(&get(d, ctx, key)?, &format!("{ctx}.{key}"))
}

fn matrix5(v: &Bound<'_, PyAny>, field: &str) -> PyResult<Matrix5<f64>> {
    let rows = arg::<Vec<Bound<'_, PyAny>>>(v, field)?
        .iter()
        .enumerate()
        .map(|(i, r)| float_list(r, &format!("{field}[{i}]")))
        .collect::<PyResult<Vec<_>>>()?;
    if rows.len() != 5 || rows.iter().any(|r| r.len() != 5) {
        return Err(PyValueError::new_err(format!(
            "{field} must have shape (5, 5)"
        )));
    }
    Ok(Matrix5::from_fn(|i, j| rows[i][j]))
}

fn interp(name: &str, field: &str) -> PyResult<Interp> {
    match name {
        "linear" => Ok(Interp::Linear),
        "hold" => Ok(Interp::Hold),
        other => Err(PyValueError::new_err(format!(
            "{field} must be 'linear' or 'hold', got {other:?}"
        ))),
    }
}

fn params_from(d: &Bound<'_, PyDict>) -> PyResult<PantographParams> {
    let c = "params";
    let p = PantographParams {
        m1: item(d, c, "m1")?,
        b1: item(d, c, "b1")?,
        k1: item(d, c, "k1")?,
        m2: item(d, c, "m2")?,
        b2: item(d, c, "b2")?,
        kc0: item(d, c, "kc0")?,
        kc1: item(d, c, "kc1")?,
        bc0: item(d, c, "bc0")?,
        bc1: item(d, c, "bc1")?,
        deltas: fixed::<8>(floats(d, c, "deltas")?, "params.deltas")?,
        speed: item(d, c, "speed")?,
        span_length: item(d, c, "span_length")?,
        nominal: flag(d, c, "nominal")?,
    };
    p.validate().map_err(core_err)?;
    Ok(p)
}

fn fault_from(d: &Bound<'_, PyDict>) -> PyResult<FaultProfile> {
    let c = "fault";
    let rho_interp: String = item(d, c, "rho_interp")?;
    let rho = Piecewise::new(
        "fault.rho",
        floats(d, c, "rho_times")?,
        floats(d, c, "rho_values")?,
        interp(&rho_interp, "fault.rho_interp")?,
    )
    .map_err(core_err)?;
    let bias_times = floats(d, c, "bias_times")?;
    let bias_interp: String = item(d, c, "bias_interp")?;
    let piecewise = if bias_times.is_empty() {
        None
    } else {
        Some(
            Piecewise::new(
                "fault.bias",
                bias_times,
                floats(d, c, "bias_values")?,
                interp(&bias_interp, "fault.bias_interp")?,
            )
            .map_err(core_err)?,
        )
    };
    let entries: Vec<Bound<'_, PyAny>> = item(d, c, "bias_sinusoids")?;
    let mut sinusoids = Vec::with_capacity(entries.len());
    for (i, e) in entries.iter().enumerate() {
        let field = format!("fault.bias_sinusoids[{i}]");
        let [amplitude, omega, phase] = fixed::<3>(float_list(e, &field)?, &field)?;
        sinusoids.push(Sinusoid {
            amplitude,
            omega,
            phase,
        });
    }
    let bias = BiasProfile {
        constant: item(d, c, "bias_constant")?,
        sinusoids,
        piecewise,
    };
    FaultProfile::new(rho, bias).map_err(core_err)
}

fn noise_from(d: &Bound<'_, PyDict>) -> PyResult<NoiseConfig> {
    let c = "noise";
    let n = NoiseConfig {
        power: item(d, c, "power")?,
        sample_time: item(d, c, "sample_time")?,
        seed: item(d, c, "seed")?,
    };
    n.validate().map_err(core_err)?;
    Ok(n)
}

fn controller_from(d: &Bound<'_, PyDict>, params: &PantographParams) -> PyResult<ControllerSpec> {
    let c = "controller";
    let kind: String = item(d, c, "kind")?;
    let spec = match kind.as_str() {
        "passive" => {
            ControllerSpec::Passive(Passive::new(item(d, c, "uplift")?).map_err(core_err)?)
        }
        "fixed_gain" => {
            let k = fixed::<5>(floats(d, c, "K")?, "controller.K")?;
            ControllerSpec::FixedGain(
                FixedGain::new(Vector5::from(k), item(d, c, "u0")?).map_err(core_err)?,
            )
        }
        "pi" => ControllerSpec::Pi(
            Pi::new(item(d, c, "kp")?, item(d, c, "ki")?, item(d, c, "u0")?).map_err(core_err)?,
        ),
        "adaptive" => {
            let p = matrix5(&get(d, c, "P")?, "controller.P")?;
            let g = sub(d, c, "gains")?;
            let gc = "controller.gains";
            let gains = AdaptiveGains {
                gamma: matrix5(&get(&g, gc, "Gamma")?, "controller.gains.Gamma")?,
                gamma1: item(&g, gc, "gamma1")?,
                gamma2: item(&g, gc, "gamma2")?,
                eta: item(&g, gc, "eta")?,
                rho0: item(&g, gc, "rho0")?,
                epsilon: item(&g, gc, "epsilon")?,
                beta: item(&g, gc, "beta")?,
            };
            let ftc = AdaptiveFtc::new(&p, &b_bar1(params), gains).map_err(core_err)?;
            let initial = AdaptiveState {
                k1_hat: Vector5::from(fixed::<5>(floats(d, c, "k1_hat0")?, "controller.k1_hat0")?),
                k4_hat: item(d, c, "k4_hat0")?,
                k5_hat: item(d, c, "k5_hat0")?,
            };
            initial.validate().map_err(core_err)?;
            ControllerSpec::Adaptive(AdaptiveController { ftc, initial })
        }
        other => {
            return Err(PyValueError::new_err(format!(
                "controller.kind {other:?} is not one of passive, fixed_gain, pi, adaptive"
            )));
        }
    };
    Ok(spec)
}

fn scenario_from(d: &Bound<'_, PyDict>) -> PyResult<Scenario> {
    let c = "scenario";
    let params = params_from(&sub(d, c, "params")?)?;
    let record_every: i64 = item(d, c, "record_every")?;
    if record_every < 1 {
        return Err(PyValueError::new_err(format!(
            "record_every must be >= 1, got {record_every}"
        )));
    }
    let sc = Scenario {
        params,
        fault: fault_from(&sub(d, c, "fault")?)?,
        noise: noise_from(&sub(d, c, "noise")?)?,
        controller: controller_from(&sub(d, c, "controller")?, &params)?,
        reference: item(d, c, "reference")?,
        x0: fixed::<5>(floats(d, c, "x0")?, "x0")?,
        t_end: item(d, c, "t_end")?,
        dt: item(d, c, "dt")?,
        record_every: record_every as usize,
        divergence_bound: item(d, c, "divergence_bound")?,
        max_output_bytes: item(d, c, "max_output_bytes")?,
    };
    sc.validate().map_err(core_err)?;
    Ok(sc)
}

fn output_dict<'py>(py: Python<'py>, out: SimOutput) -> PyResult<Bound<'py, PyDict>> {
    let n = out.time.len();
    let d = PyDict::new(py);
    d.set_item("time", out.time.into_pyarray(py))?;
    d.set_item("states", out.states.into_pyarray(py).reshape([n, 5])?)?;
    d.set_item("contact_force", out.contact_force.into_pyarray(py))?;
    d.set_item("contact_force_raw", out.contact_force_raw.into_pyarray(py))?;
    d.set_item("u", out.u.into_pyarray(py))?;
    d.set_item("u_applied", out.u_applied.into_pyarray(py))?;
    d.set_item("rho", out.rho.into_pyarray(py))?;
    d.set_item("bias", out.bias.into_pyarray(py))?;
    d.set_item("omega", out.omega.into_pyarray(py).reshape([n, 2])?)?;
    d.set_item(
        "controller_states",
        out.controller_states
            .into_pyarray(py)
            .reshape([n, panto_core::control::CONTROLLER_STATES])?,
    )?;
    d.set_item("diverged_at", out.diverged_at)?;
    Ok(d)
}

#[pymodule]
mod _core {
    use super::*;

    /// The adaptive FTC stepped at a fixed rate from a measured xbar, the way firmware runs it
    /// (panto_core's AdaptiveFtc::step): each call returns u for (t, xbar) and advances the
    /// estimates over [t, t + dt] with xbar held. Hold u until the next call.
    #[pyclass(module = "pantors._core")]
    struct AdaptiveStepper {
        ftc: AdaptiveFtc<f64>,
        state: AdaptiveState<f64>,
    }

    fn xbar_from(xbar: &Bound<'_, PyAny>) -> PyResult<Vector5<f64>> {
        let v = fixed::<5>(float_list(xbar, "xbar")?, "xbar")?;
        for (i, x) in v.iter().enumerate() {
            if !x.is_finite() {
                return Err(PyValueError::new_err(format!(
                    "xbar[{i}] must be finite, got {x:?}"
                )));
            }
        }
        Ok(Vector5::from(v))
    }

    fn time_from(t: &Bound<'_, PyAny>) -> PyResult<f64> {
        let t: f64 = arg(t, "t")?;
        if t.is_finite() {
            Ok(t)
        } else {
            Err(PyValueError::new_err(format!(
                "t must be finite, got {t:?}"
            )))
        }
    }

    #[pymethods]
    impl AdaptiveStepper {
        /// From an adaptive controller dict and a params dict (AdaptiveFtc.to_core(), params.to_core()).
        #[new]
        fn new(controller: &Bound<'_, PyAny>, params: &Bound<'_, PyAny>) -> PyResult<Self> {
            let p = params_from(&as_dict(params, "params")?)?;
            match controller_from(&as_dict(controller, "controller")?, &p)? {
                ControllerSpec::Adaptive(c) => Ok(AdaptiveStepper {
                    ftc: c.ftc,
                    state: c.initial,
                }),
                _ => Err(PyValueError::new_err(
                    "controller.kind must be 'adaptive' for a stepper",
                )),
            }
        }

        /// Command u [N] for the measured xbar at time t [s]; then advance the estimates by dt [s].
        fn step(
            &mut self,
            t: &Bound<'_, PyAny>,
            xbar: &Bound<'_, PyAny>,
            dt: &Bound<'_, PyAny>,
        ) -> PyResult<f64> {
            let x = xbar_from(xbar)?;
            let dt: f64 = arg(dt, "dt")?;
            if !(dt.is_finite() && dt > 0.0) {
                return Err(PyValueError::new_err(format!(
                    "dt must be finite and > 0, got {dt:?}"
                )));
            }
            Ok(self.ftc.step(&mut self.state, time_from(t)?, &x, dt))
        }

        /// Command u [N] for xbar at time t [s], without advancing the estimates.
        fn output(&self, t: &Bound<'_, PyAny>, xbar: &Bound<'_, PyAny>) -> PyResult<f64> {
            Ok(self
                .ftc
                .output_and_rates(time_from(t)?, &xbar_from(xbar)?, &self.state)
                .0)
        }

        /// K1hat (5 entries).
        #[getter]
        fn k1_hat(&self) -> Vec<f64> {
            self.state.k1_hat.iter().copied().collect()
        }

        /// k4hat.
        #[getter]
        fn k4_hat(&self) -> f64 {
            self.state.k4_hat
        }

        /// k5hat.
        #[getter]
        fn k5_hat(&self) -> f64 {
            self.state.k5_hat
        }
    }

    /// Checks a scenario dict without running it (raises ValueError naming the field).
    #[pyfunction]
    fn validate_scenario(spec: &Bound<'_, PyAny>) -> PyResult<()> {
        scenario_from(&as_dict(spec, "scenario")?).map(|_| ())
    }

    /// Checks a params dict (raises ValueError naming the field).
    #[pyfunction]
    fn validate_params(spec: &Bound<'_, PyAny>) -> PyResult<()> {
        params_from(&as_dict(spec, "params")?).map(|_| ())
    }

    /// Runs one scenario dict; returns a dict of numpy arrays.
    #[pyfunction]
    fn simulate<'py>(py: Python<'py>, spec: &Bound<'py, PyAny>) -> PyResult<Bound<'py, PyDict>> {
        let sc = scenario_from(&as_dict(spec, "scenario")?)?;
        let out = py.detach(|| panto_core::simulate(&sc)).map_err(core_err)?;
        output_dict(py, out)
    }

    /// Runs many scenario dicts on `workers` threads (0 = all cores, at most 1024).
    #[pyfunction]
    fn simulate_batch<'py>(
        py: Python<'py>,
        specs: &Bound<'py, PyAny>,
        workers: &Bound<'py, PyAny>,
    ) -> PyResult<Vec<Bound<'py, PyDict>>> {
        let items: Vec<Bound<'py, PyAny>> = arg(specs, "specs")?;
        let scenarios = items
            .iter()
            .enumerate()
            .map(|(i, s)| {
                scenario_from(&as_dict(s, &format!("specs[{i}]"))?)
                    .map_err(|e| PyValueError::new_err(format!("specs[{i}]: {}", e.value(py))))
            })
            .collect::<PyResult<Vec<_>>>()?;
        let workers: i64 = arg(workers, "workers")?;
        if !(0..=MAX_WORKERS as i64).contains(&workers) {
            return Err(PyValueError::new_err(format!(
                "workers must be in 0..={MAX_WORKERS}, got {workers}"
            )));
        }
        // More threads than scenarios only costs stacks; results do not depend on the count.
        let workers = (workers as usize).min(scenarios.len().max(1));
        let outs = py.detach(|| panto_core::batch::simulate_batch(&scenarios, workers));
        outs.into_iter()
            .enumerate()
            .map(|(i, r)| {
                output_dict(
                    py,
                    r.map_err(|e| PyValueError::new_err(format!("specs[{i}]: {e}")))?,
                )
            })
            .collect()
    }

    /// A, B1, B2, C, Abar, Bbar1, Bbar2 of the nominal plant as nested lists.
    #[pyfunction]
    fn plant_matrices<'py>(
        py: Python<'py>,
        params: &Bound<'py, PyAny>,
    ) -> PyResult<Bound<'py, PyDict>> {
        let p = params_from(&as_dict(params, "params")?)?;
        let m = PlantMatrices::new(&p);
        let aug = AugmentedMatrices::new(&p);
        let rows = |r: usize, c: usize, f: &dyn Fn(usize, usize) -> f64| -> Vec<Vec<f64>> {
            (0..r).map(|i| (0..c).map(|j| f(i, j)).collect()).collect()
        };
        let d = PyDict::new(py);
        d.set_item("A", rows(4, 4, &|i, j| m.a[(i, j)]))?;
        d.set_item("B1", rows(4, 1, &|i, _| m.b1[i]))?;
        d.set_item("B2", rows(4, 1, &|i, _| m.b2[i]))?;
        d.set_item("C", rows(1, 4, &|_, j| m.c[j]))?;
        d.set_item("Abar", rows(5, 5, &|i, j| aug.a_bar[(i, j)]))?;
        d.set_item("Bbar1", rows(5, 1, &|i, _| aug.b_bar1[i]))?;
        d.set_item("Bbar2", rows(5, 2, &|i, j| aug.b_bar2[(i, j)]))?;
        Ok(d)
    }

    /// Contact-force statistics over [t_from, t_to] (see panto_core::metrics).
    #[pyfunction]
    fn metrics<'py>(
        py: Python<'py>,
        time: &Bound<'py, PyAny>,
        contact_force: &Bound<'py, PyAny>,
        contact_force_raw: &Bound<'py, PyAny>,
        reference: &Bound<'py, PyAny>,
        t_from: &Bound<'py, PyAny>,
        t_to: &Bound<'py, PyAny>,
    ) -> PyResult<Bound<'py, PyDict>> {
        let time = float_list(time, "time")?;
        let contact_force = float_list(contact_force, "contact_force")?;
        let contact_force_raw = float_list(contact_force_raw, "contact_force_raw")?;
        let (reference, t_from, t_to): (f64, f64, f64) = (
            arg(reference, "reference")?,
            arg(t_from, "t_from")?,
            arg(t_to, "t_to")?,
        );
        let m = contact_force_metrics(
            &time,
            &contact_force,
            &contact_force_raw,
            reference,
            t_from,
            t_to,
        )
        .map_err(core_err)?;
        let d = PyDict::new(py);
        d.set_item("mean", m.mean)?;
        d.set_item("std", m.std)?;
        d.set_item("min", m.min)?;
        d.set_item("max", m.max)?;
        d.set_item("stat_max", m.stat_max)?;
        d.set_item("stat_min", m.stat_min)?;
        d.set_item("loss_of_contact_pct", m.loss_of_contact_pct)?;
        d.set_item("rms_error", m.rms_error)?;
        d.set_item("iae", m.iae)?;
        d.set_item("samples", m.samples)?;
        Ok(d)
    }

    /// P of the paper design baked into the Rust core (panto_core::paper::PAPER_P), 5x5 lists.
    #[pyfunction]
    fn paper_p() -> Vec<Vec<f64>> {
        panto_core::paper::PAPER_P
            .iter()
            .map(|r| r.to_vec())
            .collect()
    }

    /// `n` held noise pairs (omega_1, omega_2) [N] of a noise dict, shape (n, 2).
    #[pyfunction]
    fn noise_samples<'py>(
        py: Python<'py>,
        noise: &Bound<'py, PyAny>,
        n: &Bound<'py, PyAny>,
    ) -> PyResult<Bound<'py, PyAny>> {
        let cfg = noise_from(&as_dict(noise, "noise")?)?;
        let n: i64 = arg(n, "n")?;
        // 16 bytes a pair; refuse before allocating (a failed allocation aborts the process).
        let max = (MAX_NOISE_BYTES / 16) as i64;
        if !(0..=max).contains(&n) {
            return Err(PyValueError::new_err(format!(
                "n must be in 0..={max} (16 bytes a pair, budget {MAX_NOISE_BYTES} bytes), got {n}"
            )));
        }
        let n = n as usize;
        let mut src = NoiseSource::new(&cfg);
        let mut v = Vec::with_capacity(2 * n);
        for _ in 0..n {
            let (a, b) = src.next_pair();
            v.push(a);
            v.push(b);
        }
        let arr: Bound<'py, PyArray1<f64>> = v.into_pyarray(py);
        Ok(arr.reshape([n, 2])?.into_any())
    }
}
