//! What the analyses of one orbit per start (v̄ᵢ, δ0ᵢ) of the point mass share (Lyapunov
//! exponents, basins, orbit diagrams): their input rules and their parallel run in chunks
//! between progress records.

use crate::base::batch::Executor;
use crate::base::error::Error;
use crate::maps::evaluate::{check_angles, check_speeds};
use crate::maps::point_mass::Model;
use crate::model::hopper::Hopper;
use crate::model::spring::Spring;

/// The starts checked: the integrator's options, speeds and angles valid, and a point mass
/// (d = 0), else the error
/// `pitching` (the analysis's own words for a pitching hopper).
pub(crate) fn check_starts<S: Spring>(
    hopper: &Hopper<S>,
    model: &Model,
    v: &[f64],
    delta0: &[f64],
    pitching: &'static str,
) -> Result<(), Error> {
    model.check()?;
    check_speeds(hopper.params().m, v)?;
    check_angles(delta0)?;
    if hopper.params().d != 0.0 {
        return Err(Error::InvalidInput(pitching));
    }
    Ok(())
}

/// The lengths of the starts and the output agree.
pub(crate) fn check_lengths(v: &[f64], delta0: &[f64], out: usize) -> Result<(), Error> {
    if v.len() != delta0.len() || out != v.len() {
        return Err(Error::InvalidInput(
            "v, delta0 and the output must have the same length",
        ));
    }
    Ok(())
}

/// A tolerance `name` finite and > 0.
pub(crate) fn check_tolerance(name: &'static str, value: f64) -> Result<(), Error> {
    if value.is_finite() && value > 0.0 {
        return Ok(());
    }
    Err(Error::InvalidParameter {
        name,
        value,
        range: "finite and > 0",
    })
}

/// The starts checked by [`check_starts`], then `one(i)` for every start, in parallel, `chunk`
/// starts between progress records, into `out`.
#[allow(clippy::too_many_arguments)]
pub(crate) fn each<S: Spring, T: Copy + Send + Default, F: Fn(usize) -> T + Sync>(
    hopper: &Hopper<S>,
    model: &Model,
    v: &[f64],
    delta0: &[f64],
    pitching: &'static str,
    exec: &Executor,
    chunk: usize,
    one: &F,
    out: &mut [T],
) -> Result<(), Error> {
    check_starts(hopper, model, v, delta0, pitching)?;
    exec.map_chunked(out.len(), chunk, one, |start, recs: &[T]| {
        out[start..start + recs.len()].copy_from_slice(recs)
    })
}
