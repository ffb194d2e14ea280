//! One live sample's output for Python.

use pyo3::prelude::*;
use pyo3::types::PyAny;
use tauwatch::observer_core::MonitorOutput;
use tauwatch::report::RejectedSample;

/// What `Detector.step` gives for one sample.
#[pyclass(module = "tauwatch._tauwatch", frozen, get_all)]
pub struct StepOutput {
    /// The sample's time on the monitor's clock, s.
    pub t: f64,
    /// LPOB residual, N·m, one per joint.
    pub lpob: [f64; 6],
    /// BPOB residual, N·m.
    pub bpob: [f64; 6],
    /// The impact band, N·m.
    pub band: [f64; 6],
    /// N1 in force, N·m.
    pub n1: [f64; 6],
    /// The event decided at this sample (a dict as in the events JSON), or `None`.
    pub event: Option<Py<PyAny>>,
    /// The episode that closed at this sample (a dict as `observe --json`'s events), or `None`.
    pub closed: Option<Py<PyAny>>,
    /// Why this input sample was rejected (time, signal, joint, value, bridged, reason), or `None`.
    pub fault: Option<Py<PyAny>>,
}

pub(crate) fn json<'py>(py: Python<'py>, v: &impl serde::Serialize) -> PyResult<Option<Py<PyAny>>> {
    let text = serde_json::to_string(v).map_err(crate::error::error)?;
    Ok(Some(
        py.import("json")?.call_method1("loads", (text,))?.unbind(),
    ))
}

impl StepOutput {
    /// The output of one step.
    pub fn new(py: Python<'_>, o: &MonitorOutput<f64, 6>) -> PyResult<Self> {
        Ok(Self {
            t: o.t,
            lpob: o.lpob.into(),
            bpob: o.bpob.into(),
            band: o.impact.into(),
            n1: o.lpob_thresholds.into(),
            event: match &o.event {
                Some(e) => json(py, e)?,
                None => None,
            },
            closed: match &o.closed {
                Some(e) => json(py, e)?,
                None => None,
            },
            fault: match o.fault {
                Some(fault) => json(py, &RejectedSample { t: o.t, fault })?,
                None => None,
            },
        })
    }
}

#[pymethods]
impl StepOutput {
    fn __repr__(&self) -> String {
        format!(
            "StepOutput(t={}, event={}, closed={}, fault={})",
            self.t,
            self.event.is_some(),
            self.closed.is_some(),
            self.fault.is_some()
        )
    }
}
