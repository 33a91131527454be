//! The exact maps on hostile inputs: touchdowns within rounding of both ends of the touchdown
//! range, the same hopper in other units, and extreme constants.

#![allow(clippy::unwrap_used)] // test helpers, outside #[test] functions

use slip_core::model::gravity::{self, Entry, GRAZING};
use slip_core::model::hopper::Protocol;
use slip_core::model::hybrid::StanceOptions;
use slip_core::model::pitch::{self, Touchdown};
use slip_core::numerics::ode::{
    Measure, Method, Observation, Plain, State, Tolerances, solve_measured,
};
use slip_core::{AirSpring, Hopper, LinearSpring, Params, Status};
use std::f64::consts::FRAC_PI_2;

fn figure7() -> Hopper<LinearSpring> {
    Hopper::new(LinearSpring { k: 100.0 }, Params::new(1.0, 1.5, 1.25)).unwrap()
}

fn figure5(d: f64, inertia: f64, protocol: Protocol) -> Hopper<LinearSpring> {
    let p = Params {
        d,
        inertia: Some(inertia),
        protocol,
        ..Params::new(1.0, 1.5, 1.0)
    };
    Hopper::new(LinearSpring { k: 100.0 }, p).unwrap()
}

fn td(v: f64, delta: f64, theta: f64, omega: f64) -> Touchdown {
    Touchdown {
        v,
        delta,
        theta,
        omega,
    }
}

/// A state held relative to (3, −2): the measure adds it back.
struct Shifted;

impl Measure<2> for Shifted {
    fn size(&self, y: &State<2>) -> State<2> {
        y + State::<2>::new(3.0, -2.0)
    }

    fn error(&self, e: &State<2>) -> State<2> {
        *e
    }
}

#[test]
fn a_measured_displacement_takes_the_steps_of_the_state_it_displaces() {
    // y″ = −y from (3, −2) + (1, 0), integrated as the absolute state and as the displacement
    // from (3, −2), whose right-hand side is the same shifted: the error control measures both
    // alike, so the steps are the same and the states agree to rounding.
    let tol = Tolerances {
        rtol: 1e-9,
        atol: 1e-12,
    };
    let limits = slip_core::numerics::ode::Limits::default();
    let run = |shift: bool| {
        let c = State::<2>::new(3.0, -2.0);
        let (y0, offset) = if shift {
            (State::<2>::new(1.0, 0.0), c)
        } else {
            (State::<2>::new(4.0, -2.0), State::<2>::zeros())
        };
        let f = move |_t: f64, y: &State<2>| {
            let a = y + offset - c;
            State::<2>::new(a[1], -a[0])
        };
        let mut none = |_: Observation<'_, 2>| {};
        if shift {
            solve_measured(
                Method::Dop853,
                false,
                f,
                0.0,
                y0,
                5.0,
                tol,
                &Shifted,
                limits,
                None,
                &[],
                &mut none,
            )
        } else {
            solve_measured(
                Method::Dop853,
                false,
                f,
                0.0,
                y0,
                5.0,
                tol,
                &Plain,
                limits,
                None,
                &[],
                &mut none,
            )
        }
        .unwrap()
    };
    let (abs, rel) = (run(false), run(true));
    assert_eq!(abs.stats, rel.stats);
    let back = rel.y + State::<2>::new(3.0, -2.0);
    assert!((back - abs.y).norm() < 1e-14, "{back} {}", abs.y);
}

#[test]
fn glancing_stances_lift_off_where_the_parabola_leaves_the_leg_circle() {
    let h = figure7();
    let opts = StanceOptions::default();
    let (v, p) = (5.0, *h.params());
    let lo = p.beta - FRAC_PI_2;
    // Short stance, spring force negligible: Δψ → 2 v² e / (v² − g η0 sin β).
    let slope = 2.0 * v * v / (v * v - p.g * p.eta0 * p.beta.sin());
    for e in [3e-15, 1e-13, 1e-11, 1e-9, 1e-7] {
        let delta = lo + e;
        assert_eq!(gravity::entry(p.beta, delta), Entry::Grazing);
        let step = gravity::return_map(&h, v, delta, &opts);
        assert_eq!(step.status, Status::Ok, "{e:e}");
        assert!(
            step.liftoff.evaluations <= 200,
            "{}",
            step.liftoff.evaluations
        );
        // e to full precision: δ − lo is exact (Sterbenz), lo = β − fl(π/2) − err rounded, and
        // fl(π/2) = π/2 − 6.1e-17.
        let (_, err) = slip_core::numerics::eft::two_sum(p.beta, -FRAC_PI_2);
        let exact_e = (delta - lo) - err + 6.123_233_995_736_766e-17;
        let sweep = step.liftoff.sweep;
        assert!(
            (sweep / (slope * exact_e) - 1.0).abs() < 1e-6,
            "{e:e}: {sweep:e}"
        );
        assert!((step.v - v).abs() < 1e-13 * v);
    }
}

#[test]
fn the_map_is_continuous_where_the_touchdown_chart_takes_over() {
    // The two stance systems integrate the same equations under the same error measure: on
    // either side of the switch (cos(β − δ) = GRAZING) the results agree to the tolerance.
    let opts = StanceOptions::default();
    for (h, v) in [(figure7(), 3.0), (figure7(), 5.0), (figure7(), 8.0)] {
        let beta = h.params().beta;
        let switch = beta - GRAZING.acos();
        let (a, b) = (switch - 1e-12, switch + 1e-12);
        assert_eq!(gravity::entry(beta, a), Entry::Grazing);
        assert_eq!(gravity::entry(beta, b), Entry::Ordinary);
        let (sa, sb) = (
            gravity::return_map(&h, v, a, &opts),
            gravity::return_map(&h, v, b, &opts),
        );
        assert_eq!(sa.status, sb.status);
        assert!(
            (sa.liftoff.sweep - sb.liftoff.sweep).abs() < 1e-10,
            "{sa:?} {sb:?}"
        );
        assert!((sa.liftoff.delta_lo - sb.liftoff.delta_lo).abs() < 1e-10);
        assert!((sa.liftoff.t - sb.liftoff.t).abs() < 1e-10 * sb.liftoff.t);
    }
}

#[test]
fn touchdowns_within_rounding_of_the_ends_enter_or_are_out_of_range() {
    // The float test δ > β − π/2 can pass for a velocity that, with β − δ exact, points out of
    // the leg; such a point is outside, never a stance the integrator cannot end.
    let opts = StanceOptions::default();
    let h = figure7();
    let beta = h.params().beta;
    let mut delta = beta - FRAC_PI_2;
    for _ in 0..8 {
        let step = gravity::return_map(&h, 5.0, delta, &opts);
        assert!(
            matches!(step.status, Status::Ok | Status::TouchdownOutOfRange),
            "{delta:e}: {:?}",
            step.status
        );
        let jac = gravity::return_map_jacobian(&h, 5.0, delta, &opts);
        assert_eq!(jac.step.status, step.status);
        delta = delta.next_up();
    }
    let mut delta = beta;
    for _ in 0..8 {
        delta = delta.next_down();
        let step = gravity::return_map(&h, 5.0, delta, &opts);
        assert_eq!(step.status, Status::Reversal, "{delta:e}");
        assert!(step.liftoff.evaluations <= 400);
    }
}

#[test]
fn pitching_stances_near_glancing_lift_off_at_a_small_cost() {
    let opts = StanceOptions::default();
    for (d, inertia, protocol, theta) in [
        (0.015, 2.25e-2, Protocol::Inertial, 0.0),
        (0.015, 2.25e-2, Protocol::Body, 0.05),
        (0.15, 2.25e-4, Protocol::Inertial, 0.0),
    ] {
        let h = figure5(d, inertia, protocol);
        let be = pitch::placement_angle(protocol, 1.0, theta);
        for e in [1e-15, 1e-12, 1e-9, 1e-6] {
            // With θ̇ = 0 the hip moves with the centre of mass: it grazes the leg circle.
            let t = td(7.93, be - FRAC_PI_2 + e, theta, 0.0);
            assert_eq!(pitch::entry(&h, &t), Ok(Entry::Grazing));
            let step = pitch::return_map(&h, &t, &opts);
            assert_eq!(step.status, Status::Ok, "{protocol:?} {e:e}");
            assert!(step.liftoff.evaluations <= 200);
            let jac = pitch::return_map_jacobian(&h, &t, &opts);
            assert_eq!(jac.step.status, Status::Ok);
            assert!(jac.map.iter().all(|x| x.is_finite()));
            assert!((jac.step.next.delta - step.next.delta).abs() < 1e-12);
        }
    }
}

/// Figure 4's hopper (or Figure 5(a)'s body) in units where lengths, times and masses are
/// scaled by `l`, `t` and `m`.
fn scaled_linear(l: f64, t: f64, m: f64, pitching: bool) -> Hopper<LinearSpring> {
    let p = Params {
        m,
        g: 9.81 * l / (t * t),
        d: if pitching { 0.015 * l } else { 0.0 },
        inertia: pitching.then_some(2.25e-2 * m * l * l),
        ..Params::new(m, 1.5 * l, 1.0)
    };
    Hopper::new(
        LinearSpring {
            k: 100.0 * m / (t * t),
        },
        p,
    )
    .unwrap()
}

#[test]
fn powers_of_two_of_the_units_change_nothing() {
    let opts = StanceOptions::default();
    let deltas = [-0.570_796_326_7, -0.3, 0.0, 0.3, 0.6, 0.999_999_99];
    for (l, t, m) in [
        (2f64.powi(30), 2f64.powi(-20), 2f64.powi(600)),
        (2f64.powi(-33), 2f64.powi(37), 2f64.powi(-640)),
    ] {
        let (h1, hs) = (
            scaled_linear(1.0, 1.0, 1.0, false),
            scaled_linear(l, t, m, false),
        );
        for &delta in &deltas {
            let a = gravity::return_map_jacobian(&h1, 8.0, delta, &opts);
            let b = gravity::return_map_jacobian(&hs, 8.0 * l / t, delta, &opts);
            assert_eq!(a.step.status, b.step.status);
            assert_eq!(a.step.liftoff.evaluations, b.step.liftoff.evaluations);
            assert_eq!(a.step.delta.to_bits(), b.step.delta.to_bits());
            assert_eq!((a.step.v * l / t).to_bits(), b.step.v.to_bits());
            // ∂δ′/∂δ is dimensionless, ∂δ′/∂v goes as 1/speed.
            assert_eq!(a.map[(1, 1)].to_bits(), b.map[(1, 1)].to_bits());
            assert_eq!((a.map[(1, 0)] * t / l).to_bits(), b.map[(1, 0)].to_bits());
        }
        let (p1, ps) = (
            scaled_linear(1.0, 1.0, 1.0, true),
            scaled_linear(l, t, m, true),
        );
        for &delta in &deltas {
            let a = pitch::return_map_jacobian(&p1, &td(7.93, delta, 0.01, -0.2), &opts);
            let b =
                pitch::return_map_jacobian(&ps, &td(7.93 * l / t, delta, 0.01, -0.2 / t), &opts);
            assert_eq!(a.step.status, b.step.status);
            assert_eq!(a.step.liftoff.evaluations, b.step.liftoff.evaluations);
            assert_eq!(a.step.next.delta.to_bits(), b.step.next.delta.to_bits());
            assert_eq!(a.step.next.theta.to_bits(), b.step.next.theta.to_bits());
            assert_eq!(
                (a.step.next.omega / t).to_bits(),
                b.step.next.omega.to_bits()
            );
            assert_eq!(a.map[(2, 1)].to_bits(), b.map[(2, 1)].to_bits());
        }
    }
}

#[test]
fn a_defined_step_of_extreme_constants_is_finite() {
    // A denormal stiffness, a tiny mass and speed (and a pitching body of such constants):
    // statuses as the physics has them (the body falls, or flies off), never a NaN with OK.
    let opts = StanceOptions::default();
    for g in [9.81, 1e-80, 0.0] {
        let base = Params {
            g,
            ..Params::new(1e-200, 1.0, 1.0)
        };
        let h = Hopper::new(LinearSpring { k: 5e-324 }, base).unwrap();
        let hp = Hopper::new(
            LinearSpring { k: 5e-324 },
            Params {
                d: 0.01,
                inertia: Some(2e-202),
                ..base
            },
        )
        .unwrap();
        for i in 1..40 {
            let delta = -FRAC_PI_2 + 1.0 + FRAC_PI_2 * i as f64 / 40.0;
            let j = gravity::return_map_jacobian(&h, 1e-30, delta, &opts);
            if j.step.status.is_ok() {
                assert!(j.step.delta.is_finite() && j.map.iter().all(|x| x.is_finite()));
            }
            let j = pitch::return_map_jacobian(&hp, &td(1e-30, delta, 0.0, 0.0), &opts);
            if j.step.status.is_ok() {
                assert!(j.step.next.delta.is_finite() && j.map.iter().all(|x| x.is_finite()));
            }
        }
    }
}

#[test]
fn an_air_spring_at_glancing_contact_pushes_the_stance_short() {
    // The air spring's force is not zero at rest length: it shortens a glancing stance below
    // the chord time, and the touchdown chart resolves it all the same.
    let h = Hopper::new(AirSpring { c: 20.0 }, Params::new(1.0, 1.0, 1.1)).unwrap();
    let opts = StanceOptions::default();
    let lo = 1.1 - FRAC_PI_2;
    for e in [1e-14, 1e-10, 1e-6] {
        let step = gravity::return_map(&h, 5.0, lo + e, &opts);
        assert_eq!(step.status, Status::Ok);
        let chord = 2.0 * e / 5.0;
        assert!(
            step.liftoff.t < chord && step.liftoff.t > 0.3 * chord,
            "{:e}",
            step.liftoff.t
        );
    }
}
