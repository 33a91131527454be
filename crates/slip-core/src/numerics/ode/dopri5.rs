//! Dormand–Prince 5(4) (Hairer's `DOPRI5`) with Shampine's continuous extension: one scheme
//! of the solver in [`super::solver`].

use super::scheme::*;
use super::tableau::*;

/// Dormand–Prince 5(4) with Shampine's continuous extension (`DOPRI5`/`CONTD5`).
pub(crate) struct Dopri5Scheme<const N: usize> {
    /// k1, k3, k4, k5, k6, k7 of the last attempt (the continuous extension's ingredients).
    pub(crate) stages: [State<N>; 6],
}

impl<const N: usize> Scheme<N> for Dopri5Scheme<N> {
    const ORDER: f64 = 5.0;
    const BETA: f64 = 0.04; // PI control (Gustafsson), as in DOPRI5
    const EXPO1: f64 = 0.2 - 0.04 * 0.75;
    const FAC_MIN: f64 = 0.2; // step may shrink to a fifth ...
    const FAC_MAX: f64 = 10.0; // ... or grow tenfold
    const EVALUATIONS: usize = 6;
    const COSTLY_DENSE: bool = false;

    #[inline(always)]
    fn attempt<F: FnMut(f64, &State<N>) -> State<N>, Ms: Measure<N>>(
        &mut self,
        f: &mut F,
        t: f64,
        y: &State<N>,
        size: &State<N>,
        k1: &State<N>,
        h: f64,
        tol: Tolerances,
        measure: &Ms,
    ) -> (State<N>, State<N>, f64, State<N>) {
        let k1 = *k1;
        let k2 = f(t + C2 * h, &(y + k1 * (A21 * h)));
        let k3 = f(t + C3 * h, &(y + (k1 * A31 + k2 * A32) * h));
        let k4 = f(t + C4 * h, &(y + (k1 * A41 + k2 * A42 + k3 * A43) * h));
        let k5 = f(
            t + C5 * h,
            &(y + (k1 * A51 + k2 * A52 + k3 * A53 + k4 * A54) * h),
        );
        let k6 = f(
            t + h,
            &(y + (k1 * A61 + k2 * A62 + k3 * A63 + k4 * A64 + k5 * A65) * h),
        );
        let y1 = y + (k1 * A71 + k3 * A73 + k4 * A74 + k5 * A75 + k6 * A76) * h;
        let k7 = f(t + h, &y1);
        let e = (k1 * E1 + k3 * E3 + k4 * E4 + k5 * E5 + k6 * E6 + k7 * E7) * h;
        self.stages = [k1, k3, k4, k5, k6, k7];
        let size1 = measure.size(&y1);
        (
            y1,
            k7,
            weighted_rms(&measure.error(&e), size, &size1, tol),
            size1,
        )
    }

    #[inline(always)]
    #[allow(clippy::too_many_arguments)]
    fn dense<F: FnMut(f64, &State<N>) -> State<N>>(
        &mut self,
        _f: &mut F,
        t: f64,
        y: &State<N>,
        y1: &State<N>,
        k1: &State<N>,
        k_end: &State<N>,
        h: f64,
    ) -> (DenseStep<N>, usize) {
        let [_, k3, k4, k5, k6, _] = self.stages;
        let ydiff = y1 - y;
        let bspl = k1 * h - ydiff;
        let mut r = [State::<N>::zeros(); DENSE_TERMS];
        r[0] = *y;
        r[1] = ydiff;
        r[2] = bspl;
        r[3] = ydiff - k_end * h - bspl;
        r[4] = (k1 * D1 + k3 * D3 + k4 * D4 + k5 * D5 + k6 * D6 + k_end * D7) * h;
        (
            DenseStep {
                t0: t,
                t1: t + h,
                h,
                terms: 4,
                r,
            },
            0,
        )
    }
}
