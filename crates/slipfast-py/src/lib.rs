//! Python bindings of `slip-core`: conversion and delegation only.
//!
//! The public API is `python/slipfast`; this module is its private `slipfast._core`.

mod arrays;
mod branches;
mod callable;
mod errors;
mod gaits;
mod hopper;
mod maps;
mod options;
mod run;
mod simulate;
mod springs;
mod sweeps;
mod touchdown;

use pyo3::prelude::*;

/// The compiled core of slipfast.
#[pymodule(gil_used = false)]
fn _core(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add_class::<springs::PySpring>()?;
    m.add_class::<hopper::PyHopper>()?;
    m.add_class::<options::PyOptions>()?;
    m.add("__version__", env!("CARGO_PKG_VERSION"))?;
    m.add("STATUS_CODES", status_codes())?;
    Ok(())
}

/// (name, code) for every status, so Python's `Status` enum can be checked against the core's.
fn status_codes() -> Vec<(&'static str, i8)> {
    slip_core::Status::ALL
        .iter()
        .map(|s| (s.name(), s.code()))
        .collect()
}
