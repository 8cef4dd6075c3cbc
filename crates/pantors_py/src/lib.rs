//! Thin pyo3 layer over panto_core: spec dicts in (converted and checked by `convert`, whose
//! value rules are the core's), numpy arrays out, the GIL released around every run, and every
//! refusal a `pantors.errors.InputError` naming the field.

mod convert;
mod fe;
mod interrupt;
mod schema;
mod stepper;

use numpy::{IntoPyArray, PyArray1, PyArray2, PyArrayMethods};
use panto_core::augmented::AugmentedMatrices;
use panto_core::control::adaptive::check_spd as core_check_spd;
use panto_core::metrics::contact_force_metrics;
use panto_core::{NoiseSource, PantographParams, PlantMatrices};
use pyo3::exceptions::PyKeyboardInterrupt;
use pyo3::prelude::*;
use pyo3::types::PyDict;

use interrupt::run_interruptibly;

use convert::{
    arg, as_dict, controller_from, core_err, core_err_in, fault_from, float_vec, input_error,
    matrix5, noise_from, params_from, result_dict, scenario_from,
};

/// Budget of `noise_samples` [bytes], as for a run's recording.
const MAX_NOISE_BYTES: u64 = panto_core::sim::DEFAULT_MAX_OUTPUT_BYTES;

/// Most worker threads a batch starts (each costs a thread stack).
const MAX_WORKERS: usize = 1024;

/// The scenario specs of a batch; a refusal names its index (`specs[3]: ...`).
fn batch_specs(py: Python<'_>, specs: &Bound<'_, PyAny>) -> PyResult<Vec<panto_core::Scenario>> {
    let items: Vec<Bound<'_, PyAny>> = arg(specs, "specs")?;
    items
        .iter()
        .enumerate()
        .map(|(i, s)| {
            scenario_from(&as_dict(s, &format!("specs[{i}]"))?).map_err(|e| {
                let msg = format!("specs[{i}]: {}", e.value(py));
                let field = e
                    .value(py)
                    .getattr("field")
                    .and_then(|f| f.extract::<String>())
                    .unwrap_or_else(|_| format!("specs[{i}]"));
                let value = e.value(py).getattr("value").map(|v| v.unbind());
                input_error(py, &field, value.unwrap_or_else(|_| py.None()), msg)
            })
        })
        .collect()
}

/// The thread count of a batch of `n` scenarios: 0 (all cores) to MAX_WORKERS, and no more
/// threads than scenarios (more would only cost stacks; results do not depend on the count).
fn batch_workers(py: Python<'_>, workers: &Bound<'_, PyAny>, n: usize) -> PyResult<usize> {
    let w: i64 = arg(workers, "workers")?;
    if !(0..=MAX_WORKERS as i64).contains(&w) {
        return Err(input_error(
            py,
            "workers",
            workers.clone().unbind(),
            format!("workers must be in 0..={MAX_WORKERS}, got {w}"),
        ));
    }
    Ok((w as usize).min(n.max(1)))
}

/// A batch's results as Python objects, in input order (None where Ctrl-C stopped a run). On
/// Ctrl-C the exception is raised with them as `.partial_results`.
fn batch_results<'py, T>(
    py: Python<'py>,
    outs: Vec<Result<Option<T>, panto_core::CoreError>>,
    signal: Option<PyErr>,
    to_py: impl Fn(T) -> PyResult<Bound<'py, PyAny>>,
) -> PyResult<Vec<Bound<'py, PyAny>>> {
    let results = outs
        .into_iter()
        .enumerate()
        .map(
            |(i, r)| match r.map_err(|e| core_err_in(py, e, &format!("specs[{i}]: ")))? {
                Some(out) => to_py(out),
                None => Ok(py.None().into_bound(py)),
            },
        )
        .collect::<PyResult<Vec<_>>>()?;
    match signal {
        Some(e) => {
            e.value(py).setattr("partial_results", results)?;
            Err(e)
        }
        None => Ok(results),
    }
}

/// Two numpy arrays handed back together.
type ArrayPair<'py> = (Bound<'py, PyArray1<f64>>, Bound<'py, PyArray1<f64>>);

fn findings(
    found: impl Iterator<Item = panto_core::plausible::Implausible>,
) -> Vec<(String, f64, String)> {
    found
        .map(|f| (f.field_path().to_string(), f.value, f.to_string()))
        .collect()
}

#[pymodule]
mod _core {
    use super::*;

    #[pymodule_export]
    use crate::stepper::{AdaptiveStepper, FirmwareStepper};

    #[pymodule_export]
    use crate::fe::{
        check_fe_catenary, check_fe_pantograph, check_fe_passage, fe_elasticity,
        fe_groups_simulate, fe_groups_statistics, fe_hinged_steady_arm, fe_pack_statistics,
        fe_pack_width, fe_simulate, fe_simulate_pack, fe_static,
    };

    #[pymodule_export]
    use crate::schema::{recordings, schemas};

    #[pymodule_init]
    fn init(py: Python<'_>) -> PyResult<()> {
        // Look numpy's C API up now, at import: a first lookup later, inside a run, could meet
        // a pending KeyboardInterrupt and fail. numpy is imported first so that a Ctrl-C
        // during its import is an error of this import, not a panic in rust-numpy's lookup.
        py.import("numpy")?;
        let _ = PyArray1::<f64>::zeros(py, 0, false);
        Ok(())
    }

    /// The version of the crate this module was built from.
    #[pymodule_export]
    #[allow(non_upper_case_globals)]
    const __version__: &str = env!("CARGO_PKG_VERSION");

    /// f64 values a run records per sample (time, xbar, forces, u, rho, f, omega, controller).
    #[pymodule_export]
    const RECORDED_VALUES_PER_SAMPLE: usize = panto_core::sim::RECORDED_VALUES_PER_SAMPLE;

    /// Bytes one recorded sample takes [bytes].
    #[pymodule_export]
    const RECORDED_BYTES_PER_SAMPLE: u64 = panto_core::sim::RECORDED_BYTES_PER_SAMPLE;

    /// Bytes one firmware sample takes in a sampled run's recording [bytes].
    #[pymodule_export]
    const FIRMWARE_BYTES_PER_SAMPLE: u64 = panto_core::sampled::FIRMWARE_BYTES_PER_SAMPLE;

    /// The signals a firmware reads, in its readings' order.
    #[pymodule_export]
    const MEASURED_SIGNALS: [&str; 5] = panto_core::control::firmware::SIGNALS;

    /// How fast a pure rate limiter follows the command where its limit does not bind [s].
    #[pymodule_export]
    const RATE_TRACKING_TIME: f64 = panto_core::actuator::RATE_TRACKING_TIME;

    /// Entries of a controller's own state (unused ones stay zero).
    #[pymodule_export]
    const CONTROLLER_STATES: usize = panto_core::control::CONTROLLER_STATES;

    /// Harmonics the span feedforward learns at once.
    #[pymodule_export]
    const HARMONIC_SLOTS: usize = panto_core::HARMONIC_SLOTS;

    /// The largest harmonic number of the span frequency a slot may learn.
    #[pymodule_export]
    const MAX_HARMONIC: f64 = panto_core::control::periodic::MAX_HARMONIC;

    /// Entries of the observer's state.
    #[pymodule_export]
    const OBSERVER_STATES: usize = panto_core::OBSERVER_STATES;

    /// Signals the observer measures: x1 [m], x2 [m], C x [N].
    #[pymodule_export]
    const OBSERVER_MEASUREMENTS: usize = panto_core::OBSERVER_MEASUREMENTS;

    /// Most RK4 steps one run may take.
    #[pymodule_export]
    const MAX_STEPS: f64 = panto_core::sim::MAX_STEPS;

    /// Default budget of one run's recording [bytes].
    #[pymodule_export]
    const DEFAULT_MAX_OUTPUT_BYTES: u64 = panto_core::sim::DEFAULT_MAX_OUTPUT_BYTES;

    /// Most threads a batch may ask for.
    #[pymodule_export]
    const MAX_WORKERS: usize = super::MAX_WORKERS;

    /// Most noise samples `noise_samples` draws at once.
    #[pymodule_export]
    const MAX_NOISE_SAMPLES: u64 = MAX_NOISE_BYTES / 16;

    /// The paper scenario's RK4 step [s].
    #[pymodule_export]
    const PAPER_DT: f64 = panto_core::sim::PAPER_DT;

    /// Cut-off of the contact-force filter [Hz].
    #[pymodule_export]
    const CONTACT_FORCE_CUTOFF_HZ: f64 = panto_core::filter::CONTACT_FORCE_CUTOFF_HZ;

    /// Record every this many steps in the paper scenario.
    #[pymodule_export]
    const PAPER_RECORD_EVERY: usize = panto_core::sim::PAPER_RECORD_EVERY;

    /// Scenarios in the widest pack of the lane kernel.
    #[pymodule_export]
    const LANES: usize = panto_core::lanes::LANES;

    /// Checks a sampling spec's fields that need no step (the scenario checks the period
    /// and delay against dt); the error names the field (`sampling.sensors.contact_force.noise`).
    #[pyfunction]
    #[pyo3(signature = (spec: "SamplingSpec | None") -> "None")]
    fn check_sampling(spec: &Bound<'_, PyAny>) -> PyResult<()> {
        match convert::sampling_from(spec)? {
            Some(s) => s
                .check()
                .map_err(|e| convert::core_err(spec.py(), e.within(convert::SAMPLING))),
            None => Ok(()),
        }
    }

    /// Checks an actuator spec (`Actuator.to_core()`; None: the ideal actuator); its lag is
    /// checked against the step again with the scenario.
    #[pyfunction]
    #[pyo3(signature = (spec: "ActuatorSpec | None") -> "None")]
    fn check_actuator(spec: &Bound<'_, PyAny>) -> PyResult<()> {
        if spec.is_none() {
            return Ok(());
        }
        match convert::actuator_from(spec)? {
            Some(a) => a
                .check(0.0)
                .map_err(|e| core_err(spec.py(), e.within(convert::ACTUATOR))),
            None => Ok(()),
        }
    }

    /// Checks a params spec (`PantographParams.to_core()`); raises InputError naming the field.
    /// Returns the implausible values as (field, value, message), for the caller to warn.
    #[pyfunction]
    #[pyo3(signature = (spec: "ParamsSpec") -> "list[tuple[str, float, str]]")]
    fn check_params(spec: &Bound<'_, PyAny>) -> PyResult<Vec<(String, f64, String)>> {
        let p = params_from(&as_dict(spec, "params")?)?;
        Ok(findings(p.implausible().map(|f| f.within("params"))))
    }

    /// Checks a fault spec (`FaultProfile.to_core()`).
    #[pyfunction]
    #[pyo3(signature = (spec: "FaultSpec") -> "None")]
    fn check_fault(spec: &Bound<'_, PyAny>) -> PyResult<()> {
        fault_from(&as_dict(spec, "fault")?).map(|_| ())
    }

    /// Checks a noise spec (`Noise.to_core()`).
    #[pyfunction]
    #[pyo3(signature = (spec: "NoiseSpec") -> "None")]
    fn check_noise(spec: &Bound<'_, PyAny>) -> PyResult<()> {
        noise_from(&as_dict(spec, "noise")?).map(|_| ())
    }

    /// Checks a controller spec (`Passive/FixedGain/PI/AdaptiveFtc.to_core()`).
    #[pyfunction]
    #[pyo3(signature = (spec: "ControllerSpec") -> "None")]
    fn check_controller(spec: &Bound<'_, PyAny>) -> PyResult<()> {
        controller_from(&as_dict(spec, "controller")?, &PantographParams::default()).map(|_| ())
    }

    /// Checks adaptive gains (`AdaptiveGains.to_core()`).
    #[pyfunction]
    #[pyo3(signature = (spec: "AdaptiveGainsSpec") -> "None")]
    fn check_gains(spec: &Bound<'_, PyAny>) -> PyResult<()> {
        convert::gains_from(&as_dict(spec, "controller.gains")?).map(|_| ())
    }

    /// Checks a whole scenario spec without running it. Returns the scenario-level implausible
    /// values (a negative passive uplift, a fault after t_end) as (field, value, message).
    #[pyfunction]
    #[pyo3(signature = (spec: "ScenarioSpec") -> "list[tuple[str, float, str]]")]
    fn check_scenario(spec: &Bound<'_, PyAny>) -> PyResult<Vec<(String, f64, String)>> {
        let sc = scenario_from(&as_dict(spec, "scenario")?)?;
        Ok(findings(sc.implausible()))
    }

    /// rho(t) and f(t) [N] of a fault spec at the times `t` [s]: the core's own reading of the
    /// profiles (interpolation, steps at repeated times, sinusoids).
    #[pyfunction]
    #[pyo3(signature = (spec: "FaultSpec", t: "NDArray[np.float64]") -> "tuple[NDArray[np.float64], NDArray[np.float64]]")]
    fn fault_at<'py>(
        py: Python<'py>,
        spec: &Bound<'py, PyAny>,
        t: &Bound<'py, PyAny>,
    ) -> PyResult<ArrayPair<'py>> {
        let f = fault_from(&as_dict(spec, "fault")?)?;
        let (rho, bias): (Vec<f64>, Vec<f64>) =
            float_vec(t, "t")?.into_iter().map(|tt| f.at(tt)).unzip();
        Ok((rho.into_pyarray(py), bias.into_pyarray(py)))
    }

    /// The fault's onsets [s] (`rho`, `bias`, and `fault_time`: the later of the two present,
    /// from which recovery is measured), None where there is none.
    #[pyfunction]
    #[pyo3(signature = (spec: "FaultSpec") -> "tuple[float | None, float | None, float | None]")]
    fn fault_onsets(spec: &Bound<'_, PyAny>) -> PyResult<(Option<f64>, Option<f64>, Option<f64>)> {
        let f = fault_from(&as_dict(spec, "fault")?)?;
        Ok((f.rho_onset(), f.bias_onset(), f.fault_time()))
    }

    /// Checks that a 5x5 matrix is finite, symmetric (1e-9 of its largest entry) and positive
    /// definite: the core's rule for P and Gamma. `field` names it in the error.
    #[pyfunction]
    #[pyo3(signature = (field: "str", matrix: "Matrix") -> "None")]
    fn check_spd(field: &Bound<'_, PyAny>, matrix: &Bound<'_, PyAny>) -> PyResult<()> {
        let name: String = arg(field, "field")?;
        let m = matrix5(matrix, &name)?;
        core_check_spd("matrix", &m).map_err(|e| {
            // The core names its own fields statically; this one is the caller's.
            let msg = e.to_string().replacen("matrix", &name, 1);
            input_error(matrix.py(), &name, matrix.clone().unbind(), msg)
        })
    }

    /// Runs one scenario spec; returns a dict of numpy arrays. Stops within about 0.1 s on
    /// Ctrl-C (KeyboardInterrupt).
    #[pyfunction]
    #[pyo3(signature = (spec: "ScenarioSpec") -> "SimResultSpec")]
    fn simulate<'py>(py: Python<'py>, spec: &Bound<'py, PyAny>) -> PyResult<Bound<'py, PyDict>> {
        let sc = scenario_from(&as_dict(spec, "scenario")?)?;
        let (out, signal) =
            run_interruptibly(py, |stop| panto_core::sim::simulate_until(&sc, stop))?;
        if let Some(e) = signal {
            return Err(e);
        }
        match out.map_err(|e| core_err(py, e))? {
            Some(out) => result_dict(py, out),
            None => Err(PyKeyboardInterrupt::new_err("simulation stopped")),
        }
    }

    /// Runs many scenario specs on `workers` threads (0 = all cores, at most MAX_WORKERS). On
    /// Ctrl-C it stops within about 0.1 s and raises the KeyboardInterrupt with
    /// `.partial_results`: each spec's result dict, or None where its run did not finish.
    #[pyfunction]
    #[pyo3(signature = (specs: "list[ScenarioSpec]", workers: "int") -> "list[SimResultSpec]")]
    fn simulate_batch<'py>(
        py: Python<'py>,
        specs: &Bound<'py, PyAny>,
        workers: &Bound<'py, PyAny>,
    ) -> PyResult<Vec<Bound<'py, PyAny>>> {
        let scenarios = batch_specs(py, specs)?;
        let n = batch_workers(py, workers, scenarios.len())?;
        let (outs, signal) = run_interruptibly(py, |stop| {
            panto_core::batch::simulate_batch_until(&scenarios, n, stop)
        })?;
        batch_results(py, outs, signal, |out| Ok(result_dict(py, out)?.into_any()))
    }

    /// The metrics of each window for many scenario specs, taken while they integrate (no
    /// trace is kept): per spec a dict {"diverged_at", "windows": [metrics dict, or None for a
    /// window with no samples]}. `windows` is a list of (t_from, t_to) [s]. On Ctrl-C the
    /// KeyboardInterrupt carries `.partial_results` (None where a run did not finish).
    /// With `trace_thin` = m, each dict also holds "trace": every m-th recorded sample, as
    /// `simulate` returns them.
    #[pyfunction]
    #[pyo3(signature = (specs: "list[ScenarioSpec]", windows: "list[tuple[float, float]]", workers: "int", trace_thin: "int | None" = None) -> "list[RunMetricsSpec | None]")]
    fn batch_metrics<'py>(
        py: Python<'py>,
        specs: &Bound<'py, PyAny>,
        windows: &Bound<'py, PyAny>,
        workers: &Bound<'py, PyAny>,
        trace_thin: Option<&Bound<'py, PyAny>>,
    ) -> PyResult<Vec<Bound<'py, PyAny>>> {
        let scenarios = batch_specs(py, specs)?;
        let pairs: Vec<(f64, f64)> = arg(windows, "windows")?;
        let windows: Vec<panto_core::metrics::Window> = pairs
            .into_iter()
            .map(|(t_from, t_to)| panto_core::metrics::Window { t_from, t_to })
            .collect();
        let n = batch_workers(py, workers, scenarios.len())?;
        let every: Option<usize> = trace_thin.map(|m| arg(m, "record.every")).transpose()?;
        let (outs, signal) = run_interruptibly(py, |stop| {
            panto_core::batch::batch_metrics_until(&scenarios, &windows, every, n, stop)
        })?;
        batch_results(py, outs, signal, |run| {
            Ok(convert::run_metrics_dict(py, run)?.into_any())
        })
    }

    /// A, B1, B2, C, Abar, Bbar1, Bbar2 of the nominal plant as numpy arrays.
    #[pyfunction]
    #[pyo3(signature = (params: "ParamsSpec") -> "PlantMatricesSpec")]
    fn plant_matrices<'py>(
        py: Python<'py>,
        params: &Bound<'py, PyAny>,
    ) -> PyResult<Bound<'py, PyDict>> {
        let p = params_from(&as_dict(params, "params")?)?;
        let m = PlantMatrices::new(&p);
        let aug = AugmentedMatrices::new(&p);
        let d = PyDict::new(py);
        d.set_item("A", convert::array2(py, 4, 4, |i, j| m.a[(i, j)])?)?;
        d.set_item("B1", convert::array2(py, 4, 1, |i, _| m.b1[i])?)?;
        d.set_item("B2", convert::array2(py, 4, 1, |i, _| m.b2[i])?)?;
        d.set_item("C", convert::array2(py, 1, 4, |_, j| m.c[j])?)?;
        d.set_item("Abar", convert::array2(py, 5, 5, |i, j| aug.a_bar[(i, j)])?)?;
        d.set_item("Bbar1", convert::array2(py, 5, 1, |i, _| aug.b_bar1[i])?)?;
        d.set_item(
            "Bbar2",
            convert::array2(py, 5, 2, |i, j| aug.b_bar2[(i, j)])?,
        )?;
        Ok(d)
    }

    /// Contact-force statistics over [t_from, t_to] [s] (panto_core::metrics); float64 arrays
    /// are read in place, sequences of numbers converted.
    #[pyfunction]
    #[pyo3(signature = (time: "NDArray[np.float64]", contact_force: "NDArray[np.float64]", contact_force_raw: "NDArray[np.float64]", reference: "float", t_from: "float", t_to: "float") -> "MetricsSpec")]
    fn metrics<'py>(
        py: Python<'py>,
        time: &Bound<'py, PyAny>,
        contact_force: &Bound<'py, PyAny>,
        contact_force_raw: &Bound<'py, PyAny>,
        reference: &Bound<'py, PyAny>,
        t_from: &Bound<'py, PyAny>,
        t_to: &Bound<'py, PyAny>,
    ) -> PyResult<Bound<'py, PyDict>> {
        let time = float_vec(time, "time")?;
        let contact_force = float_vec(contact_force, "contact_force")?;
        let contact_force_raw = float_vec(contact_force_raw, "contact_force_raw")?;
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
        .map_err(|e| core_err(py, e))?;
        schema::to_dict(py, &m)
    }

    /// Control effort over [t_from, t_to] [s] (panto_core::metrics::effort_metrics): RMS and
    /// peak of u and of the delivered force, and the share of samples the actuator limits.
    #[pyfunction]
    #[pyo3(signature = (time: "NDArray[np.float64]", u: "NDArray[np.float64]", delivered: "NDArray[np.float64]", actuator_limited: "NDArray[np.bool_]", t_from: "float", t_to: "float") -> "EffortSpec")]
    fn effort<'py>(
        py: Python<'py>,
        time: &Bound<'py, PyAny>,
        u: &Bound<'py, PyAny>,
        delivered: &Bound<'py, PyAny>,
        actuator_limited: &Bound<'py, PyAny>,
        t_from: &Bound<'py, PyAny>,
        t_to: &Bound<'py, PyAny>,
    ) -> PyResult<Bound<'py, PyDict>> {
        let e = panto_core::metrics::effort_metrics(
            &float_vec(time, "time")?,
            &float_vec(u, "u")?,
            &float_vec(delivered, "delivered")?,
            &convert::bool_vec(actuator_limited, "actuator_limited")?,
            arg(t_from, "t_from")?,
            arg(t_to, "t_to")?,
        )
        .map_err(|e| core_err(py, e))?;
        schema::to_dict(py, &e)
    }

    /// `values` sampled every `sample_time` [s] through the core's 20 Hz 4th-order Butterworth
    /// (panto_core::filter), causal, from a steady state at the first sample.
    #[pyfunction]
    #[pyo3(signature = (values: "NDArray[np.float64]", sample_time: "float") -> "NDArray[np.float64]")]
    fn low_pass<'py>(
        py: Python<'py>,
        values: &Bound<'py, PyAny>,
        sample_time: &Bound<'py, PyAny>,
    ) -> PyResult<Bound<'py, PyArray1<f64>>> {
        let x = float_vec(values, "values")?;
        let filter = panto_core::filter::LowPass4::butterworth(
            panto_core::filter::CONTACT_FORCE_CUTOFF_HZ,
            arg(sample_time, "sample_time")?,
        )
        .map_err(|e| core_err(py, e))?;
        let mut y = vec![0.0; x.len()];
        filter.apply(&x, &mut y);
        Ok(y.into_pyarray(py))
    }

    /// Section 4's adaptive law as the core ships it (`AdaptiveGains::paper`,
    /// `AdaptiveState::paper`): the gains (Gamma as an array) and the initial estimates.
    #[pyfunction]
    #[pyo3(signature = () -> "PaperAdaptiveLawSpec")]
    fn paper_adaptive_law(py: Python<'_>) -> PyResult<Bound<'_, PyDict>> {
        let g = panto_core::AdaptiveGains::<f64>::paper();
        let s = panto_core::AdaptiveState::<f64>::paper();
        let gains = PyDict::new(py);
        gains.set_item("Gamma", convert::array2(py, 5, 5, |i, j| g.gamma[(i, j)])?)?;
        for (name, v) in [
            ("gamma1", g.gamma1),
            ("gamma2", g.gamma2),
            ("eta", g.eta),
            ("rho0", g.rho0),
            ("epsilon", g.epsilon),
            ("beta", g.beta),
        ] {
            gains.set_item(name, v)?;
        }
        let d = PyDict::new(py);
        d.set_item("gains", gains)?;
        d.set_item("k1_hat0", s.k1_hat.as_slice().to_vec().into_pyarray(py))?;
        d.set_item("k4_hat0", s.k4_hat)?;
        d.set_item("k5_hat0", s.k5_hat)?;
        Ok(d)
    }

    /// The paper's default LMI design as the core ships it (`panto_core::paper`): P, K1 and T
    /// (as arrays), gamma, tau, the uncertainty scale, Q's diagonal and R.
    #[pyfunction]
    #[pyo3(signature = () -> "PaperDesignSpec")]
    fn paper_design(py: Python<'_>) -> PyResult<Bound<'_, PyDict>> {
        use panto_core::paper as pp;
        let d = PyDict::new(py);
        d.set_item("P", convert::array2(py, 5, 5, |i, j| pp::PAPER_P[i][j])?)?;
        d.set_item("K1", pp::PAPER_K1.to_vec().into_pyarray(py))?;
        d.set_item("T", convert::array2(py, 5, 5, |i, j| pp::PAPER_T[i][j])?)?;
        d.set_item("gamma", pp::PAPER_GAMMA)?;
        d.set_item("tau", pp::PAPER_TAU)?;
        d.set_item("uncertainty_scale", pp::PAPER_UNCERTAINTY_SCALE)?;
        d.set_item("Q_diag", pp::PAPER_Q_DIAG.to_vec().into_pyarray(py))?;
        d.set_item("R", pp::PAPER_R)?;
        Ok(d)
    }

    /// `n` held noise pairs (omega_1, omega_2) [N] of a noise spec, shape (n, 2).
    #[pyfunction]
    #[pyo3(signature = (noise: "NoiseSpec", n: "int") -> "NDArray[np.float64]")]
    fn noise_samples<'py>(
        py: Python<'py>,
        noise: &Bound<'py, PyAny>,
        n: &Bound<'py, PyAny>,
    ) -> PyResult<Bound<'py, PyArray2<f64>>> {
        let cfg = noise_from(&as_dict(noise, "noise")?)?;
        let count: i64 = arg(n, "n")?;
        // 16 bytes a pair; refuse before allocating (a failed allocation aborts the process).
        let max = (MAX_NOISE_BYTES / 16) as i64;
        if !(0..=max).contains(&count) {
            return Err(input_error(
                py,
                "n",
                n.clone().unbind(),
                format!(
                    "n must be in 0..={max} (16 bytes a pair, budget {MAX_NOISE_BYTES} bytes), \
                     got {count}"
                ),
            ));
        }
        let count = count as usize;
        let mut src = NoiseSource::new(&cfg);
        let mut v = Vec::with_capacity(2 * count);
        for _ in 0..count {
            let w = src.next_pair();
            v.push(w.frame);
            v.push(w.head);
        }
        v.into_pyarray(py).reshape([count, 2])
    }
}
