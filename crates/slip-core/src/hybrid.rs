//! A stance phase as an ODE with events, and its integration, with or without sensitivities.
//!
//! A [`StanceSystem`] is the right-hand side of the stance equations in foot-centred Cartesian
//! coordinates (SPEC §5), the leg function η − η0 whose rise through zero is liftoff, and the
//! height whose fall to zero is a fall. [`integrate`] runs it from touchdown to liftoff;
//! [`integrate_sensitivities`] also carries ∂y/∂p for K touchdown inputs p: the variational
//! equations are the right-hand side evaluated in [`DualSVec64`] numbers, integrated with the state
//! under the same error control, and the saltation term at liftoff is the event time's derivative
//! dt*/dp = −(∇h·∂y/∂p) / (∇h·f) times the vector field there.

use crate::gravity::StanceOptions;
use crate::ode::{DenseStep, Direction, Event, Observation, OdeError, State, solve_with};
use crate::scalar::{Scalar, gradient, seeded};
use crate::status::Status;
use nalgebra::SVector;
use num_dual::{Dual64, DualSVec64};

/// The stance equations of a hopper with N state components (positions, then velocities).
pub trait StanceSystem<const N: usize> {
    /// The vector field ẏ = f(y) (autonomous).
    fn rhs<T: Scalar>(&self, y: &[T; N]) -> [T; N];
    /// η − η0: zero at touchdown, rising through zero at liftoff.
    fn leg<T: Scalar>(&self, y: &[T; N]) -> T;
    /// The height of the lowest of the centre of mass and the hip: the body falls at zero.
    fn height(&self, y: &[f64; N]) -> f64;
    /// The leg's rest length (the scale of the start-zero tolerance of the leg event).
    fn eta0(&self) -> f64;
}

/// How a stance integration ended, when it did not lift off.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct StanceFailure {
    /// [`Status::Fall`] or [`Status::NoLiftoff`].
    pub status: Status,
    /// The integrator's error, when its bounds ended the stance.
    pub error: Option<OdeError>,
    /// Right-hand-side evaluations spent.
    pub evaluations: usize,
}

/// The end of a stance that lifted off.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Lifted<const N: usize> {
    /// Liftoff time.
    pub t: f64,
    /// State at liftoff.
    pub y: State<N>,
    /// Right-hand-side evaluations spent (counting those of the variational equations as one
    /// per evaluation of the state's field).
    pub evaluations: usize,
}

#[inline(always)]
fn head<const N: usize, const M: usize>(z: &State<M>) -> [f64; N] {
    std::array::from_fn(|i| z[i])
}

/// Integrates the stance from `y0` (at t = 0) to liftoff, showing every accepted step (its
/// dense output) to `observer` if there is one. A stance that took fewer than [`MIN_STEPS`]
/// steps is integrated again with the step size capped at its duration over `MIN_STEPS`.
pub fn integrate<Sys: StanceSystem<N>, const N: usize>(
    sys: &Sys,
    y0: &State<N>,
    t_end: f64,
    opts: &StanceOptions,
    observer: Option<&mut dyn FnMut(Observation<'_, N>)>,
) -> Result<Lifted<N>, StanceFailure> {
    let rhs = |_t: f64, s: &State<N>| State::<N>::from(sys.rhs(&head::<N, N>(s)));
    let leg = |_t: f64, s: &State<N>| sys.leg(&head::<N, N>(s));
    let ground = |_t: f64, s: &State<N>| sys.height(&head::<N, N>(s));
    run(sys.eta0(), rhs, &leg, &ground, y0, t_end, opts, observer)
}

#[allow(clippy::too_many_arguments)]
fn run<const M: usize, R: FnMut(f64, &State<M>) -> State<M> + Copy>(
    eta0: f64,
    rhs: R,
    leg: &dyn Fn(f64, &State<M>) -> f64,
    ground: &dyn Fn(f64, &State<M>) -> f64,
    y0: &State<M>,
    t_end: f64,
    opts: &StanceOptions,
    observer: Option<&mut dyn FnMut(Observation<'_, M>)>,
) -> Result<Lifted<M>, StanceFailure> {
    let events = [
        Event {
            g: leg,
            direction: Direction::Rising,
            terminal: true,
            // η − η0 at touchdown is zero up to the rounding of η.
            start_zero: 8.0 * f64::EPSILON * eta0,
        },
        Event {
            g: ground,
            direction: Direction::Falling,
            terminal: true,
            start_zero: 0.0,
        },
    ];
    // Steps are shown to the observer once the attempt is known to be final.
    let mut steps: Vec<DenseStep<M>> = Vec::new();
    let observe = observer.is_some();
    let mut keep = |o: Observation<'_, M>| {
        if let Observation::Step(d) = o {
            steps.push(*d);
        }
    };
    let sol = solve_with(
        opts.method,
        observe,
        rhs,
        0.0,
        *y0,
        t_end,
        opts.tol,
        opts.limits,
        None,
        &events,
        &mut keep,
    );
    let end = match sol {
        Ok(sol) => {
            let evaluations = sol.stats.evaluations;
            match sol.event {
                Some(hit) if hit.index == 0 => {
                    // A stance of a few steps is outside the error estimate's asymptotic range
                    // (DOP853 took a short stiff stance in one step and missed by fifty times
                    // the tolerance): it is integrated again with at least MIN_STEPS steps.
                    let cap = hit.t / MIN_STEPS as f64;
                    let limits = opts.limits;
                    if sol.stats.accepted < MIN_STEPS && cap < limits.h_max && cap > limits.h_min {
                        let mut capped = *opts;
                        capped.limits.h_max = cap;
                        let again = run(eta0, rhs, leg, ground, y0, t_end, &capped, observer);
                        return again.map(|l| Lifted {
                            evaluations: l.evaluations + evaluations,
                            ..l
                        });
                    }
                    Ok(Lifted {
                        t: hit.t,
                        y: hit.y,
                        evaluations,
                    })
                }
                other => Err(StanceFailure {
                    status: if other.is_some() {
                        Status::Fall
                    } else {
                        Status::NoLiftoff
                    },
                    error: None,
                    evaluations,
                }),
            }
        }
        Err(e) => Err(StanceFailure {
            status: Status::NoLiftoff,
            error: Some(e),
            evaluations: e.evaluations(),
        }),
    };
    if let Some(obs) = observer {
        for d in &steps {
            obs(Observation::Step(d));
        }
    }
    end
}

/// Fewest steps a stance is integrated with (see [`integrate`]).
pub const MIN_STEPS: usize = 6;

/// [`integrate`] carrying the derivatives of the state with respect to K inputs: `y0` holds the
/// touchdown state with ∂y0/∂p. `M` must be N (K + 1): the state followed by ∂y/∂p row by row.
/// Returns the liftoff time and state as dual numbers (with the saltation term of the liftoff
/// event in their derivatives), and the evaluations spent.
pub fn integrate_sensitivities<
    Sys: StanceSystem<N>,
    const N: usize,
    const K: usize,
    const M: usize,
>(
    sys: &Sys,
    y0: &[DualSVec64<K>; N],
    t_end: f64,
    opts: &StanceOptions,
) -> Result<(DualSVec64<K>, [DualSVec64<K>; N], usize), StanceFailure> {
    assert_eq!(M, N * (K + 1), "M = N (K + 1)");
    let pack = |y: &[DualSVec64<K>; N]| {
        let mut z = State::<M>::zeros();
        for i in 0..N {
            z[i] = y[i].re;
            let d = gradient(&y[i]);
            for j in 0..K {
                z[N + i * K + j] = d[j];
            }
        }
        z
    };
    let unpack = |z: &State<M>| -> [DualSVec64<K>; N] {
        std::array::from_fn(|i| seeded(z[i], SVector::<f64, K>::from_fn(|j, _| z[N + i * K + j])))
    };
    let rhs = |_t: f64, z: &State<M>| pack(&sys.rhs(&unpack(z)));
    let leg = |_t: f64, z: &State<M>| sys.leg(&head::<N, M>(z));
    let ground = |_t: f64, z: &State<M>| sys.height(&head::<N, M>(z));
    let Lifted {
        t,
        y: z,
        evaluations,
    } = run(sys.eta0(), rhs, &leg, &ground, &pack(y0), t_end, opts, None)?;
    let y = unpack(&z);
    // Saltation: the liftoff time moves with the inputs, dt*/dp = −(∇h·∂y/∂p) / ḣ.
    let at: [f64; N] = head::<N, M>(&z);
    let f = sys.rhs(&at);
    let h_dot = sys
        .leg(&std::array::from_fn(|i| Dual64::new(at[i], f[i])))
        .eps;
    let dt = -gradient(&sys.leg(&y)) / h_dot;
    let y_lo = std::array::from_fn(|i| seeded(at[i], gradient(&y[i]) + dt * f[i]));
    Ok((seeded(t, dt), y_lo, evaluations))
}
