//! The exact stance with gravity for the hip at the centre of mass (d = 0): (2.6), with the
//! ballistic flight (2.5) in closed form.
//!
//! Stance is integrated in foot-centred Cartesian coordinates (SPEC §5): with ρ = √(x² + y²),
//! m ẍ = −V′(ρ) x/ρ and m ÿ = −V′(ρ) y/ρ − m g, a right-hand side with no trigonometry and no 1/ζ
//! singularity. The stance ends when the leg is back at rest length while extending (ρ = η0
//! rising, also for the air spring, whose force is not zero there); it fails when the centre of
//! mass reaches the ground (y = 0: ψ leaves (−π/2, π/2)) or when the integrator's bounds are hit.

use crate::hopper::Hopper;
use crate::ode::{Direction, Event, Limits, Observation, OdeError, State, Tolerances, solve};
use crate::spring::Spring;
use crate::status::Status;
use std::f64::consts::FRAC_PI_2;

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
    State::<4>::new(
        -eta0 * beta.cos(),
        eta0 * beta.sin(),
        v * delta.cos(),
        -v * delta.sin(),
    )
}

/// The stance of (2.6) from touchdown (v, δ) to liftoff.
pub fn stance_map<S: Spring>(
    hopper: &Hopper<S>,
    v: f64,
    delta: f64,
    opts: &StanceOptions,
) -> ExactLiftoff {
    let p = *hopper.params();
    let spring = hopper.spring();
    let undefined = |status, error| ExactLiftoff {
        status,
        t: f64::NAN,
        state: State::<4>::repeat(f64::NAN),
        v_lo: f64::NAN,
        delta_lo: f64::NAN,
        sweep: f64::NAN,
        error,
    };
    if v.is_nan() || delta.is_nan() {
        return undefined(Status::NanInput, None);
    }
    if !(delta > p.beta - FRAC_PI_2 && delta < p.beta) {
        return undefined(Status::TouchdownOutOfRange, None);
    }
    let (m, eta0, g) = (p.m, p.eta0, p.g);
    let rhs = |_t: f64, s: &State<4>| {
        let rho = (s[0] * s[0] + s[1] * s[1]).sqrt();
        // −V′(ρ)/(m ρ): the radial spring force per unit mass and length
        let f = -spring.dpotential(rho, eta0 - rho, eta0) / (m * rho);
        State::<4>::new(s[2], s[3], f * s[0], f * s[1] - g)
    };
    let leg = |_t: f64, s: &State<4>| (s[0] * s[0] + s[1] * s[1]).sqrt() - eta0;
    let ground = |_t: f64, s: &State<4>| s[1];
    let events = [
        Event {
            g: &leg,
            direction: Direction::Rising,
            terminal: true,
            // ρ − η0 at touchdown is zero up to the rounding of ρ.
            start_zero: 8.0 * f64::EPSILON * eta0,
        },
        Event {
            g: &ground,
            direction: Direction::Falling,
            terminal: true,
            start_zero: 0.0,
        },
    ];
    let start = touchdown_state(eta0, p.beta, v, delta);
    let t_end = stance_time_bound(eta0, g, v, opts.max_crossings);
    let sol = solve(
        rhs,
        0.0,
        start,
        t_end,
        opts.tol,
        opts.limits,
        None,
        &events,
        &mut |_: Observation<'_, 4>| {},
    );
    let sol = match sol {
        Ok(sol) => sol,
        Err(e) => return undefined(Status::NoLiftoff, Some(e)),
    };
    let Some(hit) = sol.event else {
        return undefined(Status::NoLiftoff, None);
    };
    if hit.index == 1 {
        return undefined(Status::Fall, None);
    }
    let s = hit.y;
    let psi_lo = s[0].atan2(s[1]);
    let status = if s[2] <= 0.0 {
        Status::Reversal
    } else {
        Status::Ok
    };
    ExactLiftoff {
        status,
        t: hit.t,
        state: s,
        v_lo: s[2].hypot(s[3]),
        delta_lo: s[3].atan2(s[2]),
        sweep: psi_lo - (p.beta - FRAC_PI_2),
        error: None,
    }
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
    let liftoff = stance_map(hopper, v, delta, opts);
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
    let s = liftoff.state;
    let (y_lo, vx, vy) = (s[1], s[2], s[3]);
    let y_td = p.eta0 * p.beta.sin();
    let g = p.g;
    // Vertical speed at the touchdown height on the way down, and the flight time.
    let (vy_td, t_flight) = if g > 0.0 {
        let disc = vy * vy + 2.0 * g * (y_lo - y_td);
        if disc < 0.0 || (y_lo < y_td && vy <= 0.0) {
            return undefined(Status::Stumble, liftoff);
        }
        let w = disc.sqrt();
        (-w, (vy + w) / g)
    } else {
        if !(vy < 0.0 && y_lo >= y_td) {
            return undefined(Status::Stumble, liftoff);
        }
        (vy, (y_lo - y_td) / -vy)
    };
    ExactStep {
        status: Status::Ok,
        v: vx.hypot(vy_td),
        delta: (-vy_td).atan2(vx),
        t_flight,
        liftoff,
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::hopper::Params;
    use crate::spring::LinearSpring;

    fn hopper(k: f64, beta: f64) -> Hopper<LinearSpring> {
        Hopper::new(LinearSpring { k }, Params::new(1.0, 1.5, beta)).unwrap()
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
            crate::spring::AirSpring { c: 2402.0 },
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
