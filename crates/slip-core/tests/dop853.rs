//! Dormand–Prince 8(5,3) (`DOP853`) against problems with closed-form solutions and event times.

#![allow(clippy::unwrap_used)] // test helpers, outside #[test] functions

use slip_core::numerics::ode::{
    Direction, Event, Limits, Method, Observation, OdeError, Solution, State, Tolerances,
    solve_with,
};
use std::f64::consts::PI;

const TIGHT: Tolerances = Tolerances {
    rtol: 1e-12,
    atol: 1e-12,
};

fn no_observer<const N: usize>() -> impl FnMut(Observation<'_, N>) {
    |_| {}
}

/// The method under test, with its steps observed (so the continuous extension is built).
#[allow(clippy::too_many_arguments)]
fn solve<const N: usize, F: FnMut(f64, &State<N>) -> State<N>>(
    f: F,
    t0: f64,
    y0: State<N>,
    t_end: f64,
    tol: Tolerances,
    limits: Limits,
    h0: Option<f64>,
    events: &[Event<'_, N>],
    observer: &mut dyn FnMut(Observation<'_, N>),
) -> Result<Solution<N>, OdeError> {
    solve_with(
        Method::Dop853,
        true,
        f,
        t0,
        y0,
        t_end,
        tol,
        limits,
        h0,
        events,
        observer,
    )
}

fn oscillator(_t: f64, y: &State<2>) -> State<2> {
    State::<2>::new(y[1], -y[0])
}

fn run_oscillator(tol: Tolerances, limits: Limits, h0: Option<f64>, t_end: f64) -> Solution<2> {
    solve_with(
        Method::Dop853,
        false,
        oscillator,
        0.0,
        State::<2>::new(1.0, 0.0),
        t_end,
        tol,
        limits,
        h0,
        &[],
        &mut no_observer(),
    )
    .unwrap()
}

#[test]
fn harmonic_oscillator_to_tolerance_with_few_steps() {
    let sol = run_oscillator(TIGHT, Limits::default(), None, 10.0);
    assert!((sol.y[0] - 10f64.cos()).abs() < 1e-10, "{}", sol.y[0]);
    assert!((sol.y[1] + 10f64.sin()).abs() < 1e-10);
    let s = sol.stats;
    // f(y0), one in hinit, twelve per attempt; no continuous extension was needed.
    assert_eq!(s.evaluations, 2 + 12 * (s.accepted + s.rejected));
    let dp5 = slip_core::numerics::ode::solve(
        oscillator,
        0.0,
        State::<2>::new(1.0, 0.0),
        10.0,
        TIGHT,
        Limits::default(),
        None,
        &[],
        &mut no_observer(),
    )
    .unwrap();
    assert!(
        s.evaluations * 2 < dp5.stats.evaluations,
        "{s:?} vs {:?}",
        dp5.stats
    );
}

#[test]
fn global_error_of_fixed_steps_is_eighth_order() {
    let loose = Tolerances {
        rtol: 1.0,
        atol: 1.0,
    };
    let err = |h: f64| {
        let limits = Limits {
            h_max: h,
            ..Limits::default()
        };
        (run_oscillator(loose, limits, Some(h), 4.0).y[0] - 4f64.cos()).abs()
    };
    let order = (err(0.4) / err(0.2)).log2();
    assert!((7.6..8.8).contains(&order), "observed order {order}");
}

#[test]
fn dense_output_is_seventh_order_between_steps() {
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
        State::<2>::new(1.0, 0.0),
        10.0,
        tol,
        Limits::default(),
        None,
        &[],
        &mut obs,
    )
    .unwrap();
    assert!(worst < 1e-8, "{worst}");
}

// Events, closed-form landings, Kepler and the bounds: the cases both methods pass.
include!("common/events.rs");
