//! The finite-element catenary's bindings: spec dicts in (read here, checked by the core),
//! numpy arrays out, the GIL released around the run.

use numpy::{IntoPyArray, PyArrayMethods};
use panto_core::fe::{
    ActivePantograph, CatenarySpec, Damping, DropperSpec, DropperStiffness, FeGroup, FeRun,
    Irregularity, Pantograph, Trailing, Train,
};
use pyo3::exceptions::PyKeyboardInterrupt;
use pyo3::prelude::*;
use pyo3::types::PyDict;

use crate::convert::{
    actuator_from, as_dict, channels_dict, controller_from, core_err, fault_from, float_vec, get,
    input_error, item, noise_from, params_from, sampling_from, sub,
};
use crate::interrupt::run_interruptibly;
use crate::schema::{read, read_lenient};

fn has(d: &Bound<'_, PyDict>, key: &str) -> PyResult<bool> {
    Ok(d.get_item(key)?.is_some())
}

/// Exactly one of `a` and `b` in `d`: which.
fn one_of(d: &Bound<'_, PyDict>, ctx: &str, a: &str, b: &str) -> PyResult<bool> {
    match (has(d, a)?, has(d, b)?) {
        (true, false) => Ok(true),
        (false, true) => Ok(false),
        _ => Err(input_error(
            d.py(),
            ctx,
            d.clone().into_any().unbind(),
            format!("{ctx} needs exactly one of {a} and {b}"),
        )),
    }
}

/// The catenary of a spec dict (`FeCatenarySpec` of `_core.pyi`).
pub fn catenary_from(v: &Bound<'_, PyAny>) -> PyResult<CatenarySpec> {
    let c = "catenary";
    let d = &as_dict(v, c)?;
    let dropper = sub(d, c, "dropper")?;
    let stiffness = if one_of(&dropper, "catenary.dropper", "axial_stiffness", "stiffness")? {
        DropperStiffness::Axial(item(&dropper, "catenary.dropper", "axial_stiffness")?)
    } else {
        DropperStiffness::Fixed(item(&dropper, "catenary.dropper", "stiffness")?)
    };
    let damping = sub(d, c, "damping")?;
    let damping = if one_of(&damping, "catenary.damping", "ratio", "alpha")? {
        Damping::Ratio {
            ratio: item(&damping, "catenary.damping", "ratio")?,
            f_low: item(&damping, "catenary.damping", "f_low")?,
            f_high: item(&damping, "catenary.damping", "f_high")?,
        }
    } else {
        Damping::Rayleigh {
            alpha: item(&damping, "catenary.damping", "alpha")?,
            beta: item(&damping, "catenary.damping", "beta")?,
        }
    };
    let spec = CatenarySpec {
        span_length: item(d, c, "span_length")?,
        n_spans: item(d, c, "n_spans")?,
        encumbrance: item(d, c, "encumbrance")?,
        presag: item(d, c, "presag")?,
        dropper_positions: float_vec(
            &get(d, c, "dropper_positions")?,
            "catenary.dropper_positions",
        )?,
        contact_wire: read(&sub(d, c, "contact_wire")?, "catenary.contact_wire")?,
        messenger: read(&sub(d, c, "messenger")?, "catenary.messenger")?,
        dropper: DropperSpec {
            mass_per_length: item(&dropper, "catenary.dropper", "mass_per_length")?,
            stiffness,
        },
        clamp_mass_messenger: item(d, c, "clamp_mass_messenger")?,
        clamp_mass_contact: item(d, c, "clamp_mass_contact")?,
        messenger_support_stiffness: item(d, c, "messenger_support_stiffness")?,
        steady_arm: read(&sub(d, c, "steady_arm")?, "catenary.steady_arm")?,
        damping,
        element_length: item(d, c, "element_length")?,
        gravity: item(d, c, "gravity")?,
        // None or missing: a catenary as designed.
        irregularity: match d.get_item("irregularity")? {
            Some(v) if !v.is_none() => read_lenient(
                &as_dict(&v, "catenary.irregularity")?,
                "catenary.irregularity",
            )?,
            _ => Irregularity::default(),
        },
    };
    spec.validate().map_err(|e| core_err(d.py(), e))?;
    Ok(spec)
}

/// The pantographs of a passage: the pantograph of a spec dict, leading, and the optional
/// "trailing" list of {"spacing" [m], "pantograph"} dicts behind it.
pub fn train_from(v: &Bound<'_, PyAny>) -> PyResult<Train> {
    let d = &as_dict(v, "pantograph")?;
    let leading = pantograph_in(d, "pantograph")?;
    let mut trailing = Vec::new();
    if let Some(list) = d.get_item("trailing")?.filter(|v| !v.is_none()) {
        for (i, t) in list.try_iter()?.enumerate() {
            let ctx = format!("trailing[{i}]");
            let t = as_dict(&t?, &ctx)?;
            trailing.push(Trailing {
                spacing: item(&t, &ctx, "spacing")?,
                pantograph: pantograph_in(
                    &sub(&t, &ctx, "pantograph")?,
                    &format!("{ctx}.pantograph"),
                )?,
            });
        }
    }
    Ok(Train { leading, trailing })
}

/// The pantograph of a spec dict (its errors in `c`): kind "two_mass", "three_mass", "force"
/// or "paper".
fn pantograph_in(d: &Bound<'_, PyDict>, c: &str) -> PyResult<Pantograph> {
    let kind: String = item(d, c, "kind")?;
    let chain = |n: usize| -> PyResult<Pantograph> {
        let mut masses = Vec::with_capacity(n);
        let mut stiffness = Vec::with_capacity(n);
        let mut damping = Vec::with_capacity(n);
        for (i, (m, k, b)) in [("m1", "k1", "c1"), ("m2", "k2", "c2"), ("m3", "k3", "c3")]
            .into_iter()
            .take(n)
            .enumerate()
        {
            let _ = i;
            masses.push(item(d, c, m)?);
            stiffness.push(item(d, c, k)?);
            damping.push(item(d, c, b)?);
        }
        Ok(Pantograph::Lumped {
            masses,
            stiffness,
            damping,
            static_force: item(d, c, "static_force")?,
        })
    };
    match kind.as_str() {
        "two_mass" => chain(2),
        "three_mass" => chain(3),
        "force" => Ok(Pantograph::Force(item(d, c, "force")?)),
        "paper" => {
            let params = params_from(&sub(d, c, "params")?)?;
            let controller = controller_from(&sub(d, c, "controller")?, &params)?;
            Ok(Pantograph::Active(Box::new(ActivePantograph {
                params,
                controller,
                fault: fault_from(&sub(d, c, "fault")?)?,
                noise: noise_from(&sub(d, c, "noise")?)?,
                reference: item(d, c, "reference")?,
                actuator: actuator_from(&get(d, c, "actuator")?)?,
                sampling: sampling_from(&get(d, c, "sampling")?)?,
            })))
        }
        other => Err(input_error(
            d.py(),
            &format!("{c}.kind"),
            other.into_pyobject(d.py())?.into_any().unbind(),
            format!("{c}.kind must be 'two_mass', 'three_mass', 'force' or 'paper', got {other:?}"),
        )),
    }
}

fn run_from(v: &Bound<'_, PyAny>) -> PyResult<FeRun> {
    read_lenient(&as_dict(v, "run")?, "run")
}

/// Checks an FE catenary's spec (every value, as the FE functions do) without solving it.
#[pyfunction]
#[pyo3(signature = (catenary: "FeCatenarySpec") -> "None")]
pub fn check_fe_catenary(catenary: &Bound<'_, PyAny>) -> PyResult<()> {
    catenary_from(catenary).map(|_| ())
}

/// The steady arm (mass [kg] and vertical stiffness [N/m] at the clamp) of a hinged arm: its
/// length [m], mass [kg], pull [N] and clamp mass [kg] (`panto_core::fe::HingedSteadyArm`).
#[pyfunction]
#[pyo3(signature = (arm: "HingedSteadyArmSpec") -> "SteadyArmSpec")]
pub fn fe_hinged_steady_arm<'py>(arm: &Bound<'py, PyAny>) -> PyResult<Bound<'py, PyDict>> {
    let py = arm.py();
    let hinged = crate::schema::read_checked(
        &as_dict(arm, "steady_arm")?,
        "steady_arm",
        panto_core::fe::HingedSteadyArm::validate,
    )?;
    let at_clamp = hinged.steady_arm().map_err(|e| core_err(py, e))?;
    crate::schema::to_dict(py, &at_clamp)
}

/// Checks an FE pantograph's spec, with the pantographs trailing it (every value, as the FE
/// functions do).
#[pyfunction]
#[pyo3(signature = (pantograph: "dict[str, Any]") -> "None")]
pub fn check_fe_pantograph(pantograph: &Bound<'_, PyAny>) -> PyResult<()> {
    let panto = train_from(pantograph)?;
    panto.validate().map_err(|e| core_err(pantograph.py(), e))
}

/// Checks a passage's inputs (the pantograph, and the run on the catenary) as a run does,
/// without solving; the steps it would take.
#[pyfunction]
#[pyo3(signature = (catenary: "FeCatenarySpec", pantograph: "dict[str, Any]", run: "FeRunSpec") -> "int")]
pub fn check_fe_passage(
    catenary: &Bound<'_, PyAny>,
    pantograph: &Bound<'_, PyAny>,
    run: &Bound<'_, PyAny>,
) -> PyResult<usize> {
    let spec = catenary_from(catenary)?;
    let panto = train_from(pantograph)?;
    let run = run_from(run)?;
    panto_core::fe::check_passage(&spec, &panto, &run).map_err(|e| core_err(catenary.py(), e))
}

/// The catenary at rest: node x, wire heights, dropper lengths and tensions, supports.
#[pyfunction]
#[pyo3(signature = (catenary: "FeCatenarySpec") -> "dict[str, Any]")]
pub fn fe_static<'py>(
    py: Python<'py>,
    catenary: &Bound<'py, PyAny>,
) -> PyResult<Bound<'py, PyDict>> {
    let spec = catenary_from(catenary)?;
    let st = py
        .detach(|| panto_core::fe::static_state(&spec))
        .map_err(|e| core_err(py, e))?;
    let per = panto_core::fe::mesh::PER_NODE;
    let n = st.mesh.n_nodes();
    let d = PyDict::new(py);
    let contact: Vec<f64> = (0..n)
        .map(|i| st.q[per * i + panto_core::fe::mesh::CONTACT_W])
        .collect();
    let messenger: Vec<f64> = (0..n).map(|i| st.messenger_height(&spec, i)).collect();
    let dropper_x: Vec<f64> = st
        .mesh
        .dropper_nodes
        .iter()
        .map(|&k| st.mesh.x[k])
        .collect();
    let support_x: Vec<f64> = spec.support_positions().collect();
    d.set_item("x", st.mesh.x.clone().into_pyarray(py))?;
    d.set_item("contact_wire", contact.into_pyarray(py))?;
    d.set_item("messenger", messenger.into_pyarray(py))?;
    d.set_item("dropper_x", dropper_x.into_pyarray(py))?;
    d.set_item("dropper_length", st.dropper_length.into_pyarray(py))?;
    d.set_item("dropper_tension", st.dropper_tension.into_pyarray(py))?;
    d.set_item("dropper_stiffness", st.dropper_stiffness.into_pyarray(py))?;
    d.set_item("support_x", support_x.into_pyarray(py))?;
    Ok(d)
}

/// Static uplift [m] of the contact wire under an upward point force [N] at each position [m].
#[pyfunction]
#[pyo3(signature = (catenary: "FeCatenarySpec", positions: "list[float]", force: "float") -> "NDArray[np.float64]")]
pub fn fe_elasticity<'py>(
    py: Python<'py>,
    catenary: &Bound<'py, PyAny>,
    positions: &Bound<'py, PyAny>,
    force: f64,
) -> PyResult<Bound<'py, numpy::PyArray1<f64>>> {
    let spec = catenary_from(catenary)?;
    let xs = float_vec(positions, "positions")?;
    let out = py
        .detach(|| panto_core::fe::elasticity(&spec, &xs, force))
        .map_err(|e| core_err(py, e))?;
    Ok(out.into_pyarray(py))
}

/// Runs a pantograph (or a moving force) over the catenary; stops on Ctrl-C.
#[pyfunction]
#[pyo3(signature = (catenary: "FeCatenarySpec", pantograph: "dict[str, Any]", run: "FeRunSpec") -> "FePassageSpec")]
pub fn fe_simulate<'py>(
    py: Python<'py>,
    catenary: &Bound<'py, PyAny>,
    pantograph: &Bound<'py, PyAny>,
    run: &Bound<'py, PyAny>,
) -> PyResult<Bound<'py, PyDict>> {
    let spec = catenary_from(catenary)?;
    let panto = train_from(pantograph)?;
    let run = run_from(run)?;
    let out = interruptible(py, |stop| {
        panto_core::fe::simulate_fe(&spec, &panto, &run, stop)
    })?;
    result_dict(py, &spec, out)
}

/// Runs each (pantograph, run) pair of `passages` over the catenary, `lanes` of them side by
/// side in one solve (1, 2, 4 or 8; None: the core picks for this CPU), each group on one of
/// `workers` threads (0: one per core); one result dict each, as `fe_simulate`'s. Every run
/// takes the same dt. Stops on Ctrl-C.
#[pyfunction]
#[pyo3(signature = (catenary: "FeCatenarySpec", passages: "list[tuple[dict[str, Any], FeRunSpec]]", lanes: "int | None" = None, workers: "int" = 0) -> "list[FePassageSpec]")]
pub fn fe_simulate_pack<'py>(
    py: Python<'py>,
    catenary: &Bound<'py, PyAny>,
    passages: &Bound<'py, PyAny>,
    lanes: Option<usize>,
    workers: usize,
) -> PyResult<Vec<Bound<'py, PyDict>>> {
    let (spec, out) = run_pack(py, catenary, passages, |spec, pairs, stop| {
        panto_core::fe::simulate_fe_pack(spec, pairs, lanes, workers, stop)
    })?;
    out.into_iter().map(|r| result_dict(py, &spec, r)).collect()
}

/// Each passage's EN 50318 figures over its own stretches (`stretches[i]`: (from, to) pairs
/// [m] for passage i), taken while it runs (no trace kept); otherwise as `fe_simulate_pack`. One dict a passage: "stretches" (a dict of
/// figures a stretch, the uplift in m), "steps", "slack_changes", "diverged_at".
#[pyfunction]
#[pyo3(signature = (catenary: "FeCatenarySpec", passages: "list[tuple[dict[str, Any], FeRunSpec]]", stretches: "list[list[tuple[float, float]]]", lanes: "int | None" = None, workers: "int" = 0) -> "list[dict[str, Any]]")]
pub fn fe_pack_statistics<'py>(
    py: Python<'py>,
    catenary: &Bound<'py, PyAny>,
    passages: &Bound<'py, PyAny>,
    stretches: Vec<Vec<(f64, f64)>>,
    lanes: Option<usize>,
    workers: usize,
) -> PyResult<Vec<Bound<'py, PyDict>>> {
    let each: Vec<&[(f64, f64)]> = stretches.iter().map(Vec::as_slice).collect();
    let (spec, out) = run_pack(py, catenary, passages, |spec, pairs, stop| {
        panto_core::fe::simulate_fe_pack_statistics(spec, pairs, &each, lanes, workers, stop)
    })?;
    out.into_iter()
        .map(|p| statistics_dict(py, &spec, p))
        .collect()
}

/// Reads a pack's catenary and (pantograph, run) pairs and runs `f` on them, interruptibly.
fn run_pack<T: Send>(
    py: Python<'_>,
    catenary: &Bound<'_, PyAny>,
    passages: &Bound<'_, PyAny>,
    f: impl FnOnce(
        &CatenarySpec,
        &[(&Train, &FeRun)],
        &std::sync::atomic::AtomicBool,
    ) -> Result<Option<T>, panto_core::CoreError>
    + Send,
) -> PyResult<(CatenarySpec, T)> {
    let spec = catenary_from(catenary)?;
    let specs = passages_from(py, passages)?;
    let pairs: Vec<(&Train, &FeRun)> = specs.iter().map(|(p, r)| (p, r)).collect();
    let out = interruptible(py, |stop| f(&spec, &pairs, stop))?;
    Ok((spec, out))
}

/// The (pantograph, run) pairs of a pack, read here, checked by the core.
fn passages_from(py: Python<'_>, passages: &Bound<'_, PyAny>) -> PyResult<Vec<(Train, FeRun)>> {
    let mut specs = Vec::new();
    for (i, item) in passages.try_iter()?.enumerate() {
        let (p, r): (Bound<'_, PyAny>, Bound<'_, PyAny>) = item?.extract().map_err(|_| {
            input_error(
                py,
                &format!("passages[{i}]"),
                passages.clone().unbind(),
                format!("passages[{i}] must be a (pantograph, run) pair"),
            )
        })?;
        specs.push((train_from(&p)?, run_from(&r)?));
    }
    Ok(specs)
}

/// A passage's streamed figures as a dict: "stretches" (the leading pantograph's, a dict of
/// figures a stretch, the uplift in m), "trailing" (each trailing one's, the same way),
/// "steps", "slack_changes", "diverged_at", and "trace" when asked for.
fn statistics_dict<'py>(
    py: Python<'py>,
    spec: &CatenarySpec,
    mut p: panto_core::fe::FeStatistics,
) -> PyResult<Bound<'py, PyDict>> {
    let d = PyDict::new(py);
    if let Some(trace) = p.trace.take() {
        d.set_item("trace", result_dict(py, spec, trace)?)?;
    }
    d.set_item("stretches", stretch_rows(py, &p.stretches)?)?;
    let trailing = p
        .trailing
        .iter()
        .map(|t| stretch_rows(py, t))
        .collect::<PyResult<Vec<_>>>()?;
    d.set_item("trailing", trailing)?;
    d.set_item("steps", p.steps)?;
    d.set_item("slack_changes", p.slack_changes)?;
    d.set_item("diverged_at", p.diverged_at)?;
    Ok(d)
}

/// One pantograph's figures, a dict a stretch: its contact-force [`Metrics`] fields (the
/// core's record), the uplift in m (the largest over the stretch's supports), and "supports",
/// each support's (position [m], uplift [m]).
///
/// [`Metrics`]: panto_core::metrics::Metrics
fn stretch_rows<'py>(
    py: Python<'py>,
    stretches: &[panto_core::fe::StretchStatistics],
) -> PyResult<Vec<Bound<'py, PyDict>>> {
    stretches
        .iter()
        .map(|s| {
            let row = crate::schema::to_dict(py, &s.metrics)?;
            row.set_item("uplift", s.uplift)?;
            row.set_item("supports", s.supports.clone())?;
            Ok(row)
        })
        .collect()
}

/// `fe_simulate_pack` over several catenaries at once: `groups` is a list of (catenary,
/// passages) pairs; every lane group of every catenary's pack runs on one of `workers` threads
/// (0: one per core). One list of result dicts a group, as `fe_simulate`'s. Errors name
/// `groups[g]`. Stops on Ctrl-C.
#[pyfunction]
#[pyo3(signature = (groups: "list[tuple[FeCatenarySpec, list[tuple[dict[str, Any], FeRunSpec]]]]", lanes: "int | None" = None, workers: "int" = 0) -> "list[list[FePassageSpec]]")]
pub fn fe_groups_simulate<'py>(
    py: Python<'py>,
    groups: &Bound<'py, PyAny>,
    lanes: Option<usize>,
    workers: usize,
) -> PyResult<Vec<Vec<Bound<'py, PyDict>>>> {
    let read = read_groups(py, groups, 2, |_| Ok(()))?;
    let (ran, signal) = run_interruptibly(py, |stop| {
        let fe_groups: Vec<(&CatenarySpec, Vec<(&Train, &FeRun)>)> = read
            .iter()
            .map(|(spec, pairs, ())| (spec, pairs.iter().map(|(p, r)| (p, r)).collect()))
            .collect();
        panto_core::fe::simulate_fe_groups(&fe_groups, lanes, workers, stop)
    })?;
    let out = grouped_outcome(py, ran, signal)?;
    out.into_iter()
        .zip(&read)
        .map(|(group, (spec, _, ()))| {
            group
                .into_iter()
                .map(|r| result_dict(py, spec, r))
                .collect()
        })
        .collect()
}

/// A groups call's outcome: its output, the Ctrl-C that stopped it, or its error with the
/// group in front of the core's location (which holds three parts at most).
fn grouped_outcome<T>(
    py: Python<'_>,
    ran: Result<Option<T>, (usize, panto_core::CoreError)>,
    signal: Option<PyErr>,
) -> PyResult<T> {
    if let Some(e) = signal {
        return Err(e);
    }
    match ran {
        Ok(Some(out)) => Ok(out),
        Ok(None) => Err(PyKeyboardInterrupt::new_err("simulation stopped")),
        Err((g, e)) => {
            let value = e.value.into_pyobject(py)?.into_any().unbind();
            let field = format!("groups[{g}].{}", e.field_path());
            Err(input_error(py, &field, value, format!("groups[{g}].{e}")))
        }
    }
}

/// `fe_pack_statistics` over several catenaries at once: `groups` is a list of (catenary,
/// passages, stretches) triples, each as `fe_pack_statistics` takes them; every lane group of
/// every catenary's pack runs on one of `workers` threads (0: one per core). One list of
/// per-passage dicts a group. With `trace_thin` = m, each dict also holds "trace": every
/// m-th record of the passage, as `fe_simulate` returns it. Errors name `groups[g]`. Stops on
/// Ctrl-C.
#[pyfunction]
#[pyo3(signature = (groups: "list[tuple[FeCatenarySpec, list[tuple[dict[str, Any], FeRunSpec]], list[list[tuple[float, float]]]]]", lanes: "int | None" = None, workers: "int" = 0, trace_thin: "int | None" = None) -> "list[list[dict[str, Any]]]")]
pub fn fe_groups_statistics<'py>(
    py: Python<'py>,
    groups: &Bound<'py, PyAny>,
    lanes: Option<usize>,
    workers: usize,
    trace_thin: Option<usize>,
) -> PyResult<Vec<Vec<Bound<'py, PyDict>>>> {
    let read = read_groups(py, groups, 3, |item| {
        item.get_item(2)?.extract::<Vec<Vec<(f64, f64)>>>()
    })?;
    let (ran, signal) = run_interruptibly(py, |stop| {
        let fe_groups: Vec<FeGroup<'_>> = read
            .iter()
            .map(|(spec, pairs, stretches)| FeGroup {
                catenary: spec,
                passages: pairs.iter().map(|(p, r)| (p, r)).collect(),
                stretches: stretches.iter().map(Vec::as_slice).collect(),
                trace_every: trace_thin,
            })
            .collect();
        panto_core::fe::simulate_fe_groups_statistics(&fe_groups, lanes, workers, stop)
    })?;
    let out = grouped_outcome(py, ran, signal)?;
    out.into_iter()
        .zip(&read)
        .map(|(group, (spec, _, _))| {
            group
                .into_iter()
                .map(|p| statistics_dict(py, spec, p))
                .collect()
        })
        .collect()
}

/// A group of a groups call, read: its catenary, its passages and what follows them.
type Group<R> = (CatenarySpec, Vec<(Train, FeRun)>, R);

/// A groups call's groups, read: each a sequence of `len` items, (catenary, passages, ...),
/// `rest` reading what follows the passages; a refusal names `groups[g]`.
fn read_groups<'py, R>(
    py: Python<'py>,
    groups: &Bound<'py, PyAny>,
    len: usize,
    rest: impl Fn(&Bound<'py, PyAny>) -> PyResult<R>,
) -> PyResult<Vec<Group<R>>> {
    let shape = if len == 2 {
        "a (catenary, passages) pair"
    } else {
        "a (catenary, passages, stretches) triple"
    };
    let mut read = Vec::new();
    for (g, item) in groups.try_iter()?.enumerate() {
        let item = item?;
        let where_ = format!("groups[{g}]");
        let refuse = || {
            let message = format!("{where_} must be {shape}");
            input_error(py, &where_, groups.clone().unbind(), message)
        };
        if item.len().ok() != Some(len) {
            return Err(refuse());
        }
        let catenary = item.get_item(0)?;
        let spec = catenary_from(&catenary).map_err(|e| prefixed(py, e, &where_))?;
        let pairs = passages_from(py, &item.get_item(1)?).map_err(|e| prefixed(py, e, &where_))?;
        read.push((spec, pairs, rest(&item).map_err(|_| refuse())?));
    }
    Ok(read)
}

/// An InputError raised while reading group `where_`, with the group in front of its field.
fn prefixed(py: Python<'_>, e: PyErr, where_: &str) -> PyErr {
    let value = e.value(py);
    match (value.getattr("field"), value.getattr("value")) {
        (Ok(field), Ok(v)) => {
            let field: String = field.extract().unwrap_or_default();
            input_error(
                py,
                &format!("{where_}.{field}"),
                v.unbind(),
                format!("{where_}: {value}"),
            )
        }
        _ => e,
    }
}

/// The lanes `fe_simulate_pack` takes for `count` passages on this CPU when not told.
#[pyfunction]
#[pyo3(signature = (count: "int") -> "int")]
pub fn fe_pack_width(count: usize) -> usize {
    panto_core::fe::pack_width(count)
}

/// Runs `f` with the GIL released and a stop flag raised on Ctrl-C: its result, a refusal as
/// the exception naming the field, or KeyboardInterrupt when it stopped.
fn interruptible<T: Send>(
    py: Python<'_>,
    f: impl FnOnce(&std::sync::atomic::AtomicBool) -> Result<Option<T>, panto_core::CoreError> + Send,
) -> PyResult<T> {
    let (out, signal) = run_interruptibly(py, f)?;
    if let Some(e) = signal {
        return Err(e);
    }
    match out.map_err(|e| core_err(py, e))? {
        Some(out) => Ok(out),
        None => Err(PyKeyboardInterrupt::new_err("simulation stopped")),
    }
}

/// A passage's record as the dict of arrays `fe_simulate` returns.
fn result_dict<'py>(
    py: Python<'py>,
    spec: &CatenarySpec,
    mut out: panto_core::fe::FeResult,
) -> PyResult<Bound<'py, PyDict>> {
    let trailing = std::mem::take(&mut out.trailing)
        .into_iter()
        .map(|t| pantograph_dict(py, t))
        .collect::<PyResult<Vec<_>>>()?;
    let n = out.time.len();
    let supports = spec.n_spans + 1;
    let support_x: Vec<f64> = spec.support_positions().collect();
    let (uplift, slack) = (
        std::mem::take(&mut out.support_uplift),
        std::mem::take(&mut out.slack_droppers),
    );
    let (energy, work) = (
        std::mem::take(&mut out.energy),
        std::mem::take(&mut out.work),
    );
    let (slack_changes, steps, diverged_at) = (out.slack_changes, out.steps, out.diverged_at);
    let d = pantograph_dict(py, out)?;
    d.set_item("support_x", support_x.into_pyarray(py))?;
    d.set_item(
        "support_uplift",
        uplift.into_pyarray(py).reshape([n, supports])?,
    )?;
    d.set_item("slack_droppers", slack.into_pyarray(py))?;
    d.set_item("energy", energy.into_pyarray(py))?;
    d.set_item("work", work.into_pyarray(py))?;
    d.set_item("slack_changes", slack_changes)?;
    d.set_item("steps", steps)?;
    d.set_item("diverged_at", diverged_at)?;
    d.set_item("trailing", trailing)?;
    Ok(d)
}

/// One pantograph's channels of a record: time, position, contact force, head, wire at
/// contact, and an active pantograph's firmware channels (no rows for the others).
fn pantograph_dict(
    py: Python<'_>,
    mut out: panto_core::fe::FeResult,
) -> PyResult<Bound<'_, PyDict>> {
    let d = PyDict::new(py);
    channels_dict(py, &d, &mut out)?;
    Ok(d)
}
