//! The gravity-free ("mixed approximation") stance and return maps, (2.14)–(2.20).
//!
//! Gravity is neglected in the sweep Δψ (2.10) but kept in the liftoff speed (2.14) and the
//! flight, so the composed map conserves energy exactly: v_{n+1} = v_n.

use crate::base::status::Status;
use crate::model::hopper::Hopper;
use crate::model::spring::Spring;
use crate::model::sweep::sweep_angle;
use crate::numerics::scalar::Scalar;
use std::f64::consts::{FRAC_PI_2, PI};

/// The liftoff state of one stance, (2.18).
#[derive(Debug, Clone, Copy)]
pub struct Liftoff<T> {
    /// Whether the stance is defined.
    pub status: Status,
    /// The sweep angle Δψ of (2.10).
    pub sweep: T,
    /// Liftoff speed v_LO (2.14).
    pub v_lo: T,
    /// Liftoff angle δ_LO above the horizontal (2.16).
    pub delta_lo: T,
}

/// One touchdown-to-touchdown step, (2.20).
#[derive(Debug, Clone, Copy)]
pub struct Step<T> {
    /// Whether the step is defined.
    pub status: Status,
    /// Next touchdown speed (equal to v).
    pub v: T,
    /// Next touchdown angle δ_{n+1}.
    pub delta: T,
    /// The stance that led there.
    pub liftoff: Liftoff<T>,
}

/// 1 − S with S = 1 − (2gη0/v²)(sin(β + Δψ) − sin β), without cancellation.
#[inline]
fn one_minus_s<T: Scalar, S: Spring>(hopper: &Hopper<S>, v: T, sweep: T) -> T {
    use crate::numerics::units::{binary_exponent, ldexp};
    let p = hopper.params();
    let half = sweep * 0.5;
    // 4 g η0 / v² with v and η0 scaled into [1, 2) by powers of two: the same bits in any units
    // so scaled, and no dual 1/v² (whose derivative factor overflows for v below ~1e-154).
    let vv = v.value();
    let speed = if vv.is_finite() && vv > 0.0 {
        -binary_exponent(vv)
    } else {
        0
    };
    let length = -binary_exponent(p.eta0);
    let c = 4.0 * ldexp(p.g, 2 * speed - length) * ldexp(p.eta0, length);
    let r = (v * ldexp(1.0, speed)).recip();
    (half + p.beta).cos() * half.sin() * (r * r * c)
}

/// The stance map P_st of (2.18), with the status of the liftoff.
pub fn stance_map<T: Scalar, S: Spring>(hopper: &Hopper<S>, v: T, delta: T) -> Liftoff<T> {
    stance(hopper, v, delta).0
}

/// [`stance_map`] and the 1 − S of its liftoff speed (NaN when the stance is undefined), which
/// the flight needs too.
fn stance<T: Scalar, S: Spring>(hopper: &Hopper<S>, v: T, delta: T) -> (Liftoff<T>, T) {
    let p = hopper.params();
    let (vv, dv) = (v.value(), delta.value());
    let undefined = |status| {
        let nan = T::nan();
        let liftoff = Liftoff {
            status,
            sweep: nan,
            v_lo: nan,
            delta_lo: nan,
        };
        (liftoff, nan)
    };
    if vv.is_nan() || dv.is_nan() {
        return undefined(Status::NanInput);
    }
    if !(dv > p.beta - FRAC_PI_2 && dv < p.beta) {
        return undefined(Status::TouchdownOutOfRange);
    }
    let sweep = sweep_angle(hopper, v, delta);
    if !sweep.value().is_finite() {
        return undefined(Status::NumericalFailure);
    }
    let oms = one_minus_s(hopper, v, sweep);
    let s = -oms + 1.0;
    let delta_lo = delta - sweep + (PI - 2.0 * p.beta); // (2.16)
    if s.value() < 0.0 {
        let liftoff = Liftoff {
            status: Status::NoLiftoffEnergy,
            sweep,
            v_lo: T::nan(),
            delta_lo,
        };
        return (liftoff, oms);
    }
    let v_lo = v * s.sqrt(); // (2.14): v_LO² = v² S
    let status = if delta_lo.value() >= FRAC_PI_2 {
        Status::Reversal
    } else {
        Status::Ok
    };
    let liftoff = Liftoff {
        status,
        sweep,
        v_lo,
        delta_lo,
    };
    (liftoff, oms)
}

/// The return map P of (2.20): touchdown (v, δ) to the next touchdown, with the reason when it
/// is undefined (the next state is then NaN).
///
/// The second component uses the stable form δ_{n+1} = atan2(√(1 − S cos²θ), √S cos θ),
/// θ = δ_LO, with 1 − S cos²θ = sin²θ + (1 − S) cos²θ. The step stumbles when the liftoff point
/// lies below the touchdown height and the flight's apex does not reach it, which is inequality
/// (2.26) for an upward liftoff (θ > 0) and always so for a downward one; with g = 0, also
/// whenever the liftoff is not downward (a straight flight that never descends).
pub fn return_map<T: Scalar, S: Spring>(hopper: &Hopper<S>, v: T, delta: T) -> Step<T> {
    let p = hopper.params();
    let (liftoff, oms) = stance(hopper, v, delta);
    let undefined = |status, liftoff| Step {
        status,
        v: T::nan(),
        delta: T::nan(),
        liftoff,
    };
    if !liftoff.status.is_ok() {
        return undefined(liftoff.status, liftoff);
    }
    let theta = liftoff.delta_lo;
    let (sin_t, cos_t) = theta.sin_cos();
    let radicand = sin_t * sin_t + oms * cos_t * cos_t;
    // Liftoff lower than touchdown, sin(β + Δψ) < sin β (geometric: also when g = 0).
    let half = 0.5 * liftoff.sweep.value();
    let below = (p.beta + half).cos() * half.sin() < 0.0;
    if below && (sin_t.value() <= 0.0 || radicand.value() < 0.0) {
        return undefined(Status::Stumble, liftoff);
    }
    // Without gravity the flight is a straight line: a liftoff that is not downward never
    // descends to the touchdown height (touchdown is a descending crossing).
    if p.g == 0.0 && sin_t.value() >= 0.0 {
        return undefined(Status::Stumble, liftoff);
    }
    let s = -oms + 1.0;
    let next = radicand.sqrt().atan2(s.sqrt() * cos_t);
    if !next.value().is_finite() {
        return undefined(Status::NumericalFailure, liftoff);
    }
    Step {
        status: Status::Ok,
        v,
        delta: next,
        liftoff,
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::model::hopper::Params;
    use crate::model::spring::LinearSpring;

    fn fig7(v: f64) -> (Hopper<LinearSpring>, f64) {
        (
            Hopper::new(LinearSpring { k: 100.0 }, Params::new(1.0, 1.5, 1.25)).unwrap(),
            v,
        )
    }

    #[test]
    fn speed_is_conserved_and_statuses_are_set() {
        let (h, v) = fig7(5.0);
        let step = return_map(&h, v, 0.3);
        assert_eq!(step.status, Status::Ok);
        assert_eq!(step.v, v);
        assert!(step.delta > 0.0 && step.delta < FRAC_PI_2);
        let out = return_map(&h, v, 1.3);
        assert_eq!(out.status, Status::TouchdownOutOfRange);
        assert!(out.delta.is_nan() && out.v.is_nan());
        assert_eq!(return_map(&h, v, f64::NAN).status, Status::NanInput);
    }

    #[test]
    fn slow_hoppers_reverse() {
        // Figure 3(a): Δψ_max < π/2 − β, so liftoff is backwards for steep touchdowns.
        let (h, v) = fig7(1.75);
        let step = return_map(&h, v, 1.2);
        assert_eq!(step.status, Status::Reversal);
    }
}
