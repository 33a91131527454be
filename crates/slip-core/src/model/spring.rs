//! Leg-spring laws V(η).
//!
//! Everything downstream sees a law only through the [`Spring`] trait: the potential V, its
//! derivatives, and the divided difference of W(η) = η² V(η) that keeps the radicand of (2.10)
//! free of cancellation near the turning point. A point on the leg is passed as the pair
//! (η, s) with s = η0 − η the compression, both accurate, so a law can use whichever form is
//! cancellation-free near rest length.

use crate::base::error::{Error, positive};
use crate::numerics::eft::two_prod;
use crate::numerics::scalar::{Scalar, c};

/// The energy scale of one gravity-free stance entered at speed v.
#[derive(Debug, Clone, Copy)]
pub struct Kinetic<T> {
    /// ε = 2 / (m v²): V ε is the spring's share of the touchdown kinetic energy.
    pub eps: T,
    /// A per-stance constant the law computes once ([`Spring::stance_constant`]).
    pub c0: T,
}

/// A leg-spring potential V(η) with V(η0) = 0, for η in (0, η0].
pub trait Spring: Send + Sync + std::fmt::Debug {
    /// V at leg length `eta` (compression `s` = η0 − η).
    fn potential<T: Scalar>(&self, eta: T, s: T, eta0: f64) -> T;

    /// V′(η) (negative while the spring pushes the leg outwards).
    fn dpotential<T: Scalar>(&self, eta: T, s: T, eta0: f64) -> T;

    /// V″(η).
    fn d2potential<T: Scalar>(&self, eta: T, s: T, eta0: f64) -> T;

    /// The law made ready for rest length `eta0`, and checked there: what a hopper calls at
    /// construction. Laws whose form is fixed (the built-ins) need nothing.
    fn bind(self, _eta0: f64) -> Result<Self, Error>
    where
        Self: Sized,
    {
        Ok(self)
    }

    /// (V, V′) at one point: what a root solve on the energy balance asks for at each step.
    /// A law known through a program gets both from one pass.
    #[inline]
    fn potential_and_derivative(&self, eta: f64, s: f64, eta0: f64) -> (f64, f64) {
        (self.potential(eta, s, eta0), self.dpotential(eta, s, eta0))
    }

    /// A constant the law wants precomputed once per stance (default 0). The linear law uses it
    /// for 1 − k η0²/(m v²) to full precision: the kinetic factor at zero length, whose sign
    /// is the change of type of section 2.1.6.
    fn stance_constant<T: Scalar>(&self, _eta0: f64, _m: f64, _v: T) -> T {
        T::zero()
    }

    /// The kinetic factor 1 − ε V(η) (the radial kinetic energy share left at η, before the
    /// angular part), computed without cancellation where the law can.
    fn kinetic_factor<T: Scalar>(&self, k: &Kinetic<T>, eta: T, s: T, eta0: f64) -> T {
        -(k.eps * self.potential(eta, s, eta0)) + 1.0
    }

    /// The divided difference G[x, y] of G(η) = η² (1 − ε V(η)): the radicand of (2.10) times η²
    /// is Q = G − a², so Q(x) = (x − y) G[x, y] when Q(y) = 0. It must be computed without
    /// cancellation; the default is (x + y) − ε W[x, y].
    fn g_divided_difference<T: Scalar>(
        &self,
        k: &Kinetic<T>,
        x: T,
        sx: T,
        y: T,
        sy: T,
        eta0: f64,
    ) -> T {
        x + y - k.eps * self.w_divided_difference(x, sx, y, sy, eta0)
    }

    /// [`Spring::g_divided_difference`] at N points x against one y: what the sweep
    /// quadrature asks for, a panel of nodes at a time. The default evaluates point by point;
    /// a law known through a program evaluates the panel in one pass.
    #[inline]
    fn g_divided_difference_panel<T: Scalar, const N: usize>(
        &self,
        k: &Kinetic<T>,
        x: &[T; N],
        sx: &[T; N],
        y: T,
        sy: T,
        eta0: f64,
    ) -> [T; N] {
        std::array::from_fn(|l| self.g_divided_difference(k, x[l], sx[l], y, sy, eta0))
    }

    /// The value of the law's constant `name` (`"k"`, `"c"`, ...), or `None` if it has none
    /// of that name: what continuation in a spring parameter reads.
    fn constant(&self, _name: &str) -> Option<f64> {
        None
    }

    /// The same law with its constant `name` set to `value` (validated), or `None` if it has
    /// no constant of that name.
    fn with_constant(&self, _name: &str, _value: f64) -> Option<Result<Self, Error>>
    where
        Self: Sized,
    {
        None
    }

    /// The same law in units where lengths are multiplied by 2^`length` and energies by
    /// 2^`energy`, or `None` when it cannot re-express its constants (a formula, a host
    /// function: those are evaluated in the hopper's units). Scaling by powers of two is exact,
    /// so the law computes the same bits in either; the gravity-free stance uses it to work with
    /// η0, m and v of order one, where no intermediate (η² V, a product of three lengths) can
    /// leave the range of doubles.
    fn in_units(&self, _length: i32, _energy: i32) -> Option<Self>
    where
        Self: Sized,
    {
        None
    }

    /// The divided difference W[x, y] = (W(x) − W(y)) / (x − y) of W(η) = η² V(η).
    ///
    /// The default is exact in exact arithmetic for every law: a direct difference when x and y
    /// are far apart, otherwise a 5-point Gauss–Legendre rule for ∫₀¹ W′(y + τ(x − y)) dτ, which
    /// has no cancellation. Built-in laws override it with closed forms.
    fn w_divided_difference<T: Scalar>(&self, x: T, sx: T, y: T, sy: T, eta0: f64) -> T {
        let h = x - y;
        let scale = x.value().abs().max(y.value().abs());
        if h.value().abs() > 0.25 * scale {
            let wx = x * x * self.potential(x, sx, eta0);
            let wy = y * y * self.potential(y, sy, eta0);
            return (wx - wy) / h;
        }
        // Gauss–Legendre on [0, 1]: nodes (1 ± ξ)/2.
        const XI: [f64; 3] = [0.0, 0.538_469_310_105_683_1, 0.906_179_845_938_664];
        const WT: [f64; 3] = [
            0.568_888_888_888_888_9,
            0.478_628_670_499_366_5,
            0.236_926_885_056_189_1,
        ];
        let dw = |tau: f64| {
            let eta = y + h * tau;
            let s = sy - h * tau;
            eta * self.potential(eta, s, eta0) * 2.0 + eta * eta * self.dpotential(eta, s, eta0)
        };
        let mut acc = dw(0.5) * WT[0];
        for i in 1..3 {
            acc += (dw(0.5 * (1.0 - XI[i])) + dw(0.5 * (1.0 + XI[i]))) * WT[i];
        }
        acc * 0.5
    }
}

/// Hooke's law V(η) = k/2 (η − η0)² (section 3.1).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct LinearSpring {
    /// Stiffness k > 0.
    pub k: f64,
}

impl LinearSpring {
    /// A linear spring of stiffness `k`.
    pub fn new(k: f64) -> Result<Self, Error> {
        Ok(Self {
            k: positive("k", k)?,
        })
    }
}

impl Spring for LinearSpring {
    fn constant(&self, name: &str) -> Option<f64> {
        (name == "k").then_some(self.k)
    }

    fn with_constant(&self, name: &str, value: f64) -> Option<Result<Self, Error>> {
        (name == "k").then(|| Self::new(value))
    }

    #[inline]
    fn in_units(&self, length: i32, energy: i32) -> Option<Self> {
        // k is an energy over a length squared.
        let k = crate::numerics::units::ldexp(self.k, energy - 2 * length);
        (k.is_normal()).then_some(Self { k })
    }

    #[inline]
    fn potential<T: Scalar>(&self, _eta: T, s: T, _eta0: f64) -> T {
        s * s * (0.5 * self.k)
    }

    #[inline]
    fn dpotential<T: Scalar>(&self, _eta: T, s: T, _eta0: f64) -> T {
        -s * self.k
    }

    #[inline]
    fn d2potential<T: Scalar>(&self, _eta: T, _s: T, _eta0: f64) -> T {
        c(self.k)
    }

    #[inline]
    fn w_divided_difference<T: Scalar>(&self, x: T, sx: T, y: T, sy: T, eta0: f64) -> T {
        // W = k/2 (η s)²; η s difference: x sx − y sy = (x − y)(sx + sy − η0).
        (x * sx + y * sy) * (sx + sy - eta0) * (0.5 * self.k)
    }

    fn stance_constant<T: Scalar>(&self, eta0: f64, m: f64, v: T) -> T {
        // w0 = 1 − k η0² / (m v²) = (m v² − k η0²) / (m v²), with both products exact (FMA) so
        // that w0 keeps its relative precision next to the change of type (w0 = 0).
        let vv = v.value();
        let (p, pe) = two_prod(m, vv);
        let (q, qe) = two_prod(p, vv);
        let (r, re) = two_prod(self.k, eta0);
        let (u, ue) = two_prod(r, eta0);
        let mv2_lo = qe + pe * vv;
        let diff = (q - u) + (mv2_lo - ue - re * eta0);
        let w0 = diff / (q + mv2_lo);
        let w0_t = -crate::numerics::scalar::per_mv2(m, v) * (self.k * eta0 * eta0) + 1.0;
        w0_t + (w0 - w0_t.value())
    }

    #[inline]
    fn kinetic_factor<T: Scalar>(&self, k: &Kinetic<T>, eta: T, s: T, eta0: f64) -> T {
        let kappa = k.eps * (0.5 * self.k);
        if s.value() > 0.5 * eta0 {
            // 1 − κ s² = w0 + κ η (η0 + s): no cancellation when w0 ≥ 0 (above v_c).
            k.c0 + kappa * eta * (s + eta0)
        } else {
            -(kappa * s * s) + 1.0
        }
    }

    #[inline]
    fn g_divided_difference<T: Scalar>(
        &self,
        k: &Kinetic<T>,
        x: T,
        sx: T,
        y: T,
        sy: T,
        eta0: f64,
    ) -> T {
        let kappa = k.eps * (0.5 * self.k);
        if (sx + sy).value() > eta0 {
            // Deep compression: G[x, y] = w0 (x + y) + κ [(x² + y²)(sx + sy) + 2 η0 x y].
            k.c0 * (x + y) + kappa * ((x * x + y * y) * (sx + sy) + x * y * (2.0 * eta0))
        } else {
            // Shallow: G[x, y] = (x + y) + κ (x sx + y sy)(x + y − η0), all terms positive.
            x + y + kappa * (x * sx + y * sy) * (-(sx + sy) + eta0)
        }
    }
}

/// The paper's air spring V(η) = c/2 (1/η² − 1/η0²) (sections 3.2, 4.2; Appendix A).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct AirSpring {
    /// Strength c > 0.
    pub c: f64,
}

impl AirSpring {
    /// An air spring of strength `c`.
    pub fn new(c: f64) -> Result<Self, Error> {
        Ok(Self {
            c: positive("c", c)?,
        })
    }
}

impl Spring for AirSpring {
    fn constant(&self, name: &str) -> Option<f64> {
        (name == "c").then_some(self.c)
    }

    fn with_constant(&self, name: &str, value: f64) -> Option<Result<Self, Error>> {
        (name == "c").then(|| Self::new(value))
    }

    #[inline]
    fn in_units(&self, length: i32, energy: i32) -> Option<Self> {
        // c is an energy times a length squared.
        let c = crate::numerics::units::ldexp(self.c, energy + 2 * length);
        (c.is_normal()).then_some(Self { c })
    }

    #[inline]
    fn potential<T: Scalar>(&self, eta: T, s: T, eta0: f64) -> T {
        // (1/η² − 1/η0²) = s (η0 + η) / (η² η0²)
        s * (eta + eta0) / (eta * eta) * (0.5 * self.c / (eta0 * eta0))
    }

    #[inline]
    fn dpotential<T: Scalar>(&self, eta: T, _s: T, _eta0: f64) -> T {
        -(eta * eta * eta).recip() * self.c
    }

    #[inline]
    fn d2potential<T: Scalar>(&self, eta: T, _s: T, _eta0: f64) -> T {
        let e2 = eta * eta;
        (e2 * e2).recip() * (3.0 * self.c)
    }

    #[inline]
    fn w_divided_difference<T: Scalar>(&self, x: T, _sx: T, y: T, _sy: T, eta0: f64) -> T {
        // W = c/2 (1 − η²/η0²) is quadratic.
        -(x + y) * (0.5 * self.c / (eta0 * eta0))
    }
}

/// The air spring of the lateral leg spring model, V(η) = c/2 (1/η − 1/η0)² (ref. \[17\] of the paper).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct AirSpringLls {
    /// Strength c > 0.
    pub c: f64,
}

impl AirSpringLls {
    /// An LLS air spring of strength `c`.
    pub fn new(c: f64) -> Result<Self, Error> {
        Ok(Self {
            c: positive("c", c)?,
        })
    }
}

impl Spring for AirSpringLls {
    fn constant(&self, name: &str) -> Option<f64> {
        (name == "c").then_some(self.c)
    }

    fn with_constant(&self, name: &str, value: f64) -> Option<Result<Self, Error>> {
        (name == "c").then(|| Self::new(value))
    }

    #[inline]
    fn in_units(&self, length: i32, energy: i32) -> Option<Self> {
        // c is an energy times a length squared.
        let c = crate::numerics::units::ldexp(self.c, energy + 2 * length);
        (c.is_normal()).then_some(Self { c })
    }

    #[inline]
    fn potential<T: Scalar>(&self, eta: T, s: T, eta0: f64) -> T {
        // (1/η − 1/η0) = s / (η η0)
        let q = s / eta;
        q * q * (0.5 * self.c / (eta0 * eta0))
    }

    #[inline]
    fn dpotential<T: Scalar>(&self, eta: T, s: T, eta0: f64) -> T {
        -s / (eta * eta * eta) * (self.c / eta0)
    }

    #[inline]
    fn d2potential<T: Scalar>(&self, eta: T, s: T, eta0: f64) -> T {
        // V″ = c (3/η⁴ − 2/(η0 η³)) = c (3 η0 − 2 η) / (η0 η⁴) = c (η + 3 s)/(η0 η⁴)
        let e2 = eta * eta;
        (eta + s * 3.0) / (e2 * e2) * (self.c / eta0)
    }

    #[inline]
    fn w_divided_difference<T: Scalar>(&self, _x: T, sx: T, _y: T, sy: T, eta0: f64) -> T {
        // W = c/2 (s/η0)²  ⇒  W[x, y] = −c (sx + sy) / (2 η0²).
        -(sx + sy) * (0.5 * self.c / (eta0 * eta0))
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::model::law::SpringLaw;
    use approx::assert_relative_eq;

    /// The same law without its closed-form divided difference, to test the default.
    #[derive(Debug)]
    struct Generic<S: Spring>(S);

    impl<S: Spring> Spring for Generic<S> {
        fn potential<T: Scalar>(&self, eta: T, s: T, eta0: f64) -> T {
            self.0.potential(eta, s, eta0)
        }
        fn dpotential<T: Scalar>(&self, eta: T, s: T, eta0: f64) -> T {
            self.0.dpotential(eta, s, eta0)
        }
        fn d2potential<T: Scalar>(&self, eta: T, s: T, eta0: f64) -> T {
            self.0.d2potential(eta, s, eta0)
        }
    }

    fn laws() -> Vec<SpringLaw> {
        vec![
            SpringLaw::Linear(LinearSpring { k: 37.0 }),
            SpringLaw::Air(AirSpring { c: 2.5 }),
            SpringLaw::AirLls(AirSpringLls { c: 4.0 }),
        ]
    }

    #[test]
    fn potentials_vanish_at_rest_length_and_match_their_formulas() {
        let eta0 = 1.3;
        for law in laws() {
            assert_eq!(law.potential(eta0, 0.0, eta0), 0.0);
            let eta = 0.7;
            let v = law.potential(eta, eta0 - eta, eta0);
            let expected = match &law {
                SpringLaw::Linear(l) => 0.5 * l.k * (eta - eta0).powi(2),
                SpringLaw::Air(a) => 0.5 * a.c * (1.0 / (eta * eta) - 1.0 / (eta0 * eta0)),
                SpringLaw::AirLls(a) => 0.5 * a.c * (1.0 / eta - 1.0 / eta0).powi(2),
                _ => unreachable!("built-in laws only"),
            };
            assert_relative_eq!(v, expected, max_relative = 1e-14);
        }
    }

    #[test]
    fn derivatives_match_central_differences() {
        let eta0 = 1.3;
        let h = 1e-5;
        for law in laws() {
            for &eta in &[0.2, 0.6, 1.1, 1.29] {
                let v = |e: f64| law.potential(e, eta0 - e, eta0);
                let dv = |e: f64| law.dpotential(e, eta0 - e, eta0);
                let fd1 = (v(eta + h) - v(eta - h)) / (2.0 * h);
                let fd2 = (dv(eta + h) - dv(eta - h)) / (2.0 * h);
                assert_relative_eq!(dv(eta), fd1, max_relative = 1e-8, epsilon = 1e-9);
                assert_relative_eq!(
                    law.d2potential(eta, eta0 - eta, eta0),
                    fd2,
                    max_relative = 1e-8
                );
            }
        }
    }

    #[test]
    fn linear_kinetic_forms_match_the_plain_ones() {
        let (eta0, m) = (1.5, 1.0);
        let law = LinearSpring { k: 100.0 };
        let generic = Generic(law);
        for &v in &[3.0, 14.9, 15.0, 15.2, 40.0] {
            let k = Kinetic {
                eps: 2.0 / (m * v * v),
                c0: law.stance_constant(eta0, m, v),
            };
            assert!((k.c0 - (1.0 - 100.0 * eta0 * eta0 / (m * v * v))).abs() < 1e-15);
            for &(x, y) in &[(0.9, 0.3), (1.2, 1.1999), (0.05, 0.01), (1.49, 0.7)] {
                let (sx, sy) = (eta0 - x, eta0 - y);
                let plain = generic.g_divided_difference(&k, x, sx, y, sy, eta0);
                let ours = law.g_divided_difference(&k, x, sx, y, sy, eta0);
                assert_relative_eq!(ours, plain, max_relative = 1e-12, epsilon = 1e-14);
                let kf = law.kinetic_factor(&k, x, sx, eta0);
                assert_relative_eq!(kf, 1.0 - k.eps * 50.0 * sx * sx, epsilon = 1e-14);
            }
        }
    }

    #[test]
    fn closed_form_divided_differences_match_the_generic_default() {
        let eta0 = 1.3;
        for law in laws() {
            let generic = Generic(law.clone());
            for &(x, y) in &[(0.9, 0.3), (1.2, 1.1999), (0.5, 0.5 + 1e-12), (1.29, 0.01)] {
                let (sx, sy) = (eta0 - x, eta0 - y);
                let exact = law.w_divided_difference(x, sx, y, sy, eta0);
                let dflt = generic.w_divided_difference(x, sx, y, sy, eta0);
                assert_relative_eq!(exact, dflt, max_relative = 1e-11);
            }
        }
    }
}
