//! Conversion of the pitching body's periodic gaits into plain Python values.

use slip_core::pitch_gaits::PitchOrbit;

/// A gait as (touchdown states (v, δ, θ, θ̇) per stride, turns, energy, eigenvalues (re, im),
/// multipliers (re, im)).
pub type OrbitTuple = (Vec<[f64; 4]>, i64, f64, Vec<(f64, f64)>, Vec<(f64, f64)>);

pub fn orbit_tuple(o: &PitchOrbit) -> OrbitTuple {
    (
        o.points
            .iter()
            .map(|t| [t.v, t.delta, t.theta, t.omega])
            .collect(),
        o.turns,
        o.energy,
        o.eigenvalues.iter().map(|z| (z.re, z.im)).collect(),
        o.multipliers.iter().map(|z| (z.re, z.im)).collect(),
    )
}
