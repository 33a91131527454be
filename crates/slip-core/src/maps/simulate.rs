//! Trajectories: dense samples of the hybrid motion over several strides, with the touchdown
//! and liftoff events (what the paper's Figures 2, 4, 5, 6 and 10 draw).
//!
//! The world frame has the ground at y = 0 and the first foot at x = 0. Stance is integrated
//! ((2.6) or (2.4)) and sampled on the integrator's dense output, evenly in time; flight (2.5)
//! is sampled in closed form. With the gravity-free stance (section 2.1) the stance is the
//! integrable one (g = 0 in stance) and the liftoff state is the mixed approximation's
//! ((2.14)–(2.16)): the trajectory then follows the gravity-free map's strides exactly.

use crate::base::control::Control;
use crate::base::error::Error;
use crate::base::status::Status;
use crate::maps::evaluate::{check_speeds, check_stance_options};
use crate::maps::gravity_free;
use crate::model::gravity::{self, Entry, GrazingPointMass, PointMass, PointStance};
use crate::model::hopper::Hopper;
use crate::model::hybrid::{Charted, StanceOptions, charted_options, integrate, stance_time_bound};
use crate::model::pitch::{self, BodyStance, GrazingBody, PitchingBody, Touchdown};
use crate::model::spring::Spring;
use crate::numerics::ode::{DenseStep, Observation, State};
use std::f64::consts::FRAC_PI_2;

/// The phase of a sample.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
#[repr(u8)]
pub enum Phase {
    /// Ballistic flight (2.5).
    Flight = 0,
    /// Stance on the foot.
    Stance = 1,
}

/// Which stance model a trajectory uses.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum StanceModel {
    /// Integrated with gravity: (2.6) for d = 0, (2.4) for d > 0.
    Gravity,
    /// The gravity-free stance of section 2.1 (d = 0 only).
    GravityFree,
}

/// One sample: time, stride, phase, the world state (x, y, θ, ẋ, ẏ, θ̇) of the centre of mass
/// and the pitch, and the foot's x (NaN in flight).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Sample {
    /// Time since the first touchdown.
    pub t: f64,
    /// Stride number (from 0; a stride is a stance and the flight after it).
    pub stride: u32,
    /// Stance or flight.
    pub phase: Phase,
    /// (x, y, θ, ẋ, ẏ, θ̇), world frame.
    pub state: [f64; 6],
    /// The foot's x in stance, NaN in flight.
    pub foot: f64,
}

/// A touchdown (entering [`Phase::Stance`]) or a liftoff (entering [`Phase::Flight`]).
pub type Transition = Sample;

/// A simulated run.
#[derive(Debug, Clone, PartialEq)]
pub struct Trajectory {
    /// Samples in time order (each phase includes its ends).
    pub samples: Vec<Sample>,
    /// Touchdowns and liftoffs in time order.
    pub events: Vec<Transition>,
    /// The touchdown states met, the first included.
    pub touchdowns: Vec<Touchdown>,
    /// [`Status::Ok`] if every stride was completed; otherwise why the run stopped.
    pub status: Status,
}

struct Run<'a, S: Spring> {
    hopper: &'a Hopper<S>,
    opts: StanceOptions,
    points: usize,
    out: Trajectory,
}

fn sample_steps<const N: usize>(
    steps: &[DenseStep<N>],
    points: usize,
    mut emit: impl FnMut(f64, [f64; 6]),
    lift: impl Fn(&State<N>) -> [f64; 6],
) {
    let (Some(first), Some(last)) = (steps.first(), steps.last()) else {
        return;
    };
    let (t0, t1) = (first.t0, last.t1);
    let mut k = 0;
    for i in 0..points {
        let t = if i + 1 == points {
            t1
        } else {
            t0 + (t1 - t0) * (i as f64 / (points - 1) as f64)
        };
        while k + 1 < steps.len() && steps[k].t1 < t {
            k += 1;
        }
        emit(t, lift(&steps[k].eval(t)));
    }
}

impl<S: Spring> Run<'_, S> {
    fn push(&mut self, t: f64, stride: u32, phase: Phase, state: [f64; 6], foot: f64) {
        let s = sample(t, stride, phase, state, foot);
        self.out.samples.push(s);
    }

    fn event(&mut self, t: f64, stride: u32, phase: Phase, state: [f64; 6], foot: f64) {
        let s = sample(t, stride, phase, state, foot);
        self.out.events.push(s);
    }

    /// Integrates one stance from the chart state `s0` of `sys`, sampling it; returns the
    /// liftoff time and state relative to the foot, or the status that ended it.
    fn stance<Sys: Charted<N>, const N: usize>(
        &mut self,
        sys: &Sys,
        s0: [f64; N],
        v: f64,
        clock: (f64, u32, f64),
    ) -> Result<(f64, [f64; 6]), Status> {
        let (t_start, stride, foot) = clock;
        let p = *self.hopper.params();
        let t_bound = stance_time_bound(p.eta0, p.g, v, self.opts.max_crossings);
        let (t_end, opts) = charted_options(sys, &s0, t_bound, &self.opts);
        let unit = sys.chart().time;
        let mut steps: Vec<DenseStep<N>> = Vec::new();
        let result = integrate(
            sys,
            &State::<N>::from(s0),
            t_end,
            &opts,
            Some(&mut |obs| {
                if let Observation::Step(s) = obs {
                    steps.push(*s);
                }
            }),
        );
        let world = |s: [f64; 6]| {
            let mut w = s;
            w[0] += foot;
            w
        };
        let lift = |s: &State<N>| sys.world(&std::array::from_fn(|i| s[i]));
        let mut emitted = Vec::with_capacity(self.points);
        sample_steps(
            &steps,
            self.points,
            |t, s| emitted.push((t * unit, s)),
            lift,
        );
        for (t, s) in emitted {
            self.push(t_start + t, stride, Phase::Stance, world(s), foot);
        }
        match result {
            Ok(lo) => Ok((lo.t * unit, lift(&lo.y))),
            Err(f) => Err(f.status),
        }
    }

    /// Samples a flight of duration `t_flight` (or to the hip's contact with the ground for a
    /// stumble) from the world liftoff state.
    fn flight(&mut self, t_start: f64, stride: u32, lo: [f64; 6], t_flight: f64) {
        let g = self.hopper.params().g;
        let n = self.points;
        for i in 0..n {
            let t = t_flight * (i as f64 / (n - 1) as f64);
            let s = ballistic(&lo, g, t);
            self.push(t_start + t, stride, Phase::Flight, s, f64::NAN);
        }
    }
}

fn sample(t: f64, stride: u32, phase: Phase, state: [f64; 6], foot: f64) -> Sample {
    Sample {
        t,
        stride,
        phase,
        state,
        foot,
    }
}

/// The flight state (2.5) a time t after the state `lo`.
fn ballistic(lo: &[f64; 6], g: f64, t: f64) -> [f64; 6] {
    [
        lo[0] + lo[3] * t,
        lo[1] + t * (lo[4] - 0.5 * g * t),
        lo[2] + lo[5] * t,
        lo[3],
        lo[4] - g * t,
        lo[5],
    ]
}

/// The time the hip of a flight from `lo` reaches the ground (where a stumble ends the run).
fn hip_ground_time(lo: &[f64; 6], g: f64, d: f64) -> f64 {
    // The hip is at y + d cos θ; its ground contact is bracketed by the COM's y = ±d.
    let (y, vy) = (lo[1], lo[4]);
    let at = |h: f64| {
        if g > 0.0 {
            (vy + (vy * vy + 2.0 * g * (y + h)).max(0.0).sqrt()) / g
        } else if vy < 0.0 {
            (y + h) / -vy
        } else {
            0.0
        }
    };
    let hip = |t: f64| {
        let s = ballistic(lo, g, t);
        s[1] + d * s[2].cos()
    };
    let (mut a, mut b) = (at(-d).max(0.0), at(d));
    if hip(a) <= 0.0 || d == 0.0 {
        return a;
    }
    for _ in 0..200 {
        let m = 0.5 * (a + b);
        if hip(m) > 0.0 {
            a = m;
        } else {
            b = m;
        }
    }
    b
}

/// Most strides of one run.
pub const MAX_STRIDES: usize = 1_000_000;
/// Most samples per phase.
pub const MAX_POINTS: usize = 10_000_000;
/// Most samples per phase times strides: a run holds two phases of samples per stride, 72
/// bytes each, so this bounds it near 1.4 GB.
pub const MAX_SAMPLES: usize = 10_000_000;

/// [`simulate`] with its inputs checked: a finite positive speed, finite angles and rates,
/// 1..=[`MAX_STRIDES`] strides, 2..=[`MAX_POINTS`] points per phase with strides × points at
/// most [`MAX_SAMPLES`], valid tolerances, and the gravity-free stance only for d = 0. A stop
/// asked of `control` is honoured at every stride.
pub fn run<S: Spring>(
    hopper: &Hopper<S>,
    td: Touchdown,
    strides: usize,
    model: StanceModel,
    opts: &StanceOptions,
    points: usize,
    control: &Control,
) -> Result<Trajectory, Error> {
    check_speeds(hopper.params().m, &[td.v])?;
    if td.v.is_nan() {
        return Err(Error::InvalidParameter {
            name: "v",
            value: td.v,
            range: "finite and > 0",
        });
    }
    for (name, x) in [
        ("delta", td.delta),
        ("theta", td.theta),
        ("omega", td.omega),
    ] {
        if !x.is_finite() {
            return Err(Error::InvalidParameter {
                name,
                value: x,
                range: "finite",
            });
        }
    }
    if !(1..=MAX_STRIDES).contains(&strides) {
        return Err(Error::InvalidParameter {
            name: "strides",
            value: strides as f64,
            range: "an integer in [1, 1000000]",
        });
    }
    if !(2..=MAX_POINTS).contains(&points) {
        return Err(Error::InvalidParameter {
            name: "points",
            value: points as f64,
            range: "an integer in [2, 10000000] (samples per phase)",
        });
    }
    if strides.saturating_mul(points) > MAX_SAMPLES {
        return Err(Error::InvalidParameter {
            name: "points",
            value: points as f64,
            range: "such that strides * points <= 10000000 (simulate fewer strides per call)",
        });
    }
    check_stance_options(opts)?;
    if model == StanceModel::GravityFree && hopper.params().d > 0.0 {
        return Err(Error::InvalidInput(
            "the gravity-free stance of section 2.1 needs d = 0; use stance='gravity'",
        ));
    }
    let mut samples = crate::base::memory::with_capacity(2 * strides * points)?;
    let mut run = Run {
        hopper,
        opts: *opts,
        points,
        out: Trajectory {
            samples: Vec::new(),
            events: crate::base::memory::with_capacity(2 * strides)?,
            touchdowns: crate::base::memory::with_capacity(strides + 1)?,
            status: Status::Ok,
        },
    };
    std::mem::swap(&mut run.out.samples, &mut samples);
    run.out.touchdowns.push(td);
    run.out.status = strides_loop(&mut run, td, strides, model, control);
    control.check()?;
    Ok(run.out)
}

/// Simulates `strides` strides from the touchdown state `td` (θ and θ̇ matter for d > 0 only),
/// with `points` samples per phase (at least 2).
pub fn simulate<S: Spring>(
    hopper: &Hopper<S>,
    td: Touchdown,
    strides: usize,
    model: StanceModel,
    opts: &StanceOptions,
    points: usize,
) -> Trajectory {
    let mut run = Run {
        hopper,
        opts: *opts,
        points: points.max(2),
        out: Trajectory {
            samples: Vec::new(),
            events: Vec::new(),
            touchdowns: vec![td],
            status: Status::Ok,
        },
    };
    run.out.status = strides_loop(&mut run, td, strides, model, &Control::new());
    run.out
}

fn strides_loop<S: Spring>(
    run: &mut Run<'_, S>,
    mut td: Touchdown,
    strides: usize,
    model: StanceModel,
    control: &Control,
) -> Status {
    let hopper = run.hopper;
    let p = *hopper.params();
    let pitching = p.d > 0.0;
    let (mut t, mut foot) = (0.0, 0.0);
    for stride in 0..strides as u32 {
        if control.stopped() {
            // The caller sees the stop; the status is not reported.
            return Status::NanInput;
        }
        if [td.v, td.delta, td.theta, td.omega]
            .iter()
            .any(|x| x.is_nan())
        {
            return Status::NanInput;
        }
        // Touchdown: the stance's start relative to the foot.
        let s0: [f64; 6] = if pitching {
            pitch::touchdown_state(hopper, [td.v, td.delta, td.theta, td.omega])
        } else {
            let be = p.beta;
            [
                -p.eta0 * be.cos(),
                p.eta0 * be.sin(),
                0.0,
                td.v * td.delta.cos(),
                -td.v * td.delta.sin(),
                0.0,
            ]
        };
        let entered = if pitching {
            // (A body placed on the ground falls at once in the stance's first step.)
            !matches!(pitch::entry(hopper, &td), Err(Status::TouchdownOutOfRange))
        } else {
            td.delta > p.beta - FRAC_PI_2
                && td.delta < p.beta
                && gravity::entry(p.beta, td.delta) != Entry::Outside
        };
        if !entered {
            return Status::TouchdownOutOfRange;
        }
        let mut world0 = s0;
        world0[0] += foot;
        run.event(t, stride, Phase::Stance, world0, foot);
        let clock = (t, stride, foot);
        let lifted = match (pitching, model) {
            (true, StanceModel::GravityFree) => return Status::NumericalFailure,
            (true, StanceModel::Gravity) => {
                let input = [td.v, td.delta, td.theta, td.omega];
                if pitch::entry(hopper, &td) == Ok(Entry::Grazing) {
                    let sys = GrazingBody::new(hopper, &td);
                    run.stance(&sys, sys.start(hopper, input), td.v, clock)
                } else {
                    let sys = PitchingBody::new(hopper, &td);
                    run.stance(&sys, sys.start(hopper, input), td.v, clock)
                }
            }
            (false, m) => {
                // The integrable stance of section 2.1 has no gravity in stance.
                let g = if m == StanceModel::GravityFree {
                    0.0
                } else {
                    p.g
                };
                if gravity::entry(p.beta, td.delta) == Entry::Grazing {
                    let sys = GrazingPointMass::new(hopper, td.v, g);
                    run.stance(&sys, sys.start(td.v, td.delta), td.v, clock)
                } else {
                    let sys = PointMass::new(hopper, td.v, g);
                    run.stance(&sys, sys.start(td.v, td.delta), td.v, clock)
                }
            }
        };
        let (t_st, mut lo) = match lifted {
            Ok(x) => x,
            Err(status) => return status,
        };
        if model == StanceModel::GravityFree {
            // The mixed approximation's liftoff: at ψ_TD + Δψ on the rest length, with the
            // speed and angle of (2.14)–(2.16).
            let l = gravity_free::stance_map(hopper, td.v, td.delta);
            if !l.status.is_ok() {
                return l.status;
            }
            let psi = p.beta - FRAC_PI_2 + l.sweep;
            lo = [
                p.eta0 * psi.sin(),
                p.eta0 * psi.cos(),
                0.0,
                l.v_lo * l.delta_lo.cos(),
                l.v_lo * l.delta_lo.sin(),
                0.0,
            ];
        }
        t += t_st;
        lo[0] += foot;
        run.event(t, stride, Phase::Flight, lo, f64::NAN);
        if lo[3] <= 0.0 {
            return Status::Reversal;
        }
        // Flight to the next touchdown (the maps' own flight, so the states agree with them).
        let rel: [f64; 6] = {
            let mut r = lo;
            r[0] -= foot;
            r
        };
        let landed = if pitching {
            pitch::flight_from(hopper, &rel, td.v, &run.opts)
        } else {
            let s = [rel[0], rel[1], rel[3], rel[4]];
            crate::model::gravity::flight_from(&s, p.eta0, p.beta, p.g)
                .map(|[v, delta, tf]| {
                    (
                        Touchdown {
                            v,
                            delta,
                            theta: 0.0,
                            omega: 0.0,
                        },
                        tf,
                    )
                })
                .ok_or(Status::Stumble)
        };
        let (next, t_fl) = match landed {
            Ok(x) => x,
            Err(status) => {
                if status == Status::Stumble {
                    let tg = hip_ground_time(&lo, p.g, p.d);
                    run.flight(t, stride, lo, tg);
                }
                return status;
            }
        };
        run.flight(t, stride, lo, t_fl);
        t += t_fl;
        let end = ballistic(&lo, p.g, t_fl);
        // The next foot: ahead of the hip along the placed leg.
        let be = pitch::placement_angle(p.protocol, p.beta, end[2]);
        let hip_x = end[0] - p.d * end[2].sin();
        foot = hip_x + p.eta0 * be.cos();
        td = next;
        run.out.touchdowns.push(td);
    }
    Status::Ok
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::model::gravity;
    use crate::model::hopper::{Params, Protocol};
    use crate::model::spring::LinearSpring;

    fn td(v: f64, delta: f64) -> Touchdown {
        Touchdown {
            v,
            delta,
            theta: 0.0,
            omega: 0.0,
        }
    }

    #[test]
    fn touchdowns_are_the_map_iterates() {
        let h = Hopper::new(LinearSpring { k: 100.0 }, Params::new(1.0, 1.5, 1.0)).unwrap();
        let opts = StanceOptions::default();
        let run = simulate(&h, td(8.0, 0.3), 4, StanceModel::Gravity, &opts, 50);
        assert_eq!(run.status, Status::Ok);
        assert_eq!(run.touchdowns.len(), 5);
        assert_eq!(run.events.len(), 8);
        let (mut v, mut delta) = (8.0, 0.3);
        for t in &run.touchdowns[1..] {
            let step = gravity::return_map(&h, v, delta, &opts);
            (v, delta) = (step.v, step.delta);
            assert!((t.delta - delta).abs() < 1e-13, "{} {delta}", t.delta);
            assert!((t.v - v).abs() < 1e-13);
        }
        // Gravity-free: the mixed approximation's strides.
        let free = simulate(&h, td(8.0, 0.3), 3, StanceModel::GravityFree, &opts, 50);
        assert_eq!(free.status, Status::Ok);
        let mut delta = 0.3;
        for t in &free.touchdowns[1..] {
            delta = gravity_free::return_map(&h, 8.0, delta).delta;
            assert!((t.delta - delta).abs() < 1e-12, "{} {delta}", t.delta);
        }
    }

    #[test]
    fn samples_are_continuous_and_stance_stays_inside_the_leg() {
        let p = Params {
            d: 0.15,
            inertia: Some(2.25e-4),
            protocol: Protocol::Inertial,
            ..Params::new(1.0, 1.5, 1.0)
        };
        let h = Hopper::new(LinearSpring { k: 100.0 }, p).unwrap();
        let run = simulate(
            &h,
            td(8.26, 0.12),
            2,
            StanceModel::Gravity,
            &StanceOptions::default(),
            200,
        );
        for w in run.samples.windows(2) {
            assert!(w[1].t >= w[0].t);
            let dx = (w[1].state[0] - w[0].state[0]).abs();
            assert!(dx < 0.1, "jump {dx} at t = {}", w[0].t);
        }
        for s in run.samples.iter().filter(|s| s.phase == Phase::Stance) {
            let (hx, hy) = (
                s.state[0] - 0.15 * s.state[2].sin() - s.foot,
                s.state[1] + 0.15 * s.state[2].cos(),
            );
            assert!(hx.hypot(hy) <= 1.5 + 1e-9);
        }
    }

    #[test]
    fn a_run_stops_with_the_failure() {
        let h = Hopper::new(LinearSpring { k: 5.0 }, Params::new(1.0, 1.5, 1.0)).unwrap();
        let run = simulate(
            &h,
            td(3.0, 0.3),
            3,
            StanceModel::Gravity,
            &StanceOptions::default(),
            20,
        );
        assert_eq!(run.status, Status::Fall);
        assert!(!run.samples.is_empty());
        let last = run.samples.last().unwrap();
        assert!(last.state[1].abs() < 1e-9, "{last:?}");
    }
}
