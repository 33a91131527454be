//! Properties of the gravity-free map through the public API of slip-core.

use slip_core::maps::evaluate::{Stage, StepColumns, gravity_free_batch};
use slip_core::maps::gravity_free;
use slip_core::numerics::roots::newton_bracketed;
use slip_core::{
    AirSpring, Dual64, Executor, Hopper, LinearSpring, Params, SpringLaw, Status, sweep_angle,
};
use std::f64::consts::{FRAC_PI_2, PI};

fn fig7() -> Hopper<LinearSpring> {
    Hopper::new(LinearSpring { k: 100.0 }, Params::new(1.0, 1.5, 1.25)).expect("valid")
}

/// The smaller root of Δψ(v, δ) = π − 2β on (0, δ_peak): the stable branch of Figure 8(a).
fn stable_fixed_point(h: &Hopper<LinearSpring>, v: f64) -> f64 {
    let beta = h.params().beta;
    let target = PI - 2.0 * beta;
    let f = |d: f64| {
        let r: Dual64 = sweep_angle(h, Dual64::from_re(v), Dual64::from_re(d).derivative());
        (r.re - target, r.eps)
    };
    // Δψ rises through the target once below its maximum; bracket on a grid.
    let grid: Vec<f64> = (1..400).map(|i| beta * i as f64 / 400.0).collect();
    let i = grid
        .windows(2)
        .position(|w| f(w[0]).0 < 0.0 && f(w[1]).0 >= 0.0)
        .expect("a fixed point");
    newton_bracketed(f, grid[i], grid[i + 1], 0.5 * (grid[i] + grid[i + 1]))
}

#[test]
fn fixed_points_have_symmetric_stance_and_are_fixed() {
    let h = fig7();
    for &v in &[4.5, 5.0, 5.5] {
        let d = stable_fixed_point(&h, v);
        let step = gravity_free::return_map(&h, v, d);
        assert_eq!(step.status, Status::Ok);
        assert!((step.delta - d).abs() < 1e-13, "{v}: {} vs {d}", step.delta);
        assert!((step.liftoff.delta_lo - d).abs() < 1e-13);
        // Liftoff at the touchdown height: v_LO = v.
        assert!((step.liftoff.v_lo - v).abs() < 1e-13);
    }
}

#[test]
fn sweep_is_positive_inside_the_range_and_below_pi() {
    for law in [
        SpringLaw::Linear(LinearSpring { k: 100.0 }),
        SpringLaw::Air(AirSpring { c: 10.0 }),
    ] {
        let h = Hopper::new(law, Params::new(1.0, 1.5, 1.25)).expect("valid");
        for &v in &[0.5, 3.0, 8.0, 40.0] {
            for i in 1..200 {
                let d = 1.25 - FRAC_PI_2 + FRAC_PI_2 * i as f64 / 200.0;
                let s: f64 = sweep_angle(&h, v, d);
                assert!(s > 0.0 && s < PI, "{v} {d} {s}");
            }
        }
    }
}

/// Owned output columns for a batch of `n` steps.
struct Columns {
    status: Vec<i8>,
    v: Vec<f64>,
    delta: Vec<f64>,
    v_lo: Vec<f64>,
    delta_lo: Vec<f64>,
    sweep: Vec<f64>,
}

impl Columns {
    fn new(n: usize) -> Self {
        Self {
            status: vec![0; n],
            v: vec![0.0; n],
            delta: vec![0.0; n],
            v_lo: vec![0.0; n],
            delta_lo: vec![0.0; n],
            sweep: vec![0.0; n],
        }
    }

    fn view(&mut self) -> StepColumns<'_> {
        StepColumns {
            status: &mut self.status,
            v: &mut self.v,
            delta: &mut self.delta,
            v_lo: &mut self.v_lo,
            delta_lo: &mut self.delta_lo,
            sweep: &mut self.sweep,
            ddelta: None,
            dsweep: None,
        }
    }
}

#[test]
fn batch_equals_pointwise_and_marks_bad_points() {
    let h = Hopper::new(
        SpringLaw::Linear(LinearSpring { k: 100.0 }),
        Params::new(1.0, 1.5, 1.25),
    )
    .expect("valid");
    let v = vec![5.0, 5.0, f64::NAN, 6.0];
    let d = vec![0.3, 2.0, 0.3, 0.62];
    let mut cols = Columns::new(4);
    let exec = Executor::new(Some(2)).expect("pool");
    gravity_free_batch(&h, Stage::Return, &v, &d, &exec, &mut cols.view()).expect("valid inputs");
    assert_eq!(cols.status[0], 0);
    assert_eq!(cols.delta[0], gravity_free::return_map(&h, 5.0, 0.3).delta);
    assert_eq!(cols.status[1], Status::TouchdownOutOfRange.code());
    assert_eq!(cols.status[2], Status::NanInput.code());
    assert!(cols.delta[1].is_nan() && cols.delta[2].is_nan());
    // v ≤ 0 is an input error, not a status.
    let mut one = Columns::new(1);
    let err = gravity_free_batch(&h, Stage::Return, &[-1.0], &[0.3], &exec, &mut one.view());
    assert!(err.is_err());
}
