//! The problem an integration solves and how a Runge–Kutta scheme plugs into the solver:
//! states, tolerances and their measure, limits, events, dense output, errors, and the
//! `Scheme` trait that [`super::dopri5`] and [`super::dop853`] implement.

use nalgebra::SVector;
use thiserror::Error;

/// A state of dimension `N`.
pub type State<const N: usize> = SVector<f64, N>;

/// Samples of each event function per step (sign changes closer than h / `EVENT_SAMPLES` can pair
/// up unseen: a grazing contact within one sample interval).
pub const EVENT_SAMPLES: usize = 8;

/// Error control: the local error of each component is kept below `atol + rtol |y|`, both
/// as the integration's [`Measure`] takes them (the integrated coordinates unless
/// [`super::solver::solve_measured`] gives another).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Tolerances {
    /// Relative tolerance.
    pub rtol: f64,
    /// Absolute tolerance.
    pub atol: f64,
}

/// How the error control measures a state held in other coordinates than those its
/// tolerances are meant for: the local error of component i is kept below
/// `atol + rtol |size(y)_i|` as measured by `error(e)_i`, where `error` is the linear part of
/// `size`. A state held as the displacement from a reference point, in a turned frame, is so
/// measured as the absolute state it stands for: its components are held to the relative
/// accuracy of the positions they displace, not to that of their own, at first tiny, sizes.
pub trait Measure<const N: usize> {
    /// The state as its tolerances are meant for.
    fn size(&self, y: &State<N>) -> State<N>;
    /// An error (or a rate) of the state, likewise: the linear part of [`Measure::size`].
    fn error(&self, e: &State<N>) -> State<N>;
}

/// The integrated coordinates themselves.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq)]
pub struct Plain;

impl<const N: usize> Measure<N> for Plain {
    #[inline(always)]
    fn size(&self, y: &State<N>) -> State<N> {
        *y
    }

    #[inline(always)]
    fn error(&self, e: &State<N>) -> State<N> {
        *e
    }
}

/// Hard bounds; hitting one is an [`OdeError`], never a hang.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Limits {
    /// Most steps (accepted and rejected).
    pub max_steps: usize,
    /// Smallest step size allowed.
    pub h_min: f64,
    /// Largest step size allowed.
    pub h_max: f64,
}

impl Default for Limits {
    fn default() -> Self {
        Self {
            max_steps: 100_000,
            h_min: 1e-14,
            h_max: f64::INFINITY,
        }
    }
}

/// Work done by an integration.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq)]
pub struct Stats {
    /// Right-hand-side evaluations.
    pub evaluations: usize,
    /// Accepted steps.
    pub accepted: usize,
    /// Rejected steps.
    pub rejected: usize,
}

/// Why an integration stopped before its end.
#[derive(Debug, Clone, Copy, PartialEq, Error)]
pub enum OdeError {
    /// More than `max_steps` steps.
    #[error("more than {max_steps} integration steps before t = {}", crate::base::error::short(*t))]
    TooManySteps {
        /// Where the integration stopped.
        t: f64,
        /// The bound.
        max_steps: usize,
        /// Right-hand-side evaluations spent.
        evaluations: usize,
    },
    /// The step size fell below `h_min`.
    #[error("integration step {} below the minimum at t = {}", crate::base::error::short(*h), crate::base::error::short(*t))]
    StepTooSmall {
        /// Where the integration stopped.
        t: f64,
        /// The rejected step size.
        h: f64,
        /// Right-hand-side evaluations spent.
        evaluations: usize,
    },
}

impl OdeError {
    /// The error of an integration whose time variable is in units of `unit`, in those units'
    /// base (what its message should show a user).
    pub fn in_time_unit(self, unit: f64) -> Self {
        match self {
            OdeError::TooManySteps {
                t,
                max_steps,
                evaluations,
            } => OdeError::TooManySteps {
                t: t * unit,
                max_steps,
                evaluations,
            },
            OdeError::StepTooSmall { t, h, evaluations } => OdeError::StepTooSmall {
                t: t * unit,
                h: h * unit,
                evaluations,
            },
        }
    }

    /// Right-hand-side evaluations spent before the bound was hit.
    pub fn evaluations(&self) -> usize {
        match *self {
            OdeError::TooManySteps { evaluations, .. }
            | OdeError::StepTooSmall { evaluations, .. } => evaluations,
        }
    }
}

/// Which sign changes of an event function count.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Direction {
    /// From negative to non-negative.
    Rising,
    /// From positive to non-positive.
    Falling,
    /// Either.
    Either,
}

/// An event g(t, y) = 0.
pub struct Event<'a, const N: usize> {
    /// The event function.
    pub g: &'a dyn Fn(f64, &State<N>) -> f64,
    /// Which crossings count.
    pub direction: Direction,
    /// Whether the integration stops at the event.
    pub terminal: bool,
    /// |g| up to this at the start counts as zero there (a function that starts on its root, like
    /// the leg length at touchdown, computed with rounding). The root at the start never fires;
    /// a crossing hidden between the start and the first sample away from zero is searched for.
    pub start_zero: f64,
}

/// A located event.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct EventHit<const N: usize> {
    /// Index of the event in the list given.
    pub index: usize,
    /// Event time.
    pub t: f64,
    /// State at the event (from the dense output).
    pub y: State<N>,
}

/// The continuous extension of one accepted step: y(t) for t in [t0, t1].
#[derive(Debug, Clone, Copy)]
pub struct DenseStep<const N: usize> {
    /// Start of the step.
    pub t0: f64,
    /// End of the part of the step that was integrated (t0 + h, or a terminal event's time).
    pub t1: f64,
    /// Step size.
    pub h: f64,
    /// Number of terms F_j in r[1..]: 4 for Dormand–Prince 5(4), 7 for DOP853.
    pub(crate) terms: usize,
    /// y(t0) and the terms: y = y(t0) + θ (F0 + (1 − θ) (F1 + θ (F2 + (1 − θ) (F3 + …)))).
    pub(crate) r: [State<N>; DENSE_TERMS],
}

/// Storage for the terms of the largest continuous extension (DOP853's seven, plus y(t0)).
pub(crate) const DENSE_TERMS: usize = 8;

impl<const N: usize> DenseStep<N> {
    /// y at time t (fourth-order accurate inside a Dormand–Prince 5(4) step, seventh-order in a
    /// DOP853 step, exact at its ends).
    #[inline]
    pub fn eval(&self, t: f64) -> State<N> {
        let th = (t - self.t0) / self.h;
        let th1 = 1.0 - th;
        let r = &self.r;
        if self.terms == 4 {
            return r[0] + (r[1] + (r[2] + (r[3] + r[4] * th1) * th) * th1) * th;
        }
        let n = self.terms;
        let mut b = self.r[n];
        for j in (1..n).rev() {
            // F_{j-1} + m (…): m is 1 − θ before odd-indexed terms, θ before even ones.
            let m = if j % 2 == 1 { th1 } else { th };
            b = self.r[j] + b * m;
        }
        self.r[0] + b * th
    }
}

/// What the observer of an integration is shown.
pub enum Observation<'s, const N: usize> {
    /// An accepted step (up to a terminal event, if one ends it).
    Step(&'s DenseStep<N>),
    /// A non-terminal event.
    Event(&'s EventHit<N>),
}

/// The end of an integration.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Solution<const N: usize> {
    /// Final time (t_end, or the time of the terminal event).
    pub t: f64,
    /// Final state.
    pub y: State<N>,
    /// The terminal event that ended it, if any.
    pub event: Option<EventHit<N>>,
    /// Work done.
    pub stats: Stats,
}

/// The RMS of the error `e` (measured) over the tolerances at the measured sizes of the step's
/// ends.
#[inline]
pub(crate) fn weighted_rms<const N: usize>(
    e: &State<N>,
    size0: &State<N>,
    size1: &State<N>,
    tol: Tolerances,
) -> f64 {
    let mut acc = 0.0;
    for i in 0..N {
        let sc = tol.atol + tol.rtol * size0[i].abs().max(size1[i].abs());
        let r = e[i] / sc;
        acc += r * r;
    }
    (acc / N as f64).sqrt()
}

/// The method of an integration.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Default)]
pub enum Method {
    /// Dormand–Prince 5(4) (`DOPRI5`): 6 evaluations per step, quartic dense output.
    #[default]
    Dopri5,
    /// Dormand–Prince 8(5,3) (`DOP853`): 12 evaluations per step, 7th-order dense output (3 more
    /// evaluations, made only where an event may lie or the steps are observed). Far fewer steps
    /// at tight tolerances.
    Dop853,
}

/// One trial step of a Runge–Kutta scheme and its continuous extension.
pub(crate) trait Scheme<const N: usize> {
    /// Order of the propagated solution (for the first-step guess).
    const ORDER: f64;
    /// Step-size control: exponent of the error, PI weight, bounds of the step ratio.
    const EXPO1: f64;
    const BETA: f64;
    const FAC_MIN: f64;
    const FAC_MAX: f64;

    /// The step from (t, y), k1 = f(t, y), of size h, with `size` the measured y: the new
    /// state, f there, the weighted error norm (≤ 1 to accept) and the new state measured.
    #[allow(clippy::too_many_arguments)]
    fn attempt<F: FnMut(f64, &State<N>) -> State<N>, Ms: Measure<N>>(
        &mut self,
        f: &mut F,
        t: f64,
        y: &State<N>,
        size: &State<N>,
        k1: &State<N>,
        h: f64,
        tol: Tolerances,
        measure: &Ms,
    ) -> (State<N>, State<N>, f64, State<N>);

    /// Evaluations made by [`Scheme::attempt`].
    const EVALUATIONS: usize;

    /// The continuous extension of the step just attempted (and accepted), with the number of
    /// extra evaluations it took.
    #[allow(clippy::too_many_arguments)]
    fn dense<F: FnMut(f64, &State<N>) -> State<N>>(
        &mut self,
        f: &mut F,
        t: f64,
        y: &State<N>,
        y1: &State<N>,
        k1: &State<N>,
        k_end: &State<N>,
        h: f64,
    ) -> (DenseStep<N>, usize);

    /// Whether [`Scheme::dense`] costs evaluations (then it is built only when needed).
    const COSTLY_DENSE: bool;
}
