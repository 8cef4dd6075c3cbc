//! Conversion at the boundary: Python spec dicts (numpy arrays or sequences inside) into core
//! types, core results into numpy arrays, and every refusal into `pantors.errors.InputError`.
//!
//! This is the one place where Python types are checked: a wrong type, a missing key or an
//! unparsable entry is an InputError naming the field and holding the object given. Value rules
//! are the core's: each reader builds the core type and calls its `validate`.

use crate::schema::{read, read_checked, to_dict, write_into};
use nalgebra::{Matrix5, SMatrix, SVector, Vector5};
use numpy::{IntoPyArray, PyArray2, PyArrayMethods, PyReadonlyArray1, PyReadonlyArray2};
use panto_core::augmented::b_bar1;
use panto_core::fault::{BIAS_FIELDS, RHO_FIELDS};
use panto_core::recording::{Column, Recording};
use panto_core::{
    Actuator, AdaptiveFtc, AdaptiveGains, AdaptiveState, BiasProfile, ControllerSpec, CoreError,
    FaultProfile, FixedGain, HARMONIC_SLOTS, Interp, Noise, OBSERVER_MEASUREMENTS, OBSERVER_STATES,
    ObserverFeedback, PI, PantographParams, Passive, Piecewise, Precision, Sampling, Scenario,
    Sensors, SimResult, Sinusoid, SpanFeedforward, control::periodic::Slot,
};
use pyo3::prelude::*;
use pyo3::sync::PyOnceLock;
use pyo3::types::{PyBool, PyByteArray, PyBytes, PyDict, PyInt, PyList, PyString, PyTuple, PyType};

static INPUT_ERROR: PyOnceLock<Py<PyType>> = PyOnceLock::new();

/// `pantors.errors.InputError(field, value, message)` as a PyErr.
pub fn input_error(py: Python<'_>, field: &str, value: Py<PyAny>, message: String) -> PyErr {
    let class = INPUT_ERROR.import(py, "pantors.errors", "InputError");
    match class.and_then(|c| c.call1((field, value, message.clone()))) {
        Ok(err) => PyErr::from_value(err),
        // The package is always beside its extension; if not, still a ValueError.
        Err(_) => pyo3::exceptions::PyValueError::new_err(message),
    }
}

/// A core refusal as an InputError: field path with its index, the number the core saw.
pub fn core_err(py: Python<'_>, e: CoreError) -> PyErr {
    core_err_in(py, e, "")
}

/// [`core_err`] with a prefix on the message (e.g. `specs[3]: `).
pub fn core_err_in(py: Python<'_>, e: CoreError, prefix: &str) -> PyErr {
    let value = e.value.into_pyobject(py).map(|v| v.into_any().unbind());
    input_error(
        py,
        &e.field_path().to_string(),
        value.unwrap_or_else(|_| py.None()),
        format!("{prefix}{e}"),
    )
}

fn shown(v: &Bound<'_, PyAny>) -> String {
    v.repr()
        .map(|r| r.to_string())
        .unwrap_or_else(|_| "?".into())
}

fn refuse(v: &Bound<'_, PyAny>, field: &str, message: String) -> PyErr {
    input_error(v.py(), field, v.clone().unbind(), message)
}

/// Converts one argument; a mistyped value is an InputError naming `field` and the value.
/// Bools are refused: Python would turn True into 1 or 1.0 without a word.
pub fn arg<'py, T>(v: &Bound<'py, PyAny>, field: &str) -> PyResult<T>
where
    T: for<'a> FromPyObject<'a, 'py>,
{
    let wrong = || {
        let what = if v.is_instance_of::<PyInt>() && !v.is_instance_of::<PyBool>() {
            "is out of range" // e.g. a negative seed, or an int too large for a float
        } else {
            "has the wrong type"
        };
        refuse(v, field, format!("{field} {what}: {}", shown(v)))
    };
    if v.is_instance_of::<PyBool>() {
        return Err(wrong());
    }
    v.extract::<T>().map_err(|_| wrong())
}

/// A finite f64 argument (times, steps): the check of a number the core takes as it is.
pub fn finite_arg(v: &Bound<'_, PyAny>, field: &str) -> PyResult<f64> {
    let x: f64 = arg(v, field)?;
    if x.is_finite() {
        Ok(x)
    } else {
        Err(refuse(
            v,
            field,
            format!("{field} must be finite, got {x:?}"),
        ))
    }
}

/// `ctx.key`, or `key` at the top level (ctx "").
pub(crate) fn path(ctx: &str, key: &str) -> String {
    if ctx.is_empty() {
        key.to_string()
    } else {
        format!("{ctx}.{key}")
    }
}

// The field's path is made only for a refusal: a scenario check reads ~45 fields.
pub(crate) fn get<'py>(
    d: &Bound<'py, PyDict>,
    ctx: &str,
    key: &str,
) -> PyResult<Bound<'py, PyAny>> {
    d.get_item(key)?.ok_or_else(|| {
        let field = path(ctx, key);
        input_error(d.py(), &field, d.py().None(), format!("{field} is missing"))
    })
}

/// Reads `key` from a spec dict; a missing or mistyped entry names `ctx.key`.
pub(crate) fn item<'py, T>(d: &Bound<'py, PyDict>, ctx: &str, key: &str) -> PyResult<T>
where
    T: for<'a> FromPyObject<'a, 'py>,
{
    let v = get(d, ctx, key)?;
    if !v.is_instance_of::<PyBool>()
        && let Ok(x) = v.extract::<T>()
    {
        return Ok(x);
    }
    arg(&v, &path(ctx, key))
}

/// Reads a bool flag (the one place a bool is the right type).
pub(crate) fn flag(d: &Bound<'_, PyDict>, ctx: &str, key: &str) -> PyResult<bool> {
    let v = get(d, ctx, key)?;
    let field = format!("{ctx}.{key}");
    v.cast::<PyBool>().map(|b| b.is_true()).map_err(|_| {
        refuse(
            &v,
            &field,
            format!("{field} must be a bool, got {}", shown(&v)),
        )
    })
}

/// A dict argument, or an InputError naming `field`.
pub fn as_dict<'py>(v: &Bound<'py, PyAny>, field: &str) -> PyResult<Bound<'py, PyDict>> {
    v.cast::<PyDict>().cloned().map_err(|_| {
        refuse(
            v,
            field,
            format!("{field} must be a dict, got {}", shown(v)),
        )
    })
}

pub(crate) fn sub<'py>(
    d: &Bound<'py, PyDict>,
    ctx: &str,
    key: &str,
) -> PyResult<Bound<'py, PyDict>> {
    let v = get(d, ctx, key)?;
    if let Ok(dict) = v.cast::<PyDict>() {
        return Ok(dict.clone());
    }
    as_dict(&v, &path(ctx, key))
}

fn fixed<const N: usize>(v: Vec<f64>, src: &Bound<'_, PyAny>, field: &str) -> PyResult<[f64; N]> {
    let n = v.len();
    v.try_into().map_err(|_| refuse_len(src, field, N, n))
}

/// The refusal of a vector of `got` entries where `want` are needed.
pub(crate) fn refuse_len(src: &Bound<'_, PyAny>, field: &str, want: usize, got: usize) -> PyErr {
    refuse(
        src,
        field,
        format!("{field} must have {want} entries, got {got}"),
    )
}

/// A vector of floats: a float64 numpy array, or a sequence of numbers. Text, bytes and bools
/// are refused (pyo3 alone would read b"abcde" as [97.0, 98.0, ...] and True as 1.0), and a
/// bad entry is named by its index.
pub fn float_vec(v: &Bound<'_, PyAny>, field: &str) -> PyResult<Vec<f64>> {
    // Tuples and lists first: tried as numpy arrays first, each would cost two raised errors
    // (most of a scenario check's time: a spec holds six such tuples).
    if let Ok(t) = v.cast::<PyTuple>() {
        return numbers(t.iter(), field);
    }
    if let Ok(l) = v.cast::<PyList>() {
        return numbers(l.iter(), field);
    }
    if let Ok(arr) = v.extract::<PyReadonlyArray1<'_, f64>>() {
        return Ok(arr.as_array().iter().copied().collect());
    }
    // Another numpy array must still be 1-D: numpy would hand out its (1,)-rows as numbers.
    if let Ok(shape) = v.getattr("shape").and_then(|s| s.extract::<Vec<usize>>())
        && shape.len() != 1
    {
        return Err(refuse(
            v,
            field,
            format!("{field} must be 1-D, got shape {shape:?}"),
        ));
    }
    if v.is_instance_of::<PyString>()
        || v.is_instance_of::<PyBytes>()
        || v.is_instance_of::<PyByteArray>()
    {
        return Err(refuse(
            v,
            field,
            format!("{field} must be a list of numbers, got {}", shown(v)),
        ));
    }
    let items: Vec<Bound<'_, PyAny>> = arg(v, field)?;
    numbers(items.into_iter(), field)
}

/// The numbers of a sequence; a bad entry is refused by [`arg`], named by its index (the name
/// is made only then).
fn numbers<'py>(items: impl Iterator<Item = Bound<'py, PyAny>>, field: &str) -> PyResult<Vec<f64>> {
    items
        .enumerate()
        .map(|(i, x)| match x.is_instance_of::<PyBool>() {
            false => match x.extract::<f64>() {
                Ok(f) => Ok(f),
                Err(_) => arg::<f64>(&x, &format!("{field}[{i}]")),
            },
            true => arg::<f64>(&x, &format!("{field}[{i}]")),
        })
        .collect()
}

/// A vector of flags: a numpy bool array, or a sequence of bools.
pub fn bool_vec(v: &Bound<'_, PyAny>, field: &str) -> PyResult<Vec<bool>> {
    if let Ok(arr) = v.extract::<PyReadonlyArray1<'_, bool>>() {
        return Ok(arr.as_array().iter().copied().collect());
    }
    arg::<Vec<bool>>(v, field)
}

pub(crate) fn floats(d: &Bound<'_, PyDict>, ctx: &str, key: &str) -> PyResult<Vec<f64>> {
    float_vec(&get(d, ctx, key)?, &path(ctx, key))
}

fn vector<const N: usize>(d: &Bound<'_, PyDict>, ctx: &str, key: &str) -> PyResult<[f64; N]> {
    let field = path(ctx, key);
    let v = get(d, ctx, key)?;
    fixed::<N>(float_vec(&v, &field)?, &v, &field)
}

/// A 5x5 matrix: a float64 numpy array, or 5 rows of 5 numbers.
pub fn matrix5(v: &Bound<'_, PyAny>, field: &str) -> PyResult<Matrix5<f64>> {
    matrix::<5, 5>(v, field)
}

/// An R x C matrix: a float64 numpy array, or R rows of C numbers.
pub fn matrix<const R: usize, const C: usize>(
    v: &Bound<'_, PyAny>,
    field: &str,
) -> PyResult<SMatrix<f64, R, C>> {
    let bad_shape = |shape: String| {
        refuse(
            v,
            field,
            format!("{field} must have shape ({R}, {C}), got {shape}"),
        )
    };
    if let Ok(arr) = v.extract::<PyReadonlyArray2<'_, f64>>() {
        let a = arr.as_array();
        if a.shape() != [R, C] {
            return Err(bad_shape(format!("{:?}", a.shape())));
        }
        return Ok(SMatrix::from_fn(|i, j| a[[i, j]]));
    }
    let rows = arg::<Vec<Bound<'_, PyAny>>>(v, field)?
        .iter()
        .enumerate()
        .map(|(i, r)| float_vec(r, &format!("{field}[{i}]")))
        .collect::<PyResult<Vec<_>>>()?;
    if rows.len() != R || rows.iter().any(|r| r.len() != C) {
        return Err(bad_shape(format!("{} rows", rows.len())));
    }
    Ok(SMatrix::from_fn(|i, j| rows[i][j]))
}

fn interp(d: &Bound<'_, PyDict>, ctx: &str, key: &str) -> PyResult<Interp> {
    let field = format!("{ctx}.{key}");
    let v = get(d, ctx, key)?;
    match arg::<String>(&v, &field)?.as_str() {
        "linear" => Ok(Interp::Linear),
        "hold" => Ok(Interp::Hold),
        _ => Err(refuse(
            &v,
            &field,
            format!("{field} must be 'linear' or 'hold', got {}", shown(&v)),
        )),
    }
}

pub fn params_from(d: &Bound<'_, PyDict>) -> PyResult<PantographParams> {
    read_checked(d, "params", PantographParams::validate)
}

pub fn fault_from(d: &Bound<'_, PyDict>) -> PyResult<FaultProfile> {
    let c = "fault";
    let py = d.py();
    let rho = Piecewise::new(
        RHO_FIELDS,
        floats(d, c, "rho_times")?,
        floats(d, c, "rho_values")?,
        interp(d, c, "rho_interp")?,
    )
    .map_err(|e| core_err(py, e))?;
    let bias_times = floats(d, c, "bias_times")?;
    let bias_values = floats(d, c, "bias_values")?;
    let bias_interp = interp(d, c, "bias_interp")?;
    let piecewise = if bias_times.is_empty() && bias_values.is_empty() {
        None
    } else {
        Some(
            Piecewise::new(BIAS_FIELDS, bias_times, bias_values, bias_interp)
                .map_err(|e| core_err(py, e))?,
        )
    };
    let entries_obj = get(d, c, "bias_sinusoids")?;
    let sinusoids_field = path(c, "bias_sinusoids");
    let entries: Vec<Bound<'_, PyAny>> = arg(&entries_obj, &sinusoids_field)?;
    let mut sinusoids = Vec::with_capacity(entries.len());
    for (i, e) in entries.iter().enumerate() {
        let field = format!("{sinusoids_field}[{i}]");
        let [amplitude, omega, phase] = fixed::<3>(float_vec(e, &field)?, e, &field)?;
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
    FaultProfile::new(rho, bias).map_err(|e| core_err(py, e))
}

pub fn noise_from(d: &Bound<'_, PyDict>) -> PyResult<Noise> {
    read_checked(d, "noise", Noise::validate)
}

/// The gains of an adaptive controller dict, named as the scenario's (`controller.gains.eta`).
pub fn gains_from(g: &Bound<'_, PyDict>) -> PyResult<AdaptiveGains<f64>> {
    let gc = "controller.gains";
    let gains = AdaptiveGains {
        gamma: matrix5(&get(g, gc, "Gamma")?, &path(gc, "Gamma"))?,
        gamma1: item(g, gc, "gamma1")?,
        gamma2: item(g, gc, "gamma2")?,
        eta: item(g, gc, "eta")?,
        rho0: item(g, gc, "rho0")?,
        epsilon: item(g, gc, "epsilon")?,
        beta: item(g, gc, "beta")?,
    };
    gains
        .validate()
        .map_err(|e| core_err(g.py(), e.within("gains").within("controller")))?;
    Ok(gains)
}

/// The adaptive FTC of a controller dict; Bbar1 comes from `params` (its m2).
pub fn adaptive_from(
    d: &Bound<'_, PyDict>,
    params: &PantographParams,
) -> PyResult<AdaptiveFtc<f64>> {
    let c = "controller";
    let p = matrix5(&get(d, c, "P")?, &path(c, "P"))?;
    let gains = gains_from(&sub(d, c, "gains")?)?;
    let initial = AdaptiveState {
        k1_hat: Vector5::from(vector::<5>(d, c, "k1_hat0")?),
        k4_hat: item(d, c, "k4_hat0")?,
        k5_hat: item(d, c, "k5_hat0")?,
    };
    AdaptiveFtc::new(&p, &b_bar1(params), gains, initial).map_err(|e| core_err(d.py(), e))
}

/// A span-periodic feedforward from its spec (`SpanFeedforward.to_core()`).
fn span_feedforward_from(d: &Bound<'_, PyDict>) -> PyResult<SpanFeedforward> {
    let c = "controller";
    let (n, g, lag, a) = (
        vector::<HARMONIC_SLOTS>(d, c, "harmonics")?,
        vector::<HARMONIC_SLOTS>(d, c, "gains")?,
        vector::<HARMONIC_SLOTS>(d, c, "lags")?,
        vector::<HARMONIC_SLOTS>(d, c, "amplitudes")?,
    );
    SpanFeedforward::new(
        Vector5::from(vector::<5>(d, c, "K")?),
        item(d, c, "u0")?,
        item(d, c, "omega")?,
        item(d, c, "phase")?,
        core::array::from_fn(|j| Slot {
            harmonic: n[j],
            gain: g[j],
            lag: lag[j],
            amplitude: a[j],
        }),
        item(d, c, "leakage")?,
        item(d, c, "head_mass")?,
    )
    .map_err(|e| core_err(d.py(), e))
}

/// An observer-based output feedback from its spec (`ObserverFeedback.to_core()`).
fn observer_feedback_from(d: &Bound<'_, PyDict>) -> PyResult<ObserverFeedback> {
    let c = "controller";
    let m = |key: &str| get(d, c, key);
    ObserverFeedback {
        a: matrix::<OBSERVER_STATES, OBSERVER_STATES>(&m("A")?, &path(c, "A"))?,
        b: SVector::from(vector::<OBSERVER_STATES>(d, c, "B")?),
        c: matrix::<OBSERVER_MEASUREMENTS, OBSERVER_STATES>(&m("C")?, &path(c, "C"))?,
        l: matrix::<OBSERVER_STATES, OBSERVER_MEASUREMENTS>(&m("L")?, &path(c, "L"))?,
        k: SVector::from(vector::<OBSERVER_STATES>(d, c, "K")?),
        k_chi: item(d, c, "k_chi")?,
        u0: item(d, c, "u0")?,
        y0: SVector::from(vector::<OBSERVER_MEASUREMENTS>(d, c, "y0")?),
        u_op: item(d, c, "u_op")?,
        u_min: item(d, c, "u_min")?,
        u_max: item(d, c, "u_max")?,
    }
    .new()
    .map_err(|e| core_err(d.py(), e))
}

pub fn controller_from(
    d: &Bound<'_, PyDict>,
    params: &PantographParams,
) -> PyResult<ControllerSpec> {
    let c = "controller";
    let py = d.py();
    let kind_obj = get(d, c, "kind")?;
    let kind_field = path(c, "kind");
    let kind: String = arg(&kind_obj, &kind_field)?;
    let spec = match kind.as_str() {
        "passive" => ControllerSpec::Passive(
            Passive::new(item(d, c, "uplift")?).map_err(|e| core_err(py, e))?,
        ),
        "fixed_gain" => ControllerSpec::FixedGain(
            FixedGain::new(Vector5::from(vector::<5>(d, c, "K")?), item(d, c, "u0")?)
                .map_err(|e| core_err(py, e))?,
        ),
        "pi" => ControllerSpec::PI(
            PI::new(item(d, c, "kp")?, item(d, c, "ki")?, item(d, c, "u0")?)
                .map_err(|e| core_err(py, e))?,
        ),
        "adaptive" => ControllerSpec::AdaptiveFtc(adaptive_from(d, params)?),
        "span_feedforward" => ControllerSpec::SpanFeedforward(span_feedforward_from(d)?),
        "observer_feedback" => ControllerSpec::ObserverFeedback(observer_feedback_from(d)?),
        _ => {
            return Err(refuse(
                &kind_obj,
                &kind_field,
                format!(
                    "{kind_field} {} is not one of passive, fixed_gain, pi, adaptive, \
                     span_feedforward, observer_feedback",
                    shown(&kind_obj)
                ),
            ));
        }
    };
    Ok(spec)
}

/// An optional number: None, or a float.
pub(crate) fn optional(d: &Bound<'_, PyDict>, ctx: &str, key: &str) -> PyResult<Option<f64>> {
    let v = get(d, ctx, key)?;
    if v.is_none() {
        Ok(None)
    } else {
        arg(&v, &path(ctx, key)).map(Some)
    }
}

/// Where a scenario keeps its actuator.
pub const ACTUATOR: &str = "actuator";

/// The actuator of a scenario: None (ideal), or its limits. Checked with the scenario (its lag
/// is checked against dt).
pub fn actuator_from(v: &Bound<'_, PyAny>) -> PyResult<Option<Actuator>> {
    if v.is_none() {
        return Ok(None);
    }
    read(&as_dict(v, ACTUATOR)?, ACTUATOR).map(Some)
}

/// Where a scenario keeps its sampled controller.
pub const SAMPLING: &str = "sampling";

/// A precision's name, as `Sampling.precision` spells it.
pub fn precision_from(v: &Bound<'_, PyAny>, field: &str) -> PyResult<Precision> {
    let name: String = arg(v, field)?;
    match name.as_str() {
        "f64" => Ok(Precision::F64),
        "f32" => Ok(Precision::F32),
        _ => Err(refuse(
            v,
            field,
            format!("{field} must be 'f64' or 'f32', got {}", shown(v)),
        )),
    }
}

/// A scenario's sampling: None (the continuous loop), or the sampled controller's period,
/// delay, precision, seed and sensors (`SamplingSpec`). Checked with the scenario (against dt).
pub fn sampling_from(v: &Bound<'_, PyAny>) -> PyResult<Option<Sampling>> {
    if v.is_none() {
        return Ok(None);
    }
    let d = as_dict(v, SAMPLING)?;
    let c = SAMPLING;
    let sensors = sub(&d, c, "sensors")?;
    let ctx = path(c, "sensors");
    let sensor = |name: &str| read(&sub(&sensors, &ctx, name)?, &path(&ctx, name));
    Ok(Some(Sampling {
        period: item(&d, c, "period")?,
        delay: item(&d, c, "delay")?,
        precision: precision_from(&get(&d, c, "precision")?, &path(c, "precision"))?,
        seed: item(&d, c, "seed")?,
        sensors: Sensors {
            head_position: sensor("head_position")?,
            head_velocity: sensor("head_velocity")?,
            frame_position: sensor("frame_position")?,
            frame_velocity: sensor("frame_velocity")?,
            contact_force: sensor("contact_force")?,
        },
    }))
}

pub fn scenario_from(d: &Bound<'_, PyDict>) -> PyResult<Scenario> {
    let c = ""; // the scenario's own fields are named bare: `dt`, `params.m1`
    let params = params_from(&sub(d, c, "params")?)?;
    let every_obj = get(d, c, "record_every")?;
    let record_every: i64 = arg(&every_obj, "record_every")?;
    if record_every < 1 {
        return Err(refuse(
            &every_obj,
            "record_every",
            format!("record_every must be >= 1, got {record_every}"),
        ));
    }
    let sc = Scenario {
        params,
        fault: fault_from(&sub(d, c, "fault")?)?,
        noise: noise_from(&sub(d, c, "noise")?)?,
        controller: controller_from(&sub(d, c, "controller")?, &params)?,
        actuator: actuator_from(&get(d, c, "actuator")?)?,
        reference: item(d, c, "reference")?,
        x0: {
            let v = get(d, c, "x0")?;
            fixed::<5>(float_vec(&v, "x0")?, &v, "x0")?
        },
        t_end: item(d, c, "t_end")?,
        dt: item(d, c, "dt")?,
        record_every: record_every as usize,
        divergence_bound: item(d, c, "divergence_bound")?,
        max_output_bytes: item(d, c, "max_output_bytes")?,
        sampling: sampling_from(&get(d, c, "sampling")?)?,
    };
    sc.validate().map_err(|e| core_err(d.py(), e))?;
    Ok(sc)
}

/// Moves a recording's channels into the dict `d` as numpy arrays under their names
/// (`panto_core::recording`): one-dimensional, or a row of `width` values per sample.
pub fn channels_dict<R: Recording>(
    py: Python<'_>,
    d: &Bound<'_, PyDict>,
    rec: &mut R,
) -> PyResult<()> {
    rec.take_channels(|channel, column| match column {
        Column::F64(v) if channel.width == 1 => d.set_item(channel.name, v.into_pyarray(py)),
        Column::F64(v) => {
            let rows = v.len() / channel.width;
            d.set_item(
                channel.name,
                v.into_pyarray(py).reshape([rows, channel.width])?,
            )
        }
        Column::Bool(v) => d.set_item(channel.name, v.into_pyarray(py)),
    })
}

/// A run's recording as a dict of numpy arrays (the `SimResultSpec` of `_core.pyi`).
pub fn result_dict<'py>(py: Python<'py>, mut out: SimResult) -> PyResult<Bound<'py, PyDict>> {
    let d = PyDict::new(py);
    channels_dict(py, &d, &mut out)?;
    if !out.firmware.is_empty() {
        let f = PyDict::new(py);
        channels_dict(py, &f, &mut out.firmware)?;
        d.set_item("firmware", f)?;
    }
    d.set_item("diverged_at", out.diverged_at)?;
    Ok(d)
}

/// An (r, c) numpy array from a function of (row, column).
pub fn array2<'py>(
    py: Python<'py>,
    rows: usize,
    cols: usize,
    f: impl Fn(usize, usize) -> f64,
) -> PyResult<Bound<'py, PyArray2<f64>>> {
    let v: Vec<f64> = (0..rows * cols).map(|k| f(k / cols, k % cols)).collect();
    v.into_pyarray(py).reshape([rows, cols])
}

/// A run's streamed metrics: {"diverged_at", "windows": [window dict or None]}.
pub fn run_metrics_dict<'py>(
    py: Python<'py>,
    run: panto_core::sim::RunMetrics,
) -> PyResult<Bound<'py, PyDict>> {
    let d = PyDict::new(py);
    d.set_item("diverged_at", run.diverged_at)?;
    let windows = run
        .windows
        .iter()
        .map(|w| match w {
            Ok((m, e)) => {
                let d = to_dict(py, m)?;
                write_into(&d, e)?;
                Ok(d.into_any())
            }
            Err(_) => Ok(py.None().into_bound(py)),
        })
        .collect::<PyResult<Vec<_>>>()?;
    d.set_item("windows", windows)?;
    if let Some(trace) = run.trace {
        d.set_item("trace", result_dict(py, trace)?)?;
    }
    Ok(d)
}
