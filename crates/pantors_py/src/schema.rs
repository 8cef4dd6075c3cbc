//! The core's records ([`panto_core::schema`]) to and from spec dicts, field by field through
//! the records' own tables, and the tables themselves for `pantors.codegen`.

use panto_core::recording::Recording;
use panto_core::schema::{Field, Schema, Visitor};
use pyo3::prelude::*;
use pyo3::types::{PyDict, PyList};

use crate::convert::{core_err, flag, float_vec, get, item, optional, path, refuse_len};

/// Reads a record's fields from a spec dict; a refusal names `ctx.field`. With `optional`
/// (a data file's table), a field the record does not require keeps its default when the
/// dict leaves it out.
pub struct DictReader<'a, 'py> {
    dict: &'a Bound<'py, PyDict>,
    ctx: &'a str,
    optional: &'static [Field],
}

impl DictReader<'_, '_> {
    /// True when `name` is left out and may be.
    fn keeps_default(&self, name: &str) -> PyResult<bool> {
        let optional = self.optional.iter().any(|f| f.name == name && !f.required);
        Ok(optional && self.dict.get_item(name)?.is_none())
    }
}

/// Reads one field unless it keeps its default.
macro_rules! field {
    ($self:ident, $name:ident, $read:expr) => {{
        if !$self.keeps_default($name)? {
            $read;
        }
        Ok(())
    }};
}

impl Visitor for DictReader<'_, '_> {
    type Error = PyErr;
    fn f64(&mut self, name: &'static str, value: &mut f64) -> PyResult<()> {
        field!(self, name, *value = item(self.dict, self.ctx, name)?)
    }
    fn bool(&mut self, name: &'static str, value: &mut bool) -> PyResult<()> {
        field!(self, name, *value = flag(self.dict, self.ctx, name)?)
    }
    fn u64(&mut self, name: &'static str, value: &mut u64) -> PyResult<()> {
        field!(self, name, *value = item(self.dict, self.ctx, name)?)
    }
    fn usize(&mut self, name: &'static str, value: &mut usize) -> PyResult<()> {
        field!(self, name, *value = item(self.dict, self.ctx, name)?)
    }
    fn option_f64(&mut self, name: &'static str, value: &mut Option<f64>) -> PyResult<()> {
        field!(self, name, *value = optional(self.dict, self.ctx, name)?)
    }
    fn f64s(&mut self, name: &'static str, value: &mut [f64]) -> PyResult<()> {
        if self.keeps_default(name)? {
            return Ok(());
        }
        let field = path(self.ctx, name);
        let v = get(self.dict, self.ctx, name)?;
        let read = float_vec(&v, &field)?;
        if read.len() != value.len() {
            return Err(refuse_len(&v, &field, value.len(), read.len()));
        }
        value.copy_from_slice(&read);
        Ok(())
    }
}

/// Writes a record's fields into a dict.
pub struct DictWriter<'a, 'py> {
    dict: &'a Bound<'py, PyDict>,
}

impl Visitor for DictWriter<'_, '_> {
    type Error = PyErr;
    fn f64(&mut self, name: &'static str, value: &mut f64) -> PyResult<()> {
        self.dict.set_item(name, *value)
    }
    fn bool(&mut self, name: &'static str, value: &mut bool) -> PyResult<()> {
        self.dict.set_item(name, *value)
    }
    fn u64(&mut self, name: &'static str, value: &mut u64) -> PyResult<()> {
        self.dict.set_item(name, *value)
    }
    fn usize(&mut self, name: &'static str, value: &mut usize) -> PyResult<()> {
        self.dict.set_item(name, *value)
    }
    fn option_f64(&mut self, name: &'static str, value: &mut Option<f64>) -> PyResult<()> {
        self.dict.set_item(name, *value)
    }
    fn f64s(&mut self, name: &'static str, value: &mut [f64]) -> PyResult<()> {
        self.dict.set_item(name, value.to_vec())
    }
}

/// A record read from the spec dict kept at `ctx` (`params`), not yet validated: every field
/// must be there (the package's dataclasses hand every one over).
pub fn read<S: Schema>(dict: &Bound<'_, PyDict>, ctx: &str) -> PyResult<S> {
    let mut record = S::default();
    record.visit(&mut DictReader {
        dict,
        ctx,
        optional: &[],
    })?;
    Ok(record)
}

/// The same, for a data file's table: a field the record does not require may be left out
/// and keeps its default.
pub fn read_lenient<S: Schema>(dict: &Bound<'_, PyDict>, ctx: &str) -> PyResult<S> {
    let mut record = S::default();
    record.visit(&mut DictReader {
        dict,
        ctx,
        optional: S::FIELDS,
    })?;
    Ok(record)
}

/// A record read and checked by `check`, whose errors are located at `ctx`.
pub fn read_checked<S: Schema>(
    dict: &Bound<'_, PyDict>,
    ctx: &'static str,
    check: impl FnOnce(&S) -> Result<(), panto_core::CoreError>,
) -> PyResult<S> {
    let record: S = read(dict, ctx)?;
    check(&record).map_err(|e| core_err(dict.py(), e.within(ctx)))?;
    Ok(record)
}

/// A record's fields written into `dict` (fresh or to be extended).
pub fn write_into<S: Schema + Clone>(dict: &Bound<'_, PyDict>, record: &S) -> PyResult<()> {
    record.clone().visit(&mut DictWriter { dict })
}

/// A record as a fresh dict.
pub fn to_dict<'py, S: Schema + Clone>(
    py: Python<'py>,
    record: &S,
) -> PyResult<Bound<'py, PyDict>> {
    let d = PyDict::new(py);
    write_into(&d, record)?;
    Ok(d)
}

/// {"name", "doc", `key`: entries}: the frame of a record's or a recording's table.
fn named_table<'py>(
    py: Python<'py>,
    (name, doc): (&str, &str),
    key: &str,
    entries: Bound<'py, PyList>,
) -> PyResult<Bound<'py, PyDict>> {
    let t = PyDict::new(py);
    t.set_item("name", name)?;
    t.set_item("doc", doc)?;
    t.set_item(key, entries)?;
    Ok(t)
}

/// One record's table: {"name", "doc", "fields": [{"name", "kind", "len", "doc", "required",
/// "default"}]}, the defaults read from the record's `Default`.
fn table<'py, S: Schema + Clone>(py: Python<'py>) -> PyResult<Bound<'py, PyDict>> {
    let defaults = to_dict(py, &S::default())?;
    let fields = PyList::empty(py);
    for Field {
        name,
        kind,
        doc,
        required,
    } in S::FIELDS
    {
        let f = PyDict::new(py);
        f.set_item("name", name)?;
        f.set_item("kind", kind.name())?;
        f.set_item("len", kind.array_len())?;
        f.set_item("doc", doc)?;
        f.set_item("required", required)?;
        f.set_item("default", defaults.get_item(name)?)?;
        fields.append(f)?;
    }
    named_table(py, (S::NAME, S::DOC), "fields", fields)
}

/// The tables of every record the core describes, in the order `pantors.codegen` writes them.
#[pyfunction]
#[pyo3(signature = () -> "list[dict[str, Any]]")]
pub fn schemas(py: Python<'_>) -> PyResult<Vec<Bound<'_, PyDict>>> {
    use panto_core::fe::{FeRun, HingedSteadyArm, Irregularity, SteadyArm, WireSpec};
    use panto_core::metrics::{Effort, Metrics};
    use panto_core::{Actuator, Noise, PantographParams, Sensor};
    Ok(vec![
        table::<PantographParams>(py)?,
        table::<Noise>(py)?,
        table::<Actuator>(py)?,
        table::<Sensor>(py)?,
        table::<Metrics>(py)?,
        table::<Effort>(py)?,
        table::<WireSpec>(py)?,
        table::<SteadyArm>(py)?,
        table::<HingedSteadyArm>(py)?,
        table::<Irregularity>(py)?,
        table::<FeRun>(py)?,
    ])
}

/// A recording's table (`panto_core::recording`): its name, documentation and channels (name,
/// kind, width, documentation).
fn recording_table<R: Recording>(py: Python<'_>) -> PyResult<Bound<'_, PyDict>> {
    let channels = PyList::empty(py);
    for c in R::CHANNELS {
        let f = PyDict::new(py);
        f.set_item("name", c.name)?;
        f.set_item("kind", c.kind.name())?;
        f.set_item("width", c.width)?;
        f.set_item("doc", c.doc)?;
        channels.append(f)?;
    }
    named_table(py, (R::NAME, R::DOC), "channels", channels)
}

/// The tables of every recording the core hands back (a run's channels, the firmware's
/// samples, an FE passage's pantograph channels), in the order `pantors.codegen` writes them.
#[pyfunction]
#[pyo3(signature = () -> "list[dict[str, Any]]")]
pub fn recordings(py: Python<'_>) -> PyResult<Vec<Bound<'_, PyDict>>> {
    use panto_core::sampled::FirmwareTrace;
    Ok(vec![
        recording_table::<FirmwareTrace>(py)?,
        recording_table::<panto_core::SimResult>(py)?,
        recording_table::<panto_core::fe::FeResult>(py)?,
    ])
}
