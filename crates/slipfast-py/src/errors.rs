//! The one conversion from core errors to Python exceptions.
//!
//! The exception classes are defined in `slipfast.exceptions` (so they have docstrings and
//! inherit from the standard `ValueError`); this module imports them.

use pyo3::PyErr;
use pyo3::exceptions::{PyKeyboardInterrupt, PyRuntimeError};
use slip_core::Error;

pyo3::import_exception!(slipfast.exceptions, InvalidParameterError);
pyo3::import_exception!(slipfast.exceptions, IntegrationError);

/// A core error as the matching Python exception.
pub fn to_py(err: Error) -> PyErr {
    match err {
        Error::Interrupted => PyKeyboardInterrupt::new_err("interrupted"),
        Error::ThreadPool(_) => PyRuntimeError::new_err(err.to_string()),
        other => InvalidParameterError::new_err(other.to_string()),
    }
}
