//! The helper every call into the core goes through: the work runs with the GIL released, a
//! Ctrl-C or an error raised by a Python spring function stops it within a poll of the core's
//! loops, progress is reported, and a panic becomes a `RuntimeError` instead of a
//! `PanicException`.
//!
//! Long work runs on another thread (one of the pool's, handed the job, or a thread of its own
//! when the caller is a pool worker itself) while the calling thread waits with the GIL
//! released and wakes every [`POLL`] to run `check_signals` (which only the main thread can do:
//! it is where Python runs its signal handlers) and the progress callback; on a Ctrl-C it stops
//! the core's [`Control`] and waits for the work to notice. Short work runs on the calling
//! thread.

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

/// The stack of a thread started for long work (when the caller is a pool worker itself).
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

/// Runs long work on another thread, watched: see the module's documentation.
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
    let mut watcher = Watcher {
        py,
        control: &control,
        progress,
        interrupt: None,
        reported: None,
    };
    let (ctl, exec_ref, finished_ref) = (control.clone(), &exec, &finished);
    let body = move || {
        let outcome = if work.python_law {
            // One thread state for the whole job: without it each evaluation would create and
            // destroy one.
            Python::attach(|py| py.detach(|| guarded(ctl, || job(exec_ref))))
        } else {
            guarded(ctl, || job(exec_ref))
        };
        finished_ref.set();
        outcome
    };
    // A thread of the pool, unless the caller is one of its workers, or the law calls Python:
    // a spring function may call slipfast, and its call would then wait on a pool that its
    // own worker holds up. Those get a thread of their own.
    let handed = match work.python_law {
        true => Err(body),
        false => exec.beside(body, || watcher.wait(&finished)),
    };
    let outcome = match handed {
        Ok(outcome) => outcome,
        Err(body) => std::thread::scope(|s| {
            let handle = std::thread::Builder::new()
                .name("slipfast-call".into())
                .stack_size(STACK)
                .spawn_scoped(s, body)
                .map_err(|e| PyRuntimeError::new_err(format!("could not start a thread: {e}")))?;
            watcher.wait(&finished);
            Ok::<_, PyErr>(
                py.detach(|| handle.join())
                    .unwrap_or_else(|payload| (Err(payload), None)),
            )
        })?,
    };
    if watcher.interrupt.is_none() && matches!(outcome.0, Ok(Ok(_))) {
        watcher.report();
    }
    settle(watcher.interrupt, outcome)
}

/// The calling thread's side of watched work: Ctrl-C and progress while it waits.
struct Watcher<'a, 'py> {
    py: Python<'py>,
    control: &'a Control,
    progress: Option<&'a Bound<'py, PyAny>>,
    /// The error that stopped the work: a signal handler's (`KeyboardInterrupt`) or the
    /// progress callback's.
    interrupt: Option<PyErr>,
    reported: Option<usize>,
}

impl Watcher<'_, '_> {
    /// Waits for `finished`, with the GIL released, waking every [`POLL`] to check for signals
    /// and report progress; the first error stops the work (which is still waited for).
    fn wait(&mut self, finished: &Finished) {
        while !self.py.detach(|| finished.wait(POLL)) {
            if self.interrupt.is_some() {
                continue;
            }
            if let Err(e) = self.py.check_signals() {
                self.control.stop();
                self.interrupt = Some(e);
                continue;
            }
            self.report();
        }
    }

    /// Calls the progress callback with the work done, if it changed.
    fn report(&mut self) {
        let Some(cb) = self.progress else { return };
        let done = self.control.done();
        if self.reported != Some(done) {
            self.reported = Some(done);
            if let Err(e) = cb.call1((done,)) {
                self.control.stop();
                self.interrupt = Some(e);
            }
        }
    }
}
