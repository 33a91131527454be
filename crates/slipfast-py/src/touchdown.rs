//! A touchdown's energy, the speed at a given energy, and the angles that start a stance.

use crate::hopper::PyHopper;
use slip_core::analysis::pitch_gaits;
use slip_core::for_law;
use slip_core::model::pitch::Touchdown;
use slip_core::model::touchdown_range::{TouchdownRange, touchdown_range};

/// The touchdown angles that start a stance, as (leg angle, intervals): the leg's angle from
/// the ground where it points up from the hip (and no angle starts one), else None and the
/// intervals.
pub type RangeTuple = (Option<f64>, Vec<(f64, f64)>);

/// The total mechanical energy at a touchdown (v, θ, θ̇), the potential from the ground.
pub fn energy(h: &PyHopper, v: f64, theta: f64, omega: f64) -> f64 {
    let td = Touchdown {
        v,
        delta: 0.0,
        theta,
        omega,
    };
    for_law!(h.hopper, h => pitch_gaits::energy(h, &td))
}

/// The touchdown speed at energy `energy` with pitch state (θ, θ̇), or None where the energy
/// does not reach the touchdown.
pub fn speed(h: &PyHopper, energy: f64, theta: f64, omega: f64) -> Option<f64> {
    for_law!(h.hopper, h => pitch_gaits::speed_at(h, energy, theta, omega))
}

/// The touchdown angles at which the pitching body enters a stance at (v, θ, θ̇).
pub fn range(h: &PyHopper, v: f64, theta: f64, omega: f64) -> RangeTuple {
    match touchdown_range(h.hopper.params(), v, theta, omega) {
        TouchdownRange::LegUp { leg } => (Some(leg), Vec::new()),
        TouchdownRange::Intervals(pieces) => (None, pieces),
    }
}
