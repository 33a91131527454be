//! What a long computation hears from outside while it runs: a request to stop (Ctrl-C, an
//! error elsewhere) and how far it got (for a progress bar).
//!
//! The computation polls [`Control::check`] at short intervals of work (every map evaluation of
//! a batch, every few iterations of an orbit, every step of a continuation), from any thread;
//! whoever drives it (the Python bindings' watchdog, a Rust caller's own thread) calls
//! [`Control::stop`] and reads [`Control::done`]. Both are relaxed atomics: a poll costs about a
//! nanosecond, and a stop is seen within one interval.

use crate::base::error::Error;
use std::sync::atomic::{AtomicBool, AtomicUsize, Ordering};

/// A stop flag and a progress counter shared between a computation and its driver.
#[derive(Debug, Default)]
pub struct Control {
    stopped: AtomicBool,
    done: AtomicUsize,
}

impl Control {
    /// A control that is not stopped and has done nothing.
    pub fn new() -> Self {
        Self::default()
    }

    /// Asks the computation to stop; it returns [`Error::Interrupted`] at its next poll.
    pub fn stop(&self) {
        self.stopped.store(true, Ordering::Relaxed);
    }

    /// Whether a stop was asked for.
    #[inline]
    pub fn stopped(&self) -> bool {
        self.stopped.load(Ordering::Relaxed)
    }

    /// `Err(Error::Interrupted)` once a stop was asked for.
    #[inline]
    pub fn check(&self) -> Result<(), Error> {
        if self.stopped() {
            Err(Error::Interrupted)
        } else {
            Ok(())
        }
    }

    /// Records that `done` units of the computation's work are complete (its own unit: points,
    /// orbits, seeds, rows).
    pub fn set_done(&self, done: usize) {
        self.done.store(done, Ordering::Relaxed);
    }

    /// The units of work recorded as complete.
    pub fn done(&self) -> usize {
        self.done.load(Ordering::Relaxed)
    }
}

/// How often an iteration polls for a stop: every `POLL` iterations (a power of two, so the test
/// is a mask). 256 gravity-free strides take ~0.1 ms, 256 exact ones ~1 ms.
pub const POLL: usize = 256;

/// `true` on the iterations where a loop should poll (every [`POLL`]th).
#[inline]
pub fn poll_due(iteration: usize) -> bool {
    iteration & (POLL - 1) == 0
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_stop_is_seen_by_check() {
        let c = Control::new();
        assert_eq!(c.check(), Ok(()));
        c.set_done(7);
        c.stop();
        assert_eq!(c.check(), Err(Error::Interrupted));
        assert_eq!(c.done(), 7);
        assert!(poll_due(0) && poll_due(POLL) && !poll_due(1));
    }
}
