//! The gravity-free stance (section 2.1): the turning point and the sweep angle Δψ of (2.10).
//!
//! With r = ζ² times the radicand of (2.10), Q(ζ) = ζ²(1 − ε V(ζ)) − a², ε = 2/(m v²) and
//! a = η0 sin(β − δ) = p_ψ/(m v), the sweep is Δψ = 2 ∫_{ζ_b}^{η0} a dζ / (ζ √Q(ζ)), with ζ_b the
//! root of Q below η0 (the midstance leg length). Two steps keep it accurate to rounding:
//!
//! * ζ_b is solved to the last bit, in the compression s = η0 − ζ when the root lies in the upper
//!   half of the leg (near glancing contact) and in ζ otherwise, so that both ζ_b and s_b carry full
//!   relative precision (an error ε in ζ_b would move Δψ by √ε).
//! * The substitution ζ = ζ_b + s_b u² removes the inverse square root at ζ_b, and
//!   writing Q = (ζ − ζ_b) G[ζ, ζ_b] with the law's cancellation-free divided difference G[·,·] of
//!   G(ζ) = ζ²(1 − ε V(ζ)) leaves a smooth integrand over a fixed interval:
//!   Δψ = 4 a √s_b ∫₀¹ du / (ζ √G[ζ, ζ_b]).
//!   (ζ = ζ_b sec φ, exact when V = 0, was tried too; it costs a second division per node and
//!   was not more accurate.)
//!
//! Everything is generic over [`Scalar`], so a dual-number input yields the exact derivative of
//! the computed Δψ (through the root, by one Newton step in dual arithmetic, and the quadrature).

use crate::model::hopper::Hopper;
use crate::model::spring::{Kinetic, Spring};
use crate::numerics::eft::two_sum;
use crate::numerics::quadrature::{MAX_SEGMENTS, PANEL, Tolerance, integrate_panels};
use crate::numerics::roots::newton_signed;
use crate::numerics::scalar::{Scalar, c};
use std::f64::consts::FRAC_PI_2;

/// Quadrature accuracy for Δψ; QUADPACK's estimate is pessimistic, so the true error is smaller.
const SWEEP_TOLERANCE: Tolerance = Tolerance {
    abs: 5e-15,
    rel: 5e-14,
};

/// The midstance (turning) point of a gravity-free stance.
#[derive(Debug, Clone, Copy)]
pub struct TurningPoint<T> {
    /// Midstance leg length ζ_b.
    pub zeta: T,
    /// Midstance compression η0 − ζ_b.
    pub s: T,
}

/// Touchdown geometry shared by the root solve and the quadrature.
#[derive(Debug, Clone, Copy)]
struct Geometry<T> {
    /// a = η0 sin(β − δ): the moment arm of the touchdown velocity about the foot.
    a: T,
    /// η0 − a, computed without cancellation near glancing contact.
    e: T,
    /// ε = 2 / (m v²) and the law's per-stance constant.
    kin: Kinetic<T>,
}

/// π/2 − fl(π/2): the low part of π/2 in double-double.
const FRAC_PI_2_LO: f64 = 6.123_233_995_736_766e-17;

impl<T: Scalar> Geometry<T> {
    fn new<S: Spring>(spring: &S, eta0: f64, m: f64, beta: f64, v: T, delta: T) -> Self {
        // θ = β − δ (the leg's angle from the touchdown velocity) and γ = π/2 − θ (the angle from
        // glancing contact), both in double-double so that sin θ keeps full relative precision
        // as δ → β and sin(γ/2) as δ → β − π/2. The T-valued angles carry the derivative; the
        // low parts are added as first-order corrections.
        let (th_hi, th_lo) = two_sum(beta, -delta.value());
        let theta = -delta + beta;
        let mut sin_theta = theta.sin();
        if th_lo != 0.0 {
            sin_theta += th_hi.cos() * th_lo;
        }
        let a = sin_theta * eta0;
        // η0 − a directly (exact for a ≥ η0/2, by Sterbenz) inherits only a's rounding; near
        // glancing contact (a → η0) that rounding dominates and 2 η0 sin²(γ/2) is better.
        let e = if a.value() < 0.75 * eta0 {
            -a + eta0
        } else {
            let (ga_hi, ga_err) = two_sum(FRAC_PI_2, -th_hi);
            let ga_lo = ga_err + FRAC_PI_2_LO - th_lo;
            let gamma = -theta + FRAC_PI_2;
            let half = (gamma * 0.5).sin() + (0.5 * ga_hi).cos() * (0.5 * ga_lo);
            half * half * (2.0 * eta0)
        };
        Geometry {
            a,
            e,
            kin: Kinetic {
                eps: crate::numerics::scalar::per_mv2(m, v) * 2.0,
                c0: spring.stance_constant(eta0, m, v),
            },
        }
    }

    fn value(&self) -> Geometry<f64> {
        Geometry {
            a: self.a.value(),
            e: self.e.value(),
            kin: Kinetic {
                eps: self.kin.eps.value(),
                c0: self.kin.c0.value(),
            },
        }
    }
}

/// Q = ζ² (1 − ε V) − a² in the leg-length form, at leg length `zeta` (compression `s`), with
/// the law's cancellation-free kinetic factor (deep compressions).
#[inline]
fn q_zeta<T: Scalar, S: Spring>(spring: &S, eta0: f64, g: &Geometry<T>, zeta: T, s: T) -> T {
    zeta * zeta * spring.kinetic_factor(&g.kin, zeta, s, eta0) - g.a * g.a
}

/// Q in the compression form (ζ − a = e − s, ζ + a = 2 η0 − e − s).
#[inline]
fn q_comp<T: Scalar, S: Spring>(spring: &S, eta0: f64, g: &Geometry<T>, zeta: T, s: T) -> T {
    q_comp_from(eta0, g, s, zeta * zeta * spring.potential(zeta, s, eta0))
}

/// [`q_comp`] given W = ζ² V.
#[inline]
fn q_comp_from<T: Scalar>(eta0: f64, g: &Geometry<T>, s: T, w: T) -> T {
    (g.e - s) * (-g.e - s + 2.0 * eta0) - g.kin.eps * w
}

/// dQ/dζ = 2ζ − ε W′(ζ), W′ = 2ζV + ζ²V′.
#[inline]
fn dq_dzeta<S: Spring>(spring: &S, eta0: f64, eps: f64, zeta: f64, s: f64) -> f64 {
    let (v, dv) = spring.potential_and_derivative(zeta, s, eta0);
    dq_from(eps, zeta, v, dv)
}

#[inline]
fn dq_from(eps: f64, zeta: f64, v: f64, dv: f64) -> f64 {
    let dw = 2.0 * zeta * v + zeta * zeta * dv;
    2.0 * zeta - eps * dw
}

/// The turning point ζ_b of the stance entered at speed `v` and angle `delta`, to the last bit.
///
/// Requires δ strictly inside (β − π/2, β).
pub fn turning_point<T: Scalar, S: Spring>(hopper: &Hopper<S>, v: T, delta: T) -> TurningPoint<T> {
    let p = hopper.params();
    let natural = Natural::of(hopper, v.value());
    let (spring, eta0, m, speed, length) = match &natural {
        Some(n) => (&n.spring, n.eta0, n.m, n.speed, n.length),
        None => (hopper.spring(), p.eta0, p.m, 1.0, 0),
    };
    let geo = Geometry::new(spring, eta0, m, p.beta, v * speed, delta);
    let tp = solve_turning_point(spring, eta0, &geo);
    let per_length = crate::numerics::units::ldexp(1.0, -length);
    TurningPoint {
        zeta: tp.zeta * per_length,
        s: tp.s * per_length,
    }
}

/// The hopper's law, rest length and mass in units where η0, m and v lie in [1, 2) (powers of
/// two, so that a stance in range gives the same bits): the stance's intermediates (ζ² V, a
/// product of three lengths) then stay in the range of doubles for any units of the hopper.
/// `None` when the law cannot be re-expressed (a formula or host function: computed as given).
struct Natural<S> {
    spring: S,
    eta0: f64,
    m: f64,
    /// v in the new units is v · `speed`.
    speed: f64,
    /// Lengths in the new units are lengths · 2^`length`.
    length: i32,
}

impl<S: Spring> Natural<S> {
    #[inline]
    fn of(hopper: &Hopper<S>, v: f64) -> Option<Self> {
        use crate::numerics::units::{binary_exponent, ldexp};
        let p = hopper.params();
        if !(v.is_finite() && v > 0.0) {
            return None;
        }
        let (length, speed, mass) = (
            -binary_exponent(p.eta0),
            -binary_exponent(v),
            -binary_exponent(p.m),
        );
        // Time scales by 2^(length − speed), so energy (m v²) by 2^(mass + 2 speed).
        let spring = hopper.spring().in_units(length, mass + 2 * speed)?;
        Some(Natural {
            spring,
            eta0: ldexp(p.eta0, length),
            m: ldexp(p.m, mass),
            speed: ldexp(1.0, speed),
            length,
        })
    }
}

fn solve_turning_point<T: Scalar, S: Spring>(
    spring: &S,
    eta0: f64,
    geo: &Geometry<T>,
) -> TurningPoint<T> {
    let g = geo.value();
    let half = 0.5 * eta0;
    // Solve in s when the root lies in the upper half of the leg, else in ζ.
    let in_comp = g.a >= half || q_zeta(spring, eta0, &g, half, half) < 0.0;
    if in_comp {
        let hi = g.e.min(half);
        // High-speed guess s ≈ e − a ε V(a)/2, clipped into the bracket by the solver.
        let guess = g.e - 0.5 * g.a * g.kin.eps * spring.potential(g.a, g.e, eta0);
        // Q(0) = η0² − a² > 0 and Q < 0 at the upper end.
        let s = newton_signed(
            |s| {
                let z = eta0 - s;
                // V and V′ once for both Q and dQ/ds.
                let (v, dv) = spring.potential_and_derivative(z, s, eta0);
                (
                    q_comp_from(eta0, &g, s, z * z * v),
                    -dq_from(g.kin.eps, z, v, dv),
                )
            },
            0.0,
            hi,
            false,
            guess,
        );
        let z = eta0 - s;
        // One Newton step in T carries the derivative: ds/dx = −(∂Q/∂x)/(∂Q/∂s).
        let qt = q_comp(spring, eta0, geo, c::<T>(z), c::<T>(s));
        let dq = -dq_dzeta(spring, eta0, g.kin.eps, z, s);
        let st = -qt / dq + s;
        TurningPoint {
            zeta: -st + eta0,
            s: st,
        }
    } else {
        let guess = g.a * (1.0 + 0.5 * g.kin.eps * spring.potential(g.a, eta0 - g.a, eta0));
        // Q(a) = −ε a² V(a) < 0 and Q(η0/2) ≥ 0.
        let z = newton_signed(
            |z| {
                let s = eta0 - z;
                (
                    q_zeta(spring, eta0, &g, z, s),
                    dq_dzeta(spring, eta0, g.kin.eps, z, s),
                )
            },
            g.a,
            half,
            true,
            guess,
        );
        let s = eta0 - z;
        let qt = q_zeta(spring, eta0, geo, c::<T>(z), c::<T>(s));
        let dq = dq_dzeta(spring, eta0, g.kin.eps, z, s);
        let zt = -qt / dq + z;
        TurningPoint {
            zeta: zt,
            s: -zt + eta0,
        }
    }
}

/// Whether δ lies in the closed touchdown range [β − π/2, β].
#[inline]
pub fn in_closed_range(beta: f64, delta: f64) -> bool {
    delta >= beta - FRAC_PI_2 && delta <= beta
}

/// The sweep angle Δψ(v, δ) of (2.10), accurate to about 1e-14 rad.
///
/// At the ends of the closed range [β − π/2, β] it is the limit 0 (glancing contact and running
/// straight into the leg). Outside that range, and for NaN inputs, it is NaN.
pub fn sweep_angle<T: Scalar, S: Spring>(hopper: &Hopper<S>, v: T, delta: T) -> T {
    let p = hopper.params();
    let (dv, vv) = (delta.value(), v.value());
    if !in_closed_range(p.beta, dv) || vv.is_nan() {
        return T::nan();
    }
    if dv == p.beta || dv == p.beta - FRAC_PI_2 {
        return T::zero();
    }
    let natural = Natural::of(hopper, vv);
    let (spring, eta0, m, speed) = match &natural {
        Some(n) => (&n.spring, n.eta0, n.m, n.speed),
        None => (hopper.spring(), p.eta0, p.m, 1.0),
    };
    sweep_in(spring, eta0, m, p.beta, v * speed, delta)
}

/// Δψ of a stance strictly inside the touchdown range, in whatever units the law is given in.
fn sweep_in<T: Scalar, S: Spring>(spring: &S, eta0: f64, m: f64, beta: f64, v: T, delta: T) -> T {
    let geo = Geometry::new(spring, eta0, m, beta, v, delta);
    let tp = solve_turning_point(spring, eta0, &geo);
    let (zb, sb) = (tp.zeta, tp.s);
    // u-substitution: ζ = ζ_b + s_b u², Δψ = 4 a √s_b ∫₀¹ du / (ζ √G[ζ, ζ_b]).
    let integrand = |u: &[f64; PANEL], out: &mut [T; PANEL]| {
        let zeta: [T; PANEL] = std::array::from_fn(|i| zb + sb * (u[i] * u[i]));
        let s: [T; PANEL] = std::array::from_fn(|i| sb * (1.0 - u[i] * u[i]));
        let g = spring.g_divided_difference_panel(&geo.kin, &zeta, &s, zb, sb, eta0);
        for i in 0..PANEL {
            out[i] = (zeta[i] * g[i].sqrt()).recip();
        }
    };
    let breaks = breakpoints(zb.value() / eta0, sb.value() / eta0);
    let q = integrate_panels(integrand, &breaks.points[..breaks.len], SWEEP_TOLERANCE);
    q.value * geo.a * sb.sqrt() * 4.0
}

/// Initial partition of u ∈ [0, 1]. When ζ_b ≪ η0 (the linear spring above its change of type,
/// fast air springs near δ = β) the integrand changes on the scale of ζ itself, so split where
/// ζ / ζ_b = 4, 16, 64, … (geometric in ζ; ζ / ζ_b = 1 + (s_b / ζ_b) u²).
struct Breaks {
    points: [f64; MAX_SEGMENTS / 2],
    len: usize,
}

fn breakpoints(zb_over_eta0: f64, sb_over_eta0: f64) -> Breaks {
    let mut points = [0.0; MAX_SEGMENTS / 2];
    let mut len = 1;
    let mut q = 4.0;
    while q * zb_over_eta0 < 0.5 && len < points.len() - 1 {
        let u = ((q - 1.0) * zb_over_eta0 / sb_over_eta0).sqrt();
        if u >= 1.0 {
            break;
        }
        points[len] = u;
        len += 1;
        q *= 4.0;
    }
    points[len] = 1.0;
    Breaks {
        points,
        len: len + 1,
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::model::hopper::Params;
    use crate::model::spring::{AirSpring, LinearSpring};
    use num_dual::Dual64;

    fn linear() -> Hopper<LinearSpring> {
        Hopper::new(LinearSpring { k: 100.0 }, Params::new(1.0, 1.5, 1.25)).unwrap()
    }

    #[test]
    fn turning_point_is_a_root_of_the_energy_balance() {
        let h = linear();
        for &(v, d) in &[(5.0, 0.3), (1.75, -0.2), (20.0, 1.2499), (3.0, -0.3207963)] {
            let tp: TurningPoint<f64> = turning_point(&h, v, d);
            let a = 1.5 * (1.25f64 - d).sin();
            // (B.2): (1 − 2V/(m v²)) ζ_b² = a²
            let vz = 50.0 * tp.s * tp.s;
            let lhs = (1.0 - 2.0 * vz / (v * v)) * tp.zeta * tp.zeta;
            assert!((lhs - a * a).abs() < 1e-14, "{v} {d}: {lhs} {}", a * a);
            assert_eq!(tp.zeta + tp.s, 1.5);
        }
    }

    #[test]
    fn air_spring_sweep_matches_closed_form_a2() {
        let h = Hopper::new(AirSpring { c: 3.0 }, Params::new(1.0, 1.5, 1.1)).unwrap();
        for &(v, d) in &[(4.0, 0.2), (9.0, -0.4), (2.0, 1.0), (30.0, 0.05)] {
            let dpsi: f64 = sweep_angle(&h, v, d);
            let (m, c, z0) = (1.0, 3.0, 1.5);
            let p = m * z0 * v * (1.1f64 - d).sin();
            let x = ((p * p + m * c) / (m * m * v * v * z0 * z0 + m * c)).sqrt();
            let closed = 2.0 * p / (m * c + p * p).sqrt() * (1.0 - x * x).sqrt().atan2(x);
            assert!((dpsi - closed).abs() < 1e-14, "{v} {d}: {dpsi} vs {closed}");
        }
    }

    #[test]
    fn dual_derivative_matches_finite_difference() {
        let h = linear();
        for &(v, d) in &[(5.0, 0.3), (3.5, -0.1), (6.0, 0.9)] {
            let x = Dual64::from_re(d).derivative();
            let r: Dual64 = sweep_angle(&h, Dual64::from_re(v), x);
            let step = 1e-5;
            let f = |d: f64| sweep_angle::<f64, _>(&h, v, d);
            let fd = (f(d - 2.0 * step) - 8.0 * f(d - step) + 8.0 * f(d + step)
                - f(d + 2.0 * step))
                / (12.0 * step);
            assert!((r.eps - fd).abs() < 1e-8, "{v} {d}: {} vs {fd}", r.eps);
            assert!((r.re - f(d)).abs() <= 4e-16, "{} vs {}", r.re, f(d));
        }
    }

    #[test]
    fn the_stance_is_the_same_in_units_scaled_by_powers_of_two() {
        // Lengths by 2^-330 (ζ² V would be ~1e-400 in those units), masses by 2^200.
        let (l, m) = (2f64.powi(-330), 2f64.powi(200));
        let base = linear();
        let scaled =
            Hopper::new(LinearSpring { k: 100.0 * m }, Params::new(m, 1.5 * l, 1.25)).unwrap();
        for &(v, d) in &[(5.0, 0.3), (1.75, -0.2), (20.0, 1.2499), (3.0, -0.3207963)] {
            let want: f64 = sweep_angle(&base, v, d);
            assert_eq!(
                sweep_angle::<f64, _>(&scaled, v * l, d).to_bits(),
                want.to_bits()
            );
            let tp: TurningPoint<f64> = turning_point(&scaled, v * l, d);
            let zb = turning_point::<f64, _>(&base, v, d).zeta;
            assert_eq!((tp.zeta / l).to_bits(), zb.to_bits());
            let x = Dual64::from_re(d).derivative();
            let r: Dual64 = sweep_angle(&scaled, Dual64::from_re(v * l), x);
            let b: Dual64 = sweep_angle(&base, Dual64::from_re(v), x);
            assert_eq!((r.re, r.eps), (b.re, b.eps));
        }
    }

    #[test]
    fn sweep_vanishes_at_both_ends() {
        let h = linear();
        let lo = 1.25 - FRAC_PI_2;
        assert_eq!(sweep_angle::<f64, _>(&h, 5.0, lo), 0.0);
        assert_eq!(sweep_angle::<f64, _>(&h, 5.0, 1.25), 0.0);
        assert!(sweep_angle::<f64, _>(&h, 5.0, lo + 1e-12) < 1e-5);
        assert!(sweep_angle::<f64, _>(&h, 5.0, 1.25 - 1e-12) < 1e-10);
        assert!(sweep_angle::<f64, _>(&h, 5.0, 1.3).is_nan());
    }
}
