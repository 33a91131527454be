//! Adaptive Gauss–Kronrod quadrature (G10/K21, QUADPACK's QAG strategy), generic over [`Scalar`].
//!
//! The integrand takes a real abscissa and returns a `T`, so a dual-number integrand gives the
//! value and the exact derivative of the same discrete rule. Subdivision is driven by the value
//! part's error estimate. No allocation: segments live in a fixed-size array.

// The node tables are QUADPACK's, kept verbatim to 33 digits so they can be checked against it.
#![allow(clippy::excessive_precision)]

use crate::numerics::scalar::Scalar;

/// Kronrod abscissae on [−1, 1] (non-negative half, QUADPACK `qk21`); odd indices are Gauss points.
const XGK: [f64; 11] = [
    0.995_657_163_025_808_080_735_527_280_689_003,
    0.973_906_528_517_171_720_077_964_012_084_452,
    0.930_157_491_355_708_226_001_207_180_059_508,
    0.865_063_366_688_984_510_732_096_688_423_493,
    0.780_817_726_586_416_897_063_717_578_345_042,
    0.679_409_568_299_024_406_234_327_365_114_874,
    0.562_757_134_668_604_683_339_000_099_272_694,
    0.433_395_394_129_247_190_799_265_943_165_784,
    0.294_392_862_701_460_198_131_126_603_103_866,
    0.148_874_338_981_631_210_884_826_001_129_720,
    0.0,
];
/// Kronrod weights.
const WGK: [f64; 11] = [
    0.011_694_638_867_371_874_278_064_396_062_192,
    0.032_558_162_307_964_727_478_818_972_459_390,
    0.054_755_896_574_351_996_031_381_300_244_580,
    0.075_039_674_810_919_952_767_043_140_916_190,
    0.093_125_454_583_697_605_535_065_465_083_366,
    0.109_387_158_802_297_641_899_210_590_325_805,
    0.123_491_976_262_065_851_077_208_980_223_911,
    0.134_709_217_311_473_325_928_054_001_771_707,
    0.142_775_938_577_060_080_797_094_273_138_717,
    0.147_739_104_901_338_491_374_841_515_972_068,
    0.149_445_554_002_916_905_664_936_468_389_821,
];
/// Weights of the 10-point Gauss rule, for the abscissae `XGK[1]`, `XGK[3]`, …, `XGK[9]`.
const WG: [f64; 5] = [
    0.066_671_344_308_688_137_593_568_809_893_332,
    0.149_451_349_150_580_593_145_776_339_657_697,
    0.219_086_362_515_982_043_995_534_934_228_163,
    0.269_266_719_309_996_355_091_226_921_569_469,
    0.295_524_224_714_752_870_173_892_994_651_338,
];
/// Points per panel.
pub const PANEL: usize = 21;

/// Most segments an adaptive integration may use.
pub const MAX_SEGMENTS: usize = 64;

/// Accuracy requested from [`integrate`].
#[derive(Debug, Clone, Copy)]
pub struct Tolerance {
    /// Absolute error bound.
    pub abs: f64,
    /// Relative error bound; the target is `max(abs, rel · |I|)`.
    pub rel: f64,
}

/// The outcome of an adaptive integration.
#[derive(Debug, Clone, Copy)]
pub struct Quadrature<T> {
    /// The integral.
    pub value: T,
    /// QUADPACK's estimate of the absolute error of the value part.
    pub error: f64,
    /// Segments in the final partition.
    pub segments: usize,
    /// Integrand evaluations.
    pub evaluations: usize,
    /// Whether the error estimate met the tolerance.
    pub converged: bool,
}

/// One 21-point Kronrod panel on [a, b]: (Kronrod value, QUADPACK error estimate).
#[inline]
pub fn kronrod21<T: Scalar, F: FnMut(f64) -> T>(f: &mut F, a: f64, b: f64) -> (T, f64) {
    kronrod21_panel(
        &mut |u: &[f64; PANEL], out: &mut [T; PANEL]| {
            for (o, &x) in out.iter_mut().zip(u) {
                *o = f(x);
            }
        },
        a,
        b,
    )
}

/// The nodes of the 21-point panel on [a, b]: the centre, then centre ∓ h x_j for j = 0..10.
#[inline]
fn panel_nodes(a: f64, b: f64) -> [f64; PANEL] {
    let centr = 0.5 * (a + b);
    let hlgth = 0.5 * (b - a);
    let mut u = [centr; PANEL];
    for j in 0..10 {
        let dx = hlgth * XGK[j];
        u[1 + j] = centr - dx;
        u[11 + j] = centr + dx;
    }
    u
}

/// [`kronrod21`] with the integrand evaluated at all 21 nodes in one call, `f(nodes, values)`
/// (a law known through a program evaluates them in one pass).
#[inline]
pub fn kronrod21_panel<T: Scalar, F: FnMut(&[f64; PANEL], &mut [T; PANEL])>(
    f: &mut F,
    a: f64,
    b: f64,
) -> (T, f64) {
    let hlgth = 0.5 * (b - a);
    let nodes = panel_nodes(a, b);
    let mut values = [T::zero(); PANEL];
    f(&nodes, &mut values);
    let fc = values[0];
    let mut resg = T::zero();
    let mut resk = fc * WGK[10];
    let mut fv1 = [0.0f64; 10];
    let mut fv2 = [0.0f64; 10];
    let mut resabs = fc.value().abs() * WGK[10];
    for j in 0..10 {
        let f1 = values[1 + j];
        let f2 = values[11 + j];
        let sum = f1 + f2;
        resk += sum * WGK[j];
        if j % 2 == 1 {
            resg += sum * WG[j / 2];
        }
        fv1[j] = f1.value();
        fv2[j] = f2.value();
        resabs += (fv1[j].abs() + fv2[j].abs()) * WGK[j];
    }
    let reskh = resk.value() * 0.5;
    let mut resasc = WGK[10] * (fc.value() - reskh).abs();
    for j in 0..10 {
        resasc += WGK[j] * ((fv1[j] - reskh).abs() + (fv2[j] - reskh).abs());
    }
    let result = resk * hlgth;
    let resabs = resabs * hlgth.abs();
    let resasc = resasc * hlgth.abs();
    let mut abserr = ((resk.value() - resg.value()) * hlgth).abs();
    if resasc != 0.0 && abserr != 0.0 {
        let x = 200.0 * abserr / resasc;
        abserr = resasc * (x * x.sqrt()).min(1.0); // QUADPACK's (200 |K − G| / resasc)^1.5
    }
    if resabs > f64::MIN_POSITIVE / (50.0 * f64::EPSILON) {
        abserr = abserr.max(50.0 * f64::EPSILON * resabs);
    }
    (result, abserr)
}

/// ∫ f over `[breaks[0], breaks[last]]` with the given initial partition, refined adaptively by
/// bisecting the segment with the largest error until the total error meets `tol`.
pub fn integrate<T: Scalar, F: FnMut(f64) -> T>(
    mut f: F,
    breaks: &[f64],
    tol: Tolerance,
) -> Quadrature<T> {
    integrate_panels(
        |u: &[f64; PANEL], out: &mut [T; PANEL]| {
            for (o, &x) in out.iter_mut().zip(u) {
                *o = f(x);
            }
        },
        breaks,
        tol,
    )
}

/// [`integrate`] with the integrand evaluated a panel of 21 nodes at a time (see
/// [`kronrod21_panel`]).
pub fn integrate_panels<T: Scalar, F: FnMut(&[f64; PANEL], &mut [T; PANEL])>(
    mut f: F,
    breaks: &[f64],
    tol: Tolerance,
) -> Quadrature<T> {
    debug_assert!(breaks.len() >= 2 && breaks.len() <= MAX_SEGMENTS + 1);
    let mut lo = [0.0f64; MAX_SEGMENTS];
    let mut hi = [0.0f64; MAX_SEGMENTS];
    let mut val = [T::zero(); MAX_SEGMENTS];
    let mut err = [0.0f64; MAX_SEGMENTS];
    let mut n = 0;
    for w in breaks.windows(2) {
        let (v, e) = kronrod21_panel(&mut f, w[0], w[1]);
        lo[n] = w[0];
        hi[n] = w[1];
        val[n] = v;
        err[n] = e;
        n += 1;
    }
    loop {
        let total: T = val[..n].iter().copied().fold(T::zero(), |s, v| s + v);
        let total_err: f64 = err[..n].iter().sum();
        let target = tol.abs.max(tol.rel * total.value().abs());
        if total_err <= target || n == MAX_SEGMENTS {
            return Quadrature {
                value: total,
                error: total_err,
                segments: n,
                evaluations: PANEL * (n + n - (breaks.len() - 1)),
                converged: total_err <= target,
            };
        }
        let worst = (0..n)
            .max_by(|&i, &j| err[i].total_cmp(&err[j]))
            .unwrap_or(0);
        let (a, b) = (lo[worst], hi[worst]);
        let mid = 0.5 * (a + b);
        if !(mid > a && mid < b) {
            // The segment cannot be split further in floating point.
            return Quadrature {
                value: total,
                error: total_err,
                segments: n,
                evaluations: PANEL * (n + n - (breaks.len() - 1)),
                converged: false,
            };
        }
        let (v1, e1) = kronrod21_panel(&mut f, a, mid);
        let (v2, e2) = kronrod21_panel(&mut f, mid, b);
        hi[worst] = mid;
        val[worst] = v1;
        err[worst] = e1;
        lo[n] = mid;
        hi[n] = b;
        val[n] = v2;
        err[n] = e2;
        n += 1;
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use num_dual::{Dual64, DualNum};

    const TIGHT: Tolerance = Tolerance {
        abs: 1e-15,
        rel: 1e-15,
    };

    #[test]
    fn kronrod21_is_exact_on_polynomials_up_to_degree_31() {
        for deg in 0..=31 {
            let (v, _) = kronrod21(&mut |x: f64| x.powi(deg), 0.0, 1.0);
            let exact = 1.0 / (deg as f64 + 1.0);
            assert!(
                (v - exact).abs() <= 4.0 * f64::EPSILON,
                "degree {deg}: {v} vs {exact}"
            );
        }
        // Degree 32 is beyond the rule's degree 3·10 + 1 = 31.
        let (v, _) = kronrod21(&mut |x: f64| x.powi(32), -1.0, 1.0);
        assert!((v - 2.0 / 33.0).abs() > 1e-13);
    }

    #[test]
    fn gauss10_embedded_rule_is_exact_to_degree_19() {
        let diff = |deg: i32| {
            let f = |x: f64| x.powi(deg);
            let mut g = 0.0;
            for j in (1..10).step_by(2) {
                g += (f(-XGK[j]) + f(XGK[j])) * WG[j / 2];
            }
            let exact = if deg % 2 == 0 {
                2.0 / (deg as f64 + 1.0)
            } else {
                0.0
            };
            (g - exact).abs()
        };
        for deg in 0..=19 {
            assert!(diff(deg) < 1e-15, "degree {deg}");
        }
        assert!(diff(20) > 1e-7);
    }

    #[test]
    fn adaptive_rule_resolves_a_peak_and_an_endpoint_singularity() {
        let tol = Tolerance {
            abs: 1e-15,
            rel: 1e-13,
        };
        let q = integrate(|x: f64| 1.0 / (1e-4 + x * x), &[-1.0, 1.0], tol);
        let exact = 2.0 * (1.0f64 / 1e-2).atan() / 1e-2;
        assert!(q.converged);
        assert!(
            (q.value - exact).abs() < 1e-12 * exact,
            "{} vs {exact}",
            q.value
        );
        let q = integrate(|x: f64| x.sqrt(), &[0.0, 1.0], TIGHT);
        assert!((q.value - 2.0 / 3.0).abs() < 1e-13);
    }

    #[test]
    fn dual_integrand_gives_the_derivative_of_the_integral() {
        // d/dp ∫₀¹ exp(p x) dx at p = 0.7 equals ∫₀¹ x exp(p x) dx.
        let p = Dual64::from_re(0.7).derivative();
        let q = integrate(|x: f64| (p * x).exp(), &[0.0, 1.0], TIGHT);
        let exact = |p: f64| ((p * 1.0).exp() * (p - 1.0) + 1.0) / (p * p);
        assert!((q.value.re - (0.7f64.exp() - 1.0) / 0.7).abs() < 1e-15);
        assert!((q.value.eps - exact(0.7)).abs() < 1e-15);
    }

    #[test]
    fn stops_when_segments_run_out() {
        let q = integrate(|x: f64| if x < 0.3 { 0.0 } else { 1.0 }, &[0.0, 1.0], TIGHT);
        assert!(q.segments <= MAX_SEGMENTS);
        assert!((q.value - 0.7).abs() < 1e-10);
    }
}
