//! Output columns as numpy arrays: allocated fallibly (their sizes come from the user) and
//! handed to numpy without a copy.

use crate::errors::to_py;
use numpy::{Element, PyArray1};
use pyo3::prelude::*;

/// `n` copies of `value` in a vector allocated fallibly and filled a block at a time, with the
/// GIL released, and a check for Ctrl-C after each: touching gigabytes of output takes a while.
pub fn filled_checked<T: Clone + Send + Sync>(
    py: Python<'_>,
    n: usize,
    value: T,
) -> PyResult<Vec<T>> {
    const BLOCK: usize = 1 << 20;
    let mut out = slip_core::base::memory::with_capacity(n).map_err(to_py)?;
    while out.len() < n {
        let k = (n - out.len()).min(BLOCK);
        py.detach(|| out.extend(std::iter::repeat_n(value.clone(), k)));
        py.check_signals()?;
    }
    Ok(out)
}

/// A vector as a numpy array, without a copy (numpy's own allocation would panic on failure;
/// the vector's is fallible).
pub fn column<T: Element>(py: Python<'_>, values: Vec<T>) -> PyResult<Bound<'_, PyArray1<T>>> {
    Ok(PyArray1::from_vec(py, values))
}

/// `f` of each item as a numpy array, allocated fallibly (the item count comes from the user).
pub fn column_of<'py, T: Element, I>(
    py: Python<'py>,
    items: &[I],
    f: impl Fn(&I) -> T,
) -> PyResult<Bound<'py, PyArray1<T>>> {
    let mut out = slip_core::base::memory::with_capacity(items.len()).map_err(to_py)?;
    out.extend(items.iter().map(f));
    column(py, out)
}
