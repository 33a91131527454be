//! Dormand–Prince 8(5,3), Hairer's `DOP853`: an eighth-order step with the combined fifth- and
//! third-order error estimate, and the seventh-order continuous extension (three more stages).
//! The step-size control is Hairer's with a PI term (β = 0.04: without it the steps
//! oscillate and a quarter of them are rejected on a stance), step ratio in [1/6, 3].

#![allow(clippy::needless_range_loop)] // the loops follow the tableau's indices

use super::dop853_tableau::{A, B, C, D, E3, E5, STAGES};
use super::scheme::{DENSE_TERMS, DenseStep, Measure, Scheme, State, Tolerances};

/// The scheme's stage storage: the 12 stages, the end point and the 3 dense-output stages.
pub(crate) struct Dop853Scheme<const N: usize> {
    k: [State<N>; 16],
}

impl<const N: usize> Dop853Scheme<N> {
    pub(crate) fn new() -> Self {
        Self {
            k: [State::<N>::zeros(); 16],
        }
    }
}

impl<const N: usize> Scheme<N> for Dop853Scheme<N> {
    const ORDER: f64 = 8.0;
    const EXPO1: f64 = 1.0 / 8.0 - 0.04 * 0.2;
    const BETA: f64 = 0.04; // PI control: without it the steps oscillate and get rejected
    const FAC_MIN: f64 = 1.0 / 3.0; // Hairer's fac1 = 0.333: shrink at most threefold ...
    const FAC_MAX: f64 = 6.0; // ... and grow at most sixfold (fac2)
    const EVALUATIONS: usize = STAGES;
    const COSTLY_DENSE: bool = true;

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
        self.k[0] = *k1;
        // Written out term by term: with literal indices the coefficients are constants, the
        // zero ones fold away, and no loop or branch is left (a loop over j cost four times
        // the arithmetic).
        macro_rules! stage {
            ($i:literal; $($j:literal)*) => {{
                #[allow(unused_mut)]
                let mut acc = self.k[0] * A[$i][0];
                $(
                    if A[$i][$j] != 0.0 {
                        acc += self.k[$j] * A[$i][$j];
                    }
                )*
                self.k[$i] = f(t + C[$i] * h, &(y + acc * h));
            }};
        }
        stage!(1;);
        stage!(2; 1);
        stage!(3; 1 2);
        stage!(4; 1 2 3);
        stage!(5; 1 2 3 4);
        stage!(6; 1 2 3 4 5);
        stage!(7; 1 2 3 4 5 6);
        stage!(8; 1 2 3 4 5 6 7);
        stage!(9; 1 2 3 4 5 6 7 8);
        stage!(10; 1 2 3 4 5 6 7 8 9);
        stage!(11; 1 2 3 4 5 6 7 8 9 10);
        // Σ w_i k_i over the 13 stages with constant weights: unrolled, zero weights fold away.
        macro_rules! combine {
            ($w:expr) => {{
                let mut acc = State::<N>::zeros();
                combine!(@ acc, $w, 0 1 2 3 4 5 6 7 8 9 10 11 12);
                acc
            }};
            (@ $acc:ident, $w:expr, $($i:literal)*) => {$(
                if let Some(&w) = $w.get($i)
                    && w != 0.0
                {
                    $acc += self.k[$i] * w;
                }
            )*};
        }
        let y1 = y + combine!(B) * h;
        let k_end = f(t + h, &y1);
        self.k[STAGES] = k_end;
        // The error: the fifth-order estimate, damped where the third-order one is larger (as
        // in dop853.f): err = h ‖e5‖² / √(‖e5‖² + 0.01 ‖e3‖²), norms weighted and averaged.
        let (e5, e3) = (measure.error(&combine!(E5)), measure.error(&combine!(E3)));
        let size1 = measure.size(&y1);
        let (mut n5, mut n3) = (0.0, 0.0);
        for c in 0..N {
            let inv = 1.0 / (tol.atol + tol.rtol * size[c].abs().max(size1[c].abs()));
            n5 += (e5[c] * inv).powi(2);
            n3 += (e3[c] * inv).powi(2);
        }
        let err = if n5 == 0.0 && n3 == 0.0 {
            0.0
        } else {
            h.abs() * n5 / ((n5 + 0.01 * n3) * N as f64).sqrt()
        };
        (y1, k_end, err, size1)
    }

    #[allow(clippy::too_many_arguments)]
    fn dense<F: FnMut(f64, &State<N>) -> State<N>>(
        &mut self,
        f: &mut F,
        t: f64,
        y: &State<N>,
        y1: &State<N>,
        k1: &State<N>,
        k_end: &State<N>,
        h: f64,
    ) -> (DenseStep<N>, usize) {
        macro_rules! stage {
            ($i:literal; $($j:literal)*) => {{
                let mut acc = self.k[0] * A[$i][0];
                $(
                    if A[$i][$j] != 0.0 {
                        acc += self.k[$j] * A[$i][$j];
                    }
                )*
                self.k[$i] = f(t + C[$i] * h, &(y + acc * h));
            }};
        }
        stage!(13; 1 2 3 4 5 6 7 8 9 10 11 12);
        stage!(14; 1 2 3 4 5 6 7 8 9 10 11 12 13);
        stage!(15; 1 2 3 4 5 6 7 8 9 10 11 12 13 14);
        let dy = y1 - y;
        let mut r = [State::<N>::zeros(); DENSE_TERMS];
        r[0] = *y;
        r[1] = dy;
        r[2] = k1 * h - dy;
        r[3] = dy * 2.0 - (k_end + k1) * h;
        for (row, d) in D.iter().enumerate() {
            let mut acc = State::<N>::zeros();
            for (j, c) in d.iter().enumerate() {
                if *c != 0.0 {
                    acc += self.k[j] * *c;
                }
            }
            r[4 + row] = acc * h;
        }
        (
            DenseStep {
                t0: t,
                t1: t + h,
                h,
                terms: 7,
                r,
            },
            16 - STAGES - 1,
        )
    }
}
