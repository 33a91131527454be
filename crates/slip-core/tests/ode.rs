//! The Dormand–Prince integrator against problems with closed-form solutions and event times.

use slip_core::numerics::ode::{
    Direction, Event, Limits, Observation, OdeError, State, Tolerances, solve,
};
use std::f64::consts::PI;

const TIGHT: Tolerances = Tolerances {
    rtol: 1e-12,
    atol: 1e-12,
};

fn no_observer<const N: usize>() -> impl FnMut(Observation<'_, N>) {
    |_| {}
}

fn oscillator(_t: f64, y: &State<2>) -> State<2> {
    State::<2>::new(y[1], -y[0])
}

#[test]
fn harmonic_oscillator_to_tolerance() {
    let y0 = State::<2>::new(1.0, 0.0);
    let sol = solve(
        oscillator,
        0.0,
        y0,
        10.0,
        TIGHT,
        Limits::default(),
        None,
        &[],
        &mut no_observer(),
    )
    .unwrap();
    assert_eq!(sol.t, 10.0);
    assert!((sol.y[0] - 10f64.cos()).abs() < 1e-10, "{}", sol.y[0]);
    assert!((sol.y[1] + 10f64.sin()).abs() < 1e-10);
    let s = sol.stats;
    // one evaluation for f(y0), one in hinit, six per step attempted (FSAL)
    assert_eq!(s.evaluations, 2 + 6 * (s.accepted + s.rejected));
}

#[test]
fn work_scales_like_a_fifth_order_method() {
    // Steps ∝ tol^(−1/5): 1e5 times tighter tolerance costs about ten times the steps.
    let y0 = State::<2>::new(1.0, 0.0);
    let steps = |tol: f64| {
        let tol = Tolerances {
            rtol: tol,
            atol: tol,
        };
        solve(
            oscillator,
            0.0,
            y0,
            20.0,
            tol,
            Limits::default(),
            None,
            &[],
            &mut no_observer(),
        )
        .unwrap()
        .stats
        .accepted as f64
    };
    let ratio = steps(1e-12) / steps(1e-7);
    assert!((7.0..14.0).contains(&ratio), "ratio {ratio}");
}

#[test]
fn global_error_of_fixed_steps_is_fifth_order() {
    // With h_max = h and a loose tolerance every step has the same size: error ∝ h⁵.
    let y0 = State::<2>::new(1.0, 0.0);
    let err = |h: f64| {
        let limits = Limits {
            h_max: h,
            ..Limits::default()
        };
        let loose = Tolerances {
            rtol: 1.0,
            atol: 1.0,
        };
        let sol = solve(
            oscillator,
            0.0,
            y0,
            2.0,
            loose,
            limits,
            Some(h),
            &[],
            &mut no_observer(),
        )
        .unwrap();
        (sol.y[0] - 2f64.cos()).abs()
    };
    let order = (err(0.04) / err(0.02)).log2();
    assert!((4.7..5.6).contains(&order), "observed order {order}");
}

#[test]
fn dense_output_is_fourth_order_between_steps() {
    let y0 = State::<2>::new(1.0, 0.0);
    let mut worst: f64 = 0.0;
    let mut obs = |o: Observation<'_, 2>| {
        if let Observation::Step(d) = o {
            for k in 1..10 {
                let t = d.t0 + (d.t1 - d.t0) * k as f64 / 10.0;
                worst = worst.max((d.eval(t)[0] - t.cos()).abs());
            }
        }
    };
    let tol = Tolerances {
        rtol: 1e-9,
        atol: 1e-9,
    };
    solve(
        oscillator,
        0.0,
        y0,
        10.0,
        tol,
        Limits::default(),
        None,
        &[],
        &mut obs,
    )
    .unwrap();
    assert!(worst < 1e-7, "{worst}");
}

// Events, closed-form landings, Kepler and the bounds: the cases both methods pass.
include!("common/events.rs");
