//! A formula law against the built-in law it equals, per map evaluation: the gravity-free map
//! (2.20) over the touchdown range, its exact derivative, and the exact maps with gravity in
//! stance (point mass, Figure 4's hopper; pitching body, Figure 5(a)'s). Both run in the same
//! process, one after the other; benches/README.md gives the ratios.

use criterion::{Criterion, criterion_group, criterion_main};
use slip_core::maps::gravity_free;
use slip_core::model::gravity;
use slip_core::model::hopper::Protocol;
use slip_core::model::hybrid::StanceOptions;
use slip_core::model::pitch::{self, Touchdown};
use slip_core::numerics::ode::{Method, Tolerances};
use slip_core::{
    AirSpring, AirSpringLls, CustomSpring, Dual64, Hopper, LinearSpring, Params, Spring,
};
use std::f64::consts::FRAC_PI_2;
use std::hint::black_box;

fn formula(src: &str, name: &str, value: f64) -> CustomSpring {
    CustomSpring::new(src, &[(name, value)], false).expect("valid formula")
}

/// 64 touchdown angles across the whole range of β = 1.25.
fn deltas() -> Vec<f64> {
    (1..=64)
        .map(|i| 1.25 - FRAC_PI_2 + f64::from(i) * (FRAC_PI_2 / 65.0))
        .collect()
}

fn gravity_free_pair<A: Spring, B: Spring>(c: &mut Criterion, label: &str, a: A, b: B, p: Params) {
    let (ha, hb) = (
        Hopper::new(a, p).expect("valid"),
        Hopper::new(b, p).expect("valid"),
    );
    let ds = deltas();
    let mut g = c.benchmark_group(format!("gravity-free map, {label}, v=5, 64 deltas"));
    g.bench_function("built-in", |bn| {
        bn.iter(|| {
            ds.iter()
                .map(|&d| gravity_free::return_map::<f64, _>(&ha, 5.0, black_box(d)).delta)
                .sum::<f64>()
        })
    });
    g.bench_function("formula", |bn| {
        bn.iter(|| {
            ds.iter()
                .map(|&d| gravity_free::return_map::<f64, _>(&hb, 5.0, black_box(d)).delta)
                .sum::<f64>()
        })
    });
    let dual = |h: &dyn Fn(f64) -> f64| ds.iter().map(|&d| h(black_box(d))).sum::<f64>();
    let da = |d: f64| derivative(&ha, d);
    let db = |d: f64| derivative(&hb, d);
    g.bench_function("built-in, with dP/ddelta", |bn| bn.iter(|| dual(&da)));
    g.bench_function("formula, with dP/ddelta", |bn| bn.iter(|| dual(&db)));
    g.finish();
}

fn derivative<S: Spring>(h: &Hopper<S>, d: f64) -> f64 {
    gravity_free::return_map::<Dual64, _>(h, Dual64::from(5.0), Dual64::new(d, 1.0))
        .delta
        .eps
}

fn opts() -> StanceOptions {
    StanceOptions {
        tol: Tolerances {
            rtol: 1e-8,
            atol: 1e-8,
        },
        method: Method::Dop853,
        ..StanceOptions::default()
    }
}

fn exact_pair<A: Spring + Clone, B: Spring + Clone>(c: &mut Criterion, label: &str, a: A, b: B) {
    let p = Params::new(1.0, 1.5, 1.0);
    let (ha, hb) = (
        Hopper::new(a, p).expect("valid"),
        Hopper::new(b, p).expect("valid"),
    );
    let o = opts();
    let mut g = c.benchmark_group(format!(
        "exact map d=0, {label}, v=8, delta=0.3, dop853 1e-8"
    ));
    g.bench_function("built-in", |bn| {
        bn.iter(|| gravity::return_map(&ha, black_box(8.0), black_box(0.3), &o))
    });
    g.bench_function("formula", |bn| {
        bn.iter(|| gravity::return_map(&hb, black_box(8.0), black_box(0.3), &o))
    });
    g.bench_function("built-in, with Jacobian", |bn| {
        bn.iter(|| gravity::return_map_jacobian(&ha, black_box(8.0), black_box(0.3), &o))
    });
    g.bench_function("formula, with Jacobian", |bn| {
        bn.iter(|| gravity::return_map_jacobian(&hb, black_box(8.0), black_box(0.3), &o))
    });
    g.finish();
    let pp = Params {
        d: 0.015,
        inertia: Some(2.25e-2),
        protocol: Protocol::Inertial,
        ..p
    };
    let (ha, hb) = (
        Hopper::new(ha.spring().clone(), pp).expect("valid"),
        Hopper::new(hb.spring().clone(), pp).expect("valid"),
    );
    let td = Touchdown {
        v: 7.93,
        delta: 0.147,
        theta: -0.01,
        omega: -0.09,
    };
    let mut g = c.benchmark_group(format!("exact map d>0 Figure 5(a), {label}, dop853 1e-8"));
    g.bench_function("built-in", |bn| {
        bn.iter(|| pitch::return_map(&ha, black_box(&td), &o))
    });
    g.bench_function("formula", |bn| {
        bn.iter(|| pitch::return_map(&hb, black_box(&td), &o))
    });
    g.finish();
}

fn bench_custom(c: &mut Criterion) {
    let lin = Params::new(1.0, 1.5, 1.25);
    let air = Params::new(1.0, 1.25, 1.25);
    gravity_free_pair(
        c,
        "linear k=100",
        LinearSpring { k: 100.0 },
        formula("k/2*(eta-eta0)^2", "k", 100.0),
        lin,
    );
    gravity_free_pair(
        c,
        "air c=10",
        AirSpring { c: 10.0 },
        formula("c/2*(1/eta^2 - 1/eta0^2)", "c", 10.0),
        air,
    );
    gravity_free_pair(
        c,
        "air_lls c=10",
        AirSpringLls { c: 10.0 },
        formula("c/2*(1/eta - 1/eta0)^2", "c", 10.0),
        air,
    );
    exact_pair(
        c,
        "linear k=100",
        LinearSpring { k: 100.0 },
        formula("k/2*(eta-eta0)^2", "k", 100.0),
    );
    exact_pair(
        c,
        "air c=2",
        AirSpring { c: 2.0 },
        formula("c/2*(1/eta^2 - 1/eta0^2)", "c", 2.0),
    );
    exact_pair(
        c,
        "air_lls c=2",
        AirSpringLls { c: 2.0 },
        formula("c/2*(1/eta - 1/eta0)^2", "c", 2.0),
    );
}

criterion_group!(benches, bench_custom);
criterion_main!(benches);
