//! Thin pyo3 layer over panto_core: converts plain Python dicts and lists into core types,
//! releases the GIL around every run, and maps core errors to ValueError.

use nalgebra::{Matrix5, Vector5};
use numpy::{IntoPyArray, PyArray1, PyArrayMethods};
use panto_core::augmented::{AugmentedMatrices, b_bar1};
use panto_core::control::adaptive::AdaptiveController;
use panto_core::metrics::contact_force_metrics;
use panto_core::sim::SimOutput;
use panto_core::{
    AdaptiveFtc, AdaptiveGains, AdaptiveState, BiasProfile, ControllerSpec, CoreError, FaultProfile, FixedGain,
    Interp, NoiseConfig, NoiseSource, PantographParams, Passive, Pi, Piecewise, PlantMatrices, Scenario, Sinusoid,
};
use pyo3::exceptions::PyValueError;
use pyo3::prelude::*;
use pyo3::types::PyDict;

fn core_err(e: CoreError) -> PyErr {
    PyValueError::new_err(e.to_string())
}

/// Reads `key` from a spec dict; a missing or mistyped entry is a ValueError naming `ctx.key`.
fn item<'py, T>(d: &Bound<'py, PyDict>, ctx: &str, key: &str) -> PyResult<T>
where
    T: for<'a> FromPyObject<'a, 'py>,
{
    let v = d
        .get_item(key)?
        .ok_or_else(|| PyValueError::new_err(format!("{ctx}.{key} is missing")))?;
    v.extract::<T>().map_err(|_| {
        let shown = v.repr().map(|r| r.to_string()).unwrap_or_else(|_| "?".into());
        PyValueError::new_err(format!("{ctx}.{key} has the wrong type: {shown}"))
    })
}

fn sub<'py>(d: &Bound<'py, PyDict>, ctx: &str, key: &str) -> PyResult<Bound<'py, PyDict>> {
    let v = d
        .get_item(key)?
        .ok_or_else(|| PyValueError::new_err(format!("{ctx}.{key} is missing")))?;
    v.cast_into::<PyDict>().map_err(|_| PyValueError::new_err(format!("{ctx}.{key} must be a dict")))
}

fn fixed<const N: usize>(v: Vec<f64>, field: &str) -> PyResult<[f64; N]> {
    let n = v.len();
    v.try_into().map_err(|_| PyValueError::new_err(format!("{field} must have {N} entries, got {n}")))
}

fn matrix5(rows: Vec<Vec<f64>>, field: &str) -> PyResult<Matrix5<f64>> {
    if rows.len() != 5 || rows.iter().any(|r| r.len() != 5) {
        return Err(PyValueError::new_err(format!("{field} must have shape (5, 5)")));
    }
    Ok(Matrix5::from_fn(|i, j| rows[i][j]))
}

fn interp(name: &str, field: &str) -> PyResult<Interp> {
    match name {
        "linear" => Ok(Interp::Linear),
        "hold" => Ok(Interp::Hold),
        other => Err(PyValueError::new_err(format!("{field} must be 'linear' or 'hold', got {other:?}"))),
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
        deltas: fixed::<8>(item(d, c, "deltas")?, "params.deltas")?,
        speed: item(d, c, "speed")?,
        span_length: item(d, c, "span_length")?,
        nominal: item(d, c, "nominal")?,
    };
    p.validate().map_err(core_err)?;
    Ok(p)
}

fn fault_from(d: &Bound<'_, PyDict>) -> PyResult<FaultProfile> {
    let c = "fault";
    let rho_interp: String = item(d, c, "rho_interp")?;
    let rho = Piecewise::new(
        "fault.rho",
        item(d, c, "rho_times")?,
        item(d, c, "rho_values")?,
        interp(&rho_interp, "fault.rho_interp")?,
    )
    .map_err(core_err)?;
    let bias_times: Vec<f64> = item(d, c, "bias_times")?;
    let bias_interp: String = item(d, c, "bias_interp")?;
    let piecewise = if bias_times.is_empty() {
        None
    } else {
        Some(
            Piecewise::new("fault.bias", bias_times, item(d, c, "bias_values")?, interp(&bias_interp, "fault.bias_interp")?)
                .map_err(core_err)?,
        )
    };
    let sinusoids = item::<Vec<(f64, f64, f64)>>(d, c, "bias_sinusoids")?
        .into_iter()
        .map(|(amplitude, omega, phase)| Sinusoid { amplitude, omega, phase })
        .collect();
    let bias = BiasProfile { constant: item(d, c, "bias_constant")?, sinusoids, piecewise };
    FaultProfile::new(rho, bias).map_err(core_err)
}

fn noise_from(d: &Bound<'_, PyDict>) -> PyResult<NoiseConfig> {
    let c = "noise";
    let n = NoiseConfig { power: item(d, c, "power")?, sample_time: item(d, c, "sample_time")?, seed: item(d, c, "seed")? };
    n.validate().map_err(core_err)?;
    Ok(n)
}

fn controller_from(d: &Bound<'_, PyDict>, params: &PantographParams) -> PyResult<ControllerSpec> {
    let c = "controller";
    let kind: String = item(d, c, "kind")?;
    let spec = match kind.as_str() {
        "passive" => ControllerSpec::Passive(Passive::new(item(d, c, "uplift")?).map_err(core_err)?),
        "fixed_gain" => {
            let k = fixed::<5>(item(d, c, "K")?, "controller.K")?;
            ControllerSpec::FixedGain(FixedGain::new(Vector5::from(k), item(d, c, "u0")?).map_err(core_err)?)
        }
        "pi" => ControllerSpec::Pi(Pi::new(item(d, c, "kp")?, item(d, c, "ki")?, item(d, c, "u0")?).map_err(core_err)?),
        "adaptive" => {
            let p = matrix5(item(d, c, "P")?, "controller.P")?;
            let g = sub(d, c, "gains")?;
            let gc = "controller.gains";
            let gains = AdaptiveGains {
                gamma: matrix5(item(&g, gc, "Gamma")?, "controller.gains.Gamma")?,
                gamma1: item(&g, gc, "gamma1")?,
                gamma2: item(&g, gc, "gamma2")?,
                eta: item(&g, gc, "eta")?,
                rho0: item(&g, gc, "rho0")?,
                epsilon: item(&g, gc, "epsilon")?,
                beta: item(&g, gc, "beta")?,
            };
            let ftc = AdaptiveFtc::new(&p, &b_bar1(params), gains).map_err(core_err)?;
            let initial = AdaptiveState {
                k1_hat: Vector5::from(fixed::<5>(item(d, c, "k1_hat0")?, "controller.k1_hat0")?),
                k4_hat: item(d, c, "k4_hat0")?,
                k5_hat: item(d, c, "k5_hat0")?,
            };
            initial.validate().map_err(core_err)?;
            ControllerSpec::Adaptive(AdaptiveController { ftc, initial })
        }
        other => return Err(PyValueError::new_err(format!("controller.kind {other:?} is not one of passive, fixed_gain, pi, adaptive"))),
    };
    Ok(spec)
}

fn scenario_from(d: &Bound<'_, PyDict>) -> PyResult<Scenario> {
    let c = "scenario";
    let params = params_from(&sub(d, c, "params")?)?;
    let record_every: i64 = item(d, c, "record_every")?;
    if record_every < 1 {
        return Err(PyValueError::new_err(format!("record_every must be >= 1, got {record_every}")));
    }
    let sc = Scenario {
        params,
        fault: fault_from(&sub(d, c, "fault")?)?,
        noise: noise_from(&sub(d, c, "noise")?)?,
        controller: controller_from(&sub(d, c, "controller")?, &params)?,
        reference: item(d, c, "reference")?,
        x0: fixed::<5>(item(d, c, "x0")?, "x0")?,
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
        out.controller_states.into_pyarray(py).reshape([n, panto_core::control::CONTROLLER_STATES])?,
    )?;
    d.set_item("diverged_at", out.diverged_at)?;
    Ok(d)
}

#[pymodule]
mod _core {
    use super::*;

    /// Checks a scenario dict without running it (raises ValueError naming the field).
    #[pyfunction]
    fn validate_scenario(spec: &Bound<'_, PyDict>) -> PyResult<()> {
        scenario_from(spec).map(|_| ())
    }

    /// Checks a params dict (raises ValueError naming the field).
    #[pyfunction]
    fn validate_params(spec: &Bound<'_, PyDict>) -> PyResult<()> {
        params_from(spec).map(|_| ())
    }

    /// Runs one scenario dict; returns a dict of numpy arrays.
    #[pyfunction]
    fn simulate<'py>(py: Python<'py>, spec: &Bound<'py, PyDict>) -> PyResult<Bound<'py, PyDict>> {
        let sc = scenario_from(spec)?;
        let out = py.detach(|| panto_core::simulate(&sc)).map_err(core_err)?;
        output_dict(py, out)
    }

    /// Runs many scenario dicts on `workers` threads (0 = all cores).
    #[pyfunction]
    fn simulate_batch<'py>(
        py: Python<'py>,
        specs: Vec<Bound<'py, PyDict>>,
        workers: usize,
    ) -> PyResult<Vec<Bound<'py, PyDict>>> {
        let scenarios = specs.iter().map(scenario_from).collect::<PyResult<Vec<_>>>()?;
        let outs = py.detach(|| panto_core::batch::simulate_batch(&scenarios, workers));
        outs.into_iter().map(|r| output_dict(py, r.map_err(core_err)?)).collect()
    }

    /// A, B1, B2, C, Abar, Bbar1, Bbar2 of the nominal plant as nested lists.
    #[pyfunction]
    fn plant_matrices<'py>(py: Python<'py>, params: &Bound<'py, PyDict>) -> PyResult<Bound<'py, PyDict>> {
        let p = params_from(params)?;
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
        time: Vec<f64>,
        contact_force: Vec<f64>,
        contact_force_raw: Vec<f64>,
        reference: f64,
        t_from: f64,
        t_to: f64,
    ) -> PyResult<Bound<'py, PyDict>> {
        let m = contact_force_metrics(&time, &contact_force, &contact_force_raw, reference, t_from, t_to)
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

    /// `n` held noise pairs (omega_1, omega_2) [N] of a noise dict, shape (n, 2).
    #[pyfunction]
    fn noise_samples<'py>(py: Python<'py>, noise: &Bound<'py, PyDict>, n: usize) -> PyResult<Bound<'py, PyAny>> {
        let cfg = noise_from(noise)?;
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
