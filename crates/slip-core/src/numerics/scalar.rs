//! The number type that flows through the maps.
//!
//! Every map is written once, generic over [`Scalar`]: with `f64` it gives values, with
//! [`Dual64`] the exact first derivative with respect to whichever input was seeded
//! (forward-mode automatic differentiation through the root solve and the quadrature), with
//! [`DualSVec64`] the derivatives with respect to K inputs at once (the variational equations of
//! an integrated stance are the right-hand side evaluated in it).

use nalgebra::SVector;
use num_dual::{Derivative, Dual64, DualNum, DualSVec64};

/// A real number or a dual number carrying derivatives.
pub trait Scalar: DualNum<f64> + Copy + Send + Sync {
    /// Whether the type carries derivatives (false only for `f64`): a law known through a
    /// program evaluates its derivatives only when they are carried.
    const DERIVATIVES: bool;

    /// The value part.
    fn value(self) -> f64;

    /// NaN in every part (an undefined result carries no derivative either).
    fn nan() -> Self;

    /// `f(self)` for a function known only through `f`, `f'` and `f''` at the value part.
    fn lift(self, f0: f64, f1: f64, f2: f64) -> Self;
}

impl Scalar for f64 {
    const DERIVATIVES: bool = false;

    #[inline(always)]
    fn nan() -> Self {
        f64::NAN
    }

    #[inline(always)]
    fn value(self) -> f64 {
        self
    }

    #[inline(always)]
    fn lift(self, f0: f64, _f1: f64, _f2: f64) -> Self {
        f0
    }
}

impl Scalar for Dual64 {
    const DERIVATIVES: bool = true;

    #[inline(always)]
    fn nan() -> Self {
        Dual64::new(f64::NAN, f64::NAN)
    }

    #[inline(always)]
    fn value(self) -> f64 {
        self.re
    }

    #[inline(always)]
    fn lift(self, f0: f64, f1: f64, _f2: f64) -> Self {
        Dual64::new(f0, f1 * self.eps)
    }
}

/// `x` as a constant of type `T`.
#[inline(always)]
pub fn c<T: Scalar>(x: f64) -> T {
    T::from(x)
}

impl<const K: usize> Scalar for DualSVec64<K> {
    const DERIVATIVES: bool = true;

    #[inline(always)]
    fn nan() -> Self {
        DualSVec64::new(f64::NAN, Derivative::some(SVector::repeat(f64::NAN)))
    }

    #[inline(always)]
    fn value(self) -> f64 {
        self.re
    }

    #[inline(always)]
    fn lift(self, f0: f64, f1: f64, _f2: f64) -> Self {
        DualSVec64::new(f0, self.eps * f1)
    }
}

/// `x` as a variable of a [`DualSVec64`]: value `x`, derivative `d` (∂x/∂p for the K inputs p).
#[inline(always)]
pub fn seeded<const K: usize>(x: f64, d: SVector<f64, K>) -> DualSVec64<K> {
    DualSVec64::new(x, Derivative::some(d))
}

/// The derivative part of a [`DualSVec64`] (zeros when it carries none).
#[inline(always)]
pub fn gradient<const K: usize>(x: &DualSVec64<K>) -> SVector<f64, K> {
    x.eps
        .unwrap_generic(nalgebra::Const::<K>, nalgebra::Const::<1>)
}

/// 1/(m v²) as a `T`, through r = 1/(v √m) squared.
///
/// A dual reciprocal carries −1/b² as its derivative factor: for b = m v² below ~1e-154 that
/// overflows, and a zero derivative part times it is NaN. v √m = √(m v²) stays within
/// [1e-150, 1e150] for the speeds the maps accept (m v² in [1e-300, 1e300]), so every part
/// stays finite.
#[inline(always)]
pub fn per_mv2<T: Scalar>(m: f64, v: T) -> T {
    let vv = v.value();
    let mv2 = m * vv * vv;
    if (1e-100..=1e100).contains(&mv2) {
        // Far from both ends (and so in the stance's own units): the plain reciprocal.
        (v * v * m).recip()
    } else {
        let r = (v * m.sqrt()).recip();
        r * r
    }
}
