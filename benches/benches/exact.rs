//! Criterion benchmarks of the exact maps (gravity in stance): the point mass (2.6) at Figure
//! 4's parameters (k = 100, m = 1, η0 = 1.5, β = 1, v = 8) and the pitching body (2.4) at
//! Figure 5(a)'s (d = 0.015, I = 2.25e-2, v = 7.93), for both integrators and tolerances, with
//! and without the Jacobian.

use criterion::{Criterion, criterion_group, criterion_main};
use slip_core::model::gravity;
use slip_core::model::hopper::Protocol;
use slip_core::model::hybrid::StanceOptions;
use slip_core::model::pitch::{self, Touchdown};
use slip_core::numerics::ode::{Method, Tolerances};
use slip_core::{Hopper, LinearSpring, Params};
use std::hint::black_box;

fn opts(tol: f64, method: Method) -> StanceOptions {
    StanceOptions {
        tol: Tolerances {
            rtol: tol,
            atol: tol,
        },
        method,
        ..StanceOptions::default()
    }
}

fn bench_point_mass(c: &mut Criterion) {
    let h = Hopper::new(LinearSpring { k: 100.0 }, Params::new(1.0, 1.5, 1.0)).expect("valid");
    let mut g = c.benchmark_group("exact d=0, v=8, delta=0.3");
    for (name, method) in [("dop853", Method::Dop853), ("dopri5", Method::Dopri5)] {
        for tol in [1e-8, 1e-10] {
            let o = opts(tol, method);
            g.bench_function(format!("{name} rtol=atol={tol:e}"), |b| {
                b.iter(|| gravity::return_map(&h, black_box(8.0), black_box(0.3), &o))
            });
        }
    }
    let o = opts(1e-8, Method::Dop853);
    g.bench_function("dop853 1e-8 with Jacobian", |b| {
        b.iter(|| gravity::return_map_jacobian(&h, black_box(8.0), black_box(0.3), &o))
    });
    g.finish();
}

fn bench_pitching(c: &mut Criterion) {
    let p = Params {
        d: 0.015,
        inertia: Some(2.25e-2),
        protocol: Protocol::Inertial,
        ..Params::new(1.0, 1.5, 1.0)
    };
    let h = Hopper::new(LinearSpring { k: 100.0 }, p).expect("valid");
    let td = Touchdown {
        v: 7.93,
        delta: 0.147,
        theta: -0.01,
        omega: -0.09,
    };
    let mut g = c.benchmark_group("exact d>0 Figure 5(a)");
    for tol in [1e-8, 1e-9, 1e-10] {
        let o = opts(tol, Method::Dop853);
        g.bench_function(format!("dop853 rtol=atol={tol:e}"), |b| {
            b.iter(|| pitch::return_map(&h, black_box(&td), &o))
        });
    }
    let o = opts(1e-8, Method::Dop853);
    g.bench_function("dop853 1e-8 with Jacobian", |b| {
        b.iter(|| pitch::return_map_jacobian(&h, black_box(&td), &o))
    });
    g.finish();
}

criterion_group!(benches, bench_point_mass, bench_pitching);
criterion_main!(benches);
