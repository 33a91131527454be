//! A spring law given by Python functions: each evaluation attaches to the interpreter, so it
//! works from the core's worker threads (serialised by the GIL) and is as slow as Python.
//!
//! A function that raises, or returns something that is not a real number, makes that
//! evaluation NaN; the first such error is kept and raised when the call into the core returns
//! ([`raise_pending`]), so a batch stops being silently wrong.

use pyo3::prelude::*;
use slip_core::Potential;
use std::any::Any;
use std::sync::Mutex;

/// The first error a Python spring function raised since the last check.
static PENDING: Mutex<Option<PyErr>> = Mutex::new(None);

fn keep(err: PyErr) {
    if let Ok(mut slot) = PENDING.lock()
        && slot.is_none()
    {
        *slot = Some(err);
    }
}

/// Raises the first error a Python spring function raised during the last call, if any.
pub fn raise_pending() -> PyResult<()> {
    match PENDING.lock().ok().and_then(|mut slot| slot.take()) {
        Some(err) => Err(err),
        None => Ok(()),
    }
}

/// A result with the pending spring-function error, if any, in its place.
pub trait Pending<T> {
    /// The pending error first: it explains whatever the core made of the NaN.
    fn pending(self) -> PyResult<T>;
}

impl<T> Pending<T> for PyResult<T> {
    fn pending(self) -> PyResult<T> {
        raise_pending()?;
        self
    }
}

/// V, V′ and optionally V″ as Python callables of η.
#[derive(Debug)]
pub struct PyPotential {
    pub v: Py<PyAny>,
    pub dv: Py<PyAny>,
    pub d2v: Option<Py<PyAny>>,
}

/// The relative step of the central differences that stand in for derivatives not given:
/// about the cube root of the rounding unit, which balances truncation and rounding (errors
/// near 1e-10 relative).
const STEP: f64 = 6e-6;

fn call(py: Python<'_>, f: &Py<PyAny>, eta: f64, name: &str) -> f64 {
    match f.call1(py, (eta,)).and_then(|r| r.extract::<f64>(py)) {
        Ok(x) => x,
        Err(e) => {
            let msg = format!("the spring's {name} failed at eta = {eta}");
            let wrapped = pyo3::exceptions::PyValueError::new_err(msg);
            wrapped.set_cause(py, Some(e));
            keep(wrapped);
            f64::NAN
        }
    }
}

impl Potential for PyPotential {
    fn eval(&self, eta: f64, order: usize) -> [f64; 4] {
        Python::attach(|py| {
            let mut out = [f64::NAN; 4];
            out[0] = call(py, &self.v, eta, "V");
            if order >= 1 {
                out[1] = call(py, &self.dv, eta, "dV");
            }
            let h = STEP * eta.abs().max(f64::MIN_POSITIVE);
            let d2 = |e: f64| match &self.d2v {
                Some(f) => call(py, f, e, "d2V"),
                None => {
                    (call(py, &self.dv, e + h, "dV") - call(py, &self.dv, e - h, "dV")) / (2.0 * h)
                }
            };
            if order >= 2 {
                out[2] = d2(eta);
            }
            if order >= 3 {
                // A wider step: without d2V this differences a difference.
                let h3 = 1e-4 * eta.abs().max(f64::MIN_POSITIVE);
                out[3] = (d2(eta + h3) - d2(eta - h3)) / (2.0 * h3);
            }
            out
        })
    }

    fn as_any(&self) -> &dyn Any {
        self
    }
}
