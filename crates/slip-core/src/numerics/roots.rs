//! Safeguarded Newton iteration for a bracketed simple root, to the last bit.

/// Finds the root of `f` in the bracket [lo, hi] (`f(lo)` and `f(hi)` of opposite signs, or one
/// of them zero). `f` returns the value and the derivative. Newton steps are taken while they stay
/// inside the current bracket and shrink it fast; otherwise the bracket is bisected. The result is
/// within one or two ulps of the exact root of the floating-point function. Never loops forever:
/// at most 200 iterations.
pub fn newton_bracketed<F: FnMut(f64) -> (f64, f64)>(
    mut f: F,
    mut lo: f64,
    mut hi: f64,
    x0: f64,
) -> f64 {
    if lo > hi {
        std::mem::swap(&mut lo, &mut hi);
    }
    let (flo, _) = f(lo);
    if flo == 0.0 {
        return lo;
    }
    let (fhi, _) = f(hi);
    if fhi == 0.0 {
        return hi;
    }
    newton_signed(f, lo, hi, flo < 0.0, x0)
}

/// [`newton_bracketed`] when the sign of `f` at the lower end is known (`lo_negative`) and
/// `lo < hi`: no evaluations at the ends.
pub fn newton_signed<F: FnMut(f64) -> (f64, f64)>(
    mut f: F,
    mut lo: f64,
    mut hi: f64,
    lo_negative: bool,
    x0: f64,
) -> f64 {
    let mut x = if x0 > lo && x0 < hi {
        x0
    } else {
        0.5 * (lo + hi)
    };
    // rtsafe-style safeguard: bisect when Newton leaves the bracket or does not halve the step.
    let mut dx_old = hi - lo;
    for _ in 0..200 {
        let (fx, dfx) = f(x);
        if fx == 0.0 {
            return x;
        }
        if (fx < 0.0) == lo_negative {
            lo = x;
        } else {
            hi = x;
        }
        let newton = x - fx / dfx;
        let inside = newton.is_finite() && newton >= lo && newton <= hi;
        if inside && (newton - x).abs() <= 2.0 * f64::EPSILON * x.abs() {
            // Converged: the step is at the rounding level of f.
            return newton;
        }
        let slow = (2.0 * fx).abs() > (dx_old * dfx).abs();
        let next = if newton.is_finite() && newton > lo && newton < hi && !slow {
            newton
        } else {
            0.5 * (lo + hi)
        };
        dx_old = next - x;
        if next == x || dx_old.abs() <= f64::EPSILON * x.abs() * 0.5 {
            return next;
        }
        // Adjacent floats bracket the root: the closer end is the answer.
        let mid = 0.5 * (lo + hi);
        if !(mid > lo && mid < hi) {
            let (a, b) = (f(lo).0.abs(), f(hi).0.abs());
            return if a <= b { lo } else { hi };
        }
        x = next;
    }
    x
}

/// A zero of `g` between `a` and `b`, where g(a) and g(b) (given) have opposite signs, by the
/// Illinois variant of regula falsi (the secant through the bracket's ends, the stale end's
/// value halved when the same end moves twice). Returns the last point evaluated: where g
/// vanishes, or once `narrow(a, b, x)` says the bracket around x is small enough, or after
/// `max` evaluations. `None` where g fails (a map undefined on the way).
pub fn illinois(
    mut g: impl FnMut(f64) -> Option<f64>,
    (mut a, mut ga): (f64, f64),
    (mut b, mut gb): (f64, f64),
    narrow: impl Fn(f64, f64, f64) -> bool,
    max: usize,
) -> Option<f64> {
    let mut side = 0;
    let mut last = None;
    for _ in 0..max {
        let x = if gb != ga {
            (a * gb - b * ga) / (gb - ga)
        } else {
            0.5 * (a + b)
        };
        let x = if x > a.min(b) && x < a.max(b) {
            x
        } else {
            0.5 * (a + b)
        };
        let gx = g(x)?;
        last = Some(x);
        if gx == 0.0 || narrow(a, b, x) {
            break;
        }
        if (gx < 0.0) == (gb < 0.0) {
            (b, gb) = (x, gx);
            if side == -1 {
                ga *= 0.5;
            }
            side = -1;
        } else {
            (a, ga) = (x, gx);
            if side == 1 {
                gb *= 0.5;
            }
            side = 1;
        }
        if narrow(a, b, x) {
            break;
        }
    }
    last
}

#[cfg(test)]
mod tests {
    use super::*;

    fn ulps(a: f64, b: f64) -> u64 {
        (a.to_bits() as i64 - b.to_bits() as i64).unsigned_abs()
    }

    #[test]
    fn square_root_of_two_to_one_ulp() {
        let r = newton_bracketed(|x| (x * x - 2.0, 2.0 * x), 0.0, 2.0, 1.0);
        assert!(ulps(r, 2f64.sqrt()) <= 1, "{r:e}");
    }

    #[test]
    fn cube_roots_over_many_scales_to_one_ulp() {
        for &t in &[1e-30f64, 1e-12, 1e-3, 0.3, 7.0, 1e6, 1e12] {
            let r = newton_bracketed(|x| (x * x * x - t, 3.0 * x * x), 0.0, t.max(1.0), t);
            assert!(ulps(r, t.cbrt()) <= 1, "t = {t:e}: {r:e} vs {:e}", t.cbrt());
        }
    }

    #[test]
    fn survives_a_useless_derivative() {
        // Derivative deliberately wrong: bisection must still converge.
        let r = newton_bracketed(|x| (x - 0.1234, 1e-30), -1.0, 1.0, 0.9);
        assert!(ulps(r, 0.1234) <= 1);
        // Root at an end of the bracket.
        assert_eq!(newton_bracketed(|x| (x, 1.0), 0.0, 1.0, 0.5), 0.0);
    }

    #[test]
    fn flat_transcendental_root() {
        // cos x − x has its root at the Dottie number.
        let r = newton_bracketed(|x| (x.cos() - x, -x.sin() - 1.0), 0.0, 1.0, 0.0);
        assert!(ulps(r, 0.739_085_133_215_160_6) <= 1);
    }

    #[test]
    fn illinois_finds_the_cube_root_of_two_to_a_few_ulps() {
        let g = |x: f64| Some(x * x * x - 2.0);
        let narrow = |a: f64, b: f64, x: f64| (b - a).abs() <= 4.0 * f64::EPSILON * x.abs();
        let x = illinois(g, (0.0, -2.0), (2.0, 6.0), narrow, 100).unwrap();
        assert!((x - 2f64.cbrt()).abs() <= 4.0 * f64::EPSILON, "{x}");
        // A failing g ends the search.
        assert_eq!(
            illinois(|_| None, (0.0, -1.0), (1.0, 1.0), narrow, 100),
            None
        );
    }
}
