//! The adaptive FTC stepped at a fixed rate from Python, as firmware runs it.

use nalgebra::Vector5;
use numpy::{IntoPyArray, PyArray1};
use panto_core::{AdaptiveFtc, AdaptiveState};
use pyo3::prelude::*;

use crate::convert::{
    adaptive_from, arg, as_dict, finite_arg, float_vec, input_error, params_from,
};

/// The adaptive FTC stepped at a fixed rate from a measured xbar, the way firmware runs it
/// (panto_core's `AdaptiveFtc::step`): each call returns u for (t, xbar) and advances the
/// estimates over [t, t + dt] with xbar held. Hold u until the next call.
#[pyclass(module = "pantors._core")]
pub struct AdaptiveStepper {
    ftc: AdaptiveFtc<f64>,
    state: AdaptiveState<f64>,
}

fn xbar_from(xbar: &Bound<'_, PyAny>) -> PyResult<Vector5<f64>> {
    let v = float_vec(xbar, "xbar")?;
    if v.len() != 5 {
        let n = v.len();
        return Err(input_error(
            xbar.py(),
            "xbar",
            xbar.clone().unbind(),
            format!("xbar must have 5 entries, got {n}"),
        ));
    }
    if let Some(i) = v.iter().position(|x| !x.is_finite()) {
        let field = format!("xbar[{i}]");
        let value = v[i].into_pyobject(xbar.py())?.into_any().unbind();
        return Err(input_error(
            xbar.py(),
            &field,
            value,
            format!("{field} must be finite, got {:?}", v[i]),
        ));
    }
    Ok(Vector5::from_column_slice(&v))
}

#[pymethods]
impl AdaptiveStepper {
    /// From an adaptive controller spec and a params spec (`AdaptiveFtc.to_core()`,
    /// `PantographParams.to_core()`).
    #[new]
    fn new(controller: &Bound<'_, PyAny>, params: &Bound<'_, PyAny>) -> PyResult<Self> {
        let p = params_from(&as_dict(params, "params")?)?;
        let d = as_dict(controller, "controller")?;
        let kind: Option<String> = d
            .get_item("kind")?
            .map(|k| arg(&k, "controller.kind"))
            .transpose()?;
        if kind.as_deref() != Some("adaptive") {
            return Err(input_error(
                controller.py(),
                "controller.kind",
                kind.into_pyobject(controller.py())?.into_any().unbind(),
                "controller.kind must be 'adaptive' for a stepper".into(),
            ));
        }
        let ftc = adaptive_from(&d, &p)?;
        Ok(AdaptiveStepper {
            state: *ftc.initial(),
            ftc,
        })
    }

    /// Command u [N] for the measured xbar at time t [s]; then advance the estimates by dt [s].
    fn step(
        &mut self,
        t: &Bound<'_, PyAny>,
        xbar: &Bound<'_, PyAny>,
        dt: &Bound<'_, PyAny>,
    ) -> PyResult<f64> {
        let x = xbar_from(xbar)?;
        let h = finite_arg(dt, "dt")?;
        if h <= 0.0 {
            return Err(input_error(
                dt.py(),
                "dt",
                dt.clone().unbind(),
                format!("dt must be finite and > 0, got {h:?}"),
            ));
        }
        Ok(self.ftc.step(&mut self.state, finite_arg(t, "t")?, &x, h))
    }

    /// Command u [N] for xbar at time t [s], without advancing the estimates.
    fn output(&self, t: &Bound<'_, PyAny>, xbar: &Bound<'_, PyAny>) -> PyResult<f64> {
        Ok(self
            .ftc
            .output_and_rates(finite_arg(t, "t")?, &xbar_from(xbar)?, &self.state)
            .0)
    }

    /// K1hat, shape (5,).
    #[getter]
    fn k1_hat<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        self.state.k1_hat.as_slice().to_vec().into_pyarray(py)
    }

    /// k4hat [N].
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
