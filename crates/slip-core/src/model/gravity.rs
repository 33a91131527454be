//! The exact stance with gravity for the hip at the centre of mass (d = 0): (2.6), with the
//! ballistic flight (2.5) in closed form.
//!
//! Stance is integrated in foot-centred Cartesian coordinates (free of the polar singularity): with ρ = √(x² + y²),
//! m ẍ = −V′(ρ) x/ρ and m ÿ = −V′(ρ) y/ρ − m g, a right-hand side with no trigonometry and no 1/ζ
//! singularity. The stance ends when the leg is back at rest length while extending (ρ = η0
//! rising, also for the air spring, whose force is not zero there); it fails when the centre of
//! mass reaches the ground (y = 0: ψ leaves (−π/2, π/2)) or when the integrator's bounds are hit.
//!
//! Time runs in the units of the stance's [`Chart`], and the error control measures the state in
//! units of η0 and U, so the map does not depend on the hopper's units. A stance entered near
//! glancing contact, whose compression is below the rounding of positions of size η0, is
//! integrated as the displacement from touchdown in the frame of the touchdown leg
//! ([`GrazingPointMass`]).

use crate::base::status::Status;
use crate::model::hopper::Hopper;
use crate::model::hybrid::{
    Chart, Charted, StanceOptions, StanceSystem, charted_options, compression, integrate,
    integrate_sensitivities, leg_velocity_trig, stance_time_bound, stretch,
};
use crate::model::spring::Spring;
use crate::numerics::ode::{OdeError, State};
use crate::numerics::scalar::{Scalar, c, gradient, seeded};
use nalgebra::{Matrix2, Matrix3x2, Vector2};
use std::f64::consts::FRAC_PI_2;

/// The options of one stance with the step size capped at a sixth of the stance's time scale
/// (as [`crate::model::hybrid::MIN_STEPS`] asks of a stance that lifted off): the shorter of the chord
/// time 2 η0 cos(β_e − δ) / v of the leg circle (a stance near glancing contact is about that
/// long) and the half period π / w of the spring at rest length,
/// w² = V″(η0) (1/m + d²/I). DOP853's error estimate is asymptotic: over a stance of only two or
/// three steps (short, stiff air-spring stances) it underestimated the error fifty-fold. (The
/// maps cap their stances by [`crate::model::hybrid::charted_options`], which also sees a slow stance
/// near glancing contact that gravity draws into the leg: long, with a vanishing chord.)
pub fn step_capped<S: Spring>(
    opts: &StanceOptions,
    hopper: &Hopper<S>,
    v: f64,
    delta: f64,
    beta_e: f64,
) -> StanceOptions {
    let p = hopper.params();
    let chord = 2.0 * p.eta0 * (beta_e - delta).cos().abs() / v;
    let stiffness = hopper.spring().d2potential(p.eta0, 0.0, p.eta0);
    let inv_mass = 1.0 / p.m + p.inertia.map_or(0.0, |i| p.d * p.d / i);
    let w = (stiffness * inv_mass).sqrt();
    let half_period = if w > 0.0 {
        std::f64::consts::PI / w
    } else {
        f64::INFINITY
    };
    let cap = chord.min(half_period) / crate::model::hybrid::MIN_STEPS as f64;
    let mut capped = *opts;
    if cap > 0.0 {
        capped.limits.h_max = capped.limits.h_max.min(cap);
    }
    capped
}

/// What the maps need of a point-mass stance system besides its equations: the stance's
/// state at touchdown, and the world quantities at liftoff, all generic so that seeded inputs
/// carry their derivatives.
pub trait PointStance: Charted<4> {
    /// The integrated state at touchdown (v, δ) (seeded inputs carry ∂y0/∂(v, δ)).
    fn start<T: Scalar>(&self, v: T, delta: T) -> [T; 4];
    /// The foot-relative world state (x, y, ẋ, ẏ) of an integrated state.
    fn world_state<T: Scalar>(&self, y: &[T; 4]) -> [T; 4];
    /// The height gained since touchdown.
    fn rise<T: Scalar>(&self, y: &[T; 4]) -> T;
    /// The sweep ψ − ψ_TD of the leg.
    fn sweep<T: Scalar>(&self, y: &[T; 4]) -> T;
}

/// The point-mass stance (2.6) in foot-centred Cartesian coordinates, in chart time
/// (see [`Chart`]): state (x, y, w_x, w_y), the centre of mass relative to the foot and its
/// velocity in lengths per unit of chart time: m ẍ = −V′(ρ) x/ρ, m ÿ = −V′(ρ) y/ρ − m g,
/// ρ = √(x² + y²), a right-hand side with no trigonometry and no 1/ζ singularity. Used unless
/// the stance is entered near glancing contact ([`GrazingPointMass`]).
#[derive(Debug, Clone, Copy)]
pub struct PointMass<'a, S: Spring> {
    spring: &'a S,
    eta0: f64,
    /// −T² / m: a force times it is the acceleration in chart units, reversed.
    per_force: f64,
    /// g T².
    gravity: f64,
    /// V″(η0) T² / m.
    stiffness: f64,
    chart: Chart,
}

/// The same stance in its touchdown [`Chart`], the frame of the placed leg: state
/// (p, q, w_p, w_q), the displacement of the centre of mass from its touchdown position along the
/// leg circle's tangent and along the leg, and its velocity. With the centre of mass at
/// (p, η0 + q) from the foot, ρ² − η0² = q (2 η0 + q) + p², and with it the compression and the
/// liftoff function, keep their relative precision however shallow the stance: near glancing
/// contact the compression is about η0 times the square of the angle from glancing, below the
/// rounding of positions of size η0 (the stance never lifted off in [`PointMass`]'s coordinates).
#[derive(Debug, Clone, Copy)]
pub struct GrazingPointMass<'a, S: Spring> {
    spring: &'a S,
    eta0: f64,
    per_force: f64,
    /// Gravity in chart units.
    gravity: [f64; 2],
    stiffness: f64,
    chart: Chart,
}

/// A stance is entered near glancing contact, and integrated in the touchdown chart, when the
/// hip's velocity at touchdown is within this cosine of the leg circle's tangent (about 7°; the
/// compression then stays below η0 / 128 unless gravity or the spring deepen it).
pub const GRAZING: f64 = 0.125;

/// The pieces shared by both point-mass systems: chart, −T²/m and V″(η0) T²/m.
fn point_mass_units<S: Spring>(hopper: &Hopper<S>, v: f64, g: f64) -> (Chart, f64, f64) {
    let p = hopper.params();
    let chart = Chart::new(p.eta0, g, v, p.beta);
    let per_mass = chart.time * chart.time / p.m;
    let stiffness = hopper.spring().d2potential(p.eta0, 0.0, p.eta0) * per_mass;
    (chart, -per_mass, stiffness)
}

fn half_period(stiffness: f64) -> f64 {
    if stiffness > 0.0 {
        std::f64::consts::PI / stiffness.sqrt()
    } else {
        f64::INFINITY
    }
}

impl<'a, S: Spring> PointMass<'a, S> {
    /// The stance system of a hopper touching down at speed `v` (its d and inertia are
    /// ignored) under gravity `g` in stance: the hopper's own, or 0 for the integrable stance
    /// of section 2.1.
    pub fn new(hopper: &'a Hopper<S>, v: f64, g: f64) -> Self {
        let (chart, per_force, stiffness) = point_mass_units(hopper, v, g);
        Self {
            spring: hopper.spring(),
            eta0: hopper.params().eta0,
            per_force,
            gravity: g * chart.time * chart.time,
            stiffness,
            chart,
        }
    }
}

impl<'a, S: Spring> GrazingPointMass<'a, S> {
    /// The stance system of a hopper touching down at speed `v` (its d and inertia are
    /// ignored) under gravity `g` in stance: the hopper's own, or 0 for the integrable stance
    /// of section 2.1.
    pub fn new(hopper: &'a Hopper<S>, v: f64, g: f64) -> Self {
        let (chart, per_force, stiffness) = point_mass_units(hopper, v, g);
        Self {
            spring: hopper.spring(),
            eta0: hopper.params().eta0,
            per_force,
            gravity: chart.gravity(g),
            stiffness,
            chart,
        }
    }
}

impl<S: Spring> StanceSystem<4> for PointMass<'_, S> {
    #[inline]
    fn rhs<T: Scalar>(&self, y: &[T; 4]) -> [T; 4] {
        let [x, h, vx, vy] = *y;
        let rho = (x * x + h * h).sqrt();
        // −V′(ρ)/(m ρ): the radial spring force per unit mass and length (a product, not a
        // quotient: the quotient's derivative squares its divisor, which for an extreme mass
        // leaves floating-point range)
        let f = self
            .spring
            .dpotential(rho, c::<T>(self.eta0) - rho, self.eta0)
            * (rho.recip() * self.per_force);
        [vx, vy, f * x, f * h - self.gravity]
    }

    #[inline]
    fn leg<T: Scalar>(&self, y: &[T; 4]) -> T {
        (y[0] * y[0] + y[1] * y[1]).sqrt() - self.eta0
    }

    #[inline]
    fn height(&self, y: &[f64; 4]) -> f64 {
        y[1]
    }

    fn eta0(&self) -> f64 {
        self.eta0
    }

    fn measure_unit(&self) -> f64 {
        // Lengths and lengths per unit of chart time: η0 per unit is U.
        self.eta0
    }
}

impl<S: Spring> StanceSystem<4> for GrazingPointMass<'_, S> {
    #[inline]
    fn rhs<T: Scalar>(&self, y: &[T; 4]) -> [T; 4] {
        let [p, q, wp, wq] = *y;
        let (rho, s) = compression(p, q, self.eta0);
        let f = self.spring.dpotential(rho, s, self.eta0) * (rho.recip() * self.per_force);
        [
            wp,
            wq,
            f * p + self.gravity[0],
            f * (q + self.eta0) + self.gravity[1],
        ]
    }

    #[inline]
    fn leg<T: Scalar>(&self, y: &[T; 4]) -> T {
        stretch(y[0], y[1], self.eta0)
    }

    #[inline]
    fn height(&self, y: &[f64; 4]) -> f64 {
        self.chart.sin * self.eta0 + self.rise(y)
    }

    fn eta0(&self) -> f64 {
        self.eta0
    }

    fn start_zero(&self) -> f64 {
        // The displacement is exactly zero at touchdown.
        0.0
    }

    #[inline(always)]
    fn measure(&self, y: &State<4>) -> State<4> {
        // As the world state relative to the foot, (x, y, w_x, w_y) of [`PointMass`].
        let (c, s) = (self.chart.cos, self.chart.sin);
        let n = y[1] + self.eta0;
        State::<4>::new(
            y[0] * s - n * c,
            y[0] * c + n * s,
            y[2] * s - y[3] * c,
            y[2] * c + y[3] * s,
        )
    }

    #[inline(always)]
    fn measure_error(&self, e: &State<4>) -> State<4> {
        let (c, s) = (self.chart.cos, self.chart.sin);
        State::<4>::new(
            e[0] * s - e[1] * c,
            e[0] * c + e[1] * s,
            e[2] * s - e[3] * c,
            e[2] * c + e[3] * s,
        )
    }

    fn measure_unit(&self) -> f64 {
        self.eta0
    }
}

impl<S: Spring> Charted<4> for PointMass<'_, S> {
    fn chart(&self) -> &Chart {
        &self.chart
    }

    fn world(&self, y: &[f64; 4]) -> [f64; 6] {
        let [x, h, vx, vy] = self.world_state(y);
        [x, h, 0.0, vx, vy, 0.0]
    }

    fn hip_motion(&self, y: &[f64; 4]) -> ([f64; 2], f64) {
        let f = self.rhs(y);
        let [wt, wn] = self.chart.to_chart(y[2], y[3]);
        ([wt, wn], self.chart.to_chart(f[2], f[3])[1])
    }

    fn half_period(&self) -> f64 {
        half_period(self.stiffness)
    }
}

impl<S: Spring> Charted<4> for GrazingPointMass<'_, S> {
    fn chart(&self) -> &Chart {
        &self.chart
    }

    fn world(&self, y: &[f64; 4]) -> [f64; 6] {
        let [x, h, vx, vy] = self.world_state(y);
        [x, h, 0.0, vx, vy, 0.0]
    }

    fn hip_motion(&self, y: &[f64; 4]) -> ([f64; 2], f64) {
        ([y[2], y[3]], self.rhs(y)[3])
    }

    fn half_period(&self) -> f64 {
        half_period(self.stiffness)
    }
}

impl<S: Spring> PointStance for PointMass<'_, S> {
    fn start<T: Scalar>(&self, v: T, delta: T) -> [T; 4] {
        let ch = &self.chart;
        let w = v * ch.time;
        [
            c(-ch.length * ch.cos),
            c(ch.length * ch.sin),
            delta.cos() * w,
            -(delta.sin() * w),
        ]
    }

    fn world_state<T: Scalar>(&self, y: &[T; 4]) -> [T; 4] {
        let per_time = 1.0 / self.chart.time;
        [y[0], y[1], y[2] * per_time, y[3] * per_time]
    }

    fn rise<T: Scalar>(&self, y: &[T; 4]) -> T {
        y[1] - self.chart.length * self.chart.sin
    }

    fn sweep<T: Scalar>(&self, y: &[T; 4]) -> T {
        y[0].atan2(y[1]) - (self.chart.angle - FRAC_PI_2)
    }
}

impl<S: Spring> PointStance for GrazingPointMass<'_, S> {
    fn start<T: Scalar>(&self, v: T, delta: T) -> [T; 4] {
        let (sin, cos) = leg_velocity_trig(self.chart.angle, delta);
        let w = v * self.chart.time;
        [T::zero(), T::zero(), w * sin, -(w * cos)]
    }

    fn world_state<T: Scalar>(&self, y: &[T; 4]) -> [T; 4] {
        let ch = &self.chart;
        let [dx, dy] = ch.to_world(y[0], y[1]);
        let [vx, vy] = ch.to_world(y[2], y[3]);
        let per_time = 1.0 / ch.time;
        [
            dx - ch.cos * ch.length,
            dy + ch.sin * ch.length,
            vx * per_time,
            vy * per_time,
        ]
    }

    fn rise<T: Scalar>(&self, y: &[T; 4]) -> T {
        self.chart.to_world(y[0], y[1])[1]
    }

    fn sweep<T: Scalar>(&self, y: &[T; 4]) -> T {
        // The angle of (p, η0 + q) from the touchdown leg: no cancellation with ψ_TD however
        // short the stance.
        y[0].atan2(y[1] + self.eta0)
    }
}

/// How a touchdown (v, δ) enters the stance, from the velocity's components along the leg
/// circle's tangent and along the leg (β − δ in double-double: their signs and relative
/// precision hold at both ends of the range, where the float test of δ against
/// (β − π/2, β) may pass within rounding of an end while the velocity points out of the stance).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Entry {
    /// The leg is not compressed, or the centre of mass does not swing forward.
    Outside,
    /// Near glancing contact: integrated by [`GrazingPointMass`].
    Grazing,
    /// Integrated by [`PointMass`].
    Ordinary,
}

/// How the touchdown (v, δ) of a point-mass hopper with leg angle β enters the stance.
pub fn entry(beta: f64, delta: f64) -> Entry {
    let (along, into) = leg_velocity_trig(beta, delta);
    if !(along > 0.0 && into > 0.0) {
        Entry::Outside
    } else if into < GRAZING {
        Entry::Grazing
    } else {
        Entry::Ordinary
    }
}

/// The liftoff state of an exact stance.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ExactLiftoff {
    /// Whether the stance ended in a liftoff moving forwards.
    pub status: Status,
    /// Stance duration.
    pub t: f64,
    /// Centre of mass relative to the foot at liftoff, and its velocity.
    pub state: State<4>,
    /// Liftoff speed.
    pub v_lo: f64,
    /// Liftoff angle above the horizontal.
    pub delta_lo: f64,
    /// Leg sweep ψ_LO − ψ_TD.
    pub sweep: f64,
    /// The integrator's error, when its bounds ended the stance ([`Status::NoLiftoff`]).
    pub error: Option<OdeError>,
    /// Right-hand-side evaluations of the stance integration.
    pub evaluations: usize,
}

/// One exact touchdown-to-touchdown step.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ExactStep {
    /// Whether the step is defined.
    pub status: Status,
    /// Next touchdown speed (equal to v up to the integration error: energy is conserved).
    pub v: f64,
    /// Next touchdown angle below the horizontal.
    pub delta: f64,
    /// Flight duration.
    pub t_flight: f64,
    /// The stance that led there.
    pub liftoff: ExactLiftoff,
}

/// The touchdown state relative to the foot: COM at ψ_TD = β − π/2, velocity v at δ below the
/// horizontal.
pub fn touchdown_state(eta0: f64, beta: f64, v: f64, delta: f64) -> State<4> {
    State::<4>::from(touchdown(eta0, beta, v, delta))
}

/// [`touchdown_state`] for any scalar (seeded inputs carry ∂y0/∂(v, δ)).
pub fn touchdown<T: Scalar>(eta0: f64, beta: f64, v: T, delta: T) -> [T; 4] {
    [
        c(-eta0 * beta.cos()),
        c(eta0 * beta.sin()),
        delta.cos() * v,
        -delta.sin() * v,
    ]
}

/// Liftoff speed, angle above the horizontal and sweep ψ_LO − ψ_TD from the integrated state
/// at liftoff.
fn liftoff_fields<T: Scalar, Sys: PointStance>(sys: &Sys, s: &[T; 4]) -> [T; 3] {
    let w = sys.world_state(s);
    [
        (w[2] * w[2] + w[3] * w[3]).sqrt(),
        w[3].atan2(w[2]),
        sys.sweep(s),
    ]
}

/// The ballistic flight (2.5) from a liftoff `rise` above the touchdown height η0 sin β with
/// velocity (vx, vy) to the descending crossing of that height: (v, δ) there and the flight
/// time, or `None` for a stumble.
fn flight<T: Scalar>(rise: T, vx: T, vy: T, g: f64) -> Option<[T; 3]> {
    // Vertical speed at the touchdown height on the way down, and the flight time.
    let (vy_td, t_flight) = if g > 0.0 {
        let disc = vy * vy + rise * (2.0 * g);
        if disc.value() < 0.0 || (rise.value() < 0.0 && vy.value() <= 0.0) {
            return None;
        }
        let w = disc.sqrt();
        (-w, (vy + w) / g)
    } else {
        if !(vy.value() < 0.0 && rise.value() >= 0.0) {
            return None;
        }
        (vy, rise / -vy)
    };
    Some([
        (vx * vx + vy_td * vy_td).sqrt(),
        (-vy_td).atan2(vx),
        t_flight,
    ])
}

/// The flight from the integrated state at liftoff (the rise from the state: exact in the
/// touchdown chart, where the stance is short).
fn flight_of<T: Scalar, Sys: PointStance>(sys: &Sys, s: &[T; 4], g: f64) -> Option<[T; 3]> {
    let w = sys.world_state(s);
    flight(sys.rise(s), w[2], w[3], g)
}

/// Whether every part of `x` is finite: a defined step never carries a NaN or an infinity (a
/// number outside floating-point range becomes [`Status::NumericalFailure`]).
fn finite(x: &[f64]) -> bool {
    x.iter().all(|v| v.is_finite())
}

fn no_liftoff(status: Status, error: Option<OdeError>, evaluations: usize) -> ExactLiftoff {
    ExactLiftoff {
        status,
        t: f64::NAN,
        state: State::<4>::repeat(f64::NAN),
        v_lo: f64::NAN,
        delta_lo: f64::NAN,
        sweep: f64::NAN,
        error,
        evaluations,
    }
}

/// The stance of (2.6) from touchdown (v, δ) to liftoff.
pub fn stance_map<S: Spring>(
    hopper: &Hopper<S>,
    v: f64,
    delta: f64,
    opts: &StanceOptions,
) -> ExactLiftoff {
    stance(hopper, v, delta, opts).0
}

/// [`stance_map`], with the liftoff's rise above the touchdown height.
fn stance<S: Spring>(
    hopper: &Hopper<S>,
    v: f64,
    delta: f64,
    opts: &StanceOptions,
) -> (ExactLiftoff, f64) {
    let p = *hopper.params();
    let undefined = |status| (no_liftoff(status, None, 0), f64::NAN);
    if v.is_nan() || delta.is_nan() {
        return undefined(Status::NanInput);
    }
    if !(delta > p.beta - FRAC_PI_2 && delta < p.beta) {
        return undefined(Status::TouchdownOutOfRange);
    }
    match entry(p.beta, delta) {
        Entry::Outside => undefined(Status::TouchdownOutOfRange),
        Entry::Grazing => stance_of(
            &GrazingPointMass::new(hopper, v, hopper.params().g),
            hopper,
            v,
            delta,
            opts,
        ),
        Entry::Ordinary => stance_of(
            &PointMass::new(hopper, v, hopper.params().g),
            hopper,
            v,
            delta,
            opts,
        ),
    }
}

fn stance_of<Sys: PointStance, S: Spring>(
    sys: &Sys,
    hopper: &Hopper<S>,
    v: f64,
    delta: f64,
    opts: &StanceOptions,
) -> (ExactLiftoff, f64) {
    let p = hopper.params();
    let start = sys.start(v, delta);
    if !finite(&start) || !finite(&sys.rhs(&start)) {
        return (no_liftoff(Status::NumericalFailure, None, 0), f64::NAN);
    }
    let t_bound = stance_time_bound(p.eta0, p.g, v, opts.max_crossings);
    let (t_end, opts) = charted_options(sys, &start, t_bound, opts);
    let lifted = integrate(sys, &State::<4>::from(start), t_end, &opts, None);
    let (t, s, evaluations) = match lifted {
        Ok(lo) => (lo.t * sys.chart().time, lo.y, lo.evaluations),
        Err(f) => {
            let error = f.error.map(|e| e.in_time_unit(sys.chart().time));
            return (no_liftoff(f.status, error, f.evaluations), f64::NAN);
        }
    };
    let arr: [f64; 4] = s.into();
    let world = State::<4>::from(sys.world_state(&arr));
    let [v_lo, delta_lo, sweep] = liftoff_fields(sys, &arr);
    let rise = sys.rise(&arr);
    if !finite(&[t, v_lo, delta_lo, sweep, rise]) || !finite(world.as_slice()) {
        return (
            no_liftoff(Status::NumericalFailure, None, evaluations),
            f64::NAN,
        );
    }
    let lifted = ExactLiftoff {
        status: if world[2] <= 0.0 {
            Status::Reversal
        } else {
            Status::Ok
        },
        t,
        state: world,
        v_lo,
        delta_lo,
        sweep,
        error: None,
        evaluations,
    };
    (lifted, rise)
}

/// The exact return map: stance (2.6), then the ballistic flight (2.5) to the next touchdown on
/// the descending branch at height η0 sin β; a stumble when the flight never gets there.
pub fn return_map<S: Spring>(
    hopper: &Hopper<S>,
    v: f64,
    delta: f64,
    opts: &StanceOptions,
) -> ExactStep {
    let p = *hopper.params();
    let (liftoff, rise) = stance(hopper, v, delta, opts);
    let undefined = |status, liftoff| ExactStep {
        status,
        v: f64::NAN,
        delta: f64::NAN,
        t_flight: f64::NAN,
        liftoff,
    };
    if !liftoff.status.is_ok() {
        return undefined(liftoff.status, liftoff);
    }
    let s: [f64; 4] = liftoff.state.into();
    match flight(rise, s[2], s[3], p.g) {
        Some([v, delta, t_flight]) if finite(&[v, delta, t_flight]) => ExactStep {
            status: Status::Ok,
            v,
            delta,
            t_flight,
            liftoff,
        },
        Some(_) => undefined(Status::NumericalFailure, liftoff),
        None => undefined(Status::Stumble, liftoff),
    }
}

/// The ballistic flight (2.5) from a liftoff state (x, y, ẋ, ẏ) relative to the foot: (v, δ) at
/// the next touchdown and the flight time, or `None` for a stumble.
pub fn flight_from(s: &[f64; 4], eta0: f64, beta: f64, g: f64) -> Option<[f64; 3]> {
    flight(s[1] - eta0 * beta.sin(), s[2], s[3], g)
}

/// Exact derivatives of the stance and return maps with respect to the touchdown state.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ExactJacobian {
    /// The step (values from the integration that carried the derivatives).
    pub step: ExactStep,
    /// ∂(v_{n+1}, δ_{n+1})/∂(v_n, δ_n), rows the outputs (NaN unless the step is defined).
    pub map: Matrix2<f64>,
    /// ∂(v_LO, δ_LO, Δψ)/∂(v_n, δ_n) (NaN unless the stance lifted off).
    pub liftoff: Matrix3x2<f64>,
}

impl ExactJacobian {
    fn undefined(status: Status, error: Option<OdeError>, evaluations: usize) -> Self {
        Self {
            step: ExactStep {
                status,
                v: f64::NAN,
                delta: f64::NAN,
                t_flight: f64::NAN,
                liftoff: no_liftoff(status, error, evaluations),
            },
            map: Matrix2::repeat(f64::NAN),
            liftoff: Matrix3x2::repeat(f64::NAN),
        }
    }
}

/// The return map with its exact Jacobian: the variational equations of (2.6) integrated with
/// the state, the saltation term of the liftoff event, and the flight (2.5) differentiated in
/// closed form.
pub fn return_map_jacobian<S: Spring>(
    hopper: &Hopper<S>,
    v: f64,
    delta: f64,
    opts: &StanceOptions,
) -> ExactJacobian {
    let p = *hopper.params();
    if v.is_nan() || delta.is_nan() {
        return ExactJacobian::undefined(Status::NanInput, None, 0);
    }
    if !(delta > p.beta - FRAC_PI_2 && delta < p.beta) {
        return ExactJacobian::undefined(Status::TouchdownOutOfRange, None, 0);
    }
    match entry(p.beta, delta) {
        Entry::Outside => ExactJacobian::undefined(Status::TouchdownOutOfRange, None, 0),
        Entry::Grazing => jacobian_of(
            &GrazingPointMass::new(hopper, v, hopper.params().g),
            hopper,
            v,
            delta,
            opts,
        ),
        Entry::Ordinary => jacobian_of(
            &PointMass::new(hopper, v, hopper.params().g),
            hopper,
            v,
            delta,
            opts,
        ),
    }
}

fn jacobian_of<Sys: PointStance, S: Spring>(
    sys: &Sys,
    hopper: &Hopper<S>,
    v: f64,
    delta: f64,
    opts: &StanceOptions,
) -> ExactJacobian {
    let p = *hopper.params();
    let vd = seeded(v, Vector2::new(1.0, 0.0));
    let dd = seeded(delta, Vector2::new(0.0, 1.0));
    let start = sys.start(vd, dd);
    let values: [f64; 4] = std::array::from_fn(|i| start[i].re);
    if !finite(&values) || !finite(&sys.rhs(&values)) {
        return ExactJacobian::undefined(Status::NumericalFailure, None, 0);
    }
    let t_bound = stance_time_bound(p.eta0, p.g, v, opts.max_crossings);
    let (t_end, opts) = charted_options(sys, &values, t_bound, opts);
    // The inputs' units: speed and angle.
    let units = [sys.chart().speed, 1.0];
    let (t, s, evaluations) =
        match integrate_sensitivities::<_, 4, 2, 12>(sys, &start, units, t_end, &opts) {
            Ok(lo) => lo,
            Err(f) => {
                let error = f.error.map(|e| e.in_time_unit(sys.chart().time));
                return ExactJacobian::undefined(f.status, error, f.evaluations);
            }
        };
    let t = t * sys.chart().time;
    let fields = liftoff_fields(sys, &s);
    let world = sys.world_state(&s);
    let world_values: [f64; 4] = std::array::from_fn(|i| world[i].re);
    let liftoff = ExactLiftoff {
        status: if world_values[2] <= 0.0 {
            Status::Reversal
        } else {
            Status::Ok
        },
        t: t.re,
        state: State::<4>::from(world_values),
        v_lo: fields[0].re,
        delta_lo: fields[1].re,
        sweep: fields[2].re,
        error: None,
        evaluations,
    };
    let d_liftoff = Matrix3x2::from_rows(&fields.map(|f| gradient(&f).transpose()));
    if !finite(&[t.re, liftoff.v_lo, liftoff.delta_lo, liftoff.sweep])
        || !finite(&world_values)
        || !finite(d_liftoff.as_slice())
    {
        return ExactJacobian::undefined(Status::NumericalFailure, None, evaluations);
    }
    let mut out = ExactJacobian {
        step: ExactStep {
            status: liftoff.status,
            v: f64::NAN,
            delta: f64::NAN,
            t_flight: f64::NAN,
            liftoff,
        },
        map: Matrix2::repeat(f64::NAN),
        liftoff: d_liftoff,
    };
    if !liftoff.status.is_ok() {
        return out;
    }
    match flight_of(sys, &s, p.g) {
        Some([vn, dn, tf]) => {
            let map = Matrix2::from_rows(&[gradient(&vn).transpose(), gradient(&dn).transpose()]);
            if !finite(&[vn.re, dn.re, tf.re]) || !finite(map.as_slice()) {
                out.step.status = Status::NumericalFailure;
                return out;
            }
            out.step.status = Status::Ok;
            out.step.v = vn.re;
            out.step.delta = dn.re;
            out.step.t_flight = tf.re;
            out.map = map;
        }
        None => out.step.status = Status::Stumble,
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::model::hopper::Params;
    use crate::model::spring::LinearSpring;
    use crate::numerics::ode::{Limits, Tolerances};

    fn hopper(k: f64, beta: f64) -> Hopper<LinearSpring> {
        Hopper::new(LinearSpring { k }, Params::new(1.0, 1.5, beta)).unwrap()
    }

    #[test]
    fn the_jacobian_matches_finite_differences() {
        let tight = StanceOptions {
            tol: Tolerances {
                rtol: 1e-13,
                atol: 1e-14,
            },
            ..StanceOptions::default()
        };
        let air = Hopper::new(
            crate::model::law::SpringLaw::Air(crate::model::spring::AirSpring { c: 20.0 }),
            Params::new(1.0, 1.0, 1.1),
        )
        .unwrap();
        let linear = |k, beta| {
            Hopper::new(
                crate::model::law::SpringLaw::Linear(LinearSpring { k }),
                Params::new(1.0, 1.5, beta),
            )
            .unwrap()
        };
        for (h, v, delta) in [
            (linear(100.0, 1.0), 8.0, 0.3),
            (linear(100.0, 1.0), 7.0, -0.2),
            (air, 4.0, 0.3),
        ] {
            let jac = return_map_jacobian(&h, v, delta, &tight);
            assert_eq!(jac.step.status, Status::Ok);
            let plain = return_map(&h, v, delta, &tight);
            assert!((jac.step.delta - plain.delta).abs() < 1e-11);
            let e = 1e-5;
            for (j, (dv, dd)) in [(e, 0.0), (0.0, e)].into_iter().enumerate() {
                let up = return_map(&h, v + dv, delta + dd, &tight);
                let dn = return_map(&h, v - dv, delta - dd, &tight);
                let fd_v = (up.v - dn.v) / (2.0 * e);
                let fd_d = (up.delta - dn.delta) / (2.0 * e);
                let fd_s = (up.liftoff.sweep - dn.liftoff.sweep) / (2.0 * e);
                assert!(
                    (jac.map[(0, j)] - fd_v).abs() < 1e-6,
                    "{j} {} {fd_v}",
                    jac.map
                );
                assert!(
                    (jac.map[(1, j)] - fd_d).abs() < 1e-6,
                    "{j} {} {fd_d}",
                    jac.map
                );
                assert!(
                    (jac.liftoff[(2, j)] - fd_s).abs() < 1e-6,
                    "{j} {}",
                    jac.liftoff
                );
            }
            // Energy: v_{n+1} = v_n for every touchdown state.
            assert!((jac.map[(0, 0)] - 1.0).abs() < 1e-8 && jac.map[(0, 1)].abs() < 1e-8);
        }
    }

    #[test]
    fn energy_is_conserved_through_a_step() {
        let h = hopper(100.0, 1.0);
        let opts = StanceOptions::default();
        let step = return_map(&h, 8.0, 0.3, &opts);
        assert_eq!(step.status, Status::Ok);
        assert!((step.v - 8.0).abs() < 1e-8, "{}", step.v);
        // At liftoff: kinetic + gravitational (spring at rest length, V = 0).
        let s = step.liftoff.state;
        let e_td = 0.5 * 64.0 + 9.81 * 1.5 * 1f64.sin();
        let e_lo = 0.5 * (s[2] * s[2] + s[3] * s[3]) + 9.81 * s[1];
        assert!((e_lo - e_td).abs() < 1e-8);
        assert!((s[0].hypot(s[1]) - 1.5).abs() < 1e-12);
    }

    #[test]
    fn soft_springs_fall_and_slow_steep_hoppers_reverse() {
        let opts = StanceOptions::default();
        assert_eq!(
            stance_map(&hopper(5.0, 1.0), 3.0, 0.3, &opts).status,
            Status::Fall
        );
        let steep = stance_map(&hopper(100.0, 1.4), 1.0, 1.35, &opts);
        assert_eq!(steep.status, Status::Reversal);
        let out = return_map(&hopper(100.0, 1.0), 8.0, 1.2, &opts);
        assert_eq!(out.status, Status::TouchdownOutOfRange);
    }

    #[test]
    fn a_stance_shorter_than_the_first_step_still_lifts_off() {
        // A very stiff air spring touched almost at glancing contact: the whole stance is shorter
        // than the integrator's first step (found against the SciPy reference).
        let h = Hopper::new(
            crate::model::spring::AirSpring { c: 2402.0 },
            Params {
                g: 1.62,
                ..Params::new(0.5, 0.5, 1.0)
            },
        )
        .unwrap();
        let step = return_map(&h, 1.0, -0.533_980_787_885_641_2, &StanceOptions::default());
        assert_eq!(step.status, Status::Ok);
        assert!((step.v - 1.0).abs() < 1e-9);
    }

    #[test]
    fn too_few_steps_is_no_liftoff_with_the_error() {
        let opts = StanceOptions {
            limits: Limits {
                max_steps: 3,
                ..Limits::default()
            },
            ..StanceOptions::default()
        };
        let r = stance_map(&hopper(100.0, 1.0), 8.0, 0.3, &opts);
        assert_eq!(r.status, Status::NoLiftoff);
        assert!(matches!(r.error, Some(OdeError::TooManySteps { .. })));
    }
}
