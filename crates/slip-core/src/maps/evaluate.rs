//! Batch entry points: validate the inputs of many points, then evaluate them in parallel.
//!
//! These are what the bindings call; they hold the input rules so that every front end applies
//! the same ones.

use crate::base::batch::Executor;
use crate::base::error::Error;
use crate::base::status::Status;
use crate::maps::gravity_free::{Step, return_map, stance_map};
use crate::model::hopper::Hopper;
use crate::model::hybrid::StanceOptions;
use crate::model::spring::Spring;
use crate::model::sweep::{in_closed_range, sweep_angle, turning_point};
use crate::numerics::scalar::Scalar;
use num_dual::Dual64;

/// The most iterations of any loop whose count the user sets (integration steps, strides of
/// an orbit): they cost time, not memory, and 10¹² is beyond any sensible run.
pub const MAX_ITERATIONS: usize = 1_000_000_000_000;

/// Points per chunk between progress records (about a millisecond of work).
pub const CHUNK: usize = 4096;

/// One evaluated step of a map, flattened for transfer into arrays.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct StepRecord {
    /// [`Status`] code.
    pub status: i8,
    /// Next touchdown speed.
    pub v: f64,
    /// Next touchdown angle.
    pub delta: f64,
    /// Liftoff speed.
    pub v_lo: f64,
    /// Liftoff angle.
    pub delta_lo: f64,
    /// Sweep angle Δψ.
    pub sweep: f64,
    /// dδ_{n+1}/dδ_n (NaN unless derivatives were asked for).
    pub ddelta: f64,
    /// ∂Δψ/∂δ_n (NaN unless derivatives were asked for).
    pub dsweep: f64,
}

impl Default for StepRecord {
    fn default() -> Self {
        Self {
            status: Status::NanInput.code(),
            v: f64::NAN,
            delta: f64::NAN,
            v_lo: f64::NAN,
            delta_lo: f64::NAN,
            sweep: f64::NAN,
            ddelta: f64::NAN,
            dsweep: f64::NAN,
        }
    }
}

/// Output columns of a batch of steps: one slice per field, all of the batch's length.
#[derive(Debug)]
pub struct StepColumns<'a> {
    /// [`Status`] codes.
    pub status: &'a mut [i8],
    /// Next touchdown speed.
    pub v: &'a mut [f64],
    /// Next touchdown angle.
    pub delta: &'a mut [f64],
    /// Liftoff speed.
    pub v_lo: &'a mut [f64],
    /// Liftoff angle.
    pub delta_lo: &'a mut [f64],
    /// Sweep angle Δψ.
    pub sweep: &'a mut [f64],
    /// dδ_{n+1}/dδ_n, when derivatives are asked for.
    pub ddelta: Option<&'a mut [f64]>,
    /// ∂Δψ/∂δ_n, when derivatives are asked for.
    pub dsweep: Option<&'a mut [f64]>,
}

impl StepColumns<'_> {
    fn len(&self) -> usize {
        self.status.len()
    }

    fn write(&mut self, start: usize, records: &[StepRecord]) {
        for (i, r) in records.iter().enumerate() {
            let j = start + i;
            self.status[j] = r.status;
            self.v[j] = r.v;
            self.delta[j] = r.delta;
            self.v_lo[j] = r.v_lo;
            self.delta_lo[j] = r.delta_lo;
            self.sweep[j] = r.sweep;
            if let Some(d) = self.ddelta.as_deref_mut() {
                d[j] = r.ddelta;
            }
            if let Some(d) = self.dsweep.as_deref_mut() {
                d[j] = r.dsweep;
            }
        }
    }
}

/// Whether `v` is a usable speed: finite, positive, and with m v² far enough from the ends of
/// floating-point range that the energy ratios of the stance stay representable.
fn valid_speed(m: f64, v: f64) -> bool {
    let mv2 = m * v * v;
    v.is_finite() && v > 0.0 && (1e-300..=1e300).contains(&mv2)
}

const SPEED_RANGE: &str = "finite and > 0, with m v^2 in [1e-300, 1e300]";

/// Speeds must be finite and > 0 with m v² in [1e-300, 1e300]; NaN is allowed and yields
/// [`Status::NanInput`].
pub fn check_speeds(m: f64, v: &[f64]) -> Result<(), Error> {
    match v.iter().find(|&&x| !x.is_nan() && !valid_speed(m, x)) {
        Some(&bad) => Err(Error::InvalidParameter {
            name: "v",
            value: bad,
            range: "finite and > 0, with m v^2 in [1e-300, 1e300] (NaN gives status NAN_INPUT)",
        }),
        None => Ok(()),
    }
}

/// Touchdown angles must be finite or NaN; values outside the touchdown range are a status.
pub fn check_angles(delta: &[f64]) -> Result<(), Error> {
    match delta.iter().find(|x| x.is_infinite()) {
        Some(&bad) => Err(Error::InvalidParameter {
            name: "delta",
            value: bad,
            range: "finite (NaN gives status NAN_INPUT)",
        }),
        None => Ok(()),
    }
}

fn check_lengths(v: &[f64], delta: &[f64]) -> Result<(), Error> {
    if v.len() == delta.len() {
        Ok(())
    } else {
        Err(Error::InvalidInput("v and delta must have the same length"))
    }
}

fn record<T: Scalar>(step: &Step<T>, deriv: impl Fn(T) -> f64) -> StepRecord {
    StepRecord {
        status: step.status.code(),
        v: step.v.value(),
        delta: step.delta.value(),
        v_lo: step.liftoff.v_lo.value(),
        delta_lo: step.liftoff.delta_lo.value(),
        sweep: step.liftoff.sweep.value(),
        ddelta: deriv(step.delta),
        dsweep: deriv(step.liftoff.sweep),
    }
}

/// `r`, or a NUMERICAL_FAILURE when it says OK but one of the fields it defines is not finite:
/// at constants of extreme magnitude an intermediate (η² for η0 below ~1e-154, a product of
/// the law's constants) can leave the range of doubles, and an OK status must mean a usable
/// value and derivative.
fn defined_or_failed(r: StepRecord, stage: Stage, derivative: bool) -> StepRecord {
    if r.status != Status::Ok.code() {
        return r;
    }
    let liftoff = [r.v_lo, r.delta_lo, r.sweep];
    let next = if stage == Stage::Return {
        [r.v, r.delta]
    } else {
        [0.0; 2]
    };
    let derivatives = match (derivative, stage) {
        (false, _) => [0.0; 2],
        (true, Stage::Return) => [r.ddelta, r.dsweep],
        (true, Stage::Stance) => [0.0, r.dsweep],
    };
    if liftoff
        .iter()
        .chain(&next)
        .chain(&derivatives)
        .all(|x| x.is_finite())
    {
        r
    } else {
        StepRecord {
            status: Status::NumericalFailure.code(),
            ..StepRecord::default()
        }
    }
}

fn seeded(v: f64, delta: f64) -> (Dual64, Dual64) {
    (Dual64::from_re(v), Dual64::from_re(delta).derivative())
}

/// Which gravity-free map to evaluate.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Stage {
    /// The stance map P_st (2.18): the next-touchdown fields stay NaN.
    Stance,
    /// The full return map P (2.20).
    Return,
}

fn step_of<T: Scalar, S: Spring>(hopper: &Hopper<S>, stage: Stage, v: T, delta: T) -> Step<T> {
    match stage {
        Stage::Return => return_map(hopper, v, delta),
        Stage::Stance => {
            let liftoff = stance_map(hopper, v, delta);
            let nan = T::nan();
            Step {
                status: liftoff.status,
                v: nan,
                delta: nan,
                liftoff,
            }
        }
    }
}

/// The checks every map batch makes: lengths, speeds, angles.
fn check_map_inputs<S: Spring>(
    hopper: &Hopper<S>,
    v: &[f64],
    delta: &[f64],
    out: &StepColumns<'_>,
) -> Result<(), Error> {
    check_lengths(v, delta)?;
    let optional = [out.ddelta.as_deref(), out.dsweep.as_deref()];
    if out.len() != v.len()
        || [&out.v, &out.delta, &out.v_lo, &out.delta_lo, &out.sweep]
            .iter()
            .any(|c| c.len() != v.len())
        || optional.iter().flatten().any(|c| c.len() != v.len())
    {
        return Err(Error::InvalidInput(
            "output columns must have the batch's length",
        ));
    }
    check_speeds(hopper.params().m, v)?;
    check_angles(delta)
}

/// Tolerances must be positive and finite, bounds sensible.
pub fn check_stance_options(opts: &StanceOptions) -> Result<(), Error> {
    let tol = |name, x: f64| {
        if x.is_finite() && x > 0.0 && x < 1.0 {
            Ok(())
        } else {
            Err(Error::InvalidParameter {
                name,
                value: x,
                range: "finite and in (0, 1)",
            })
        }
    };
    tol("rtol", opts.tol.rtol)?;
    tol("atol", opts.tol.atol)?;
    if opts.tol.rtol < 1e-15 {
        return Err(Error::InvalidParameter {
            name: "rtol",
            value: opts.tol.rtol,
            range: ">= 1e-15 (below that rounding errors dominate)",
        });
    }
    if !(1..=MAX_ITERATIONS).contains(&opts.limits.max_steps) {
        return Err(Error::InvalidParameter {
            name: "max_steps",
            value: opts.limits.max_steps as f64,
            range: "an integer in [1, 1e12]",
        });
    }
    Ok(())
}

/// The gravity-free stance or return map at every `(v[i], delta[i])`, into `out` (with
/// derivatives when its derivative columns are given).
#[allow(clippy::too_many_arguments)]
pub fn gravity_free_batch<S: Spring>(
    hopper: &Hopper<S>,
    stage: Stage,
    v: &[f64],
    delta: &[f64],
    exec: &Executor,
    out: &mut StepColumns<'_>,
) -> Result<(), Error> {
    check_map_inputs(hopper, v, delta, out)?;
    let derivative = out.ddelta.is_some() || out.dsweep.is_some();
    if hopper.params().d != 0.0 {
        return Err(Error::InvalidInput(
            "the gravity-free map of section 2.1 needs d = 0 (the hip at the centre of mass)",
        ));
    }
    let eval = |i: usize| -> StepRecord {
        let r = if derivative {
            let (vi, di) = seeded(v[i], delta[i]);
            record(&step_of(hopper, stage, vi, di), |x: Dual64| x.eps)
        } else {
            record(&step_of(hopper, stage, v[i], delta[i]), |_| f64::NAN)
        };
        defined_or_failed(r, stage, derivative)
    };
    exec.map_chunked(v.len(), CHUNK, &eval, |start, recs| out.write(start, recs))
}

/// Δψ and, when `derivatives` is given, ∂Δψ/∂δ at every point. δ must lie in the closed touchdown range.
#[allow(clippy::too_many_arguments)]
pub fn sweep_batch<S: Spring>(
    hopper: &Hopper<S>,
    v: &[f64],
    delta: &[f64],
    exec: &Executor,
    values: &mut [f64],
    mut derivatives: Option<&mut [f64]>,
) -> Result<(), Error> {
    check_range(hopper, v, delta)?;
    if values.len() != v.len() || derivatives.as_ref().is_some_and(|d| d.len() != v.len()) {
        return Err(Error::InvalidInput(
            "output arrays must have the batch's length",
        ));
    }
    let derivative = derivatives.is_some();
    let eval = |i: usize| {
        if v[i].is_nan() || delta[i].is_nan() {
            (f64::NAN, f64::NAN)
        } else if derivative {
            let (vi, di) = seeded(v[i], delta[i]);
            let r = sweep_angle(hopper, vi, di);
            (r.re, r.eps)
        } else {
            (sweep_angle(hopper, v[i], delta[i]), f64::NAN)
        }
    };
    let write = |start: usize, pairs: &[(f64, f64)]| {
        for (i, &(x, dx)) in pairs.iter().enumerate() {
            values[start + i] = x;
            if let Some(d) = derivatives.as_deref_mut() {
                d[start + i] = dx;
            }
        }
    };
    exec.map_chunked(v.len(), CHUNK, &eval, write)?;
    overflow_check("the sweep angle", v, delta, values.iter().copied())?;
    match derivatives {
        Some(d) => overflow_check("the sweep angle's derivative", v, delta, d.iter().copied()),
        None => Ok(()),
    }
}

/// Valid inputs must give finite results; where they do not, say so instead of returning NaN.
/// A NaN input gives NaN (as the maps give it a status).
fn overflow_check(
    what: &'static str,
    v: &[f64],
    delta: &[f64],
    values: impl Iterator<Item = f64>,
) -> Result<(), Error> {
    match values
        .zip(v.iter().zip(delta))
        .find(|(x, (v, d))| !x.is_finite() && !v.is_nan() && !d.is_nan())
    {
        Some((_, (&v, &delta))) => Err(Error::Overflow { what, v, delta }),
        None => Ok(()),
    }
}

/// The midstance leg length ζ_b at every point (δ strictly inside the touchdown range).
pub fn turning_point_batch<S: Spring>(
    hopper: &Hopper<S>,
    v: &[f64],
    delta: &[f64],
    exec: &Executor,
    out: &mut [f64],
) -> Result<(), Error> {
    check_range(hopper, v, delta)?;
    let beta = hopper.params().beta;
    let eval = |i: usize| {
        let d = delta[i];
        if v[i].is_nan() || d.is_nan() {
            return f64::NAN;
        }
        if d == beta || d == beta - std::f64::consts::FRAC_PI_2 {
            // The limits: no compression at glancing contact; at δ = β the radial bounce.
            return if d == beta {
                turning_point(hopper, v[i], d.next_down()).zeta
            } else {
                hopper.params().eta0
            };
        }
        turning_point::<f64, _>(hopper, v[i], d).zeta
    };
    if out.len() != v.len() {
        return Err(Error::InvalidInput(
            "output array must have the batch's length",
        ));
    }
    let write = |start: usize, zs: &[f64]| out[start..start + zs.len()].copy_from_slice(zs);
    exec.map_chunked(v.len(), CHUNK, &eval, write)?;
    overflow_check("the turning point", v, delta, out.iter().copied())
}

fn check_range<S: Spring>(hopper: &Hopper<S>, v: &[f64], delta: &[f64]) -> Result<(), Error> {
    check_lengths(v, delta)?;
    let m = hopper.params().m;
    if let Some(&bad) = v.iter().find(|&&x| !x.is_nan() && !valid_speed(m, x)) {
        return Err(Error::InvalidParameter {
            name: "v",
            value: bad,
            range: SPEED_RANGE,
        });
    }
    let beta = hopper.params().beta;
    if let Some(&bad) = delta
        .iter()
        .find(|&&d| !d.is_nan() && !in_closed_range(beta, d))
    {
        return Err(Error::InvalidParameter {
            name: "delta",
            value: bad,
            range: "in the touchdown range [beta - pi/2, beta]",
        });
    }
    Ok(())
}
