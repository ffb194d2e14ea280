//! `tauwatch._tauwatch`, the compiled half of the Python package `tauwatch`: a [`Detector`]
//! that reads and writes `detector.toml`, replays numpy arrays or any log the command line
//! reads (without the GIL), steps one sample at a time for live use, and pickles through its
//! TOML; `calibrate` runs the library's calibration and returns its report as objects. The pure-Python half
//! (`pysrc/tauwatch/__init__.py`) adds the episode dataclasses and the keyword API.

mod arrays;
mod calibrate;
mod detector;
mod error;
mod replay;
mod report;
mod step;

use std::path::PathBuf;

use pyo3::prelude::*;

pub use detector::Detector;
use error::error;
pub use error::TauwatchError;
pub use replay::Replay;
pub use step::StepOutput;

/// Replays a log file of any format the command line reads, with the detector's `[input]`
/// layout, releasing the GIL while it runs. `read_ahead` parses the log on a second thread,
/// as `observe` does with a core to spare (turn it off where each core already replays a
/// log: a fleet's workers). For a ROS 2 bag, `topic` and `time` ("header" or "log") override
/// the layout's, as `--topic` and `--time` do.
#[pyfunction]
#[pyo3(signature = (path, detector, traces = true, read_ahead = true, *, topic = None, time = None))]
fn observe_file(
    py: Python<'_>,
    path: PathBuf,
    detector: &Detector,
    traces: bool,
    read_ahead: bool,
    topic: Option<String>,
    time: Option<String>,
) -> PyResult<Replay> {
    let time = match time.as_deref() {
        None => None,
        Some("header") => Some(tauwatch::log::BagTime::Header),
        Some("log") => Some(tauwatch::log::BagTime::Log),
        Some(other) => return Err(error(format!("--time: `{other}`: expected header or log"))),
    };
    if topic.as_deref() == Some("") {
        return Err(error(
            "--topic: expected a ROS 2 topic such as /joint_states",
        ));
    }
    detector.observe_path(py, &path, traces, read_ahead, topic, time)
}

/// The module.
#[pymodule]
fn _tauwatch(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add_class::<Detector>()?;
    m.add_class::<Replay>()?;
    m.add_class::<StepOutput>()?;
    m.add("TauwatchError", m.py().get_type::<TauwatchError>())?;
    m.add_function(wrap_pyfunction!(observe_file, m)?)?;
    m.add_class::<report::Finding>()?;
    m.add_class::<report::CalibrationReport>()?;
    m.add_function(wrap_pyfunction!(calibrate::calibrate, m)?)?;
    Ok(())
}
