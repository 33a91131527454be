// Event and accuracy cases shared by the tests of both methods: each including file defines
// `solve` (the method under test), `TIGHT` and `no_observer`.

#[test]
fn projectile_lands_at_the_closed_form_time() {
    // (x, y, vx, vy) under gravity; the event y = 0 while falling.
    let g = 9.81;
    let (y0, vy0) = (1.5, 4.0);
    let rhs = |_t: f64, s: &State<4>| State::<4>::new(s[2], s[3], 0.0, -g);
    let ground = |_t: f64, s: &State<4>| s[1];
    let events = [Event {
        g: &ground,
        direction: Direction::Falling,
        terminal: true,
        start_zero: 0.0,
    }];
    let start = State::<4>::new(0.0, y0, 3.0, vy0);
    let sol = solve(
        rhs,
        0.0,
        start,
        10.0,
        TIGHT,
        Limits::default(),
        None,
        &events,
        &mut no_observer(),
    )
    .unwrap();
    let exact = (vy0 + (vy0 * vy0 + 2.0 * g * y0).sqrt()) / g;
    let hit = sol.event.expect("lands");
    // The solution is a polynomial the method and its dense output integrate exactly, so the
    // event time is exact up to the root solve's few ulps.
    assert!(
        (hit.t - exact).abs() <= 8.0 * f64::EPSILON * exact,
        "{} vs {exact}",
        hit.t
    );
    assert!(hit.y[1].abs() < 1e-13);
    assert!((hit.y[0] - 3.0 * exact).abs() < 1e-12);
    assert_eq!(sol.t, hit.t);
}

#[test]
fn kepler_orbit_keeps_its_energy_and_period() {
    // Eccentric orbit (e = 0.6), one period 2π for a = 1, μ = 1.
    let rhs = |_t: f64, s: &State<4>| {
        let r3 = (s[0] * s[0] + s[1] * s[1]).powf(1.5);
        State::<4>::new(s[2], s[3], -s[0] / r3, -s[1] / r3)
    };
    let e = 0.6;
    let start = State::<4>::new(1.0 - e, 0.0, 0.0, ((1.0 + e) / (1.0 - e)).sqrt());
    let energy =
        |s: &State<4>| 0.5 * (s[2] * s[2] + s[3] * s[3]) - 1.0 / (s[0] * s[0] + s[1] * s[1]).sqrt();
    let sol = solve(
        rhs,
        0.0,
        start,
        2.0 * PI,
        TIGHT,
        Limits::default(),
        None,
        &[],
        &mut no_observer(),
    )
    .unwrap();
    assert!((energy(&sol.y) - energy(&start)).abs() < 1e-10);
    assert!((sol.y - start).norm() < 1e-8, "{}", (sol.y - start).norm());
}

#[test]
fn event_that_is_zero_at_the_start_is_skipped() {
    // y = sin t from t = 0: the root at t = 0 is the start of the phase; the next is π.
    let rhs = |_t: f64, s: &State<2>| State::<2>::new(s[1], -s[0]);
    let g = |_t: f64, s: &State<2>| s[0];
    let events = [Event {
        g: &g,
        direction: Direction::Either,
        terminal: true,
        start_zero: 0.0,
    }];
    let sol = solve(
        rhs,
        0.0,
        State::<2>::new(0.0, 1.0),
        10.0,
        TIGHT,
        Limits::default(),
        None,
        &events,
        &mut no_observer(),
    )
    .unwrap();
    assert!((sol.t - PI).abs() < 1e-12, "{}", sol.t);
}

#[test]
fn a_crossing_hidden_between_a_zero_start_and_the_first_sample_is_found() {
    // y = t (t − 0.05): zero at the start, negative until 0.05, then rising through zero, all
    // before the first of the step's samples (t = 1/8).
    let rhs = |t: f64, _s: &State<1>| State::<1>::new(2.0 * t - 0.05);
    let g = |_t: f64, s: &State<1>| s[0];
    let events = [Event {
        g: &g,
        direction: Direction::Rising,
        terminal: true,
        start_zero: 0.0,
    }];
    let sol = solve(
        rhs,
        0.0,
        State::<1>::new(0.0),
        1.0,
        TIGHT,
        Limits::default(),
        Some(1.0),
        &events,
        &mut no_observer(),
    )
    .unwrap();
    assert!((sol.t - 0.05).abs() < 1e-15, "{}", sol.t);
}

#[test]
fn two_sign_changes_inside_one_step_give_the_earlier() {
    // y′ = 1 is integrated in one step over [0, 1]; g = (y − 0.3)(y − 0.7) is positive at both
    // ends of that step, so only sampling inside the step sees the crossings.
    let rhs = |_t: f64, _s: &State<1>| State::<1>::new(1.0);
    let g = |_t: f64, s: &State<1>| (s[0] - 0.3) * (s[0] - 0.7);
    let events = [Event {
        g: &g,
        direction: Direction::Either,
        terminal: true,
        start_zero: 0.0,
    }];
    let mut steps = 0;
    let mut obs = |o: Observation<'_, 1>| {
        if let Observation::Step(_) = o {
            steps += 1;
        }
    };
    let sol = solve(
        rhs,
        0.0,
        State::<1>::new(0.0),
        1.0,
        TIGHT,
        Limits::default(),
        Some(1.0),
        &events,
        &mut obs,
    )
    .unwrap();
    assert_eq!(steps, 1);
    assert!((sol.t - 0.3).abs() <= 4.0 * f64::EPSILON, "{}", sol.t);
    // Direction decides: the rising crossing is the later one.
    let rising = [Event {
        g: &g,
        direction: Direction::Rising,
        terminal: true,
        start_zero: 0.0,
    }];
    let sol = solve(
        rhs,
        0.0,
        State::<1>::new(0.0),
        1.0,
        TIGHT,
        Limits::default(),
        Some(1.0),
        &rising,
        &mut no_observer(),
    )
    .unwrap();
    assert!((sol.t - 0.7).abs() <= 4.0 * f64::EPSILON, "{}", sol.t);
}

/// Fly y′ = v, v′ = −g from y0 with upward speed vy in one large step, with the event y = 0
/// rising; the apex is at y0 + vy²/(2g).
fn fly_once(y0: f64, vy: f64) -> Option<f64> {
    let g0 = 9.81;
    let rhs = |_t: f64, s: &State<2>| State::<2>::new(s[1], -g0);
    let g = |_t: f64, s: &State<2>| s[0];
    let events = [Event {
        g: &g,
        direction: Direction::Rising,
        terminal: true,
        start_zero: 0.0,
    }];
    let loose = Tolerances {
        rtol: 1e-3,
        atol: 1e-3,
    };
    let sol = solve(
        rhs,
        0.0,
        State::<2>::new(y0, vy),
        2.0,
        loose,
        Limits::default(),
        Some(2.0),
        &events,
        &mut no_observer(),
    )
    .expect("a polynomial flight integrates");
    sol.event.map(|hit| hit.t)
}

#[test]
fn near_grazing_crossings_inside_one_step_are_found() {
    // The apex rises 1e-9 above the event height: the two crossings are 2.9e-5 apart inside a
    // step of 2 s, between two samples; the dip search finds the first.
    let (g0, vy, above): (f64, f64, f64) = (9.81, 3.0, 1e-9);
    let y0 = -(vy * vy / (2.0 * g0) - above);
    let t1 = (vy - (2.0 * g0 * above).sqrt()) / g0;
    let t = fly_once(y0, vy).expect("the near-grazing crossing");
    // The crossing's slope is only √(2 g · 1e-9) = 1.4e-4, so each rounding of y (~1e-16) moves
    // it by ~1e-12: the dense output's few roundings (seven terms for DOP853) and those of y0
    // and t1 add up to a few 1e-11.
    assert!((t - t1).abs() < 4e-11, "{t} vs {t1}");
}

#[test]
fn an_apex_just_below_the_event_height_fires_nothing() {
    let (g0, vy) = (9.81, 3.0);
    assert_eq!(fly_once(-(vy * vy / (2.0 * g0) + 1e-9), vy), None);
}

#[test]
fn non_terminal_events_are_reported_and_integration_goes_on() {
    let rhs = |_t: f64, s: &State<2>| State::<2>::new(s[1], -s[0]);
    let g = |_t: f64, s: &State<2>| s[0];
    let events = [Event {
        g: &g,
        direction: Direction::Either,
        terminal: false,
        start_zero: 0.0,
    }];
    let mut times = Vec::new();
    let mut obs = |o: Observation<'_, 2>| {
        if let Observation::Event(hit) = o {
            times.push(hit.t);
        }
    };
    let sol = solve(
        rhs,
        0.0,
        State::<2>::new(1.0, 0.0),
        10.0,
        TIGHT,
        Limits::default(),
        None,
        &events,
        &mut obs,
    )
    .unwrap();
    assert_eq!(sol.t, 10.0);
    let expected = [PI / 2.0, 1.5 * PI, 2.5 * PI];
    assert_eq!(times.len(), 3);
    for (t, e) in times.iter().zip(expected) {
        assert!((t - e).abs() < 1e-11, "{t} vs {e}");
    }
}

#[test]
fn bounds_are_errors_not_hangs() {
    let y0 = State::<2>::new(1.0, 0.0);
    let few = Limits {
        max_steps: 5,
        ..Limits::default()
    };
    let r = solve(
        oscillator,
        0.0,
        y0,
        100.0,
        TIGHT,
        few,
        None,
        &[],
        &mut no_observer(),
    );
    assert!(matches!(
        r,
        Err(OdeError::TooManySteps { max_steps: 5, .. })
    ));
    // A stiff problem drives an explicit method's step below a bound.
    let stiff = |t: f64, s: &State<1>| State::<1>::new(-1e9 * (s[0] - t.cos()));
    let limits = Limits {
        h_min: 1e-6,
        ..Limits::default()
    };
    let r = solve(
        stiff,
        0.0,
        State::<1>::new(0.0),
        1.0,
        TIGHT,
        limits,
        None,
        &[],
        &mut no_observer(),
    );
    assert!(matches!(r, Err(OdeError::StepTooSmall { .. })), "{r:?}");
    // A right-hand side that blows up is rejected down to the bound as well.
    let blow = |_t: f64, s: &State<1>| State::<1>::new(s[0] * s[0]);
    let r = solve(
        blow,
        0.0,
        State::<1>::new(1.0),
        2.0,
        TIGHT,
        Limits::default(),
        None,
        &[],
        &mut no_observer(),
    );
    assert!(r.is_err());
}
