//! The helper every batch call goes through: the GIL is released while a chunk is computed, and
//! between chunks the calling thread re-attaches to honour Ctrl-C and report progress.

use crate::callable::{Pending, raise_pending};
use crate::errors::to_py;
use pyo3::prelude::*;
use slip_core::Error;

/// Runs `job` (a core batch call taking a `between` callback) with the GIL released per chunk.
/// After each chunk, an error raised by a Python spring function stops the job, pending signals
/// are checked (Ctrl-C raises `KeyboardInterrupt`) and
/// `progress(done)` is called when given.
pub fn run_detached<F>(py: Python<'_>, progress: Option<&Bound<'_, PyAny>>, job: F) -> PyResult<()>
where
    F: FnOnce(slip_core::evaluate::Between<'_>) -> Result<(), Error>,
{
    let mut pending: Option<PyErr> = None;
    let mut between = |work: &mut (dyn FnMut() + Send), done: usize| -> Result<(), Error> {
        py.detach(work);
        let checked = raise_pending()
            .and_then(|()| py.check_signals())
            .and_then(|()| progress.map_or(Ok(()), |cb| cb.call1((done,)).map(drop)));
        if let Err(e) = checked {
            pending = Some(e);
            return Err(Error::Interrupted);
        }
        Ok(())
    };
    let result = job(&mut between);
    if let Some(e) = pending {
        return Err(e);
    }
    result.map_err(to_py).pending()
}
