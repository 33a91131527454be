//! Error-free transformations of floating-point sums and products (the building blocks of
//! double-double arithmetic), for the few places where a rounding error must be carried.

/// `(s, e)` with `s = fl(x + y)` and `x + y = s + e` exactly (Knuth's TwoSum).
#[inline]
pub fn two_sum(x: f64, y: f64) -> (f64, f64) {
    let s = x + y;
    let bb = s - x;
    (s, (x - (s - bb)) + (y - bb))
}

/// `(p, e)` with `p = fl(a b)` and `a b = p + e` exactly (by a fused multiply-add).
#[inline]
pub fn two_prod(a: f64, b: f64) -> (f64, f64) {
    let p = a * b;
    (p, a.mul_add(b, -p))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn sums_and_products_are_exact() {
        let (s, e) = two_sum(1.0, 1e-20);
        assert_eq!((s, e), (1.0, 1e-20));
        let (s, e) = two_sum(std::f64::consts::FRAC_PI_2, -1.5);
        assert_eq!(s + e, s);
        let x = 1.0 + f64::EPSILON;
        let (p, e) = two_prod(x, x);
        // (1 + ε)² = 1 + 2ε + ε²: the ε² is the error term.
        assert_eq!(p, 1.0 + 2.0 * f64::EPSILON);
        assert_eq!(e, f64::EPSILON * f64::EPSILON);
    }
}
