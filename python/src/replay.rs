//! What a replay gives Python: the episodes (as `observe --json` has them), the rejected
//! samples and the repairs, and
//! the residual traces as (n, 6) arrays.

use numpy::ndarray::Array2;
use numpy::{IntoPyArray, PyArray1, PyArray2};
use pyo3::prelude::*;
use pyo3::types::{PyDict, PyList};
use tauwatch::detector::{LogReplay, Watched};

use crate::error::error;
use tauwatch::log::Sample;
use tauwatch::observer_core::MonitorOutput;
use tauwatch::report::{events_document, ReportError, Sink};

/// The residuals of every sample, row by row.
#[derive(Default)]
pub struct Traces {
    t: Vec<f64>,
    lpob: Vec<f64>,
    bpob: Vec<f64>,
    band: Vec<f64>,
    n1: Vec<f64>,
}

impl Traces {
    /// Room for `n` samples.
    pub fn with_capacity(n: usize) -> Self {
        Self {
            t: Vec::with_capacity(n),
            lpob: Vec::with_capacity(6 * n),
            bpob: Vec::with_capacity(6 * n),
            band: Vec::with_capacity(6 * n),
            n1: Vec::with_capacity(6 * n),
        }
    }
}

/// The traces as a sink of the replay: one row a stepped sample.
impl Sink<6> for Traces {
    fn sample(
        &mut self,
        _: &Sample<6>,
        o: &MonitorOutput<f64, 6>,
        _truth: Option<&tauwatch::prelude::SVector<f64, 6>>,
    ) -> Result<(), ReportError> {
        self.t.push(o.t);
        self.lpob.extend(o.lpob.iter());
        self.bpob.extend(o.bpob.iter());
        self.band.extend(o.impact.iter());
        self.n1.extend(o.lpob_thresholds.iter());
        Ok(())
    }
}

/// The arrays, made once.
struct Arrays {
    t: Py<PyArray1<f64>>,
    lpob: Py<PyArray2<f64>>,
    bpob: Py<PyArray2<f64>>,
    band: Py<PyArray2<f64>>,
    n1: Py<PyArray2<f64>>,
}

fn matrix(py: Python<'_>, v: Vec<f64>) -> PyResult<Py<PyArray2<f64>>> {
    let n = v.len() / 6;
    let a = Array2::from_shape_vec((n, 6), v)
        .map_err(|e| pyo3::exceptions::PyRuntimeError::new_err(e.to_string()))?;
    Ok(a.into_pyarray(py).unbind())
}

/// The result of `Detector.observe` and `observe_file`: the episodes, the rejected samples and
/// the repairs, and (unless
/// `traces=False`) the residuals of every sample.
#[pyclass(module = "tauwatch._tauwatch", frozen)]
pub struct Replay {
    /// The log's name (its file name without extensions), `None` for arrays without a name.
    #[pyo3(get)]
    name: Option<String>,
    /// Samples replayed.
    #[pyo3(get)]
    samples: usize,
    /// The sample period, s.
    #[pyo3(get)]
    dt: f64,
    /// Samples the monitor watched (the others were rejected; `rejected` says why).
    #[pyo3(get)]
    watched: usize,
    /// `observe --json`'s document for this log.
    document: String,
    episode_count: usize,
    arrays: Option<Arrays>,
}

impl Replay {
    /// The result of one replay, its arrays made from `traces`, with the command line's
    /// verdict on it ([`LogReplay::verdict`]): limits below what the arm reaches raise, a log
    /// watched for less than half its samples warns (`RuntimeWarning`; the command line exits
    /// with code 3).
    ///
    /// # Errors
    /// `TauwatchError` for samples beyond the joint limits too often.
    pub fn new(
        py: Python<'_>,
        name: Option<String>,
        r: &LogReplay,
        traces: Option<Traces>,
    ) -> PyResult<Self> {
        let shown = name.as_deref().unwrap_or("arrays");
        if let Watched::LessThanHalf { watched, samples } = r.verdict(shown).map_err(error)? {
            let message = std::ffi::CString::new(format!(
                "{shown}: watched {watched} of {samples} samples, less than half (the rest was rejected; the replay's `rejected` says why)"
            ))
            .unwrap_or_default();
            PyErr::warn(
                py,
                &py.get_type::<pyo3::exceptions::PyRuntimeWarning>(),
                &message,
                1,
            )?;
        }
        let document = events_document(
            [(name.as_deref(), r.episodes.as_slice())],
            [(name.as_deref(), &r.repairs)],
            [(name.as_deref(), &r.rejected)],
        );
        let arrays = match traces {
            Some(tr) => Some(Arrays {
                t: tr.t.into_pyarray(py).unbind(),
                lpob: matrix(py, tr.lpob)?,
                bpob: matrix(py, tr.bpob)?,
                band: matrix(py, tr.band)?,
                n1: matrix(py, tr.n1)?,
            }),
            None => None,
        };
        Ok(Self {
            name,
            samples: r.samples,
            dt: r.dt,
            watched: r.samples - r.rejected.count,
            document,
            episode_count: r.episodes.len(),
            arrays,
        })
    }

    fn parsed<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyDict>> {
        Ok(py
            .import("json")?
            .call_method1("loads", (self.document.as_str(),))?
            .cast_into::<PyDict>()?)
    }
}

impl Replay {
    /// The document's first entry under `key` (a replay is one log), or `None`.
    fn first_of<'py>(&self, py: Python<'py>, key: &str) -> PyResult<Option<Bound<'py, PyAny>>> {
        match self.parsed(py)?.get_item(key)? {
            Some(list) => list.try_iter()?.next().transpose(),
            None => Ok(None),
        }
    }
}

#[pymethods]
impl Replay {
    /// The episodes as dictionaries, exactly the `events` of `tauwatch observe --json`.
    fn to_dicts<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        self.parsed(py)?.as_any().get_item("events")
    }

    /// `tauwatch observe --json`'s document for this log, as text.
    fn to_json(&self) -> &str {
        &self.document
    }

    /// The episodes, as `tauwatch.Episode` dataclasses in time order.
    #[getter]
    fn episodes<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyList>> {
        let make = py
            .import("tauwatch")?
            .getattr("Episode")?
            .getattr("from_dict")?;
        let items: Vec<Bound<'py, PyAny>> = self
            .to_dicts(py)?
            .try_iter()?
            .map(|d| make.call1((d?,)))
            .collect::<PyResult<_>>()?;
        PyList::new(py, items)
    }

    /// The input samples the monitor rejected (faults), as `observe --json` has them: count,
    /// bridged and the first samples with time, signal, joint and value; `None` where none was.
    #[getter]
    fn rejected<'py>(&self, py: Python<'py>) -> PyResult<Option<Bound<'py, PyAny>>> {
        self.first_of(py, "rejected")
    }

    /// What was repaired in the input, as `observe --json` has it: reordered, repeated and
    /// off-grid rows, the gaps and the samples filled; `None` where nothing was.
    #[getter]
    fn repairs<'py>(&self, py: Python<'py>) -> PyResult<Option<Bound<'py, PyAny>>> {
        self.first_of(py, "repairs")
    }

    /// The sample times on the monitor's clock, s, (n,).
    #[getter]
    fn t(&self, py: Python<'_>) -> Option<Py<PyArray1<f64>>> {
        self.arrays.as_ref().map(|a| a.t.clone_ref(py))
    }

    /// LPOB residual τ_cf (Eq. 31, the low-pass observer), N·m, (n, 6).
    #[getter]
    fn lpob(&self, py: Python<'_>) -> Option<Py<PyArray2<f64>>> {
        self.arrays.as_ref().map(|a| a.lpob.clone_ref(py))
    }

    /// BPOB residual (the band-pass observer), N·m, (n, 6).
    #[getter]
    fn bpob(&self, py: Python<'_>) -> Option<Py<PyArray2<f64>>> {
        self.arrays.as_ref().map(|a| a.bpob.clone_ref(py))
    }

    /// The impact band (the BPOB through one more high-pass section), N·m, (n, 6).
    #[getter]
    fn band(&self, py: Python<'_>) -> Option<Py<PyArray2<f64>>> {
        self.arrays.as_ref().map(|a| a.band.clone_ref(py))
    }

    /// N1, the LPOB thresholds in force at each sample, N·m, (n, 6).
    #[getter]
    fn n1(&self, py: Python<'_>) -> Option<Py<PyArray2<f64>>> {
        self.arrays.as_ref().map(|a| a.n1.clone_ref(py))
    }

    fn __len__(&self) -> usize {
        self.samples
    }

    fn __repr__(&self) -> String {
        format!(
            "Replay(name={:?}, samples={}, dt={}, episodes={})",
            self.name, self.samples, self.dt, self.episode_count
        )
    }
}
