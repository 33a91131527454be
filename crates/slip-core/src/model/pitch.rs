//! The pitching body, d > 0 (section 2.3): stance (2.4), flight (2.5), and the four-dimensional
//! touchdown-to-touchdown map of (v, δ, θ, θ̇).
//!
//! Geometry: the hip is at H = G + d (−sin θ, cos θ), the leg runs from the foot O to H
//! and η = |H| (2.1). Stance is integrated in foot-centred Cartesian coordinates, state
//! (x, y, θ, ẋ, ẏ, θ̇) of the centre of mass G and the pitch: the leg force F = −V′(η) H/η acts
//! at the hip, so m G̈ = F − m g ŷ and I θ̈ = d (−sin θ F_y − cos θ F_x), which is (2.4) in these
//! coordinates (its torque d ζ V′(η)/η sin(ψ + θ) is the same cross product).
//!
//! Leg placement (section 2): the leg touches down at β_e from the ground, β_e = β for the
//! inertial protocol and β − θ for the body protocol; the hip is then at height η0 sin β_e and
//! the foot ahead of it. The stance is entered when the leg is being compressed (η̇ < 0) and the
//! centre of mass swings forward about the foot (ψ̇ > 0): for d = 0 that is δ ∈ (β − π/2, β).
//! Liftoff is the return of η to η0 while extending. Flight: G ballistic, θ turning uniformly;
//! the next touchdown is the first time the hip comes down through its placement height
//! η0 sin β_e(t) (a zero of the difference at liftoff itself does not count), a stumble when the
//! hip reaches the ground first.
//!
//! As for the point mass ([`crate::model::gravity`]), time runs in the units of the stance's
//! [`Chart`] and the error control measures the state in units of η0 and U; a stance whose hip
//! grazes the leg circle at touchdown is integrated as the displacement from touchdown in the
//! frame of the placed leg ([`GrazingBody`]).

use crate::base::status::Status;
use crate::model::gravity::{Entry, GRAZING};
use crate::model::hopper::{Hopper, Protocol};
use crate::model::hybrid::{
    Chart, Charted, StanceSystem, charted_options, compression, integrate, integrate_sensitivities,
    leg_velocity_trig, stretch,
};
use crate::model::hybrid::{StanceOptions, stance_time_bound};
use crate::model::spring::Spring;
use crate::numerics::ode::{OdeError, State};
use crate::numerics::roots::newton_bracketed;
use crate::numerics::scalar::{Scalar, c, gradient, seeded};
use nalgebra::{Matrix3x4, Matrix4, SVector};
use num_dual::DualSVec64;

/// A touchdown state of the pitching body.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Touchdown {
    /// Speed of the centre of mass.
    pub v: f64,
    /// Angle of its velocity below the horizontal.
    pub delta: f64,
    /// Pitch angle (counter-clockwise).
    pub theta: f64,
    /// Pitch rate θ̇.
    pub omega: f64,
}

impl Touchdown {
    fn nan() -> Self {
        Self {
            v: f64::NAN,
            delta: f64::NAN,
            theta: f64::NAN,
            omega: f64::NAN,
        }
    }
}

/// The liftoff of a pitching stance.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PitchLiftoff {
    /// Whether the stance ended in a liftoff moving forwards.
    pub status: Status,
    /// Stance duration.
    pub t: f64,
    /// (x, y, θ, ẋ, ẏ, θ̇) at liftoff, the centre of mass relative to the foot.
    pub state: State<6>,
    /// Speed of the centre of mass.
    pub v_lo: f64,
    /// Angle of its velocity above the horizontal.
    pub delta_lo: f64,
    /// Clockwise sweep of the foot–centre-of-mass ray, ψ_LO − ψ_TD.
    pub sweep: f64,
    /// The integrator's error, when its bounds ended the stance ([`Status::NoLiftoff`]).
    pub error: Option<OdeError>,
    /// Right-hand-side evaluations of the stance integration.
    pub evaluations: usize,
}

/// One touchdown-to-touchdown step of the pitching body.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PitchStep {
    /// Whether the step is defined.
    pub status: Status,
    /// The next touchdown state.
    pub next: Touchdown,
    /// Flight duration.
    pub t_flight: f64,
    /// The stance that led there.
    pub liftoff: PitchLiftoff,
}

/// The rigid-body stance (2.4) in foot-centred Cartesian coordinates. The integrated state is
/// (x, y, θ, cos θ, sin θ, ẋ, ẏ, θ̇) (see [`to_stance`]): carrying cos θ and sin θ as state
/// (c′ = −θ̇ s, s′ = θ̇ c) takes the trigonometry off the right-hand side, where it sat on the
/// critical path of every stage before the leg length's square root; they stay on the unit
/// circle to the integration's accuracy.
#[derive(Debug, Clone)]
pub struct RigidBody<'a, S: Spring> {
    spring: &'a S,
    eta0: f64,
    g: f64,
    d: f64,
    /// 1/m and d/I: multiplications on the right-hand side's critical path, not divisions.
    inv_m: f64,
    d_over_i: f64,
}

/// The integrated stance state from the physical one (x, y, θ, ẋ, ẏ, θ̇): cos θ and sin θ
/// inserted after θ.
pub fn to_stance<T: Scalar>(s: &[T; 6]) -> [T; 8] {
    let (sin, cos) = s[2].sin_cos();
    [s[0], s[1], s[2], cos, sin, s[3], s[4], s[5]]
}

/// The physical state (x, y, θ, ẋ, ẏ, θ̇) from the integrated one.
pub fn from_stance<T: Scalar>(s: &[T; 8]) -> [T; 6] {
    [s[0], s[1], s[2], s[5], s[6], s[7]]
}

/// sin and cos of angles near the last one computed: the samples of the flight's touchdown
/// search see nearby pitch angles, so sin(θ_ref + δ) and cos(θ_ref + δ) follow from the cached
/// sin θ_ref, cos θ_ref and short series in δ, at a fraction of the library's cost (it was a
/// third of the pitching map's time when the stance used it too). The series to δ⁷ and δ⁶ for |δ| ≤ 1/32 leave less than
/// 1e-19 and 3e-17 (a quarter of an ulp of 1).
#[derive(Debug, Clone)]
struct NearbyAngle {
    reference: std::cell::Cell<[f64; 3]>,
}

impl NearbyAngle {
    const REACH: f64 = 1.0 / 32.0;

    fn new() -> Self {
        Self {
            reference: std::cell::Cell::new([f64::NAN; 3]),
        }
    }

    #[inline]
    fn sin_cos(&self, x: f64) -> (f64, f64) {
        let [x0, s0, c0] = self.reference.get();
        let d = x - x0;
        if d.is_nan() || d.abs() > Self::REACH {
            let (s, c) = x.sin_cos();
            self.reference.set([x, s, c]);
            return (s, c);
        }
        // Taylor coefficients as constants (multiplications, not divisions), evaluated in
        // Estrin's order (z and z² in parallel): the pitch's sine and cosine sit on the
        // right-hand side's critical path, before the leg length's square root.
        const S3: f64 = -1.0 / 6.0;
        const S5: f64 = 1.0 / 120.0;
        const S7: f64 = -1.0 / 5040.0;
        const C2: f64 = -0.5;
        const C4: f64 = 1.0 / 24.0;
        const C6: f64 = -1.0 / 720.0;
        let z = d * d;
        let z2 = z * z;
        let sd = d * ((1.0 + z * S3) + z2 * (S5 + z * S7));
        let cd = (1.0 + z * C2) + z2 * (C4 + z * C6);
        (s0 * cd + c0 * sd, c0 * cd - s0 * sd)
    }
}

impl<'a, S: Spring> RigidBody<'a, S> {
    /// The stance system of a hopper (without an inertia the body does not turn: only d = 0
    /// hoppers may lack one).
    pub fn new(hopper: &'a Hopper<S>) -> Self {
        let p = hopper.params();
        Self {
            spring: hopper.spring(),
            eta0: p.eta0,
            g: p.g,
            d: p.d,
            inv_m: 1.0 / p.m,
            d_over_i: p.inertia.map_or(0.0, |i| p.d / i),
        }
    }

    /// The hip from the centre of mass and sin θ, cos θ.
    #[inline]
    fn hip<T: Scalar>(&self, x: T, y: T, sin: T, cos: T) -> (T, T) {
        (x - sin * self.d, y + cos * self.d)
    }
}

impl<S: Spring> StanceSystem<8> for RigidBody<'_, S> {
    #[inline]
    fn rhs<T: Scalar>(&self, s: &[T; 8]) -> [T; 8] {
        let [x, y, _th, cos, sin, vx, vy, om] = *s;
        let (hx, hy) = self.hip(x, y, sin, cos);
        let eta = (hx * hx + hy * hy).sqrt();
        // −V′(η)/η: the leg force per unit length, along O→H
        let phi = -self
            .spring
            .dpotential(eta, c::<T>(self.eta0) - eta, self.eta0)
            / eta;
        let (fx, fy) = (phi * hx, phi * hy);
        // I θ̈ = d (−sin θ F_y − cos θ F_x)
        let alpha = -(sin * fy + cos * fx) * self.d_over_i;
        [
            vx,
            vy,
            om,
            -om * sin,
            om * cos,
            fx * self.inv_m,
            fy * self.inv_m - self.g,
            alpha,
        ]
    }

    #[inline]
    fn leg<T: Scalar>(&self, s: &[T; 8]) -> T {
        let (hx, hy) = self.hip(s[0], s[1], s[4], s[3]);
        (hx * hx + hy * hy).sqrt() - self.eta0
    }

    #[inline]
    fn height(&self, s: &[f64; 8]) -> f64 {
        s[1].min(s[1] + self.d * s[3])
    }

    fn eta0(&self) -> f64 {
        self.eta0
    }
}

/// What the maps need of a pitching stance system besides its equations: the state at
/// touchdown, and the world state and the sweep at liftoff, generic so that seeded inputs carry
/// their derivatives.
pub trait BodyStance: Charted<8> {
    /// The integrated state at the touchdown `td` (seeded inputs carry the derivatives).
    fn start<T: Scalar, S: Spring>(&self, hopper: &Hopper<S>, td: [T; 4]) -> [T; 8];
    /// The foot-relative world state (x, y, θ, ẋ, ẏ, θ̇) of an integrated state.
    fn world_state<T: Scalar>(&self, y: &[T; 8]) -> [T; 6];
    /// The clockwise angle from the touchdown ray of the centre of mass (`y0`, the integrated
    /// state at touchdown) to its ray at `y`.
    fn sweep<T: Scalar>(&self, y0: &[T; 8], y: &[T; 8]) -> T;
}

/// The rigid-body stance (2.4) in foot-centred Cartesian coordinates, in chart time (see
/// [`Chart`]): [`RigidBody`]'s state (x, y, θ, cos θ, sin θ, w_x, w_y, ω), its velocities per
/// unit of chart time. Used unless the stance is entered near glancing contact
/// ([`GrazingBody`]).
#[derive(Debug, Clone)]
pub struct PitchingBody<'a, S: Spring> {
    body: RigidBody<'a, S>,
    /// 1 / η0, the scale of the error control's measure.
    inv_length: f64,
    /// V″(η0) (1/m + d²/I) T².
    stiffness: f64,
    chart: Chart,
}

impl<'a, S: Spring> PitchingBody<'a, S> {
    /// The stance system of a hopper touching down in the state `td`.
    pub fn new(hopper: &'a Hopper<S>, td: &Touchdown) -> Self {
        let p = hopper.params();
        let be = placement_angle(p.protocol, p.beta, td.theta);
        let chart = Chart::new(p.eta0, p.g, td.v, be);
        let t2 = chart.time * chart.time;
        let mut body = RigidBody::new(hopper);
        // Accelerations per unit of chart time squared.
        body.g *= t2;
        body.inv_m *= t2;
        body.d_over_i *= t2;
        Self {
            body,
            inv_length: 1.0 / p.eta0,
            stiffness: body_stiffness(hopper) * t2,
            chart,
        }
    }
}

/// V″(η0) (1/m + d²/I): the square of the leg's angular frequency at rest length.
fn body_stiffness<S: Spring>(hopper: &Hopper<S>) -> f64 {
    let p = hopper.params();
    let inv_mass = 1.0 / p.m + p.inertia.map_or(0.0, |i| p.d * p.d / i);
    hopper.spring().d2potential(p.eta0, 0.0, p.eta0) * inv_mass
}

fn half_period(stiffness: f64) -> f64 {
    if stiffness > 0.0 {
        std::f64::consts::PI / stiffness.sqrt()
    } else {
        f64::INFINITY
    }
}

impl<S: Spring> StanceSystem<8> for PitchingBody<'_, S> {
    #[inline]
    fn rhs<T: Scalar>(&self, y: &[T; 8]) -> [T; 8] {
        self.body.rhs(y)
    }

    #[inline]
    fn leg<T: Scalar>(&self, y: &[T; 8]) -> T {
        self.body.leg(y)
    }

    #[inline]
    fn height(&self, y: &[f64; 8]) -> f64 {
        self.body.height(y)
    }

    fn eta0(&self) -> f64 {
        self.body.eta0
    }

    #[inline(always)]
    fn measure(&self, y: &State<8>) -> State<8> {
        self.measure_error(y)
    }

    #[inline(always)]
    fn measure_error(&self, e: &State<8>) -> State<8> {
        // Lengths and lengths per unit of chart time in units of η0 (η0 per unit is U).
        let k = self.inv_length;
        State::<8>::from([
            e[0] * k,
            e[1] * k,
            e[2],
            e[3],
            e[4],
            e[5] * k,
            e[6] * k,
            e[7],
        ])
    }
}

impl<S: Spring> Charted<8> for PitchingBody<'_, S> {
    fn chart(&self) -> &Chart {
        &self.chart
    }

    fn world(&self, y: &[f64; 8]) -> [f64; 6] {
        self.world_state(y)
    }

    fn hip_motion(&self, y: &[f64; 8]) -> ([f64; 2], f64) {
        let [_, _, _, cos, sin, vx, vy, om] = *y;
        let f = self.rhs(y);
        let d = self.body.d;
        // H = G + d (−sin θ, cos θ): Ḣ = V − d ω (cos θ, sin θ), Ḧ = A − d (ω̇ (cos, sin) +
        // ω² (−sin, cos)).
        let hv = self.chart.to_chart(vx - d * om * cos, vy - d * om * sin);
        let ha = self.chart.to_chart(
            f[5] - d * (f[7] * cos - om * om * sin),
            f[6] - d * (f[7] * sin + om * om * cos),
        );
        (hv, ha[1])
    }

    fn half_period(&self) -> f64 {
        half_period(self.stiffness)
    }
}

impl<S: Spring> BodyStance for PitchingBody<'_, S> {
    fn start<T: Scalar, S2: Spring>(&self, hopper: &Hopper<S2>, td: [T; 4]) -> [T; 8] {
        let mut s = to_stance(&touchdown_state(hopper, td));
        for i in [5, 6, 7] {
            s[i] *= self.chart.time;
        }
        s
    }

    fn world_state<T: Scalar>(&self, y: &[T; 8]) -> [T; 6] {
        let per_time = 1.0 / self.chart.time;
        let s = from_stance(y);
        [
            s[0],
            s[1],
            s[2],
            s[3] * per_time,
            s[4] * per_time,
            s[5] * per_time,
        ]
    }

    fn sweep<T: Scalar>(&self, y0: &[T; 8], y: &[T; 8]) -> T {
        (y0[1] * y[0] - y0[0] * y[1]).atan2(y0[0] * y[0] + y0[1] * y[1])
    }
}

/// The rigid-body stance (2.4) in its touchdown [`Chart`], the frame of the placed leg, for a
/// stance entered near glancing contact (see [`PitchingBody`] otherwise): state
/// (p, q, φ, C, S, w_p, w_q, ω), the displacement of the centre of mass from its touchdown
/// position (along the leg circle's tangent and along the leg), the pitch turned since
/// touchdown φ = θ − θ0 with C = cos φ − 1 and S = sin φ, the velocity and the pitch rate (per
/// unit of chart time). The hip's displacement from its touchdown point (0, η0) is then
/// (p, q) + d (b(θ) − b(θ0)), b = (−sin θ, cos θ), formed from C and S without cancellation, so
/// that the compression keeps its relative precision however shallow the stance (as for the
/// point mass, [`crate::model::gravity::GrazingPointMass`]). C′ = −ω S and S′ = ω (1 + C) keep the
/// trigonometry off the right-hand side.
#[derive(Debug, Clone)]
pub struct GrazingBody<'a, S: Spring> {
    spring: &'a S,
    eta0: f64,
    /// −T² / m: a force times it is the acceleration in chart units, reversed.
    per_force: f64,
    /// The hip's offset d.
    d: f64,
    /// d m / I: the pitch acceleration per unit of the chart's b × a.
    d_over_i: f64,
    /// 1 / η0, the scale of the error control's measure.
    inv_length: f64,
    /// Gravity in chart units.
    gravity: [f64; 2],
    /// cos λ, sin λ of λ = θ0 + β_e: b(θ0) in the chart is (cos λ, sin λ).
    body: (f64, f64),
    /// The centre of mass at touchdown relative to the foot, chart and world components.
    com: [f64; 2],
    com_world: [f64; 2],
    /// θ at touchdown, and its cos and sin.
    theta0: f64,
    pitch_trig: (f64, f64),
    /// V″(η0) (1/m + d²/I) T².
    stiffness: f64,
    chart: Chart,
}

impl<'a, S: Spring> GrazingBody<'a, S> {
    /// The stance system of a hopper touching down in the state `td`.
    pub fn new(hopper: &'a Hopper<S>, td: &Touchdown) -> Self {
        let p = hopper.params();
        let be = placement_angle(p.protocol, p.beta, td.theta);
        let chart = Chart::new(p.eta0, p.g, td.v, be);
        let inertia = p.inertia.unwrap_or(f64::INFINITY);
        let (sin_l, cos_l) = (td.theta + be).sin_cos();
        let d = p.d;
        let world = touchdown_state(hopper, [td.v, td.delta, td.theta, td.omega]);
        let inv_mass = 1.0 / p.m + p.d * p.d / inertia;
        let stiffness =
            hopper.spring().d2potential(p.eta0, 0.0, p.eta0) * inv_mass * chart.time * chart.time;
        Self {
            spring: hopper.spring(),
            eta0: p.eta0,
            per_force: -chart.time * chart.time / p.m,
            d,
            d_over_i: p.d * p.m / inertia,
            inv_length: 1.0 / p.eta0,
            gravity: chart.gravity(p.g),
            body: (cos_l, sin_l),
            com: [-d * cos_l, p.eta0 - d * sin_l],
            com_world: [world[0], world[1]],
            theta0: td.theta,
            pitch_trig: (td.theta.cos(), td.theta.sin()),
            stiffness,
            chart,
        }
    }

    /// Whether the chart state at touchdown `y0` enters the stance (see [`enters_stance`]),
    /// decided on the chart's velocities, which keep their relative precision near glancing
    /// contact.
    pub fn enters(&self, y0: &[f64; 8]) -> bool {
        let (_, hip_n) = self.hip_velocity(y0);
        // The centre of mass's angular momentum about the foot, clockwise: G_n w_p − G_t w_q.
        let swing = self.com[1] * y0[5] - self.com[0] * y0[6];
        self.chart.sin > 0.0 && hip_n < 0.0 && swing > 0.0
    }

    /// The chart state at the touchdown `td` (seeded inputs carry the derivatives: the chart
    /// itself is fixed at the values).
    fn chart_start<T: Scalar, S2: Spring>(&self, hopper: &Hopper<S2>, td: [T; 4]) -> [T; 8] {
        let [v, delta, theta, omega] = td;
        let w = touchdown_state(hopper, td);
        let ch = &self.chart;
        // Zero at the values; their derivatives move the touchdown point (body protocol).
        let dx = w[0] - w[0].value();
        let dy = w[1] - w[1].value();
        let [pt, qn] = ch.to_chart(dx, dy);
        let phi = theta - theta.value();
        let (sin_phi, cos_phi) = phi.sin_cos();
        let (sin, cos) = leg_velocity_trig(ch.angle, delta);
        let u = v * ch.time;
        [
            pt,
            qn,
            phi,
            cos_phi - 1.0,
            sin_phi,
            u * sin,
            -(u * cos),
            omega * ch.time,
        ]
    }

    /// The pitch's body vector b(θ0 + φ) minus b(θ0), chart components, from C and S.
    #[inline(always)]
    fn body_shift<T: Scalar>(&self, cc: T, ss: T) -> (T, T) {
        let (cl, sl) = self.body;
        (cc * cl - ss * sl, cc * sl + ss * cl)
    }

    /// The hip's displacement from its touchdown point, chart components.
    #[inline(always)]
    fn hip<T: Scalar>(&self, y: &[T; 8]) -> (T, T) {
        let (bt, bn) = self.body_shift(y[3], y[4]);
        (y[0] + bt * self.d, y[1] + bn * self.d)
    }

    /// The foot-relative world state (x, y, θ, ẋ, ẏ, θ̇) of a chart state.
    fn chart_world_state<T: Scalar>(&self, y: &[T; 8]) -> [T; 6] {
        let ch = &self.chart;
        let [dx, dy] = ch.to_world(y[0], y[1]);
        let [vx, vy] = ch.to_world(y[5], y[6]);
        let per_time = 1.0 / ch.time;
        [
            dx + self.com_world[0],
            dy + self.com_world[1],
            y[2] + self.theta0,
            vx * per_time,
            vy * per_time,
            y[7] * per_time,
        ]
    }

    /// The hip's chart velocity at `y`.
    fn hip_velocity<T: Scalar>(&self, y: &[T; 8]) -> (T, T) {
        // d/dt (b(θ) − b(θ0)) = ω b′(θ), b′ = (−b_n, b_t) in the chart.
        let (cl, sl) = self.body;
        let (bt, bn) = self.body_shift(y[3], y[4]);
        let (bt, bn) = (bt + cl, bn + sl);
        let om = y[7] * self.d;
        (y[5] - om * bn, y[6] + om * bt)
    }
}

impl<S: Spring> StanceSystem<8> for GrazingBody<'_, S> {
    #[inline]
    fn rhs<T: Scalar>(&self, y: &[T; 8]) -> [T; 8] {
        let [_, _, _, cc, ss, wp, wq, om] = *y;
        let (ht, hn) = self.hip(y);
        let (rho, s) = compression(ht, hn, self.eta0);
        // −V′(η)/(m η): the leg force per unit mass and length, along O→H
        let phi = self.spring.dpotential(rho, s, self.eta0) * (rho.recip() * self.per_force);
        let (ft, fnn) = (phi * ht, phi * (hn + self.eta0));
        // I θ̈ = d (b × F)
        let (cl, sl) = self.body;
        let (bt, bn) = self.body_shift(cc, ss);
        let alpha = ((bt + cl) * fnn - (bn + sl) * ft) * self.d_over_i;
        [
            wp,
            wq,
            om,
            -(om * ss),
            om * (cc + 1.0),
            ft + self.gravity[0],
            fnn + self.gravity[1],
            alpha,
        ]
    }

    #[inline]
    fn leg<T: Scalar>(&self, y: &[T; 8]) -> T {
        let (ht, hn) = self.hip(y);
        stretch(ht, hn, self.eta0)
    }

    #[inline]
    fn height(&self, y: &[f64; 8]) -> f64 {
        let ch = &self.chart;
        let com = self.com_world[1] + ch.to_world(y[0], y[1])[1];
        let (ht, hn) = self.hip(y);
        let hip = ch.sin * self.eta0 + ch.to_world(ht, hn)[1];
        com.min(hip)
    }

    fn eta0(&self) -> f64 {
        self.eta0
    }

    fn start_zero(&self) -> f64 {
        0.0
    }

    #[inline(always)]
    fn measure(&self, y: &State<8>) -> State<8> {
        // As the world state (x, y, θ, cos θ, sin θ, ẋ, ẏ, θ̇) it stands for, in units of η0, U
        // and U / η0.
        let m = self.measure_error(y);
        let (c0, s0) = self.pitch_trig;
        let k = self.inv_length;
        let [gx, gy] = self.com_world;
        State::<8>::from([
            m[0] + gx * k,
            m[1] + gy * k,
            m[2] + self.theta0,
            m[3] + c0,
            m[4] + s0,
            m[5],
            m[6],
            m[7],
        ])
    }

    #[inline(always)]
    fn measure_error(&self, e: &State<8>) -> State<8> {
        let (c, s, k) = (self.chart.cos, self.chart.sin, self.inv_length);
        let (c0, s0) = self.pitch_trig;
        State::<8>::from([
            (e[0] * s - e[1] * c) * k,
            (e[0] * c + e[1] * s) * k,
            e[2],
            c0 * e[3] - s0 * e[4],
            s0 * e[3] + c0 * e[4],
            (e[5] * s - e[6] * c) * k,
            (e[5] * c + e[6] * s) * k,
            e[7],
        ])
    }
}

impl<S: Spring> Charted<8> for GrazingBody<'_, S> {
    fn chart(&self) -> &Chart {
        &self.chart
    }

    fn world(&self, y: &[f64; 8]) -> [f64; 6] {
        self.chart_world_state(y)
    }

    fn hip_motion(&self, y: &[f64; 8]) -> ([f64; 2], f64) {
        let (ht, hn) = self.hip_velocity(y);
        let f = self.rhs(y);
        // ḧ_n = a_n + d (ω̇ b_t − ω² b_n)
        let (cl, sl) = self.body;
        let (bt, bn) = self.body_shift(y[3], y[4]);
        let (bt, bn) = (bt + cl, bn + sl);
        let an = f[6] + self.d * (f[7] * bt - y[7] * y[7] * bn);
        ([ht, hn], an)
    }

    fn half_period(&self) -> f64 {
        if self.stiffness > 0.0 {
            std::f64::consts::PI / self.stiffness.sqrt()
        } else {
            f64::INFINITY
        }
    }
}

impl<S: Spring> BodyStance for GrazingBody<'_, S> {
    fn start<T: Scalar, S2: Spring>(&self, hopper: &Hopper<S2>, td: [T; 4]) -> [T; 8] {
        self.chart_start(hopper, td)
    }

    fn world_state<T: Scalar>(&self, y: &[T; 8]) -> [T; 6] {
        self.chart_world_state(y)
    }

    fn sweep<T: Scalar>(&self, y0: &[T; 8], y: &[T; 8]) -> T {
        // With A the touchdown ray and D the displacement, atan2(A × D, |A|² + A·D): free of
        // cancellation however short the stance.
        let (at, an) = (y0[0] + self.com[0], y0[1] + self.com[1]);
        let (dt, dn) = (y[0] - y0[0], y[1] - y0[1]);
        (an * dt - at * dn).atan2(at * at + an * an + at * dt + an * dn)
    }
}

/// The leg's angle from the ground at touchdown: β, or β − θ for the body protocol.
#[inline]
pub fn placement_angle<T: Scalar>(protocol: Protocol, beta: f64, theta: T) -> T {
    match protocol {
        Protocol::Inertial => c(beta),
        Protocol::Body => -theta + beta,
    }
}

/// The stance's initial state (x, y, θ, ẋ, ẏ, θ̇) from a touchdown state: hip at
/// η0 (−cos β_e, sin β_e), centre of mass d below it along the body.
pub fn touchdown_state<T: Scalar, S: Spring>(hopper: &Hopper<S>, td: [T; 4]) -> [T; 6] {
    let p = hopper.params();
    let [v, delta, theta, omega] = td;
    let be = placement_angle(p.protocol, p.beta, theta);
    let (hx, hy) = (-be.cos() * p.eta0, be.sin() * p.eta0);
    [
        hx + theta.sin() * p.d,
        hy - theta.cos() * p.d,
        theta,
        delta.cos() * v,
        -delta.sin() * v,
        omega,
    ]
}

/// Whether a stance is entered from this touchdown: the leg points down at its placement angle,
/// is being compressed, and the centre of mass swings forward about the foot.
pub fn enters_stance<S: Spring>(hopper: &Hopper<S>, theta: f64, s: &[f64; 6]) -> bool {
    let p = hopper.params();
    let be = placement_angle(p.protocol, p.beta, theta);
    let [x, y, th, vx, vy, om] = *s;
    let (hx, hy) = (x - p.d * th.sin(), y + p.d * th.cos());
    let (hvx, hvy) = (vx - p.d * om * th.cos(), vy - p.d * om * th.sin());
    be.sin() > 0.0 && hx * hvx + hy * hvy < 0.0 && y * vx - x * vy > 0.0
}

/// Whether every part of `x` is finite (see [`crate::model::gravity`]'s maps: a defined step never
/// carries a NaN or an infinity).
fn finite(x: &[f64]) -> bool {
    x.iter().all(|v| v.is_finite())
}

/// The stance of (2.4) from a touchdown state to liftoff.
pub fn stance_map<S: Spring>(
    hopper: &Hopper<S>,
    td: &Touchdown,
    opts: &StanceOptions,
) -> PitchLiftoff {
    let input = [td.v, td.delta, td.theta, td.omega];
    if input.iter().any(|x| x.is_nan()) {
        return no_liftoff(Status::NanInput, None, 0);
    }
    let grazing = GrazingBody::new(hopper, td);
    match entry_of(&grazing, hopper, td) {
        Err(status) => no_liftoff(status, None, 0),
        Ok(Entry::Grazing) => stance_of(&grazing, hopper, td, opts),
        Ok(_) => stance_of(&PitchingBody::new(hopper, td), hopper, td, opts),
    }
}

fn no_liftoff(status: Status, error: Option<OdeError>, evaluations: usize) -> PitchLiftoff {
    PitchLiftoff {
        status,
        t: f64::NAN,
        state: State::<6>::repeat(f64::NAN),
        v_lo: f64::NAN,
        delta_lo: f64::NAN,
        sweep: f64::NAN,
        error,
        evaluations,
    }
}

/// How the touchdown `td` enters the stance (see [`entry_of`]), or the status that ends the
/// step at touchdown.
pub fn entry<S: Spring>(hopper: &Hopper<S>, td: &Touchdown) -> Result<Entry, Status> {
    entry_of(&GrazingBody::new(hopper, td), hopper, td)
}

/// How the touchdown `td` enters the stance, decided in the touchdown chart (its velocities
/// keep their relative precision near glancing contact): [`Entry::Grazing`] when the hip's
/// velocity is within [`GRAZING`] of the leg circle's tangent, or the status that ends the step
/// at touchdown (no stance, or the body placed on the ground).
fn entry_of<S: Spring>(
    chart: &GrazingBody<'_, S>,
    hopper: &Hopper<S>,
    td: &Touchdown,
) -> Result<Entry, Status> {
    let y0 = chart.start(hopper, [td.v, td.delta, td.theta, td.omega]);
    if !chart.enters(&y0) {
        return Err(Status::TouchdownOutOfRange);
    }
    if chart.com_world[1] <= 0.0 {
        // The hip is placed so low (d cos θ ≥ η0 sin β_e) that the body is on the ground.
        return Err(Status::Fall);
    }
    let (ht, hn) = chart.hip_velocity(&y0);
    Ok(if -hn < GRAZING * ht.hypot(hn) {
        Entry::Grazing
    } else {
        Entry::Ordinary
    })
}

fn stance_of<Sys: BodyStance, S: Spring>(
    sys: &Sys,
    hopper: &Hopper<S>,
    td: &Touchdown,
    opts: &StanceOptions,
) -> PitchLiftoff {
    let p = hopper.params();
    let start = sys.start(hopper, [td.v, td.delta, td.theta, td.omega]);
    if !finite(&start) || !finite(&sys.rhs(&start)) {
        return no_liftoff(Status::NumericalFailure, None, 0);
    }
    let t_bound = stance_time_bound(p.eta0, p.g, td.v, opts.max_crossings);
    let (t_end, opts) = charted_options(sys, &start, t_bound, opts);
    let (t, s, evaluations) = match integrate(sys, &State::<8>::from(start), t_end, &opts, None) {
        Ok(lo) => (lo.t * sys.chart().time, lo.y, lo.evaluations),
        Err(f) => {
            let error = f.error.map(|e| e.in_time_unit(sys.chart().time));
            return no_liftoff(f.status, error, f.evaluations);
        }
    };
    let arr: [f64; 8] = s.into();
    let world = sys.world_state(&arr);
    let status = if world[3] <= 0.0 {
        Status::Reversal
    } else {
        Status::Ok
    };
    let [v_lo, delta_lo, sweep] = liftoff_fields(sys, &start, &arr);
    if !finite(&[t, v_lo, delta_lo, sweep]) || !finite(&world) {
        return no_liftoff(Status::NumericalFailure, None, evaluations);
    }
    PitchLiftoff {
        status,
        t,
        state: State::<6>::from(world),
        v_lo,
        delta_lo,
        sweep,
        error: None,
        evaluations,
    }
}

/// Liftoff speed, angle above the horizontal and the sweep from the integrated states at
/// touchdown (`s0`) and liftoff (`s`).
fn liftoff_fields<T: Scalar, Sys: BodyStance>(sys: &Sys, s0: &[T; 8], s: &[T; 8]) -> [T; 3] {
    let w = sys.world_state(s);
    [
        (w[3] * w[3] + w[4] * w[4]).sqrt(),
        w[4].atan2(w[3]),
        sys.sweep(s0, s),
    ]
}

/// The flight from a liftoff state: f(t) = hip height − placement height, with its first two
/// time derivatives, for the state (y, ẏ, θ, θ̇) at liftoff.
struct Flight {
    y: f64,
    vy: f64,
    theta: f64,
    omega: f64,
    g: f64,
    d: f64,
    eta0: f64,
    beta: f64,
    body: bool,
    /// sin β and cos β.
    beta_trig: (f64, f64),
    /// sin and cos of the pitch at nearby sample times.
    trig: NearbyAngle,
}

impl Flight {
    /// (f, f′, f″) at time t.
    fn eval(&self, t: f64) -> (f64, f64, f64) {
        let th = self.theta + self.omega * t;
        let (s, c) = self.trig.sin_cos(th);
        let mut f = self.y + t * (self.vy - 0.5 * self.g * t) + self.d * c;
        let mut f1 = self.vy - self.g * t - self.d * self.omega * s;
        let mut f2 = -self.g - self.d * self.omega * self.omega * c;
        let (sin_b, cos_b) = self.beta_trig;
        let (sb, cb) = if self.body {
            // sin(β − θ), cos(β − θ) by the difference formulas
            (sin_b * c - cos_b * s, cos_b * c + sin_b * s)
        } else {
            (sin_b, cos_b)
        };
        f -= self.eta0 * sb;
        if self.body {
            f1 += self.eta0 * self.omega * cb;
            f2 -= self.eta0 * self.omega * self.omega * sb;
        }
        (f, f1, f2)
    }

    fn hip(&self, t: f64) -> f64 {
        let (_, c) = self.trig.sin_cos(self.theta + self.omega * t);
        self.y + t * (self.vy - 0.5 * self.g * t) + self.d * c
    }

    /// The first falling zero of f after t = 0, or `None` (a stumble) if the hip reaches the
    /// ground first; `Err` when the flight is too long to search (more than `max_samples`).
    fn touchdown(&self, t_cap: f64, max_samples: usize) -> Result<Option<f64>, ()> {
        let zero = 8.0 * f64::EPSILON * self.eta0;
        // After t_ground the hip is surely below the ground (y + d < 0).
        let t_ground = self.level_times(-self.d).map_or(0.0, |(_, fall)| fall);
        let t_end = t_ground.min(t_cap);
        if t_end.is_nan() || t_end <= 0.0 {
            return Ok(None);
        }
        // f = P + q with P the centre of mass's height (a parabola) and q = d cos θ − η0 sin β_e
        // bounded: f can vanish only where P lies in [−q_hi, −q_lo], which is at most two short
        // windows of the flight (rising and falling through the placement height); elsewhere
        // f > 0 (P above) or f < 0 (P below, after which it never returns).
        let (q_lo, q_hi) = self.offset_bounds(t_end);
        // Widened so that f has a clear sign at the windows' ends despite rounding.
        let margin = 1e-12 * (self.y.abs() + self.eta0 + self.d);
        let (q_lo, q_hi) = (q_lo - margin, q_hi + margin);
        let Some((w0, w1)) = self.level_times(-q_hi) else {
            return Ok(None);
        };
        let (w0, w1) = (w0.max(0.0), w1.min(t_end));
        if w1 <= w0 {
            return Ok(None);
        }
        let windows = match self.level_times(-q_lo) {
            Some((r2, f2)) if r2 < w1 && f2 > w0 => [(w0, r2.max(w0)), (f2.min(w1), w1)],
            _ => [(w0, w1), (w1, w1)],
        };
        let max_dt = if self.omega != 0.0 {
            std::f64::consts::PI / (8.0 * self.omega.abs())
        } else {
            f64::INFINITY
        };
        let samples: f64 = windows
            .iter()
            .map(|(a, b)| ((b - a) / max_dt).ceil().max(8.0))
            .sum();
        if samples > max_samples as f64 {
            return Err(());
        }
        let root = |a: f64, b: f64| {
            newton_bracketed(
                |t| {
                    let (f, f1, _) = self.eval(t);
                    (f, f1)
                },
                a,
                b,
                a,
            )
        };
        let turning = |a: f64, b: f64| {
            newton_bracketed(
                |t| {
                    let (_, f1, f2) = self.eval(t);
                    (f1, f2)
                },
                a,
                b,
                a,
            )
        };
        for (k, &(lo, hi)) in windows.iter().enumerate() {
            if hi <= lo && k > 0 {
                continue;
            }
            let n = ((hi - lo) / max_dt).ceil().max(8.0) as usize;
            let (f_lo, d_lo, _) = self.eval(lo);
            // A zero at liftoff itself is skipped: count f(0) as neither above nor below.
            let f_lo = if lo == 0.0 && f_lo.abs() <= zero {
                0.0
            } else {
                f_lo
            };
            let (mut a, mut fa, mut da) = (lo, f_lo, d_lo);
            for i in 1..=n {
                let b = if i == n {
                    hi
                } else {
                    lo + (hi - lo) * (i as f64 / n as f64)
                };
                let (fb, db, _) = self.eval(b);
                if fa > 0.0 && fb <= 0.0 {
                    return Ok(Some(root(a, b)));
                }
                // f may dip below zero and come back between samples (a grazing descent).
                if fa > 0.0 && fb > 0.0 && da < 0.0 && db > 0.0 {
                    let tm = turning(a, b);
                    if self.eval(tm).0 <= 0.0 {
                        return Ok(Some(root(a, tm)));
                    }
                }
                // A grazing apex: the hip just reaches its placement height (to rounding) and
                // turns back; it touches down there, as the point mass does at a zero
                // discriminant.
                if fa <= 0.0 && fb <= 0.0 && da > 0.0 && db <= 0.0 {
                    let tm = turning(a, b);
                    if self.eval(tm).0 >= -zero {
                        return Ok(Some(tm));
                    }
                }
                if self.hip(b) <= 0.0 {
                    return Ok(None);
                }
                (a, fa, da) = (b, fb, db);
            }
        }
        Ok(None)
    }

    /// The times at which the centre of mass's height P(t) = y + ẏ t − g t²/2 passes `level`
    /// going up and coming down (infinite for a flight without gravity), if it reaches it.
    fn level_times(&self, level: f64) -> Option<(f64, f64)> {
        let dy = self.y - level;
        if self.g > 0.0 {
            let disc = self.vy * self.vy + 2.0 * self.g * dy;
            if disc < 0.0 {
                return None;
            }
            let w = disc.sqrt();
            Some(((self.vy - w) / self.g, (self.vy + w) / self.g))
        } else if self.vy > 0.0 {
            Some((-dy / self.vy, f64::INFINITY))
        } else if self.vy < 0.0 {
            Some((f64::NEG_INFINITY, -dy / self.vy))
        } else if dy >= 0.0 {
            Some((f64::NEG_INFINITY, f64::INFINITY))
        } else {
            None
        }
    }

    /// Bounds of q = d cos θ − η0 sin β_e over the first `t_end` of the flight.
    fn offset_bounds(&self, t_end: f64) -> (f64, f64) {
        let sweep = self.omega * t_end;
        let (a, b) = if sweep >= 0.0 {
            (self.theta, self.theta + sweep)
        } else {
            (self.theta + sweep, self.theta)
        };
        let (c_lo, c_hi) = cos_range(a, b);
        // sin(β − θ) = cos(θ − β + π/2)
        let (s_lo, s_hi) = if self.body {
            let shift = std::f64::consts::FRAC_PI_2 - self.beta;
            cos_range(a + shift, b + shift)
        } else {
            let s = self.beta.sin();
            (s, s)
        };
        (
            self.d * c_lo - self.eta0 * s_hi,
            self.d * c_hi - self.eta0 * s_lo,
        )
    }
}

/// The range of cos over [a, b].
fn cos_range(a: f64, b: f64) -> (f64, f64) {
    use std::f64::consts::{PI, TAU};
    if (b - a).is_nan() || b - a >= TAU {
        return (-1.0, 1.0);
    }
    let (ca, cb) = (a.cos(), b.cos());
    let contains = |x0: f64| ((a - x0) / TAU).ceil() <= ((b - x0) / TAU).floor();
    let hi = if contains(0.0) { 1.0 } else { ca.max(cb) };
    let lo = if contains(PI) { -1.0 } else { ca.min(cb) };
    (lo, hi)
}

/// The ballistic flight (2.5) from a liftoff state to the next touchdown, generic so that the
/// touchdown time's dependence on the liftoff state is carried (one Newton step at the root).
fn land<T: Scalar>(
    s: &[T; 6],
    t_root: f64,
    df: f64,
    p: &crate::model::hopper::Params,
) -> ([T; 4], T) {
    let [_, y, th, vx, vy, om] = *s;
    let g = p.g;
    let f = |t: T| {
        let tht = th + om * t;
        let be = placement_angle(p.protocol, p.beta, tht);
        y + t * (vy - t * (0.5 * g)) + tht.cos() * p.d - be.sin() * p.eta0
    };
    let tr = c::<T>(t_root);
    // f′ at the root, as a constant: the Newton step's derivative is then the implicit one.
    let t = tr - f(tr) / df;
    let vy_td = vy - t * g;
    let next = [
        (vx * vx + vy_td * vy_td).sqrt(),
        (-vy_td).atan2(vx),
        th + om * t,
        om,
    ];
    (next, t)
}

/// The flight from a liftoff state to the next touchdown (v, δ, θ, θ̇) and the flight time, or
/// the status that ends the step there.
fn fly<T: Scalar>(
    s: &[T; 6],
    p: &crate::model::hopper::Params,
    v: f64,
    opts: &StanceOptions,
) -> Result<([T; 4], T), Status> {
    let flight = Flight {
        y: s[1].value(),
        vy: s[4].value(),
        theta: s[2].value(),
        omega: s[5].value(),
        g: p.g,
        d: p.d,
        eta0: p.eta0,
        beta: p.beta,
        body: p.protocol == Protocol::Body,
        beta_trig: p.beta.sin_cos(),
        trig: NearbyAngle::new(),
    };
    let t_cap = stance_time_bound(p.eta0, p.g, v, opts.max_crossings);
    match flight.touchdown(t_cap, opts.limits.max_steps.max(64)) {
        Ok(Some(t)) => Ok(land(s, t, flight.eval(t).1, p)),
        Ok(None) => Err(Status::Stumble),
        Err(()) => Err(Status::NumericalFailure),
    }
}

/// The flight (2.5) from a liftoff state (x, y, θ, ẋ, ẏ, θ̇) relative to the foot to the next
/// touchdown state and the flight time; the status (a stumble) when there is none. `v` is the
/// touchdown speed of the stride (it scales the search's time bound).
pub fn flight_from<S: Spring>(
    hopper: &Hopper<S>,
    liftoff: &[f64; 6],
    v: f64,
    opts: &StanceOptions,
) -> Result<(Touchdown, f64), Status> {
    let (n, t) = fly(liftoff, hopper.params(), v, opts)?;
    Ok((
        Touchdown {
            v: n[0],
            delta: n[1],
            theta: n[2],
            omega: n[3],
        },
        t,
    ))
}

/// The exact return map of the pitching body: stance (2.4), then flight (2.5) to the next
/// touchdown, from and to the touchdown state (v, δ, θ, θ̇).
pub fn return_map<S: Spring>(
    hopper: &Hopper<S>,
    td: &Touchdown,
    opts: &StanceOptions,
) -> PitchStep {
    let p = *hopper.params();
    let liftoff = stance_map(hopper, td, opts);
    let undefined = |status, liftoff| PitchStep {
        status,
        next: Touchdown::nan(),
        t_flight: f64::NAN,
        liftoff,
    };
    if !liftoff.status.is_ok() {
        return undefined(liftoff.status, liftoff);
    }
    let arr: [f64; 6] = liftoff.state.into();
    let (next, t) = match fly(&arr, &p, td.v, opts) {
        Ok(landed) => landed,
        Err(status) => return undefined(status, liftoff),
    };
    if !finite(&[next[0], next[1], next[2], next[3], t]) {
        return undefined(Status::NumericalFailure, liftoff);
    }
    PitchStep {
        status: Status::Ok,
        next: Touchdown {
            v: next[0],
            delta: next[1],
            theta: next[2],
            omega: next[3],
        },
        t_flight: t,
        liftoff,
    }
}

/// Exact derivatives of the pitching maps with respect to the touchdown state (v, δ, θ, θ̇).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PitchJacobian {
    /// The step (values from the integration that carried the derivatives).
    pub step: PitchStep,
    /// ∂(v, δ, θ, θ̇)_{n+1}/∂(v, δ, θ, θ̇)_n (NaN unless the step is defined).
    pub map: Matrix4<f64>,
    /// ∂(v_LO, δ_LO, Δψ)/∂(v, δ, θ, θ̇)_n (NaN unless the stance lifted off).
    pub liftoff: Matrix3x4<f64>,
}

/// The return map with its exact Jacobian: the variational equations of (2.4) integrated with
/// the state, the saltation terms of the liftoff and touchdown events, and the flight (2.5)
/// differentiated in closed form.
pub fn return_map_jacobian<S: Spring>(
    hopper: &Hopper<S>,
    td: &Touchdown,
    opts: &StanceOptions,
) -> PitchJacobian {
    let nan_step = |status, error, evaluations| PitchStep {
        status,
        next: Touchdown::nan(),
        t_flight: f64::NAN,
        liftoff: PitchLiftoff {
            status,
            t: f64::NAN,
            state: State::<6>::repeat(f64::NAN),
            v_lo: f64::NAN,
            delta_lo: f64::NAN,
            sweep: f64::NAN,
            error,
            evaluations,
        },
    };
    let mut out = PitchJacobian {
        step: nan_step(Status::NanInput, None, 0),
        map: Matrix4::repeat(f64::NAN),
        liftoff: Matrix3x4::repeat(f64::NAN),
    };
    let input = [td.v, td.delta, td.theta, td.omega];
    if input.iter().any(|x| x.is_nan()) {
        return out;
    }
    let grazing = GrazingBody::new(hopper, td);
    match entry_of(&grazing, hopper, td) {
        Err(status) => {
            out.step = nan_step(status, None, 0);
            out
        }
        Ok(Entry::Grazing) => jacobian_of(&grazing, hopper, td, opts),
        Ok(_) => jacobian_of(&PitchingBody::new(hopper, td), hopper, td, opts),
    }
}

fn jacobian_of<Sys: BodyStance, S: Spring>(
    sys: &Sys,
    hopper: &Hopper<S>,
    td: &Touchdown,
    opts: &StanceOptions,
) -> PitchJacobian {
    let p = *hopper.params();
    let nan_step = |status, error, evaluations| PitchStep {
        status,
        next: Touchdown::nan(),
        t_flight: f64::NAN,
        liftoff: no_liftoff(status, error, evaluations),
    };
    let mut out = PitchJacobian {
        step: nan_step(Status::NanInput, None, 0),
        map: Matrix4::repeat(f64::NAN),
        liftoff: Matrix3x4::repeat(f64::NAN),
    };
    let input = [td.v, td.delta, td.theta, td.omega];
    let seeds: [DualSVec64<4>; 4] =
        std::array::from_fn(|i| seeded(input[i], SVector::<f64, 4>::ith(i, 1.0)));
    let start = sys.start(hopper, seeds);
    let values: [f64; 8] = std::array::from_fn(|i| start[i].re);
    if !finite(&values) || !finite(&sys.rhs(&values)) {
        out.step = nan_step(Status::NumericalFailure, None, 0);
        return out;
    }
    let t_bound = stance_time_bound(p.eta0, p.g, td.v, opts.max_crossings);
    let (t_end, opts) = &charted_options(sys, &values, t_bound, opts);
    // The inputs' units: speed, angles and pitch rate.
    let ch = sys.chart();
    let units = [ch.speed, 1.0, 1.0, 1.0 / ch.time];
    let (t, s8, evaluations) =
        match integrate_sensitivities::<_, 8, 4, 40>(sys, &start, units, *t_end, opts) {
            Ok(lifted) => lifted,
            Err(f) => {
                let error = f.error.map(|e| e.in_time_unit(ch.time));
                out.step = nan_step(f.status, error, f.evaluations);
                return out;
            }
        };
    let t = t * sys.chart().time;
    let s = sys.world_state(&s8);
    let fields = liftoff_fields(sys, &start, &s8);
    let values: [f64; 6] = std::array::from_fn(|i| s[i].re);
    let status = if values[3] <= 0.0 {
        Status::Reversal
    } else {
        Status::Ok
    };
    out.step.status = status;
    out.step.liftoff = PitchLiftoff {
        status,
        t: t.re,
        state: State::<6>::from(values),
        v_lo: fields[0].re,
        delta_lo: fields[1].re,
        sweep: fields[2].re,
        error: None,
        evaluations,
    };
    out.liftoff = Matrix3x4::from_rows(&fields.map(|f| gradient(&f).transpose()));
    let l = &out.step.liftoff;
    if !finite(&[t.re, l.v_lo, l.delta_lo, l.sweep])
        || !finite(&values)
        || !finite(out.liftoff.as_slice())
    {
        out.step = nan_step(Status::NumericalFailure, None, evaluations);
        out.liftoff = Matrix3x4::repeat(f64::NAN);
        return out;
    }
    if !status.is_ok() {
        return out;
    }
    match fly(&s, &p, td.v, opts) {
        Ok((next, tf)) => {
            let map = Matrix4::from_rows(&next.map(|x| gradient(&x).transpose()));
            let nv = [next[0].re, next[1].re, next[2].re, next[3].re, tf.re];
            if !finite(&nv) || !finite(map.as_slice()) {
                out.step.status = Status::NumericalFailure;
                return out;
            }
            out.step.next = Touchdown {
                v: next[0].re,
                delta: next[1].re,
                theta: next[2].re,
                omega: next[3].re,
            };
            out.step.t_flight = tf.re;
            out.map = map;
        }
        Err(status) => out.step.status = status,
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::model::gravity;
    use crate::model::hopper::Params;
    use crate::model::spring::{AirSpring, LinearSpring};

    fn figure5(d: f64, inertia: f64, protocol: Protocol) -> Hopper<LinearSpring> {
        let p = Params {
            d,
            inertia: Some(inertia),
            protocol,
            ..Params::new(1.0, 1.5, 1.0)
        };
        Hopper::new(LinearSpring { k: 100.0 }, p).unwrap()
    }

    fn energy<S: Spring>(h: &Hopper<S>, td: &Touchdown) -> f64 {
        let p = h.params();
        let s = touchdown_state(h, [td.v, td.delta, td.theta, td.omega]);
        0.5 * p.m * td.v * td.v + 0.5 * p.inertia.unwrap() * td.omega * td.omega + p.m * p.g * s[1]
    }

    #[test]
    fn a_tiny_offset_is_the_point_mass() {
        let opts = StanceOptions::default();
        let h0 = Hopper::new(LinearSpring { k: 100.0 }, Params::new(1.0, 1.5, 1.0)).unwrap();
        let point = gravity::return_map(&h0, 8.0, 0.3, &opts);
        for protocol in [Protocol::Inertial, Protocol::Body] {
            let h = figure5(1e-9, 0.02, protocol);
            let td = Touchdown {
                v: 8.0,
                delta: 0.3,
                theta: 0.0,
                omega: 0.0,
            };
            let step = return_map(&h, &td, &opts);
            assert_eq!(step.status, Status::Ok);
            assert!((step.next.v - point.v).abs() < 1e-8, "{step:?} {point:?}");
            assert!((step.next.delta - point.delta).abs() < 1e-8);
            assert!(step.next.theta.abs() < 1e-6);
        }
    }

    #[test]
    fn energy_is_conserved_over_strides_of_both_protocols() {
        let opts = StanceOptions::default();
        for (protocol, d, inertia, v) in [
            (Protocol::Inertial, 0.015, 2.25e-2, 7.93),
            (Protocol::Body, 0.015, 2.25e-2, 7.93),
            (Protocol::Inertial, 0.15, 2.25e-4, 8.26),
        ] {
            let h = figure5(d, inertia, protocol);
            let mut td = Touchdown {
                v,
                delta: 0.2,
                theta: 0.0,
                omega: 0.0,
            };
            let e0 = energy(&h, &td);
            for _ in 0..5 {
                let step = return_map(&h, &td, &opts);
                assert_eq!(step.status, Status::Ok, "{protocol:?} {td:?}");
                td = step.next;
                assert!((energy(&h, &td) - e0).abs() < 1e-8 * e0, "{td:?}");
            }
        }
    }

    #[test]
    fn the_jacobian_matches_finite_differences() {
        let tight = StanceOptions {
            tol: crate::numerics::ode::Tolerances {
                rtol: 1e-13,
                atol: 1e-14,
            },
            ..StanceOptions::default()
        };
        for protocol in [Protocol::Inertial, Protocol::Body] {
            let h = figure5(0.05, 2e-2, protocol);
            let td = Touchdown {
                v: 8.0,
                delta: 0.25,
                theta: 0.05,
                omega: -0.3,
            };
            let jac = return_map_jacobian(&h, &td, &tight);
            assert_eq!(jac.step.status, Status::Ok);
            let e = 1e-5;
            for j in 0..4 {
                let shift = |sign: f64| {
                    let mut x = [td.v, td.delta, td.theta, td.omega];
                    x[j] += sign * e;
                    let t = Touchdown {
                        v: x[0],
                        delta: x[1],
                        theta: x[2],
                        omega: x[3],
                    };
                    let n = return_map(&h, &t, &tight).next;
                    [n.v, n.delta, n.theta, n.omega]
                };
                let (up, dn) = (shift(1.0), shift(-1.0));
                for i in 0..4 {
                    let fd = (up[i] - dn[i]) / (2.0 * e);
                    let tol = 1e-6 * (1.0 + fd.abs());
                    assert!(
                        (jac.map[(i, j)] - fd).abs() < tol,
                        "{protocol:?} ({i},{j}) {} vs {fd}",
                        jac.map[(i, j)]
                    );
                }
            }
        }
    }

    fn flight(y: f64, vy: f64, theta: f64, omega: f64, body: bool) -> Flight {
        Flight {
            y,
            vy,
            theta,
            omega,
            g: 4.0,
            d: 0.1,
            eta0: 1.0,
            beta: 1.0,
            body,
            beta_trig: 1f64.sin_cos(),
            trig: NearbyAngle::new(),
        }
    }

    #[test]
    fn a_flight_without_spin_lands_at_the_parabola_root() {
        for (y, vy) in [(0.9, 1.0), (0.8, 0.5), (1.2, -0.3), (0.95, 3.0)] {
            let f = flight(y, vy, 0.2, 0.0, false);
            let f0 = f.eval(0.0).0;
            let exact = (vy + (vy * vy + 2.0 * 4.0 * f0).sqrt()) / 4.0;
            let t = f.touchdown(100.0, 100_000).unwrap().unwrap();
            assert!((t - exact).abs() < 1e-14 * exact.max(1.0), "{t} {exact}");
        }
        // Below the placement height and sinking: a stumble.
        assert_eq!(
            flight(0.5, -0.1, 0.0, 0.0, false).touchdown(100.0, 1000),
            Ok(None)
        );
    }

    #[test]
    fn a_grazing_apex_is_a_touchdown_at_the_apex() {
        // f(t) = f0 + 2 t − 2 t² with f0 = −1/2: the apex at t = 1/2 is exactly on zero.
        let probe = flight(0.0, 2.0, 0.0, 0.0, false);
        let y = -0.5 - probe.eval(0.0).0;
        let f = flight(y, 2.0, 0.0, 0.0, false);
        let t = f.touchdown(100.0, 100_000).unwrap().unwrap();
        assert!((t - 0.5).abs() < 1e-7, "{t}"); // f ~ (t − 1/2)²: √ε resolution
        // Just below: a stumble.
        let low = flight(y - 1e-9, 2.0, 0.0, 0.0, false);
        assert_eq!(low.touchdown(100.0, 100_000), Ok(None));
    }

    #[test]
    fn a_spinning_body_lands_at_the_first_descent_of_its_hip() {
        // Body protocol with a fast spin: f oscillates and falls through zero many times.
        let f = flight(0.95, 2.0, 0.0, 40.0, true);
        let t = f.touchdown(100.0, 1_000_000).unwrap().unwrap();
        let (ft, f1, _) = f.eval(t);
        assert!(ft.abs() < 1e-14 && f1 < 0.0);
        // No earlier falling crossing on a fine grid.
        let n = 200_000;
        let first = (1..n)
            .map(|i| t * i as f64 / n as f64)
            .find(|&s| f.eval(s).0 <= 0.0 && f.eval(s - t / n as f64).0 > 0.0);
        assert!(first.is_none(), "{first:?} before {t}");
        assert!(f.eval(0.0).0 > 0.0 || f.eval(t * 0.5).0 > 0.0);
    }

    #[test]
    fn nearby_angles_give_the_library_sin_and_cos() {
        let trig = NearbyAngle::new();
        let mut x = 0.3_f64;
        let mut worst: f64 = 0.0;
        for i in 0..20_000 {
            // Small wandering steps, and now and then a jump.
            x += if i % 997 == 0 {
                2.5
            } else {
                0.0137 * ((i as f64) * 0.7).sin()
            };
            let (s, c) = trig.sin_cos(x);
            let (s0, c0) = x.sin_cos();
            worst = worst.max((s - s0).abs()).max((c - c0).abs());
        }
        assert!(worst <= 4.0 * f64::EPSILON, "{worst}");
    }

    #[test]
    fn the_air_spring_lifts_off_at_rest_length() {
        let p = Params {
            d: 0.05,
            inertia: Some(0.05),
            ..Params::new(1.0, 1.0, 1.1)
        };
        let h = Hopper::new(AirSpring { c: 20.0 }, p).unwrap();
        let td = Touchdown {
            v: 4.0,
            delta: 0.3,
            theta: 0.1,
            omega: -0.5,
        };
        let lo = stance_map(&h, &td, &StanceOptions::default());
        assert_eq!(lo.status, Status::Ok);
        let s = lo.state;
        let (hx, hy) = (s[0] - 0.05 * s[2].sin(), s[1] + 0.05 * s[2].cos());
        assert!((hx.hypot(hy) - 1.0).abs() < 1e-13);
    }
}
