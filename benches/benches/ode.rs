//! Criterion benchmarks of the Dormand–Prince integrator on problems with known solutions.

use criterion::{Criterion, criterion_group, criterion_main};
use slip_core::numerics::ode::{Direction, Event, Limits, Observation, State, Tolerances, solve};
use std::hint::black_box;

fn bench_dopri(c: &mut Criterion) {
    let tol = Tolerances {
        rtol: 1e-10,
        atol: 1e-10,
    };
    let oscillator = |_t: f64, y: &State<2>| State::<2>::new(y[1], -y[0]);
    c.bench_function("dopri5 harmonic oscillator, 0..10, rtol 1e-10", |b| {
        b.iter(|| {
            solve(
                oscillator,
                0.0,
                black_box(State::<2>::new(1.0, 0.0)),
                10.0,
                tol,
                Limits::default(),
                None,
                &[],
                &mut |_: Observation<'_, 2>| {},
            )
        })
    });
    let kepler = |_t: f64, s: &State<4>| {
        let r3 = (s[0] * s[0] + s[1] * s[1]).powf(1.5);
        State::<4>::new(s[2], s[3], -s[0] / r3, -s[1] / r3)
    };
    let crossing = |_t: f64, s: &State<4>| s[1];
    let events = [Event {
        g: &crossing,
        direction: Direction::Falling,
        terminal: true,
        start_zero: 0.0,
    }];
    c.bench_function("dopri5 Kepler half orbit to an event, rtol 1e-10", |b| {
        b.iter(|| {
            solve(
                kepler,
                0.0,
                black_box(State::<4>::new(0.4, 0.0, 0.0, 2.0)),
                100.0,
                tol,
                Limits::default(),
                None,
                &events,
                &mut |_: Observation<'_, 4>| {},
            )
        })
    });
}

criterion_group!(benches, bench_dopri);
criterion_main!(benches);
