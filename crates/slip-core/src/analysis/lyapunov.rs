//! Lyapunov exponents of the one-dimensional map δ ↦ P₂(v̄, δ), (3.1) with the stopping rule
//! (3.2), from exact derivatives along the orbit.

use crate::analysis::fixed_points::Model;
use crate::analysis::starts;
use crate::base::batch::Executor;
use crate::base::control::{Control, poll_due};
use crate::base::error::Error;
use crate::base::status::Status;
use crate::maps::point_mass::PointMass;
use crate::maps::return_map::{Linearisation, ReturnMap, State};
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
pub fn exponent<S: Spring + Clone>(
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
    largest_exponent(
        &PointMass::new(hopper, v, model),
        &State::<1>::new(delta0),
        rule,
        control,
    )
}

/// The largest Lyapunov exponent of the orbit of x0 under any map on its energy level, by
/// renormalised tangent iteration: a tangent vector is carried by the Jacobian on the level and
/// rescaled to unit length each stride, and the exponent is the mean of the logarithms of
/// the growths, λ_K = (1/K) Σ ln |M_k w_{k−1}|. For N = 1 this is (3.1), (1/K) Σ ln |P′(δ_k)|,
/// to the last bit. The rule (3.2) stops it early. A stop asked of `control` ends the orbit
/// early (its exponent is then meaningless).
pub fn largest_exponent<const N: usize, M: ReturnMap<N>>(
    map: &M,
    x0: &State<N>,
    rule: &Rule,
    control: &Control,
) -> Exponent {
    if x0.iter().any(|x| x.is_nan()) {
        return Exponent::default();
    }
    let mut x = *x0;
    // Along the diagonal: no special direction, and not orthogonal to the growing one but by
    // coincidence.
    let mut w = State::<N>::repeat(1.0 / (N as f64).sqrt());
    let mut sum = 0.0;
    let mut previous = f64::NAN;
    for k in 1..=rule.n_max {
        if poll_due(k) && control.stopped() {
            return Exponent::default();
        }
        let lin = match map.linearise(&x) {
            Ok(l) => l,
            Err(status) => {
                return Exponent {
                    exponent: f64::NAN,
                    iterations: k - 1,
                    status,
                };
            }
        };
        w = lin.on_level() * w;
        // The length without overflow: the derivative diverges towards the gap's edge.
        let scale = w.amax();
        let growth = if scale > 0.0 {
            scale * (w / scale).norm()
        } else {
            0.0
        };
        sum += growth.ln();
        if growth > 0.0 {
            w /= growth;
        } else {
            // A collapsed tangent (P′ = 0): the sum is −∞ for good; carry on from a fresh one.
            w = State::<N>::repeat(1.0 / (N as f64).sqrt());
        }
        let lambda = sum / k as f64;
        if !rule.full && k > 1 && (lambda - previous).abs() < rule.tol {
            return Exponent {
                exponent: lambda,
                iterations: k,
                status: Status::Ok,
            };
        }
        previous = lambda;
        x = lin.next();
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

/// A rule's N̄ in [2, 10¹²] and its ε finite and > 0.
pub(crate) fn check_rule(rule: &Rule) -> Result<(), Error> {
    if !(2..=crate::maps::evaluate::MAX_ITERATIONS).contains(&rule.n_max) {
        return Err(Error::InvalidParameter {
            name: "n_max",
            value: rule.n_max as f64,
            range: "an integer in [2, 1e12]",
        });
    }
    starts::check_tolerance("tol", rule.tol)
}

/// The exponents at every (v[i], δ0[i]), in parallel, into `out`.
#[allow(clippy::too_many_arguments)]
pub fn exponents<S: Spring + Clone>(
    hopper: &Hopper<S>,
    v: &[f64],
    delta0: &[f64],
    model: &Model,
    rule: &Rule,
    exec: &Executor,
    out: &mut [Exponent],
) -> Result<(), Error> {
    starts::check_lengths(v, delta0, out.len())?;
    check_rule(rule)?;
    let pitching = "Lyapunov exponents of the pitching map (d > 0) are not available";
    let one = |i: usize| exponent(hopper, v[i], delta0[i], model, rule, exec.control());
    starts::each(
        hopper,
        model,
        v,
        delta0,
        pitching,
        exec,
        chunk(model),
        &one,
        out,
    )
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

    #[test]
    fn the_tangent_iteration_of_a_point_mass_is_the_sum_of_log_slopes() {
        // (3.1) written out: (1/K) Σ ln |P′(δ_k)| along the orbit, against the generic rule.
        let h = Hopper::new(LinearSpring { k: 100.0 }, Params::new(1.0, 1.5, 1.25)).unwrap();
        let v = 5.0;
        let start = crate::analysis::fixed_points::fixed_points(
            &h,
            v,
            &Model::GravityFree,
            512,
            &Executor::default(),
        )
        .unwrap()[0]
            .delta
            + 1e-3;
        let map = PointMass::new(&h, v, &Model::GravityFree);
        let rule = Rule {
            n_max: 500,
            tol: 1e-6,
            full: true,
        };
        let e = exponent(&h, v, start, &Model::GravityFree, &rule, &Control::new());
        assert_eq!(e.status, Status::Ok);
        let (mut delta, mut sum) = (start, 0.0);
        for _ in 0..500 {
            let (next, slope) = map.step_with_slope(delta).unwrap();
            sum += slope.abs().ln();
            delta = next;
        }
        assert_eq!(e.exponent, sum / 500.0);
    }

    #[test]
    fn the_largest_exponent_of_a_pitching_gait_is_the_log_of_its_largest_multiplier() {
        use crate::analysis::pitch_gaits::{Level, energy, pitch_orbits_from};
        use crate::maps::pitching::PitchingMap;
        use crate::model::hopper::Protocol;
        use crate::model::hybrid::StanceOptions;
        // Figure 5(b): a stiff pitch, the gait a saddle (|μ| ≈ 4.9) on its energy level.
        let p = Params {
            d: 0.15,
            inertia: Some(2.25e-4),
            protocol: Protocol::Inertial,
            ..Params::new(1.0, 1.5, 1.0)
        };
        let h = Hopper::new(LinearSpring { k: 100.0 }, p).unwrap();
        let mut opts = StanceOptions::default();
        opts.tol.rtol = 1e-12;
        opts.tol.atol = 1e-14;
        let gait = pitch_orbits_from(
            &h,
            Level::Speed(8.26),
            1,
            &opts,
            &[[0.124, -0.3184, -3.048]],
            &Executor::default(),
        )
        .unwrap()
        .remove(0);
        let td = gait.points[0];
        let map = PitchingMap::new(&h, Level::Energy(energy(&h, &td)), 1, &opts);
        let rho = gait.multipliers[0].norm();
        let x0 = crate::maps::return_map::State::<3>::new(td.delta, td.theta, td.omega);
        // The orbit leaves the saddle like ρᴷ times the gait's residual (≈ 1e-10): over 8
        // strides it stays where the Jacobian is the gait's, M, and the tangent iteration is
        // (1/K) ln |Mᴷ w0| to the drift's order.
        let rule = Rule {
            n_max: 8,
            tol: 1e-6,
            full: true,
        };
        let e = largest_exponent(&map, &x0, &rule, &Control::new());
        assert_eq!((e.status, e.iterations), (Status::Ok, 8));
        let m = map.linearise(&x0).unwrap().on_level();
        let w0 = crate::maps::return_map::State::<3>::repeat(1.0 / 3.0_f64.sqrt());
        let power = |k: i32| {
            let mut w = w0;
            let mut sum = 0.0;
            for _ in 0..k {
                w = m * w;
                sum += w.norm().ln();
                w /= w.norm();
            }
            sum / k as f64
        };
        assert!((e.exponent - power(8)).abs() < 1e-4, "{e:?} {}", power(8));
        // And the powers of M grow like ρᴷ: the exponent of a long orbit is ln ρ.
        assert!(
            (power(2000) - rho.ln()).abs() < 5e-3,
            "{} {}",
            power(2000),
            rho.ln()
        );
    }
}
