//! The package's one exception: a bad input, setting or log, with the command line's message.

use pyo3::create_exception;
use pyo3::exceptions::PyValueError;
use pyo3::PyErr;

create_exception!(
    tauwatch,
    TauwatchError,
    PyValueError,
    "A bad input, setting or log: the command line's one-line message."
);

/// The error as Python sees it: [`TauwatchError`] with the command line's message.
pub(crate) fn error(e: impl std::fmt::Display) -> PyErr {
    TauwatchError::new_err(e.to_string())
}
