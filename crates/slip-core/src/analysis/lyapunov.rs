//! Lyapunov exponents of the one-dimensional map δ ↦ P₂(v̄, δ), (3.1) with the stopping rule
//! (3.2), from exact derivatives along the orbit.

use crate::analysis::fixed_points::Model;
use crate::base::batch::Executor;
use crate::base::control::{Control, poll_due};
use crate::base::error::Error;
use crate::base::status::Status;
use crate::model::hopper::Hopper;
use crate::model::spring::Spring;

/// The exponent of one orbit.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Exponent {
    /// λ_K of (3.1) (NaN when the orbit left the map's domain).
    pub exponent: f64,
    /// Iterations K summed.
    pub iterations: usize,
    /// [`Status::Ok`], or why the orbit ended (a stumble into the gap, a reversal, …).
    pub status: Status,
}

impl Default for Exponent {
    fn default() -> Self {
        Self {
            exponent: f64::NAN,
            iterations: 0,
            status: Status::NanInput,
        }
    }
}

/// How to run an orbit: at most `n_max` iterations, stopping early by (3.2) when
/// |λ_K − λ_{K−1}| < `tol` unless `full`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Rule {
    /// N̄ of (3.2).
    pub n_max: usize,
    /// ε of (3.2).
    pub tol: f64,
    /// Run all N̄ iterations (the rule (3.2) can stop early by coincidence).
    pub full: bool,
}

/// The Lyapunov exponent (3.1) of the orbit of δ0 at speed v, with the rule (3.2). A stop asked
/// of `control` ends the orbit early (its exponent is then meaningless).
pub fn exponent<S: Spring>(
    hopper: &Hopper<S>,
    v: f64,
    delta0: f64,
    model: &Model,
    rule: &Rule,
    control: &Control,
) -> Exponent {
    if v.is_nan() || delta0.is_nan() {
        return Exponent::default();
    }
    let mut delta = delta0;
    let mut sum = 0.0;
    let mut previous = f64::NAN;
    for k in 1..=rule.n_max {
        if poll_due(k) && control.stopped() {
            return Exponent::default();
        }
        let (next, slope) = match model.step_with_slope(hopper, v, delta) {
            Ok(s) => s,
            Err(status) => {
                return Exponent {
                    exponent: f64::NAN,
                    iterations: k - 1,
                    status,
                };
            }
        };
        sum += slope.abs().ln();
        let lambda = sum / k as f64;
        if !rule.full && k > 1 && (lambda - previous).abs() < rule.tol {
            return Exponent {
                exponent: lambda,
                iterations: k,
                status: Status::Ok,
            };
        }
        previous = lambda;
        delta = next;
    }
    Exponent {
        exponent: previous,
        iterations: rule.n_max,
        status: Status::Ok,
    }
}

/// Speeds per chunk between progress records: an orbit of 10⁴ gravity-free steps takes a few
/// milliseconds, one with gravity in stance about 50 ms.
pub fn chunk(model: &Model) -> usize {
    match model {
        Model::GravityFree => 16,
        Model::Gravity(_) => 1,
    }
}

/// The exponents at every (v[i], δ0[i]), in parallel, into `out`.
#[allow(clippy::too_many_arguments)]
pub fn exponents<S: Spring>(
    hopper: &Hopper<S>,
    v: &[f64],
    delta0: &[f64],
    model: &Model,
    rule: &Rule,
    exec: &Executor,
    out: &mut [Exponent],
) -> Result<(), Error> {
    if v.len() != delta0.len() || out.len() != v.len() {
        return Err(Error::InvalidInput(
            "v, delta0 and the output must have the same length",
        ));
    }
    if !(2..=crate::maps::evaluate::MAX_ITERATIONS).contains(&rule.n_max) {
        return Err(Error::InvalidParameter {
            name: "n_max",
            value: rule.n_max as f64,
            range: "an integer in [2, 1e12]",
        });
    }
    if !(rule.tol.is_finite() && rule.tol > 0.0) {
        return Err(Error::InvalidParameter {
            name: "tol",
            value: rule.tol,
            range: "finite and > 0",
        });
    }
    crate::maps::evaluate::check_speeds(hopper.params().m, v)?;
    crate::maps::evaluate::check_angles(delta0)?;
    if hopper.params().d != 0.0 {
        return Err(Error::InvalidInput(
            "Lyapunov exponents of the pitching map (d > 0) are not available",
        ));
    }
    let eval = |i: usize| exponent(hopper, v[i], delta0[i], model, rule, exec.control());
    exec.map_chunked(v.len(), chunk(model), &eval, |start, recs: &[Exponent]| {
        out[start..start + recs.len()].copy_from_slice(recs)
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::model::hopper::Params;
    use crate::model::spring::LinearSpring;

    #[test]
    fn a_stable_gait_has_the_log_of_its_multiplier() {
        let h = Hopper::new(LinearSpring { k: 100.0 }, Params::new(1.0, 1.5, 1.25)).unwrap();
        let fps = crate::analysis::fixed_points::fixed_points(
            &h,
            5.0,
            &Model::GravityFree,
            512,
            &Executor::default(),
        )
        .unwrap();
        let stable = fps.iter().find(|f| f.stable()).unwrap();
        let rule = Rule {
            n_max: 20_000,
            tol: 1e-6,
            full: true,
        };
        let e = exponent(
            &h,
            5.0,
            stable.delta + 1e-3,
            &Model::GravityFree,
            &rule,
            &Control::new(),
        );
        assert_eq!(e.status, Status::Ok);
        assert_eq!(e.iterations, 20_000);
        // The orbit converges: λ → ln |λ₂| as the transient's weight decays like 1/N.
        assert!(
            (e.exponent - stable.multiplier.abs().ln()).abs() < 2e-3,
            "{e:?} {stable:?}"
        );
    }
}
