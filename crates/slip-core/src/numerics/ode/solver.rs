//! The adaptive integration loop on fixed-size states, with dense output and event location,
//! for either scheme ([`super::dopri5`], [`super::dop853`]).
//!
//! Hairer's codes in structure: automatic first step (`hinit`), PI step-size control, FSAL,
//! Shampine's continuous extension, statistics, and hard bounds on steps and step size reported as
//! errors. Events are located on the dense output of each accepted step: the event functions are
//! sampled at [`EVENT_SAMPLES`] points inside the step (so that two sign changes within one step
//! are seen and the earliest is taken, where a check of the step's ends would miss both; a dip of
//! |g| between samples is searched for a hidden crossing pair, as at a near-grazing contact), then the
//! crossing is solved by a bracketed Illinois iteration to a few ulps in time. A function that is
//! zero at the start of the integration does not fire there. Nothing is allocated per step.

use super::dop853::Dop853Scheme;
use super::dopri5::Dopri5Scheme;
use super::scheme::*;

/// x^a for x > 0 to about 1e-5 relative: enough for a step-size factor (which is clamped and
/// multiplied by a safety factor anyway), at a fraction of the cost of `powf`.
#[inline]
fn pow_approx(x: f64, a: f64) -> f64 {
    // log2 x = e + log2 m, m in [1, 2): log2 m = (2/ln 2) atanh((m − 1)/(m + 1)), three terms.
    let bits = x.to_bits();
    let e = ((bits >> 52) & 0x7ff) as i64 - 1023;
    let m = f64::from_bits((bits & 0x000f_ffff_ffff_ffff) | 0x3ff0_0000_0000_0000);
    let u = (m - 1.0) / (m + 1.0);
    let u2 = u * u;
    let log2m =
        u * (2.0 / std::f64::consts::LN_2) * (1.0 + u2 * (1.0 / 3.0 + u2 * (1.0 / 5.0 + u2 / 7.0)));
    let y = a * (e as f64 + log2m);
    // 2^y = 2^n 2^f, f in [0, 1): 2^f by its Taylor series in f ln 2 to the seventh power.
    let n = y.floor();
    let z = (y - n) * std::f64::consts::LN_2;
    let p = 1.0
        + z * (1.0
            + z * (0.5
                + z * (1.0 / 6.0
                    + z * (1.0 / 24.0 + z * (1.0 / 120.0 + z * (1.0 / 720.0 + z / 5040.0))))));
    let n = n.clamp(-1000.0, 1000.0) as i64;
    p * f64::from_bits(((n + 1023) as u64) << 52)
}

/// Hairer's `hinit`: a first step from the size of y, f(y) and an estimate of y″ (as the
/// error control measures them), for a method of the given order.
#[allow(clippy::too_many_arguments)]
fn initial_step<const N: usize, F: FnMut(f64, &State<N>) -> State<N>, Ms: Measure<N>>(
    f: &mut F,
    t0: f64,
    y0: &State<N>,
    f0: &State<N>,
    tol: Tolerances,
    measure: &Ms,
    h_max: f64,
    order: f64,
    stats: &mut Stats,
) -> f64 {
    let size = measure.size(y0);
    let sk = size.map(|y| tol.atol + tol.rtol * y.abs());
    let dnf = measure.error(f0).component_div(&sk).norm_squared() / N as f64;
    let dny = size.component_div(&sk).norm_squared() / N as f64;
    let mut h = if dnf <= 1e-10 || dny <= 1e-10 {
        1e-6
    } else {
        (dny / dnf).sqrt() * 0.01
    };
    h = h.min(h_max);
    let y1 = y0 + f0 * h;
    let f1 = f(t0 + h, &y1);
    stats.evaluations += 1;
    let der2 = (measure.error(&(f1 - f0)).component_div(&sk).norm_squared() / N as f64).sqrt() / h;
    let der12 = der2.abs().max(dnf.sqrt());
    let h1 = if der12 <= 1e-15 {
        (h * 1e-3).max(1e-6)
    } else {
        (0.01 / der12).powf(1.0 / order)
    };
    (100.0 * h).min(h1).min(h_max)
}

/// Per-event state between steps.
#[derive(Clone, Copy)]
struct Tracker {
    /// g at the end of the last accepted step (or where it was last non-zero).
    last: f64,
    /// False while g has stayed within `zero` of zero since the start.
    armed: bool,
    /// The event's `start_zero`.
    zero: f64,
}

fn crosses(dir: Direction, a: f64, b: f64) -> bool {
    match dir {
        Direction::Rising => a < 0.0 && b >= 0.0,
        Direction::Falling => a > 0.0 && b <= 0.0,
        Direction::Either => (a < 0.0 && b >= 0.0) || (a > 0.0 && b <= 0.0),
    }
}

/// The earliest crossing of `g` (on a step's dense output) in [t, t + h] in the given direction,
/// from [`EVENT_SAMPLES`] samples (the caller has ruled out the common case of a step far from
/// any zero with [`far_from_zero`]): a sign change between samples is solved for directly; where
/// |g| dips between samples without changing sign (a near-grazing approach), the dip's bottom is
/// searched, and a crossing pair there is found too. Updates the tracker to the step's end.
fn first_crossing(
    g: &dyn Fn(f64) -> f64,
    dir: Direction,
    tr: &mut Tracker,
    t: f64,
    h: f64,
    g_end: f64,
) -> Option<f64> {
    let mut ts = [0.0; EVENT_SAMPLES + 1];
    let mut gs = [0.0; EVENT_SAMPLES + 1];
    ts[0] = t;
    gs[0] = tr.last;
    for j in 1..=EVENT_SAMPLES {
        ts[j] = if j == EVENT_SAMPLES {
            t + h
        } else {
            t + h * (j as f64 / EVENT_SAMPLES as f64)
        };
        gs[j] = if j == EVENT_SAMPLES { g_end } else { g(ts[j]) };
    }
    // Until g has left zero (it started there), nothing counts; but if it leaves zero on the side
    // a crossing would end on, it may have been to the other side and back in between.
    let mut start = 0;
    if !tr.armed {
        match (1..=EVENT_SAMPLES).find(|&j| gs[j].abs() > tr.zero) {
            Some(j) => {
                tr.armed = true;
                start = j;
                let (tj, gj) = (ts[j], gs[j]);
                let ends_a_crossing = crosses(dir, -gj, gj);
                if ends_a_crossing {
                    let (tm, gm) = bottom_of_dip(g, t, tj, gj.signum());
                    if gm.signum() != gj.signum() && gm.abs() > tr.zero {
                        tr.last = g_end;
                        return Some(locate(g, tm, gm, tj, gj));
                    }
                }
            }
            None => return None,
        }
    }
    tr.last = g_end;
    for j in start + 1..=EVENT_SAMPLES {
        let (ta, ga, tb, gb) = (ts[j - 1], gs[j - 1], ts[j], gs[j]);
        if crosses(dir, ga, gb) {
            return Some(locate(g, ta, ga, tb, gb));
        }
        // A dip of |g| around sample j that does not change sign at the samples.
        if j < EVENT_SAMPLES && j > start {
            let gc = gs[j + 1];
            let same_sign = ga.signum() == gb.signum() && gb.signum() == gc.signum() && gb != 0.0;
            if same_sign && gb.abs() < ga.abs() && gb.abs() <= gc.abs() {
                let (tm, gm) = bottom_of_dip(g, ta, ts[j + 1], gb.signum());
                if gm.signum() != gb.signum() || gm == 0.0 {
                    if crosses(dir, ga, gm) {
                        return Some(locate(g, ta, ga, tm, gm));
                    }
                    if crosses(dir, gm, gc) {
                        return Some(locate(g, tm, gm, ts[j + 1], gc));
                    }
                }
            }
        }
    }
    None
}

/// Whether g keeps one sign across the step with a clear margin, judged from its values at the
/// start, middle and end: the parabola through them (which follows the quartic dense output to
/// O(h³)) stays on one side of zero by more than a tenth of g's size. Steps far from an event
/// then cost one evaluation instead of the full sample scan.
fn far_from_zero(g0: f64, gm: f64, g1: f64) -> bool {
    let side = g0.signum();
    if g0 == 0.0 || gm.signum() != side || g1.signum() != side || gm == 0.0 || g1 == 0.0 {
        return false;
    }
    let scale = g0.abs().max(gm.abs()).max(g1.abs());
    let mut nearest = g0.abs().min(gm.abs()).min(g1.abs());
    // q(θ) = g0 + a1 θ + a2 θ², the parabola through θ = 0, 1/2, 1
    let a2 = 2.0 * (g0 - 2.0 * gm + g1);
    let a1 = -3.0 * g0 + 4.0 * gm - g1;
    if a2 != 0.0 {
        let th = -a1 / (2.0 * a2);
        if th > 0.0 && th < 1.0 {
            let q = g0 + th * (a1 + th * a2);
            if q.signum() != side {
                return false;
            }
            nearest = nearest.min(q.abs());
        }
    }
    nearest > 0.1 * scale
}

/// Searches [a, b] for the bottom of a dip of |g| (golden section) and returns a point where g has
/// crossed to the other sign than `side`, if the search meets one, else the bottom.
fn bottom_of_dip(g: &dyn Fn(f64) -> f64, mut a: f64, mut b: f64, side: f64) -> (f64, f64) {
    const R: f64 = 0.618_033_988_749_894_9;
    let mut x1 = b - R * (b - a);
    let mut x2 = a + R * (b - a);
    let (mut g1, mut g2) = (g(x1), g(x2));
    for _ in 0..60 {
        if g1.abs() <= g2.abs() {
            b = x2;
            x2 = x1;
            g2 = g1;
            x1 = b - R * (b - a);
            g1 = g(x1);
        } else {
            a = x1;
            x1 = x2;
            g1 = g2;
            x2 = a + R * (b - a);
            g2 = g(x2);
        }
        if g1.signum() != side || g1 == 0.0 {
            return (x1, g1);
        }
        if g2.signum() != side || g2 == 0.0 {
            return (x2, g2);
        }
        if (b - a) <= 4.0 * f64::EPSILON * b.abs() {
            break;
        }
    }
    if g1.abs() <= g2.abs() {
        (x1, g1)
    } else {
        (x2, g2)
    }
}

/// The root of g on [ta, tb] (g(ta), g(tb) of opposite signs or g(tb) = 0), by the Illinois
/// variant of regula falsi, to a few ulps in t.
fn locate<F: FnMut(f64) -> f64>(
    mut g: F,
    mut ta: f64,
    mut ga: f64,
    mut tb: f64,
    mut gb: f64,
) -> f64 {
    let mut side = 0i8;
    for _ in 0..200 {
        if gb == 0.0 {
            return tb;
        }
        let width = tb - ta;
        if width.abs() <= 4.0 * f64::EPSILON * ta.abs().max(tb.abs()).max(f64::MIN_POSITIVE) {
            return tb;
        }
        let mut t = tb - gb * width / (gb - ga);
        if !(t > ta.min(tb) && t < ta.max(tb)) {
            t = 0.5 * (ta + tb);
        }
        let gt = g(t);
        if gt == 0.0 {
            return t;
        }
        if (gt < 0.0) == (gb < 0.0) {
            tb = t;
            gb = gt;
            if side == 1 {
                ga *= 0.5;
            }
            side = 1;
        } else {
            ta = t;
            ga = gt;
            if side == -1 {
                gb *= 0.5;
            }
            side = -1;
        }
    }
    tb
}

/// Integrates y′ = f(t, y) from (t0, y0) to `t_end` (> t0) with Dormand–Prince 5(4), stopping
/// at the first terminal event.
///
/// `h0` fixes the first step (else `hinit` chooses it). The observer sees every accepted step's
/// dense output and every non-terminal event.
#[allow(clippy::too_many_arguments)]
pub fn solve<const N: usize, F>(
    f: F,
    t0: f64,
    y0: State<N>,
    t_end: f64,
    tol: Tolerances,
    limits: Limits,
    h0: Option<f64>,
    events: &[Event<'_, N>],
    observer: &mut dyn FnMut(Observation<'_, N>),
) -> Result<Solution<N>, OdeError>
where
    F: FnMut(f64, &State<N>) -> State<N>,
{
    solve_with(
        Method::Dopri5,
        true,
        f,
        t0,
        y0,
        t_end,
        tol,
        limits,
        h0,
        events,
        observer,
    )
}

/// [`solve`] with a choice of [`Method`]; `observe_steps` false spares the dense output of
/// steps no event needs (the observer then sees events only, for [`Method::Dop853`]).
#[allow(clippy::too_many_arguments)]
pub fn solve_with<const N: usize, F>(
    method: Method,
    observe_steps: bool,
    f: F,
    t0: f64,
    y0: State<N>,
    t_end: f64,
    tol: Tolerances,
    limits: Limits,
    h0: Option<f64>,
    events: &[Event<'_, N>],
    observer: &mut dyn FnMut(Observation<'_, N>),
) -> Result<Solution<N>, OdeError>
where
    F: FnMut(f64, &State<N>) -> State<N>,
{
    solve_measured(
        method,
        observe_steps,
        f,
        t0,
        y0,
        t_end,
        tol,
        &Plain,
        limits,
        h0,
        events,
        observer,
    )
}

/// [`solve_with`] with the error control (and the first step's estimate) measuring the state
/// by `measure`.
#[allow(clippy::too_many_arguments)]
pub fn solve_measured<const N: usize, F, Ms: Measure<N>>(
    method: Method,
    observe_steps: bool,
    f: F,
    t0: f64,
    y0: State<N>,
    t_end: f64,
    tol: Tolerances,
    measure: &Ms,
    limits: Limits,
    h0: Option<f64>,
    events: &[Event<'_, N>],
    observer: &mut dyn FnMut(Observation<'_, N>),
) -> Result<Solution<N>, OdeError>
where
    F: FnMut(f64, &State<N>) -> State<N>,
{
    macro_rules! with {
        ($scheme:expr) => {
            run(
                $scheme,
                observe_steps,
                f,
                t0,
                y0,
                t_end,
                tol,
                measure,
                limits,
                h0,
                events,
                observer,
            )
        };
    }
    match method {
        Method::Dopri5 => with!(Dopri5Scheme {
            stages: [State::<N>::zeros(); 6],
        }),
        Method::Dop853 => with!(Dop853Scheme::<N>::new()),
    }
}

/// The integration loop shared by the schemes: step-size control, bounds, events, observer.
#[allow(clippy::too_many_arguments)]
fn run<const N: usize, F, S: Scheme<N>, Ms: Measure<N>>(
    mut scheme: S,
    observe_steps: bool,
    mut f: F,
    t0: f64,
    y0: State<N>,
    t_end: f64,
    tol: Tolerances,
    measure: &Ms,
    limits: Limits,
    h0: Option<f64>,
    events: &[Event<'_, N>],
    observer: &mut dyn FnMut(Observation<'_, N>),
) -> Result<Solution<N>, OdeError>
where
    F: FnMut(f64, &State<N>) -> State<N>,
{
    const SAFE: f64 = 0.9;

    let mut stats = Stats::default();
    let mut t = t0;
    let mut y = y0;
    let mut size = measure.size(&y);
    let mut k1 = f(t, &y);
    stats.evaluations += 1;
    let mut h = match h0 {
        Some(h) => h,
        None => initial_step(
            &mut f,
            t,
            &y,
            &k1,
            tol,
            measure,
            limits.h_max,
            S::ORDER,
            &mut stats,
        ),
    }
    .min(limits.h_max);
    let mut fac_old: f64 = 1e-4;
    let mut rejected_last = false;

    const NO_TRACK: Tracker = Tracker {
        last: 0.0,
        armed: false,
        zero: 0.0,
    };
    let mut trackers = [NO_TRACK; 8];
    assert!(events.len() <= trackers.len(), "at most 8 events");
    for (tr, ev) in trackers.iter_mut().zip(events) {
        let g = (ev.g)(t, &y);
        *tr = Tracker {
            last: g,
            armed: g.abs() > ev.start_zero,
            zero: ev.start_zero,
        };
    }

    loop {
        if stats.accepted + stats.rejected >= limits.max_steps {
            return Err(OdeError::TooManySteps {
                t,
                max_steps: limits.max_steps,
                evaluations: stats.evaluations,
            });
        }
        let mut last = false;
        if t + h >= t_end {
            h = t_end - t;
            last = true;
        }
        if h < limits.h_min && !last {
            return Err(OdeError::StepTooSmall {
                t,
                h,
                evaluations: stats.evaluations,
            });
        }
        let (y1, k_end, err, size1) = scheme.attempt(&mut f, t, &y, &size, &k1, h, tol, measure);
        stats.evaluations += S::EVALUATIONS;
        if !err.is_finite() {
            // A stage left the domain of f (or overflowed): retry much shorter.
            stats.rejected += 1;
            rejected_last = true;
            h *= S::FAC_MIN;
            if h < limits.h_min {
                return Err(OdeError::StepTooSmall {
                    t,
                    h,
                    evaluations: stats.evaluations,
                });
            }
            continue;
        }
        let fac11 = pow_approx(err, S::EXPO1);
        if err > 1.0 {
            stats.rejected += 1;
            rejected_last = true;
            h /= (fac11 / SAFE).min(1.0 / S::FAC_MIN);
            continue;
        }
        stats.accepted += 1;
        // Events: screen each function across the step (cheaply when the continuous extension
        // costs evaluations), then sample it on the dense output and take the earliest crossing.
        let mut dense: Option<DenseStep<N>> = None;
        let mut build = |f: &mut F, stats: &mut Stats| {
            let (d, extra) = scheme.dense(f, t, &y, &y1, &k1, &k_end, h);
            stats.evaluations += extra;
            d
        };
        if !S::COSTLY_DENSE || observe_steps {
            dense = Some(build(&mut f, &mut stats));
        }
        let mut first: Option<(f64, usize)> = None;
        if !events.is_empty() {
            // The state mid-step: from the dense output when it is cheap, else the cubic
            // Hermite interpolant (O(h⁴), enough to tell that g stays clear of zero).
            let mid = match &dense {
                Some(d) if !S::COSTLY_DENSE => d.eval(t + 0.5 * h),
                _ => hermite(&y, &y1, &k1, &k_end, h, 0.5),
            };
            for (i, ev) in events.iter().enumerate() {
                let g_end = (ev.g)(t + h, &y1);
                let tr = &mut trackers[i];
                if tr.armed && far_from_zero(tr.last, (ev.g)(t + 0.5 * h, &mid), g_end) {
                    tr.last = g_end;
                    continue;
                }
                let d = match dense {
                    Some(d) => d,
                    None => *dense.insert(build(&mut f, &mut stats)),
                };
                let g = |s: f64| (ev.g)(s, &d.eval(s));
                let hit = first_crossing(&g, ev.direction, tr, t, h, g_end);
                if let Some(te) = hit
                    && first.is_none_or(|(tf, _)| te < tf)
                {
                    first = Some((te, i));
                }
            }
        }
        if let Some((te, i)) = first {
            let d = dense.expect("an event was located on the dense output");
            let hit = EventHit {
                index: i,
                t: te,
                y: d.eval(te),
            };
            if events[i].terminal {
                if observe_steps {
                    observer(Observation::Step(&DenseStep { t1: te, ..d }));
                }
                return Ok(Solution {
                    t: te,
                    y: hit.y,
                    event: Some(hit),
                    stats,
                });
            }
            observer(Observation::Event(&hit));
        }
        if observe_steps && let Some(d) = &dense {
            observer(Observation::Step(d));
        }
        t += h;
        y = y1;
        size = size1;
        k1 = k_end; // FSAL
        if last {
            return Ok(Solution {
                t,
                y,
                event: None,
                stats,
            });
        }
        // PI step-size control.
        let mut fac = if S::BETA == 0.0 {
            fac11
        } else {
            fac11 / pow_approx(fac_old, S::BETA)
        };
        fac = (fac / SAFE).clamp(1.0 / S::FAC_MAX, 1.0 / S::FAC_MIN);
        let mut h_new = (h / fac).min(limits.h_max);
        if rejected_last {
            h_new = h_new.min(h);
        }
        fac_old = err.max(1e-4);
        rejected_last = false;
        h = h_new;
    }
}

/// The cubic Hermite interpolant of a step at t + θh from its ends and slopes: accurate to
/// O(h⁴), enough to screen an event function before paying for the continuous extension.
#[inline]
fn hermite<const N: usize>(
    y0: &State<N>,
    y1: &State<N>,
    f0: &State<N>,
    f1: &State<N>,
    h: f64,
    th: f64,
) -> State<N> {
    let d = y1 - y0;
    y0 + d * th + (d * (1.0 - 2.0 * th) + f0 * ((th - 1.0) * h) + f1 * (th * h)) * (th * (th - 1.0))
}
