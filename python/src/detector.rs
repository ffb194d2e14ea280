//! `tauwatch.Detector`: a calibrated detector (its `detector.toml`), its replays, and a live
//! monitor for one sample at a time.

use std::path::{Path, PathBuf};

use numpy::{AllowTypeChange, PyArrayLike1, PyArrayLike2};
use pyo3::prelude::*;
use pyo3::types::PyTuple;
use tauwatch::detector::{self, Overrides};
use tauwatch::report::Each;
use tauwatch::settings::{Arm, DetectorFile};

use crate::arrays;
use crate::error::error;
use crate::replay::{Replay, Traces};
use crate::report::CalibrationReport;
use crate::step::StepOutput;

/// A calibrated detector: `detector.toml` resolved (arm, model correction, friction, filters,
/// thresholds, log layout). It replays arrays and logs, steps live samples, and pickles
/// through its TOML (with its URDF's text, so a worker needs no copy of the file).
#[pyclass(module = "tauwatch._tauwatch")]
pub struct Detector {
    detector: detector::Detector,
    /// The settings' text (what `to_toml` gives and a pickle carries).
    toml: String,
    /// The URDF's text, where the settings name a URDF.
    urdf: Option<String>,
    /// The live session of `step`, built at the first sample.
    live: Option<detector::Session<6>>,
    /// What the calibration that made it found (`tauwatch.calibrate`); `None` for a detector
    /// read from a file.
    pub(crate) report: Option<Py<CalibrationReport>>,
}

impl Detector {
    /// The detector of a settings text; `path` names it in errors and anchors a relative
    /// URDF path; `urdf` is the URDF's text if the caller has it (else it is read from disk).
    fn resolve(text: &str, path: &Path, urdf: Option<String>) -> PyResult<Self> {
        let cfg = DetectorFile::from_toml_str(text, path).map_err(error)?;
        let urdf = match (&cfg.robot.urdf, urdf) {
            (Some(_), Some(u)) => Some(u),
            (Some(p), None) => Some(
                std::fs::read_to_string(p).map_err(|e| error(format!("{}: {e}", p.display())))?,
            ),
            (None, _) => None,
        };
        // The arm comes from the URDF's text: the fingerprint check still holds it to the
        // arm the settings were calibrated on.
        let arm = match (&urdf, &cfg.robot.urdf) {
            (Some(u), Some(p)) => {
                let spec = tauwatch::robots::model::urdf::chain_from_urdf_str(u)
                    .map_err(|e| error(format!("{}: {e}", p.display())))?;
                Some(Arm::from_spec(&spec).map_err(|e| error(format!("{}: {e}", p.display())))?)
            }
            _ => None,
        };
        let overrides = Overrides {
            arm,
            ..Overrides::default()
        };
        let detector = detector::Detector::from_file(cfg, Some(path), overrides).map_err(error)?;
        let toml = detector
            .file()
            .map(DetectorFile::to_toml)
            .transpose()
            .map_err(error)?
            .unwrap_or_default();
        Ok(Self {
            detector,
            toml,
            urdf,
            live: None,
            report: None,
        })
    }

    /// Replays the log at `path` without the GIL.
    pub fn observe_path(
        &self,
        py: Python<'_>,
        path: &Path,
        traces: bool,
        read_ahead: bool,
        topic: Option<String>,
        time: Option<tauwatch::log::BagTime>,
    ) -> PyResult<Replay> {
        // The name `observe` gives the log's events.
        let name = tauwatch::report::output::log_name(path);
        let overridden;
        let d = if topic.is_some() || time.is_some() {
            let mut d = self.detector.clone();
            if let Some(t) = topic {
                d.map.bag.topic = t;
            }
            if let Some(t) = time {
                d.map.bag.time = t;
            }
            overridden = d;
            &overridden
        } else {
            &self.detector
        };
        let (replay, tr) = py
            .detach(|| {
                let mut tr = traces.then(|| Traces::with_capacity(1 << 16));
                d.replay_file(path, read_ahead, &mut tr).map(|r| (r, tr))
            })
            .map_err(error)?;
        Replay::new(py, Some(name), &replay, tr)
    }
}

#[pymethods]
impl Detector {
    /// Reads `detector.toml` (as `tauwatch calibrate` writes it), validating every key.
    #[staticmethod]
    fn from_toml(path: PathBuf) -> PyResult<Self> {
        let text = std::fs::read_to_string(&path)
            .map_err(|e| error(format!("{}: {e}", path.display())))?;
        Self::resolve(&text, &path, None)
    }

    /// A detector from the text of a `detector.toml`, with its URDF's text where it names a
    /// URDF (`None`: read the file it names). What unpickling runs.
    #[staticmethod]
    #[pyo3(signature = (text, urdf = None))]
    pub(crate) fn from_toml_str(text: &str, urdf: Option<String>) -> PyResult<Self> {
        Self::resolve(text, Path::new("detector.toml"), urdf)
    }

    /// The settings as `detector.toml` text, a comment per key.
    fn to_toml(&self) -> &str {
        &self.toml
    }

    /// The report of the calibration that made this detector (`tauwatch.calibrate`): its
    /// findings in order, `str()` the whole report as `tauwatch calibrate` prints it. None for
    /// a detector read from `detector.toml` (the file keeps its results, not its report).
    #[getter]
    fn report(&self, py: Python<'_>) -> Option<Py<CalibrationReport>> {
        self.report.as_ref().map(|r| r.clone_ref(py))
    }

    /// The calibration's sample period, s.
    #[getter]
    fn dt(&self) -> Option<f64> {
        self.detector.dt
    }

    /// Replays one log's arrays: `t` (n,) in s, `q` (n, 6) in rad, `qd` (n, 6) in rad/s and
    /// `tau` (n, 6) in N·m, on one sample grid in time order (a step of several periods is a
    /// gap, after which the observers restart). The GIL is released during the replay.
    /// `traces=False` keeps no residual arrays (for long logs); `name` labels the events.
    #[pyo3(signature = (t, q, qd, tau, *, traces = true, name = None))]
    fn observe(
        &self,
        py: Python<'_>,
        t: PyArrayLike1<'_, f64, AllowTypeChange>,
        q: PyArrayLike2<'_, f64, AllowTypeChange>,
        qd: PyArrayLike2<'_, f64, AllowTypeChange>,
        tau: PyArrayLike2<'_, f64, AllowTypeChange>,
        traces: bool,
        name: Option<String>,
    ) -> PyResult<Replay> {
        let samples = arrays::samples(t, q, qd, tau)?;
        let d = &self.detector;
        let (replay, tr) = py
            .detach(|| {
                let mut tr = traces.then(|| Traces::with_capacity(samples.len()));
                d.replay_samples(&samples, &mut tr).map(|r| (r, tr))
            })
            .map_err(error)?;
        Replay::new(py, name, &replay, tr)
    }

    /// One live sample at time `t` s (q rad, qd rad/s, tau N·m; six values each) through
    /// the detector's session at the calibration's period; the first call builds it. The
    /// sample is held to what a log's are: the layout's channel corrections apply (q's sign
    /// and offset, the torque's gain and delay), a repeated time is dropped as a duplicate, a
    /// time off the grid or before the last is dropped, a gap of up to 10 periods is filled
    /// by interpolation and a longer one restarts the observers (`live_repairs` counts each).
    /// Returns the outputs this sample released, oldest first: none while a torque delay of
    /// k periods holds the state (the first k calls) or when the sample is dropped, one
    /// usually, and the filled samples' first after a short gap. Each has the residuals, the
    /// event decided then, the episode closed then and the fault, if any.
    fn step(
        &mut self,
        py: Python<'_>,
        t: f64,
        q: PyArrayLike1<'_, f64, AllowTypeChange>,
        qd: PyArrayLike1<'_, f64, AllowTypeChange>,
        tau: PyArrayLike1<'_, f64, AllowTypeChange>,
    ) -> PyResult<Vec<StepOutput>> {
        let sample = tauwatch::log::Sample {
            t,
            q: arrays::vector("q", q)?,
            qd: arrays::vector("qd", qd)?,
            tau: arrays::vector("tau", tau)?,
        };
        let session = match &mut self.live {
            Some(live) => live,
            live @ None => {
                let dt = self.detector.dt.unwrap_or(1e-3);
                live.insert(self.detector.session(dt).map_err(error)?)
            }
        };
        let mut outputs = Vec::new();
        session
            .step(&sample, &mut Each(|_: &_, o: &_| outputs.push(*o)))
            .map_err(error)?;
        outputs.iter().map(|o| StepOutput::new(py, o)).collect()
    }

    /// What the live session repaired in the samples given to `step` so far (duplicates,
    /// samples off the grid, gaps, samples filled), as `observe`'s `repairs`; `None` before
    /// the first `step`.
    #[getter]
    fn live_repairs(&self, py: Python<'_>) -> PyResult<Option<Py<PyAny>>> {
        match &self.live {
            Some(s) => crate::step::json(py, s.repairs()),
            None => Ok(None),
        }
    }

    /// Back to the state before the first `step`: the observers restart at the next sample.
    fn reset(&mut self) {
        self.live = None;
    }

    /// Pickles as its TOML and URDF text.
    fn __reduce__<'py>(slf: &Bound<'py, Self>) -> PyResult<Bound<'py, PyTuple>> {
        let py = slf.py();
        let this = slf.borrow();
        let make = slf.get_type().getattr("from_toml_str")?;
        let args = (this.toml.clone(), this.urdf.clone()).into_pyobject(py)?;
        PyTuple::new(py, [make, args.into_any()])
    }

    fn __repr__(&self) -> String {
        match self.detector.dt {
            Some(dt) => format!("Detector(dt={dt})"),
            None => "Detector(dt=None)".to_string(),
        }
    }
}
