//! A stance phase as an ODE with events, and its integration, with or without sensitivities.
//!
//! A [`StanceSystem`] is the right-hand side of the stance equations in foot-centred Cartesian
//! coordinates, the leg function η − η0 whose rise through zero is liftoff, and the
//! height whose fall to zero is a fall. [`integrate`] runs it from touchdown to liftoff;
//! [`integrate_sensitivities`] also carries ∂y/∂p for K touchdown inputs p: the variational
//! equations are the right-hand side evaluated in [`DualSVec64`] numbers, integrated with the state
//! under the same error control, and the saltation term at liftoff is the event time's derivative
//! dt*/dp = −(∇h·∂y/∂p) / (∇h·f) times the vector field there.

use crate::base::status::Status;
use crate::numerics::eft::two_sum;
use crate::numerics::ode::{
    DenseStep, Direction, Event, Limits, Measure, Method, Observation, OdeError, State, Tolerances,
    solve_measured,
};
use crate::numerics::scalar::{Scalar, gradient, seeded};
use nalgebra::SVector;
use num_dual::{Dual64, DualSVec64};

/// Accuracy and bounds of the stance integration.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct StanceOptions {
    /// Error control of the integrator.
    pub tol: Tolerances,
    /// Step bounds.
    pub limits: Limits,
    /// The stance may last at most this many times the longer of the crossing time η0 / v and
    /// the free-fall time from rest length (see [`stance_time_bound`]).
    pub max_crossings: f64,
    /// The integration method.
    pub method: Method,
}

impl Default for StanceOptions {
    fn default() -> Self {
        Self {
            tol: Tolerances {
                rtol: 1e-10,
                atol: 1e-12,
            },
            limits: Limits::default(),
            max_crossings: 1000.0,
            method: Method::Dop853,
        }
    }
}

/// The time bound of a stance: `max_crossings` times η0 / v, or the free-fall time from the
/// rest length, whichever is longer (a slow hopper still sinks onto its spring).
pub fn stance_time_bound(eta0: f64, g: f64, v: f64, max_crossings: f64) -> f64 {
    let crossing = eta0 / v;
    let fall = if g > 0.0 {
        (2.0 * eta0 / g).sqrt()
    } else {
        0.0
    };
    max_crossings * crossing.max(fall)
}

/// The stance equations of a hopper with N state components (positions, then velocities).
pub trait StanceSystem<const N: usize> {
    /// The vector field ẏ = f(y) (autonomous).
    fn rhs<T: Scalar>(&self, y: &[T; N]) -> [T; N];
    /// The leg function: zero at touchdown, rising through zero at liftoff. η − η0, or any
    /// function with its sign and zeros (a state of displacements from touchdown gives η² − η0²
    /// without a square root or cancellation).
    fn leg<T: Scalar>(&self, y: &[T; N]) -> T;
    /// The height of the lowest of the centre of mass and the hip: the body falls at zero.
    fn height(&self, y: &[f64; N]) -> f64;
    /// The leg's rest length (the scale of the start-zero tolerance of the leg event).
    fn eta0(&self) -> f64;
    /// |leg| up to this at touchdown counts as zero there: the rounding of η − η0 computed from
    /// positions of size η0. A system whose state holds the displacement from touchdown has the
    /// leg function exactly zero there and returns 0.
    fn start_zero(&self) -> f64 {
        8.0 * f64::EPSILON * self.eta0()
    }
    /// The state as the error control measures it (see [`Measure`]): itself, for a state of
    /// positions relative to the foot and velocities.
    #[inline(always)]
    fn measure(&self, y: &State<N>) -> State<N> {
        *y
    }
    /// An error (or a rate) of the state as the error control measures it: the linear part of
    /// [`StanceSystem::measure`].
    #[inline(always)]
    fn measure_error(&self, e: &State<N>) -> State<N> {
        *e
    }
    /// The unit of [`StanceSystem::measure`]'s components: the absolute tolerance applies to
    /// them in it (a measure whose components share a unit returns them unscaled).
    fn measure_unit(&self) -> f64 {
        1.0
    }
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
    let opts = &in_measure_units(opts, sys.measure_unit());
    run(
        sys.start_zero(),
        &Measured(sys),
        rhs,
        &leg,
        &ground,
        y0,
        t_end,
        opts,
        observer,
    )
}

/// The options with the absolute tolerance in the measure's unit.
fn in_measure_units(opts: &StanceOptions, unit: f64) -> StanceOptions {
    let mut o = *opts;
    o.tol.atol *= unit;
    o
}

/// A system's [`StanceSystem::measure`] as the integrator's [`Measure`].
struct Measured<'a, Sys>(&'a Sys);

impl<Sys: StanceSystem<N>, const N: usize> Measure<N> for Measured<'_, Sys> {
    #[inline(always)]
    fn size(&self, y: &State<N>) -> State<N> {
        self.0.measure(y)
    }

    #[inline(always)]
    fn error(&self, e: &State<N>) -> State<N> {
        self.0.measure_error(e)
    }
}

/// The measure of a state with its sensitivities (the layout of [`integrate_sensitivities`]):
/// the system's for the state, and its linear part for each input's ∂y/∂p times the input's
/// unit (so that each is measured in the state's units, whatever the hopper's).
struct MeasuredSensitivities<'a, Sys, const N: usize, const K: usize> {
    sys: &'a Sys,
    input_units: [f64; K],
}

impl<'a, Sys: StanceSystem<N>, const N: usize, const K: usize>
    MeasuredSensitivities<'a, Sys, N, K>
{
    #[inline(always)]
    fn rows<const M: usize>(&self, z: &State<M>, mut out: State<M>) -> State<M> {
        for k in 0..K {
            let unit = self.input_units[k];
            let row = State::<N>::from_fn(|i, _| z[N + i * K + k] * unit);
            let m = self.sys.measure_error(&row);
            for i in 0..N {
                out[N + i * K + k] = m[i];
            }
        }
        out
    }
}

impl<Sys: StanceSystem<N>, const N: usize, const K: usize, const M: usize> Measure<M>
    for MeasuredSensitivities<'_, Sys, N, K>
{
    #[inline(always)]
    fn size(&self, z: &State<M>) -> State<M> {
        let mut out = *z;
        let s = self.sys.measure(&State::<N>::from(head::<N, M>(z)));
        out.as_mut_slice()[..N].copy_from_slice(s.as_slice());
        self.rows(z, out)
    }

    #[inline(always)]
    fn error(&self, e: &State<M>) -> State<M> {
        let mut out = *e;
        let s = self.sys.measure_error(&State::<N>::from(head::<N, M>(e)));
        out.as_mut_slice()[..N].copy_from_slice(s.as_slice());
        self.rows(e, out)
    }
}

#[allow(clippy::too_many_arguments)]
fn run<const M: usize, R: FnMut(f64, &State<M>) -> State<M> + Copy, Ms: Measure<M>>(
    start_zero: f64,
    measure: &Ms,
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
            // η − η0 at touchdown is zero, up to the rounding of η in a state of positions.
            start_zero,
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
    let sol = solve_measured(
        opts.method,
        observe,
        rhs,
        0.0,
        *y0,
        t_end,
        opts.tol,
        measure,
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
                        let again = run(
                            start_zero, measure, rhs, leg, ground, y0, t_end, &capped, observer,
                        );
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
/// touchdown state with ∂y0/∂p, `input_units` the unit of each input (the error control holds
/// ∂y/∂p times it to the state's tolerances). `M` must be N (K + 1): the state followed by ∂y/∂p
/// row by row. Returns the liftoff time and state as dual numbers (with the saltation term of
/// the liftoff event in their derivatives), and the evaluations spent.
pub fn integrate_sensitivities<
    Sys: StanceSystem<N>,
    const N: usize,
    const K: usize,
    const M: usize,
>(
    sys: &Sys,
    y0: &[DualSVec64<K>; N],
    input_units: [f64; K],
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
    let measure = MeasuredSensitivities::<Sys, N, K> { sys, input_units };
    let opts = &in_measure_units(opts, sys.measure_unit());
    let Lifted {
        t,
        y: z,
        evaluations,
    } = run(
        sys.start_zero(),
        &measure,
        rhs,
        &leg,
        &ground,
        &pack(y0),
        t_end,
        opts,
        None,
    )?;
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

/// The units and the frame of an integrated stance: its touchdown chart.
///
/// Time is counted in units of T = η0 / U, U = max(v, √(g η0)), so that velocities are lengths
/// per unit T, and the error control measures positions relative to the foot in units of η0 and
/// velocities in units of U (see [`StanceSystem::measure`]): the integration does not see the
/// hopper's units, and the same hopper in other units takes the same steps to the same relative
/// result. Lengths stay in the hopper's unit (the spring law is evaluated at them directly).
///
/// The frame is that of the touchdown leg: t along the forward tangent of its circle, n along
/// the leg from the foot to the hip. A stance entered near glancing contact is integrated in it,
/// as the displacement from the touchdown position: the compression η0 − η, whose return to
/// zero is liftoff, then comes from the displacement without the cancellation of η0 − |H|, where
/// such a stance is shorter and shallower than the rounding of positions of size η0 (its
/// compression is about η0 times the square of the angle from glancing).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Chart {
    /// The leg's rest length η0, the unit in which the error control measures lengths.
    pub length: f64,
    /// The unit of speed, U.
    pub speed: f64,
    /// The unit of time, η0 / U.
    pub time: f64,
    /// The touchdown leg's angle β_e from the ground.
    pub angle: f64,
    /// sin β_e.
    pub sin: f64,
    /// cos β_e.
    pub cos: f64,
}

impl Chart {
    /// The chart of a stance entered at speed `v` with the leg at `leg_angle` from the ground.
    pub fn new(eta0: f64, g: f64, v: f64, leg_angle: f64) -> Self {
        // √(g η0), also where g η0 alone overflows.
        let ge = g * eta0;
        let fall = if ge.is_finite() {
            ge.sqrt()
        } else {
            g.sqrt() * eta0.sqrt()
        };
        let speed = v.max(fall);
        let (sin, cos) = leg_angle.sin_cos();
        Self {
            length: eta0,
            speed,
            time: eta0 / speed,
            angle: leg_angle,
            sin,
            cos,
        }
    }

    /// The world components (x, y) of a vector with chart components (t, n).
    #[inline]
    pub fn to_world<T: Scalar>(&self, t: T, n: T) -> [T; 2] {
        [t * self.sin - n * self.cos, t * self.cos + n * self.sin]
    }

    /// The chart components (t, n) of a world vector (x, y).
    #[inline]
    pub fn to_chart<T: Scalar>(&self, x: T, y: T) -> [T; 2] {
        [x * self.sin + y * self.cos, y * self.sin - x * self.cos]
    }

    /// Gravity g in chart units: its (t, n) components per unit time squared.
    pub fn gravity(&self, g: f64) -> [f64; 2] {
        let a = g * self.time * self.time;
        [-a * self.cos, -a * self.sin]
    }
}

/// sin(a − δ) and cos(a − δ) for a touchdown velocity at δ below the horizontal and a leg at a
/// from the ground, with a − δ formed in double-double: both keep their relative precision as
/// the velocity turns along the leg circle (glancing contact, cos → 0) or along the leg
/// (sin → 0). The derivative rides on the T-valued difference; the low part is a first-order
/// correction of the value.
pub fn leg_velocity_trig<T: Scalar>(a: f64, delta: T) -> (T, T) {
    let (_, lo) = two_sum(a, -delta.value());
    let angle = -delta + a;
    let (sin, cos) = angle.sin_cos();
    // The value parts are sin and cos of the rounded difference.
    let (s, c) = (sin.value(), cos.value());
    (sin + c * lo, cos - s * lo)
}

/// ρ² − η0² = n (2 η0 + n) + t² for a leg whose far end is displaced by (t, n) from its
/// touchdown point (0, η0): no cancellation, the displacement carries the compression.
#[inline(always)]
pub fn stretch<T: Scalar>(t: T, n: T, eta0: f64) -> T {
    n * (n + 2.0 * eta0) + t * t
}

/// The length ρ and the compression η0 − ρ of a leg displaced by (t, n) from its touchdown
/// point (see [`stretch`]). Near rest length the compression is −(ρ² − η0²)/(η0 + ρ), with the
/// relative precision of the displacement (the law sees it as accurately there as deep in the
/// stance); deeper, η0 − ρ is accurate to a few ulps and spares the right-hand side's critical
/// path a division.
#[inline(always)]
pub fn compression<T: Scalar>(t: T, n: T, eta0: f64) -> (T, T) {
    let y = n + eta0;
    let rho = (y * y + t * t).sqrt();
    let s = if rho.value() < (15.0 / 16.0) * eta0 {
        -rho + eta0
    } else {
        (T::zero() - stretch(t, n, eta0)) / (rho + eta0)
    };
    (rho, s)
}

/// A stance system integrated in the units of its touchdown [`Chart`].
pub trait Charted<const N: usize>: StanceSystem<N> {
    /// The chart.
    fn chart(&self) -> &Chart;
    /// The foot-relative world state (x, y, θ, ẋ, ẏ, θ̇) of an integrated state.
    fn world(&self, y: &[f64; N]) -> [f64; 6];
    /// The hip's chart velocity (t, n) and the n component of its acceleration at `y` (lengths
    /// per unit of chart time and its square).
    fn hip_motion(&self, y: &[f64; N]) -> ([f64; 2], f64);
    /// Half the period of the leg spring's small oscillation at rest length, in chart time
    /// (infinite for a law with no stiffness there).
    fn half_period(&self) -> f64;
}

/// The time a stance entered at `y0` would last if the leg's squared length followed its
/// Taylor polynomial of degree two, |H|² − η0² ≈ 2 η0 ḣ_n t + (|ḣ|² + η0 ḧ_n) t² (chart time):
/// the length of a stance near glancing contact, and infinite when the hip does not curve back
/// out (gravity bends its path into the leg circle faster than the circle bends).
pub fn contact_time<Sys: Charted<N>, const N: usize>(sys: &Sys, y0: &[f64; N]) -> f64 {
    let ([ht, hn], an) = sys.hip_motion(y0);
    let l = sys.chart().length;
    let curvature = ht * ht + hn * hn + l * an;
    let t = -2.0 * l * hn / curvature;
    if curvature > 0.0 && t > 0.0 {
        t
    } else {
        f64::INFINITY
    }
}

/// The chart-time bound and the options of a stance from `y0` whose time bound is `t_bound`
/// (seconds): the step size is capped at the stance's time scale over [`MIN_STEPS`] (the shorter
/// of [`contact_time`] and the spring's half period), and the smallest step is `h_min` of that
/// scale (at most of the chart's unit of time). DOP853's error estimate is asymptotic: over a
/// stance of only two or three steps it underestimated the error fifty-fold.
pub fn charted_options<Sys: Charted<N>, const N: usize>(
    sys: &Sys,
    y0: &[f64; N],
    t_bound: f64,
    opts: &StanceOptions,
) -> (f64, StanceOptions) {
    let unit = sys.chart().time;
    let scale = contact_time(sys, y0).min(sys.half_period());
    let mut o = *opts;
    o.limits.h_max = opts.limits.h_max / unit;
    if scale.is_finite() && scale > 0.0 {
        o.limits.h_max = o.limits.h_max.min(scale / MIN_STEPS as f64);
        o.limits.h_min = opts.limits.h_min * scale.min(1.0);
    }
    (t_bound / unit, o)
}
