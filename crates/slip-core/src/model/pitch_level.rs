//! The energy level of the pitching body's touchdown map and its periodic orbits: what the
//! gait search ([`crate::analysis::pitch_gaits`]), the symmetric scan ([`crate::analysis::pitch_symmetric`]) and the
//! branches ([`crate::analysis::pitch_branches`]) share.
//!
//! Energy is conserved, so on a level the touchdown speed is a function of the pitch state,
//! ½ m v² = E − ½ I θ̇² − m g y_G(θ) (y_G the height of the centre of mass at touchdown, which
//! depends on θ through the hip and the protocol), and the map reduces to (δ, θ, θ̇).

use crate::model::hopper::{Hopper, Params, Protocol};
use crate::model::pitch::Touchdown;
use crate::model::spring::Spring;
use nalgebra::Complex;
use std::f64::consts::{PI, TAU};

/// The level the gaits are solved on.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Level {
    /// Gaits through the touchdown speed v.
    Speed(f64),
    /// Gaits of total mechanical energy E (see [`energy`]).
    Energy(f64),
}

/// A periodic gait of the pitching body.
#[derive(Debug, Clone, PartialEq)]
pub struct PitchOrbit {
    /// Its touchdown states, one per stride, in orbit order from the one of smallest δ, with θ
    /// in (−π, π].
    pub points: Vec<Touchdown>,
    /// Whole turns of the body over one period (θ returns to itself plus 2π · turns).
    pub turns: i64,
    /// Its total mechanical energy.
    pub energy: f64,
    /// Eigenvalues of the period-n map's Jacobian in (v, δ, θ, θ̇): the reduced multipliers and
    /// the energy's 1 (to the integration's accuracy), in decreasing modulus.
    pub eigenvalues: [Complex<f64>; 4],
    /// Multipliers of the period-n map on the energy level, in (δ, θ, θ̇), in decreasing modulus.
    pub multipliers: [Complex<f64>; 3],
}

impl PitchOrbit {
    /// Asymptotically stable on its energy level: every multiplier inside the unit circle.
    pub fn stable(&self) -> bool {
        self.multipliers.iter().all(|m| m.norm() < 1.0)
    }
}

/// The height of the centre of mass at a touchdown with pitch θ, and its derivative in θ.
pub(crate) fn touchdown_height(p: &Params, theta: f64) -> (f64, f64) {
    let (s, c) = theta.sin_cos();
    match p.protocol {
        Protocol::Inertial => (p.eta0 * p.beta.sin() - p.d * c, p.d * s),
        Protocol::Body => {
            let (sb, cb) = (p.beta - theta).sin_cos();
            (p.eta0 * sb - p.d * c, -p.eta0 * cb + p.d * s)
        }
    }
}

/// The total mechanical energy at a touchdown: ½ m v² + ½ I θ̇² + m g y_G, the potential
/// measured from the ground (the spring is at rest length at touchdown).
pub fn energy<S: Spring>(hopper: &Hopper<S>, td: &Touchdown) -> f64 {
    let p = hopper.params();
    let inertia = p.inertia.unwrap_or(0.0);
    let (y, _) = touchdown_height(p, td.theta);
    0.5 * p.m * td.v * td.v + 0.5 * inertia * td.omega * td.omega + p.m * p.g * y
}

/// The touchdown speed at energy E (see [`energy`]) with pitch state (θ, θ̇); `None` where the
/// energy does not reach the touchdown height with that pitch rate.
pub fn speed_at<S: Spring>(hopper: &Hopper<S>, e: f64, theta: f64, omega: f64) -> Option<f64> {
    level_speed(hopper.params(), e, theta, omega).map(|(v, _, _)| v)
}

/// The touchdown speed at energy E with pitch state (θ, θ̇), with its gradient in (θ, θ̇);
/// `None` where the energy does not reach that state.
pub(crate) fn level_speed(p: &Params, e: f64, theta: f64, omega: f64) -> Option<(f64, f64, f64)> {
    let inertia = p.inertia.unwrap_or(0.0);
    let (y, dy) = touchdown_height(p, theta);
    let v2 = (2.0 * e - inertia * omega * omega) / p.m - 2.0 * p.g * y;
    if v2.is_nan() || v2 <= 0.0 {
        return None;
    }
    let v = v2.sqrt();
    Some((v, -p.g * dy / v, -inertia * omega / (p.m * v)))
}

/// The angle in (−π, π].
pub(crate) fn wrap(a: f64) -> f64 {
    let w = a - TAU * (a / TAU).round();
    if w <= -PI { w + TAU } else { w }
}

/// Touchdown states this close (angles in radians, rates relative to 1 + |θ̇|) are one.
pub(crate) const SAME: f64 = 1e-7;

/// Whether two first strides (δ, θ, θ̇) are one, to [`SAME`].
pub(crate) fn same_start(a: &[f64; 3], b: &[f64; 3]) -> bool {
    (a[0] - b[0]).abs() < SAME
        && wrap(a[1] - b[1]).abs() < SAME
        && (a[2] - b[2]).abs() < SAME * (1.0 + a[2].abs())
}
