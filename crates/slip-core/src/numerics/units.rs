//! Exact changes of unit by powers of two.
//!
//! Multiplying by 2^e changes no significand bit, so a computation whose every operation is
//! consistent in its dimensions gives the same bits in units scaled by powers of two, unless an
//! intermediate leaves the range of doubles. Computing in units where the hopper's own scales
//! are of order one keeps every intermediate (a product of three lengths, η² V) in range without
//! changing a single result that was in range before.

/// x · 2^e, exact unless the result is subnormal, zero or infinite.
#[inline]
pub fn ldexp(x: f64, e: i32) -> f64 {
    if (-1022..=1023).contains(&e) {
        return x * pow2(e);
    }
    // 2^±1000 steps keep each factor a normal double.
    let (mut x, mut e) = (x, e);
    while e > 1000 {
        x *= pow2(1000);
        e -= 1000;
    }
    while e < -1000 {
        x *= pow2(-1000);
        e += 1000;
    }
    x * pow2(e)
}

/// 2^e for e in [-1022, 1023], built from its bits.
#[inline(always)]
fn pow2(e: i32) -> f64 {
    debug_assert!((-1022..=1023).contains(&e));
    f64::from_bits(((e + 1023) as u64) << 52)
}

/// The exponent n with x · 2^-n in [1, 2), for finite x > 0 (subnormals included).
///
/// Scaling each of a hopper's inputs by 2^-n makes them the same doubles in any units that
/// differ by powers of two, so everything computed from them is the same too.
#[inline]
pub fn binary_exponent(x: f64) -> i32 {
    debug_assert!(x.is_finite() && x > 0.0);
    let (y, shift) = if x.is_normal() {
        (x, 0)
    } else {
        (x * pow2(64), 64)
    };
    ((y.to_bits() >> 52) & 0x7ff) as i32 - 1023 - shift
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn scaled_values_lie_in_one_to_two() {
        for &x in &[
            1.0,
            1.5,
            2.0,
            3.999,
            4.0,
            5e-324,
            1e-310,
            1e-200,
            1e300,
            f64::MAX,
            0.3,
        ] {
            let n = binary_exponent(x);
            let y = ldexp(x, -n);
            assert!((1.0..2.0).contains(&y), "{x}: {n} gives {y}");
        }
    }

    #[test]
    fn ldexp_is_exact_across_the_range() {
        assert_eq!(ldexp(3.0, 2000).to_bits(), f64::INFINITY.to_bits());
        assert_eq!(ldexp(ldexp(0.7, -900), 900), 0.7);
        assert_eq!(ldexp(ldexp(0.7, 1020), -1020), 0.7);
        assert_eq!(ldexp(f64::MIN_POSITIVE, -52), 5e-324);
        assert_eq!(ldexp(5e-324, 1074), 1.0);
        assert_eq!(binary_exponent(5e-324), -1074);
        assert_eq!(binary_exponent(f64::MAX), 1023);
    }
}
