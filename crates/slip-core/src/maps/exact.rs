//! Batch entry points of the exact maps (gravity in stance): the point mass (d = 0, state
//! (v, δ)) and the pitching body (d > 0, state (v, δ, θ, θ̇)), with or without Jacobians.

use crate::base::batch::Executor;
use crate::base::error::Error;
use crate::base::status::Status;
use crate::maps::evaluate::{Stage, check_angles, check_speeds, check_stance_options};
use crate::model::gravity;
use crate::model::hopper::Hopper;
use crate::model::hybrid::StanceOptions;
use crate::model::pitch::{self, Touchdown};
use crate::model::spring::Spring;
use crate::numerics::ode::OdeError;

/// Points per chunk between progress records (a pitching map with its Jacobian takes about
/// 0.1 ms).
pub const EXACT_CHUNK: usize = 512;

/// The dimension of a hopper's touchdown state: 2 for d = 0, 4 when the body pitches.
pub fn state_dimension<S: Spring>(hopper: &Hopper<S>) -> usize {
    if hopper.params().d > 0.0 { 4 } else { 2 }
}

/// The touchdown states of a batch: θ and θ̇ are given for a pitching hopper only.
#[derive(Debug, Clone, Copy)]
pub struct ExactInputs<'a> {
    /// Speeds.
    pub v: &'a [f64],
    /// Angles below the horizontal.
    pub delta: &'a [f64],
    /// Pitch angles (pitching hoppers).
    pub theta: Option<&'a [f64]>,
    /// Pitch rates (pitching hoppers).
    pub omega: Option<&'a [f64]>,
}

/// One evaluated exact step.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ExactRecord {
    /// [`Status`] code.
    pub status: i8,
    /// Next touchdown state (v, δ, θ, θ̇); θ and θ̇ NaN for d = 0.
    pub next: [f64; 4],
    /// Liftoff speed, angle and sweep.
    pub liftoff: [f64; 3],
    /// Stance and flight durations.
    pub times: [f64; 2],
    /// ∂next/∂state, row-major D × D (D = 2 or 4), when asked for.
    pub jacobian: [f64; 16],
    /// ∂liftoff/∂state, row-major 3 × D, when asked for.
    pub dliftoff: [f64; 12],
    /// The integrator's error, when its bounds ended the stance.
    pub error: Option<OdeError>,
    /// Right-hand-side evaluations of the stance.
    pub evaluations: u64,
}

impl ExactRecord {
    /// Stores the Jacobians, given row-major (nalgebra is column-major: pass the transposes).
    fn set_derivatives(&mut self, map: &[f64], liftoff: &[f64]) {
        self.jacobian[..map.len()].copy_from_slice(map);
        self.dliftoff[..liftoff.len()].copy_from_slice(liftoff);
    }
}

impl Default for ExactRecord {
    fn default() -> Self {
        Self {
            status: Status::NanInput.code(),
            next: [f64::NAN; 4],
            liftoff: [f64::NAN; 3],
            times: [f64::NAN; 2],
            jacobian: [f64::NAN; 16],
            dliftoff: [f64::NAN; 12],
            error: None,
            evaluations: 0,
        }
    }
}

/// Output columns of an exact batch, each of the batch's length (times D × D or 3 × D for the
/// derivative columns).
#[derive(Debug)]
pub struct ExactColumns<'a> {
    /// [`Status`] codes.
    pub status: &'a mut [i8],
    /// Next touchdown v, δ, θ, θ̇ (θ and θ̇ may be empty for d = 0).
    pub next: [&'a mut [f64]; 4],
    /// Liftoff v, δ, sweep.
    pub liftoff: [&'a mut [f64]; 3],
    /// Stance and flight durations.
    pub times: [&'a mut [f64]; 2],
    /// Right-hand-side evaluations of each stance.
    pub evaluations: &'a mut [u64],
    /// Jacobians of the next state, row-major.
    pub jacobian: Option<&'a mut [f64]>,
    /// Jacobians of the liftoff fields, row-major.
    pub dliftoff: Option<&'a mut [f64]>,
}

impl ExactColumns<'_> {
    fn check(&self, n: usize, dim: usize) -> Result<(), Error> {
        let next_ok = self.next[..2].iter().all(|c| c.len() == n)
            && self.next[2..]
                .iter()
                .all(|c| c.len() == n || (dim == 2 && c.is_empty()));
        let ok = self.status.len() == n
            && next_ok
            && self.liftoff.iter().all(|c| c.len() == n)
            && self.times.iter().all(|c| c.len() == n)
            && self.evaluations.len() == n
            && self
                .jacobian
                .as_ref()
                .is_none_or(|c| c.len() == n * dim * dim)
            && self
                .dliftoff
                .as_ref()
                .is_none_or(|c| c.len() == n * 3 * dim);
        if ok {
            Ok(())
        } else {
            Err(Error::InvalidInput(
                "output columns must have the batch's length",
            ))
        }
    }

    fn write(&mut self, start: usize, dim: usize, records: &[ExactRecord]) {
        for (i, r) in records.iter().enumerate() {
            let j = start + i;
            self.status[j] = r.status;
            for (col, x) in self.next.iter_mut().zip(r.next) {
                if let Some(slot) = col.get_mut(j) {
                    *slot = x;
                }
            }
            for (col, x) in self.liftoff.iter_mut().zip(r.liftoff) {
                col[j] = x;
            }
            for (col, x) in self.times.iter_mut().zip(r.times) {
                col[j] = x;
            }
            self.evaluations[j] = r.evaluations;
            if let Some(c) = self.jacobian.as_deref_mut() {
                let k = dim * dim;
                c[j * k..(j + 1) * k].copy_from_slice(&r.jacobian[..k]);
            }
            if let Some(c) = self.dliftoff.as_deref_mut() {
                let k = 3 * dim;
                c[j * k..(j + 1) * k].copy_from_slice(&r.dliftoff[..k]);
            }
        }
    }
}

/// The exact stance or return map at every touchdown state of `inputs`. A stance that hits the
/// integrator's bounds is [`Status::NoLiftoff`] here, with the error in the record of a scalar
/// call ([`exact_point`]).
#[allow(clippy::too_many_arguments)]
pub fn exact_batch<S: Spring>(
    hopper: &Hopper<S>,
    stage: Stage,
    inputs: ExactInputs<'_>,
    opts: &StanceOptions,
    exec: &Executor,
    out: &mut ExactColumns<'_>,
) -> Result<(), Error> {
    let n = check_exact(hopper, &inputs, opts)?;
    let dim = state_dimension(hopper);
    out.check(n, dim)?;
    let derivative = out.jacobian.is_some() || out.dliftoff.is_some();
    let eval = |i: usize| exact_point(hopper, stage, &inputs, i, derivative, opts);
    exec.map_chunked(n, EXACT_CHUNK, &eval, |start, recs| {
        out.write(start, dim, recs)
    })
}

/// The checks of an exact batch: input lengths and values, tolerances. Returns the length.
pub fn check_exact<S: Spring>(
    hopper: &Hopper<S>,
    inputs: &ExactInputs<'_>,
    opts: &StanceOptions,
) -> Result<usize, Error> {
    check_stance_options(opts)?;
    let n = inputs.v.len();
    let pitching = state_dimension(hopper) == 4;
    let given = [inputs.theta, inputs.omega];
    if !pitching && given.iter().any(Option::is_some) {
        return Err(Error::InvalidInput(
            "theta and omega belong to a pitching hopper (d > 0); this hopper has d = 0",
        ));
    }
    let lengths_match = inputs.delta.len() == n && given.iter().flatten().all(|c| c.len() == n);
    if !lengths_match {
        return Err(Error::InvalidInput(
            "v, delta, theta and omega must have the same length",
        ));
    }
    check_speeds(hopper.params().m, inputs.v)?;
    check_angles(inputs.delta)?;
    for (name, col) in [("theta", inputs.theta), ("omega", inputs.omega)] {
        if let Some(&bad) = col.into_iter().flatten().find(|x| x.is_infinite()) {
            return Err(Error::InvalidParameter {
                name,
                value: bad,
                range: "finite (NaN gives status NAN_INPUT)",
            });
        }
    }
    Ok(n)
}

/// The exact step at point `i` of `inputs`.
pub fn exact_point<S: Spring>(
    hopper: &Hopper<S>,
    stage: Stage,
    inputs: &ExactInputs<'_>,
    i: usize,
    derivative: bool,
    opts: &StanceOptions,
) -> ExactRecord {
    let (v, delta) = (inputs.v[i], inputs.delta[i]);
    let mut r = ExactRecord::default();
    if state_dimension(hopper) == 2 {
        let (step, jac) = if derivative {
            let j = gravity::return_map_jacobian(hopper, v, delta, opts);
            (j.step, Some((j.map, j.liftoff)))
        } else {
            (gravity::return_map(hopper, v, delta, opts), None)
        };
        let l = &step.liftoff;
        r.status = step.status.code();
        r.next[..2].copy_from_slice(&[step.v, step.delta]);
        r.liftoff = [l.v_lo, l.delta_lo, l.sweep];
        r.times = [l.t, step.t_flight];
        r.error = l.error;
        r.evaluations = l.evaluations as u64;
        if let Some((map, lift)) = jac {
            r.set_derivatives(map.transpose().as_slice(), lift.transpose().as_slice());
        }
    } else {
        let td = Touchdown {
            v,
            delta,
            theta: inputs.theta.map_or(0.0, |c| c[i]),
            omega: inputs.omega.map_or(0.0, |c| c[i]),
        };
        let (step, jac) = if derivative {
            let j = pitch::return_map_jacobian(hopper, &td, opts);
            (j.step, Some((j.map, j.liftoff)))
        } else {
            (pitch::return_map(hopper, &td, opts), None)
        };
        let (l, n) = (&step.liftoff, &step.next);
        r.status = step.status.code();
        r.next = [n.v, n.delta, n.theta, n.omega];
        r.liftoff = [l.v_lo, l.delta_lo, l.sweep];
        r.times = [l.t, step.t_flight];
        r.error = l.error;
        r.evaluations = l.evaluations as u64;
        if let Some((map, lift)) = jac {
            r.set_derivatives(map.transpose().as_slice(), lift.transpose().as_slice());
        }
    }
    if stage == Stage::Stance {
        // The stance map ends at liftoff: a step the flight made undefined is defined here.
        let lifted = r.liftoff[0].is_finite();
        if lifted && r.status != Status::Reversal.code() {
            r.status = Status::Ok.code();
        }
        r.next = [f64::NAN; 4];
        r.times[1] = f64::NAN;
        r.jacobian = [f64::NAN; 16];
    }
    defined_or_failed(r, stage, state_dimension(hopper), derivative)
}

/// `r`, or a NUMERICAL_FAILURE when it says OK but one of the fields it defines is not finite
/// (constants of extreme magnitude can take an intermediate out of the range of doubles): an
/// OK status must mean a usable value and derivative.
fn defined_or_failed(r: ExactRecord, stage: Stage, dim: usize, derivative: bool) -> ExactRecord {
    if r.status != Status::Ok.code() {
        return r;
    }
    let ret = stage == Stage::Return;
    let finite = |x: &[f64]| x.iter().all(|x| x.is_finite());
    let ok = finite(&r.liftoff)
        && finite(&r.times[..if ret { 2 } else { 1 }])
        && (!ret || finite(&r.next[..dim]))
        && (!derivative || finite(&r.dliftoff[..3 * dim]))
        && (!derivative || !ret || finite(&r.jacobian[..dim * dim]));
    if ok {
        r
    } else {
        ExactRecord {
            status: Status::NumericalFailure.code(),
            error: r.error,
            evaluations: r.evaluations,
            ..ExactRecord::default()
        }
    }
}
