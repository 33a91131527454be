//! The helper every call into the core goes through: the work runs with the GIL released, a
//! Ctrl-C or an error raised by a Python spring function stops it within a poll of the core's
//! loops, progress is reported, and a panic becomes a `RuntimeError` instead of a
//! `PanicException`.
//!
//! Long work runs on a thread of its own while the calling thread waits with the GIL released
//! and wakes every [`POLL`] to run `check_signals` (which only the main thread can do: it is
//! where Python runs its signal handlers) and the progress callback; on a Ctrl-C it stops the
//! core's [`Control`] and waits for the work to notice. Short work runs on the calling thread.

use crate::callable::Scope;
use crate::errors::to_py;
use pyo3::exceptions::PyRuntimeError;
use pyo3::prelude::*;
use slip_core::{Control, Error, Executor};
use std::any::Any;
use std::panic::{AssertUnwindSafe, catch_unwind};
use std::sync::{Arc, Condvar, Mutex};
use std::time::Duration;

/// How often a waiting caller checks for Ctrl-C and reports progress.
const POLL: Duration = Duration::from_millis(25);

/// The stack of the thread that runs long work: generous, as the main thread's, for deep
/// (but bounded) recursions in user formulas.
const STACK: usize = 16 << 20;

/// The signal that a job finished, which the waiting caller can wait for with a timeout.
#[derive(Default)]
struct Finished {
    done: Mutex<bool>,
    wake: Condvar,
}

impl Finished {
    fn set(&self) {
        *self.done.lock().unwrap_or_else(|e| e.into_inner()) = true;
        self.wake.notify_all();
    }

    /// Whether the job finished, waiting up to `timeout` for it.
    fn wait(&self, timeout: Duration) -> bool {
        let done = self.done.lock().unwrap_or_else(|e| e.into_inner());
        let (done, _) = self
            .wake
            .wait_timeout_while(done, timeout, |d| !*d)
            .unwrap_or_else(|e| e.into_inner());
        *done
    }
}

/// Where a call's work runs.
pub struct Work {
    /// The executor the core's parallel loops use.
    pub exec: Executor,
    /// The law calls into Python: the work's thread keeps an interpreter thread state, so that
    /// each evaluation attaches cheaply.
    pub python_law: bool,
}

/// The panic's message, for the `RuntimeError` that replaces it.
fn panic_message(payload: &(dyn Any + Send)) -> String {
    let what = payload
        .downcast_ref::<&str>()
        .map(|s| (*s).to_owned())
        .or_else(|| payload.downcast_ref::<String>().cloned())
        .unwrap_or_else(|| "unknown cause".to_owned());
    format!("internal error in slipfast's core (please report it): {what}")
}

/// `f()`, with a panic turned into a `RuntimeError`: the last resort at the boundary for calls
/// that do not go through [`run_here`] or [`run_watched`].
pub fn unpanicked<T>(f: impl FnOnce() -> PyResult<T>) -> PyResult<T> {
    catch_unwind(AssertUnwindSafe(f))
        .unwrap_or_else(|payload| Err(PyRuntimeError::new_err(panic_message(payload.as_ref()))))
}

/// The outcome of a job: its result, or the panic that ended it, with the first error of its
/// spring functions.
type Outcome<T> = (std::thread::Result<Result<T, Error>>, Option<PyErr>);

/// Runs `job` with the context that keeps spring-function errors, catching a panic.
fn guarded<T>(control: Arc<Control>, job: impl FnOnce() -> Result<T, Error>) -> Outcome<T> {
    let scope = Scope::enter(Some(control));
    let result = catch_unwind(AssertUnwindSafe(job));
    (result, scope.finish())
}

/// The Python result of an outcome: an interrupt first, then a spring function's error (it
/// explains whatever the core made of the NaN), a panic, and the core's own result.
fn settle<T>(interrupt: Option<PyErr>, (result, pending): Outcome<T>) -> PyResult<T> {
    if let Some(e) = interrupt.or(pending) {
        return Err(e);
    }
    match result {
        Ok(r) => r.map_err(to_py),
        Err(payload) => Err(PyRuntimeError::new_err(panic_message(payload.as_ref()))),
    }
}

/// Runs short work on the calling thread, with the GIL released (`detach`) or held.
pub fn run_here<T: Send>(
    py: Python<'_>,
    work: Work,
    detach: bool,
    job: impl FnOnce(&Executor) -> Result<T, Error> + Send,
) -> PyResult<T> {
    let control = Arc::new(Control::new());
    let exec = work.exec.with_control(control.clone());
    let outcome = if detach {
        py.detach(|| guarded(control, || job(&exec)))
    } else {
        guarded(control, || job(&exec))
    };
    settle(None, outcome)
}

/// Runs long work on a thread of its own, watched: see the module's documentation.
/// `progress(done)` is called with the units of work the core records as done, when they
/// change, and once at the end.
pub fn run_watched<T: Send>(
    py: Python<'_>,
    work: Work,
    progress: Option<&Bound<'_, PyAny>>,
    job: impl FnOnce(&Executor) -> Result<T, Error> + Send,
) -> PyResult<T> {
    let control = Arc::new(Control::new());
    let exec = work.exec.with_control(control.clone());
    let finished = Finished::default();
    std::thread::scope(|s| {
        let ctl = control.clone();
        let finished = &finished;
        let body = move || {
            let outcome = if work.python_law {
                // One thread state for the whole job: without it each evaluation would create
                // and destroy one.
                Python::attach(|py| py.detach(|| guarded(ctl, || job(&exec))))
            } else {
                guarded(ctl, || job(&exec))
            };
            finished.set();
            outcome
        };
        let handle = std::thread::Builder::new()
            .name("slipfast-call".into())
            .stack_size(STACK)
            .spawn_scoped(s, body)
            .map_err(|e| PyRuntimeError::new_err(format!("could not start a thread: {e}")))?;
        let mut interrupt: Option<PyErr> = None;
        let mut reported = None;
        let mut report = |interrupt: &mut Option<PyErr>| {
            let Some(cb) = progress else { return };
            let done = control.done();
            if reported != Some(done) {
                reported = Some(done);
                if let Err(e) = cb.call1((done,)) {
                    control.stop();
                    *interrupt = Some(e);
                }
            }
        };
        loop {
            if py.detach(|| finished.wait(POLL)) {
                break;
            }
            if interrupt.is_some() {
                continue;
            }
            if let Err(e) = py.check_signals() {
                control.stop();
                interrupt = Some(e);
                continue;
            }
            report(&mut interrupt);
        }
        let outcome = py
            .detach(|| handle.join())
            .unwrap_or_else(|payload| (Err(payload), None));
        if interrupt.is_none() && matches!(outcome.0, Ok(Ok(_))) {
            report(&mut interrupt);
        }
        settle(interrupt, outcome)
    })
}
