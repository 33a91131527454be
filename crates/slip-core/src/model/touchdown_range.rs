//! The touchdown angles at which a pitching body enters a stance, in closed form.
//!
//! The maps decide each touchdown themselves (see [`crate::model::pitch::enters_stance`]); this
//! is the range of angles they accept, which the error of a single map call states.
//!
//! The leg is placed at `leg` from the ground (β, or β − θ for the body protocol), the hip at
//! η0 (−cos leg, sin leg) from the foot and the centre of mass d below the hip along the body.
//! A stance starts where the hip moves towards the foot, v cos(leg − δ) > d θ̇ cos(leg + θ), and
//! the centre of mass swings forward about it, η0 sin(leg − δ) > d cos(θ + δ). In u = leg − δ
//! the first is an arc about u = 0 and the second the half circle (α, α + π) with
//! tan α = d cos(leg + θ) / (η0 − d sin(leg + θ)); for d = 0 their intersection is
//! δ ∈ (β − π/2, β).

use crate::model::hopper::Params;
use crate::model::pitch::placement_angle;
use std::f64::consts::PI;

/// The touchdown angles δ that start a stance, at a given speed and pitch state.
#[derive(Debug, Clone, PartialEq)]
pub enum TouchdownRange {
    /// The leg, placed at `leg` from the ground (the body protocol's β − θ), points up from the
    /// hip (sin(leg) ≤ 0): no angle starts a stance.
    LegUp {
        /// The leg's angle from the ground.
        leg: f64,
    },
    /// The open intervals of δ that do, increasing (none where the hip moves away from the
    /// foot or the body swings backwards about it at every angle).
    Intervals(Vec<(f64, f64)>),
}

/// The touchdown angles at which the body of `params` enters a stance from a touchdown with
/// speed `v`, pitch angle `theta` and pitch rate `omega`.
pub fn touchdown_range(params: &Params, v: f64, theta: f64, omega: f64) -> TouchdownRange {
    let leg = placement_angle(params.protocol, params.beta, theta);
    // A NaN sine counts as pointing up: no stance starts there either.
    if leg.sin() > 0.0 {
        TouchdownRange::Intervals(intervals(params.eta0, params.d, leg, v, theta, omega))
    } else {
        TouchdownRange::LegUp { leg }
    }
}

/// The touchdown angles δ in (leg − π, leg + π) at which the body enters a stance, as open
/// intervals (see the module's documentation); two pieces at both ends of that window are one
/// interval across δ = leg ± π.
pub fn intervals(eta0: f64, d: f64, leg: f64, v: f64, theta: f64, omega: f64) -> Vec<(f64, f64)> {
    let ratio = d * omega * (leg + theta).cos() / v;
    if ratio >= 1.0 {
        return Vec::new();
    }
    let half = if ratio < -1.0 { PI } else { ratio.acos() };
    let alpha = (d * (leg + theta).cos()).atan2(eta0 - d * (leg + theta).sin());
    // The half circle within (−π, π]: one piece, or two where it wraps past π.
    let swings = if alpha <= 0.0 {
        vec![(alpha, alpha + PI)]
    } else {
        vec![(alpha, PI), (-PI, alpha - PI)]
    };
    let mut pieces = Vec::new();
    for (lo, hi) in swings {
        // The intersection with the arc (−half, half), NaN-free inputs keeping their order.
        let a = if -half > lo { -half } else { lo };
        let b = if half < hi { half } else { hi };
        if a < b {
            pieces.push((leg - b, leg - a));
        }
    }
    pieces.sort_by(|x, y| x.partial_cmp(y).unwrap_or(std::cmp::Ordering::Equal));
    if let [first, last] = pieces[..]
        && first.0 == leg - PI
        && last.1 == leg + PI
    {
        pieces = vec![(last.0 - 2.0 * PI, first.1)];
    }
    pieces
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::model::hopper::{Hopper, Protocol};
    use crate::model::pitch::{enters_stance, touchdown_state};
    use crate::model::spring::LinearSpring;
    use std::f64::consts::FRAC_PI_2;

    fn body(protocol: Protocol, d: f64) -> Hopper<LinearSpring> {
        let params = Params {
            d,
            inertia: Some(2.25e-4),
            protocol,
            ..Params::new(1.0, 1.5, 1.0)
        };
        Hopper::new(LinearSpring::new(100.0).expect("a valid law"), params).expect("valid")
    }

    #[test]
    fn without_an_offset_it_is_the_point_mass_range() {
        let beta = 1.25;
        assert_eq!(
            intervals(1.5, 0.0, beta, 5.0, 0.3, -2.0),
            vec![(beta - FRAC_PI_2, beta)]
        );
    }

    #[test]
    fn a_leg_that_points_up_starts_no_stance() {
        let h = body(Protocol::Body, 0.15);
        assert_eq!(
            touchdown_range(h.params(), 5.0, 2.0, 0.0),
            TouchdownRange::LegUp { leg: 1.0 - 2.0 }
        );
    }

    #[test]
    fn a_hip_that_always_moves_away_starts_no_stance() {
        // d θ̇ cos(β + θ) ≥ v: the spin carries the hip away from the foot at every angle.
        assert_eq!(intervals(1.5, 0.15, 1.0, 1.0, -1.0, 10.0), vec![]);
    }

    #[test]
    fn the_intervals_are_where_the_maps_enter_a_stance() {
        let cases = [
            (Protocol::Inertial, 8.26, 0.0, 0.0),
            (Protocol::Inertial, 8.26, -0.32, -3.05),
            (Protocol::Inertial, 0.3, 0.4, -5.0),
            (Protocol::Inertial, 2.0, 2.5, 12.0),
            (Protocol::Body, 4.0, 0.3, 7.0),
            (Protocol::Body, 1.0, -0.6, -9.0),
        ];
        for d in [0.15, 0.9, 2.0] {
            for (protocol, v, theta, omega) in cases {
                let h = body(protocol, d);
                let TouchdownRange::Intervals(pieces) =
                    touchdown_range(h.params(), v, theta, omega)
                else {
                    panic!("the leg points down in every case");
                };
                let leg = placement_angle(protocol, 1.0, theta);
                let n = 2000;
                for i in 1..n {
                    let delta = leg - PI + 2.0 * PI * i as f64 / n as f64;
                    // Angles within the rounding of an end may fall on either side.
                    let near = |x: f64| {
                        [-2.0 * PI, 0.0, 2.0 * PI]
                            .iter()
                            .any(|k| (delta - x - k).abs() < 1e-9)
                    };
                    if pieces.iter().any(|&(a, b)| near(a) || near(b)) {
                        continue;
                    }
                    let inside = pieces.iter().any(|&(a, b)| {
                        (a < delta && delta < b) || (a < delta - 2.0 * PI && delta - 2.0 * PI < b)
                    });
                    let s = touchdown_state(&h, [v, delta, theta, omega]);
                    assert_eq!(
                        inside,
                        enters_stance(&h, theta, &s),
                        "d = {d}, {protocol:?}, v = {v}, θ = {theta}, θ̇ = {omega}, δ = {delta}: {pieces:?}"
                    );
                }
            }
        }
    }
}
