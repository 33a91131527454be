//! A spring law given by Python functions: each evaluation attaches to the interpreter, so it
//! works from any thread (serialised by the GIL) and is as slow as Python.
//!
//! A function that raises, or returns something that is not a real number, makes that
//! evaluation NaN; the first such error is kept in the [`Scope`] of the call into the core
//! that made the evaluation, which stops, and the call raises it. A scope belongs to one call
//! on one thread: concurrent calls from other Python threads keep their own errors. Errors
//! that are not `Exception`s (`KeyboardInterrupt`, `SystemExit`) are raised as themselves;
//! others become a `ValueError` naming the function and the leg length, chained to the
//! original.
//!
//! Evaluations happen on the thread that runs the call's work (the core runs such laws on one
//! thread: see `PyHopper::executor`), which is the thread that entered the scope.

use pyo3::exceptions::PyException;
use pyo3::prelude::*;
use slip_core::{Control, Potential};
use std::any::Any;
use std::cell::RefCell;
use std::sync::Arc;

/// What one call into the core keeps for its spring functions: the first error they raised and
/// the control that stops the call.
#[derive(Default)]
struct Frame {
    error: Option<PyErr>,
    control: Option<Arc<Control>>,
}

thread_local! {
    /// The innermost call's frame on this thread (a spring function may itself call slipfast).
    static FRAME: RefCell<Option<Frame>> = const { RefCell::new(None) };
}

/// The error context of one call into the core on this thread; restores the enclosing call's
/// context when finished (or dropped).
pub struct Scope {
    outer: Option<Option<Frame>>,
}

impl Scope {
    /// Enters a fresh context; a kept error stops `control`.
    pub fn enter(control: Option<Arc<Control>>) -> Self {
        let frame = Frame {
            error: None,
            control,
        };
        let outer = FRAME.with(|f| f.borrow_mut().replace(frame));
        Self { outer: Some(outer) }
    }

    /// Leaves the context, returning the first error a spring function raised in it.
    pub fn finish(mut self) -> Option<PyErr> {
        self.restore().and_then(|f| f.error)
    }

    fn restore(&mut self) -> Option<Frame> {
        let outer = self.outer.take()?;
        FRAME.with(|f| std::mem::replace(&mut *f.borrow_mut(), outer))
    }
}

impl Drop for Scope {
    fn drop(&mut self) {
        self.restore();
    }
}

/// Runs `f` in a fresh context and returns its result with the context's error in its place
/// (and a panic as a `RuntimeError`).
pub fn scoped<T>(f: impl FnOnce() -> PyResult<T>) -> PyResult<T> {
    let scope = Scope::enter(None);
    let result = crate::run::unpanicked(f);
    match scope.finish() {
        Some(err) => Err(err),
        None => result,
    }
}

/// Keeps `err` as the call's error unless one is kept already, and stops the call.
fn keep(err: PyErr) {
    FRAME.with(|f| {
        if let Some(frame) = f.borrow_mut().as_mut() {
            if let Some(c) = &frame.control {
                c.stop();
            }
            if frame.error.is_none() {
                frame.error = Some(err);
            }
        }
    });
}

/// Whether the current call was asked to stop (by an error or an interrupt): its remaining
/// evaluations need not call Python.
fn stopped() -> bool {
    FRAME.with(|f| {
        f.borrow()
            .as_ref()
            .and_then(|frame| frame.control.as_ref())
            .is_some_and(|c| c.stopped())
    })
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
        Err(e) if !e.is_instance_of::<PyException>(py) => {
            keep(e);
            f64::NAN
        }
        Err(e) => {
            let msg = format!(
                "the spring's {name} failed at eta = {}",
                slip_core::base::error::short(eta)
            );
            let wrapped = pyo3::exceptions::PyValueError::new_err(msg);
            wrapped.set_cause(py, Some(e));
            keep(wrapped);
            f64::NAN
        }
    }
}

impl Potential for PyPotential {
    fn eval(&self, eta: f64, order: usize) -> [f64; 4] {
        if stopped() {
            return [f64::NAN; 4];
        }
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
