//! A calibration's report as Python objects: its findings in order, each with its kind, its
//! sentence, its numbers and whether the detector applies it.

use pyo3::prelude::*;

/// One finding of a calibration: its `kind` (e.g. "torque_gain", "thresholds"), whether the
/// detector applies it (`applied`: True, False where an option would, None for a
/// measurement), its sentence (`text`, as `tauwatch calibrate` prints it) and its numbers
/// (`values`, a dict).
#[pyclass(module = "tauwatch._tauwatch", frozen)]
pub struct Finding {
    #[pyo3(get)]
    pub(crate) kind: &'static str,
    #[pyo3(get)]
    pub(crate) applied: Option<bool>,
    #[pyo3(get)]
    pub(crate) text: String,
    pub(crate) json: String,
}

#[pymethods]
impl Finding {
    /// The finding's numbers, as a dict (its fields, "kind" among them).
    #[getter]
    fn values<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        py.import("json")?
            .call_method1("loads", (self.json.as_str(),))
    }

    fn __str__(&self) -> &str {
        &self.text
    }

    fn __repr__(&self) -> String {
        format!("Finding(kind={:?}, applied={:?})", self.kind, self.applied)
    }
}

/// What a calibration found, in order: `findings`, and `str()` the whole report as the
/// command prints it.
#[pyclass(module = "tauwatch._tauwatch", frozen)]
pub struct CalibrationReport {
    pub(crate) findings: Vec<Py<Finding>>,
    pub(crate) text: String,
}

#[pymethods]
impl CalibrationReport {
    /// The findings, in the order they were found.
    #[getter]
    fn findings(&self, py: Python<'_>) -> Vec<Py<Finding>> {
        self.findings.iter().map(|f| f.clone_ref(py)).collect()
    }

    fn __str__(&self) -> &str {
        &self.text
    }

    fn __len__(&self) -> usize {
        self.findings.len()
    }
}
