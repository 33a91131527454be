//! Criterion benchmarks of the gravity-free stance: the sweep quadrature (2.10) and the map (2.20).
//!
//! Parameters are Figure 7's (k = 100, m = 1, η0 = 1.5, β = 1.25) and Figure 11's air spring.

use criterion::{Criterion, criterion_group, criterion_main};
use slip_core::maps::{evaluate, gravity_free};
use slip_core::{
    AirSpring, Dual64, Executor, Hopper, LinearSpring, Params, SpringLaw, sweep_angle,
};
use std::hint::black_box;

fn linear() -> Hopper<LinearSpring> {
    Hopper::new(LinearSpring { k: 100.0 }, Params::new(1.0, 1.5, 1.25)).expect("valid")
}

fn bench_sweep(c: &mut Criterion) {
    let h = linear();
    let air = Hopper::new(AirSpring { c: 10.0 }, Params::new(1.0, 1.25, 1.25)).expect("valid");
    let mut g = c.benchmark_group("sweep_angle");
    g.bench_function("linear v=5 delta=0.3", |b| {
        b.iter(|| sweep_angle::<f64, _>(&h, black_box(5.0), black_box(0.3)))
    });
    g.bench_function("linear v=5 delta sweep", |b| {
        // 64 touchdown angles across the whole range, per iteration.
        let ds: Vec<f64> = (1..=64)
            .map(|i| {
                1.25 - std::f64::consts::FRAC_PI_2 + i as f64 * (std::f64::consts::FRAC_PI_2 / 65.0)
            })
            .collect();
        b.iter(|| {
            ds.iter()
                .map(|&d| sweep_angle::<f64, _>(&h, 5.0, black_box(d)))
                .sum::<f64>()
        })
    });
    let dyn_law = Hopper::new(
        SpringLaw::Linear(LinearSpring { k: 100.0 }),
        Params::new(1.0, 1.5, 1.25),
    )
    .expect("valid");
    g.bench_function("linear via SpringLaw v=5 delta=0.3", |b| {
        b.iter(|| sweep_angle::<f64, _>(&dyn_law, black_box(5.0), black_box(0.3)))
    });
    g.bench_function("air v=5 delta=0.3", |b| {
        b.iter(|| sweep_angle::<f64, _>(&air, black_box(5.0), black_box(0.3)))
    });
    g.bench_function("linear with derivative", |b| {
        b.iter(|| {
            sweep_angle::<Dual64, _>(
                &h,
                Dual64::from_re(black_box(5.0)),
                Dual64::from_re(black_box(0.3)).derivative(),
            )
        })
    });
    g.finish();
}

fn bench_map(c: &mut Criterion) {
    let h = linear();
    c.bench_function("return_map linear v=5 delta=0.3", |b| {
        b.iter(|| gravity_free::return_map::<f64, _>(&h, black_box(5.0), black_box(0.3)))
    });
}

fn bench_batch(c: &mut Criterion) {
    let h = Hopper::new(
        SpringLaw::Linear(LinearSpring { k: 100.0 }),
        Params::new(1.0, 1.5, 1.25),
    )
    .expect("valid");
    let n = 16_384;
    let v = vec![5.0; n];
    let d = vec![0.3; n];
    let mut out = vec![0.0; n];
    let mut g = c.benchmark_group("batch");
    g.throughput(criterion::Throughput::Elements(n as u64));
    for threads in [1, 2] {
        let exec = Executor::new(Some(threads)).expect("pool");
        g.bench_function(format!("sweep {n} points, {threads} threads"), |b| {
            b.iter(|| evaluate::sweep_batch(&h, &v, &d, &exec, &mut out, None))
        });
    }
    g.finish();
}

criterion_group!(benches, bench_sweep, bench_map, bench_batch);
criterion_main!(benches);
