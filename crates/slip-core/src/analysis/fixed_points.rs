//! Period-1 gaits: the fixed points δ̄ of the return map δ ↦ P(v̄, δ) at a speed v̄ (section
//! 2.1.5), with their stability multiplier λ = ∂P/∂δ (2.24).
//!
//! Both stance models conserve the speed, so a gait is a root of F(δ) = P(δ) − δ on (0, β).
//! The roots are bracketed on a grid clustered towards both ends of the interval (the boundary
//! layer at δ → β and the fast change near 0), and pairs of roots closer than the grid (near a
//! saddle node) are caught where F′ changes sign between grid points without F doing so: the
//! extremum of F is located and, when it crosses zero, splits the interval. Each root is
//! polished by a safeguarded Newton iteration with the exact derivative (dual numbers through
//! the quadrature for the gravity-free map, the variational equations for the exact one).

use crate::base::batch::Executor;
use crate::base::control::Control;
use crate::base::error::Error;
use crate::base::status::Status;
pub use crate::maps::point_mass::Model;
use crate::maps::point_mass::{Gap, PointMass};
use crate::maps::return_map::Linearisation;
use crate::maps::return_map::{Iterate, Linearised, ReturnMap, State};
use crate::model::hopper::Hopper;
use crate::model::spring::Spring;
use crate::numerics::roots::{illinois, newton_bracketed};
use crate::numerics::small;

/// A period-1 gait.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct FixedPoint {
    /// Touchdown angle δ̄.
    pub delta: f64,
    /// Stability multiplier λ = ∂P/∂δ at δ̄ (the nontrivial eigenvalue; the other is 1).
    pub multiplier: f64,
}

impl FixedPoint {
    /// Asymptotically stable: |λ| < 1.
    pub fn stable(&self) -> bool {
        self.multiplier.abs() < 1.0
    }
}

/// Grid points per search (the gravity-free map; a quarter of it for the exact map).
pub const DEFAULT_GRID: usize = 512;

/// A grid point and F, F′ there (or why the map is undefined there).
type Sample = (f64, Result<(f64, f64), Status>);

/// F = Pⁿ(δ) − δ and F′ = (Pⁿ)′(δ) − 1 at δ, or the status where an iterate is undefined.
fn residual<M: ReturnMap<1, Linear = Linearised<1>>>(
    map: &Iterate<'_, M>,
    delta: f64,
) -> Result<(f64, f64), Status> {
    let l = map.linearise(&State::<1>::new(delta))?;
    Ok((l.next[0] - delta, l.jacobian[(0, 0)] - 1.0))
}

/// F = Pⁿ(δ) − δ alone (no derivative: cheaper for the exact map), or `None`.
fn value<M: ReturnMap<1, Linear = Linearised<1>>>(map: &Iterate<'_, M>, delta: f64) -> Option<f64> {
    Some(map.step(&State::<1>::new(delta)).ok()?[0] - delta)
}

/// The search grid on [0, β): δ = β s(u) with s the smoothstep 3u² − 2u³ of uniform u, so the
/// spacing shrinks quadratically towards both ends. δ = 0 is included: it is inside the
/// touchdown range and never a root (P(0) > 0), and it brackets the gaits below the first
/// interior point, where a lower branch meets the gap's edge at δ̄ → 0.
fn grid(beta: f64, n: usize) -> impl Iterator<Item = f64> {
    (0..n).map(move |i| clustered(0.0, beta, i as f64 / n as f64))
}

/// The point a fraction `u` ∈ [0, 1] of the way from `lo` to `hi` on the smoothstep
/// 3u² − 2u³: uniform `u` gives points clustered quadratically towards both ends.
pub(crate) fn clustered(lo: f64, hi: f64, u: f64) -> f64 {
    lo + (hi - lo) * u * u * (3.0 - 2.0 * u)
}

/// The most grid points of a search (of Pⁿ: `period` × `grid`), a few seconds of work for the
/// gravity-free map and a minute with gravity in stance.
pub const MAX_GRID: usize = 10_000_000;

/// Every period-1 fixed point at speed `v` with δ̄ in (0, β), in increasing δ̄, searched on a
/// grid of `n` points (16 ≤ n ≤ [`MAX_GRID`]) evaluated on `exec`.
pub fn fixed_points<S: Spring + Clone>(
    hopper: &Hopper<S>,
    v: f64,
    model: &Model,
    n: usize,
    exec: &Executor,
) -> Result<Vec<FixedPoint>, Error> {
    check_search(hopper, v, model, n)?;
    let map = PointMass::new(hopper, v, model);
    bracketed_roots(&map, hopper.params().beta, n, 1, exec)
}

/// The speed, integrator, grid and hopper of a point-mass search checked.
fn check_search<S: Spring>(
    hopper: &Hopper<S>,
    v: f64,
    model: &Model,
    n: usize,
) -> Result<(), Error> {
    if v.is_nan() {
        return Err(Error::InvalidParameter {
            name: "v",
            value: v,
            range: "finite and > 0",
        });
    }
    crate::maps::evaluate::check_speeds(hopper.params().m, &[v])?;
    model.check()?;
    check_grid(n)?;
    if hopper.params().d != 0.0 {
        return Err(Error::InvalidInput(
            "the pitching map (d > 0) has four dimensions: its gaits are pitch_gaits::pitch_orbits",
        ));
    }
    Ok(())
}

/// A search grid of `n` points: at least 16, at most [`MAX_GRID`].
pub(crate) fn check_grid(n: usize) -> Result<(), Error> {
    if n < 16 {
        return Err(Error::InvalidParameter {
            name: "grid",
            value: n as f64,
            range: "at least 16 points",
        });
    }
    if n > MAX_GRID {
        return Err(Error::InvalidParameter {
            name: "grid",
            value: n as f64,
            range: "at most 10000000 points (times the period for periodic orbits)",
        });
    }
    Ok(())
}

/// The roots δ ∈ (0, β) of Pⁿ(δ) = δ (n = `period`) of a one-dimensional map, with (Pⁿ)′
/// there, bracketed on a grid of `n` points.
pub fn bracketed_roots<M: ReturnMap<1, Linear = Linearised<1>>>(
    map: &M,
    beta: f64,
    n: usize,
    period: usize,
    exec: &Executor,
) -> Result<Vec<FixedPoint>, Error> {
    let map = Iterate { map, n: period };
    let f = |d: f64| residual(&map, d).ok();
    // The grid's maps are independent: evaluated in parallel (most of the search's time).
    let mut points = crate::base::memory::with_capacity(n)?;
    points.extend(grid(beta, n));
    let samples: Vec<Sample> = exec.map(&points, &|&d| (d, residual(&map, d)))?;
    let mut roots: Vec<f64> = Vec::new();
    let newton = |a: f64, b: f64| -> Option<f64> {
        // F is defined at both ends; a gap inside would make the Newton iteration meet NaN.
        let r = newton_bracketed(
            |d| f(d).unwrap_or((f64::NAN, f64::NAN)),
            a,
            b,
            0.5 * (a + b),
        );
        f(r).map(|_| r)
    };
    for w in samples.windows(2) {
        let ((a, fa), (b, fb)) = (w[0], w[1]);
        let (Ok((fa, da)), Ok((fb, db))) = (fa, fb) else {
            // A gap begins between a and b: at its edge δ_{n+1} → 0, so F → −δ < 0 there, and
            // F changes sign just before it if it is positive inside.
            let edge = match (fa, fb) {
                (Ok((fa, _)), Err(Status::Stumble)) if fa > 0.0 => Some((a, fa, b)),
                (Err(Status::Stumble), Ok((fb, _))) if fb > 0.0 => Some((b, fb, a)),
                _ => None,
            };
            let g = |d: f64| value(&map, d);
            if let Some((inside, f_in, outside)) = edge
                && let Some((edge, f_edge)) = domain_edge(&g, inside, outside)
                && (f_in < 0.0) != (f_edge < 0.0)
            {
                let (lo, hi) = if inside < edge {
                    (inside, edge)
                } else {
                    (edge, inside)
                };
                roots.extend(newton(lo, hi));
            }
            continue;
        };
        if fa == 0.0 {
            roots.push(a);
            continue;
        }
        if (fa < 0.0) != (fb < 0.0) && fb != 0.0 {
            roots.extend(newton(a, b));
            continue;
        }
        // Same sign at both ends: a pair of roots may hide around an extremum of F.
        if (da < 0.0) != (db < 0.0) && (fa > 0.0) == (da < 0.0) {
            let Some(c) = extremum(&f, a, b, da) else {
                continue;
            };
            if let Some((fc, _)) = f(c)
                && (fc < 0.0) != (fa < 0.0)
            {
                roots.extend(newton(a, c));
                roots.extend(newton(c, b));
            }
        }
    }
    if let Some(&(last, Ok((fl, _)))) = samples.last()
        && fl == 0.0
    {
        roots.push(last);
    }
    roots.sort_by(f64::total_cmp);
    roots.dedup_by(|x, y| (*x - *y).abs() <= 4.0 * f64::EPSILON * y.abs());
    Ok(roots
        .into_iter()
        .filter_map(|d| {
            f(d).map(|(_, df)| FixedPoint {
                delta: d,
                multiplier: df + 1.0,
            })
        })
        .collect())
}

/// The last point where `g` is defined going from `inside` (defined) towards `outside` (not),
/// by bisection to a few ulps, with g there.
fn domain_edge(
    g: &dyn Fn(f64) -> Option<f64>,
    mut inside: f64,
    mut outside: f64,
) -> Option<(f64, f64)> {
    let mut g_edge = g(inside)?;
    for _ in 0..60 {
        let mid = 0.5 * (inside + outside);
        if (mid - inside).abs() <= 2.0 * f64::EPSILON * mid.abs() {
            break;
        }
        match g(mid) {
            Some(gm) => {
                inside = mid;
                g_edge = gm;
            }
            None => outside = mid,
        }
    }
    Some((inside, g_edge))
}

/// The zero of F′ in [a, b] (F′(a) = `da`, F′(b) of the other sign), by Illinois iterations
/// on F′ (F″ is not available) to a few ulps, or `None` if F is undefined on the way.
fn extremum(f: &dyn Fn(f64) -> Option<(f64, f64)>, a: f64, b: f64, da: f64) -> Option<f64> {
    let db = f(b)?.1;
    let narrow = |a: f64, b: f64, x: f64| (b - a).abs() <= 4.0 * f64::EPSILON * x.abs();
    illinois(|x| f(x).map(|(_, d)| d), (a, da), (b, db), narrow, 100)
}

/// Newton steps at most; a start that has not converged by then is given up.
const MAX_ITERATIONS: usize = 60;
/// The longest Newton step, in the units of [`ReturnMap::scale`].
const MAX_STEP: f64 = 0.5;
/// Step halvings per Newton step before the start is given up.
const MAX_HALVINGS: usize = 30;

/// A fixed point of any map from a start: a damped Newton iteration on P(x) − x = 0 with the
/// exact Jacobian. The full step is taken when it lowers the residual, halved otherwise (and
/// when it leaves the map's domain). Converged when a full step is below 1e-11 of the state's
/// scale, or when the residual is at the map's `noise` and no step lowers it further. `None`
/// where it does not converge, or when `control` is stopped.
pub fn newton<const N: usize, M: ReturnMap<N>>(
    map: &M,
    start: State<N>,
    noise: f64,
    control: &Control,
) -> Option<(State<N>, M::Linear)> {
    // The largest component in units of the state's scale.
    let sup = |v: &State<N>, at: &State<N>| v.component_div(&map.scale(at)).amax();
    let residual = |l: &M::Linear, x: &State<N>| map.difference(&l.next(), x);
    let mut x = start;
    let mut here = map.linearise(&x).ok()?;
    for _ in 0..MAX_ITERATIONS {
        if control.stopped() {
            return None;
        }
        let r = residual(&here, &x);
        let mut step = small::solve(&here.residual_jacobian(), &(-r))?;
        if !step.iter().all(|s| s.is_finite()) {
            return None;
        }
        // A trust region: a near-singular Jacobian throws the iterate far from where it was
        // linearised, and the halving below only guards the residual.
        let length = sup(&step, &x);
        if length > MAX_STEP {
            step *= MAX_STEP / length;
        }
        let size = sup(&r, &x);
        let mut alpha = 1.0;
        let mut accepted = None;
        for _ in 0..MAX_HALVINGS {
            let trial = x + step * alpha;
            if let Ok(l) = map.linearise(&trial)
                && sup(&residual(&l, &trial), &trial)
                    < size.max(f64::MIN_POSITIVE) * (1.0 - 1e-4 * alpha)
            {
                accepted = Some((trial, l));
                break;
            }
            alpha *= 0.5;
        }
        match accepted {
            Some((trial, l)) => {
                let done = alpha == 1.0 && length <= 1e-11;
                x = trial;
                here = l;
                if done {
                    return Some((x, here));
                }
            }
            None if size <= noise => return Some((x, here)),
            None => return None,
        }
    }
    None
}

/// The saddle-node speed v̄_SN (2.27): the lowest speed in [v_lo, v_hi] at which period-1
/// gaits exist. The range is scanned on `scan` geometric steps for the first speed with a gait,
/// then the speed is bisected between it and the last without one to a relative 1e-10 (the
/// pair born at the fold is found by the extremum test of [`fixed_points`]). `None` if gaits
/// exist at `v_lo` already or nowhere in the range.
pub fn saddle_node_speed<S: Spring + Clone>(
    hopper: &Hopper<S>,
    model: &Model,
    v_lo: f64,
    v_hi: f64,
    scan: usize,
    grid: usize,
    exec: &Executor,
) -> Result<Option<f64>, Error> {
    lowest_speed(v_lo, v_hi, scan, exec, &|v| {
        Ok(!fixed_points(hopper, v, model, grid, exec)?.is_empty())
    })
}

/// A periodic orbit of the map at one speed.
#[derive(Debug, Clone, PartialEq)]
pub struct PeriodicOrbit {
    /// Its points δ₁ < … in orbit order from the smallest, one per stride.
    pub points: Vec<f64>,
    /// Its multiplier (Pⁿ)′ = ∏ P′(δᵢ): stable when |·| < 1.
    pub multiplier: f64,
}

/// The longest period searched for: orbit searches, basins and the pitching gaits.
pub(crate) const MAX_PERIOD: usize = 64;

/// A period (or period bound) `name` in [1, [`MAX_PERIOD`]].
pub(crate) fn check_period(name: &'static str, period: usize) -> Result<(), Error> {
    if (1..=MAX_PERIOD).contains(&period) {
        return Ok(());
    }
    Err(Error::InvalidParameter {
        name,
        value: period as f64,
        range: "an integer in [1, 64]",
    })
}

/// Every orbit of least period `period` (≥ 1) at speed `v` with a point in (0, β), each once,
/// ordered by its smallest point. The roots of Pⁿ(δ) = δ are searched on a grid of
/// `n · period` points (Pⁿ oscillates n times as fast); those of a smaller period are dropped.
pub fn periodic_orbits<S: Spring + Clone>(
    hopper: &Hopper<S>,
    v: f64,
    model: &Model,
    period: usize,
    n: usize,
    exec: &Executor,
) -> Result<Vec<PeriodicOrbit>, Error> {
    check_period("period", period)?;
    let n = n.saturating_mul(period);
    check_search(hopper, v, model, n)?;
    let map = PointMass::new(hopper, v, model);
    let roots = bracketed_roots(&map, hopper.params().beta, n, period, exec)?;
    let mut orbits: Vec<PeriodicOrbit> = Vec::new();
    for root in roots {
        let mut points = vec![root.delta];
        let mut x = root.delta;
        for _ in 1..period {
            match map.step_delta(x) {
                Ok(next) => x = next,
                Err(_) => break,
            }
            points.push(x);
        }
        if points.len() < period {
            continue;
        }
        // Least period: no earlier return to the start.
        let scale = 1e-9 * (1.0 + root.delta.abs());
        if points[1..].iter().any(|p| (p - root.delta).abs() < scale) {
            continue;
        }
        let start = (0..period)
            .min_by(|&a, &b| points[a].total_cmp(&points[b]))
            .unwrap_or(0);
        points.rotate_left(start);
        let seen = orbits
            .iter()
            .any(|o| (o.points[0] - points[0]).abs() < scale);
        if !seen {
            orbits.push(PeriodicOrbit {
                points,
                multiplier: root.multiplier,
            });
        }
    }
    orbits.sort_by(|a, b| a.points[0].total_cmp(&b.points[0]));
    Ok(orbits)
}

/// The smallest stumble margin over the touchdown range at speed v: a grid of `n` points
/// clustered at both ends (evaluated on `exec`), refined around its smallest value by
/// golden-section search.
pub(crate) fn least_margin<S: Spring + Clone>(
    hopper: &Hopper<S>,
    v: f64,
    model: &Model,
    n: usize,
    exec: &Executor,
) -> Result<f64, Error> {
    let beta = hopper.params().beta;
    let lo = beta - std::f64::consts::FRAC_PI_2;
    let at = |u: f64| clustered(lo, beta, u);
    let map = PointMass::new(hopper, v, model);
    let m = |u: f64| map.stumble_margin(at(u)).unwrap_or(f64::INFINITY);
    let mut us = crate::base::memory::with_capacity(n)?;
    us.extend((1..n).map(|i| i as f64 / n as f64));
    let vals: Vec<f64> = exec.map(&us, &|&u| m(u))?;
    let Some((k, &best)) = vals.iter().enumerate().min_by(|a, b| a.1.total_cmp(b.1)) else {
        return Ok(f64::INFINITY);
    };
    if best < 0.0 || !best.is_finite() {
        return Ok(best);
    }
    // Golden-section search in the cell around the smallest sample.
    let (mut a, mut b) = (
        if k == 0 { 0.0 } else { us[k - 1] },
        if k + 1 == us.len() { 1.0 } else { us[k + 1] },
    );
    const R: f64 = 0.618_033_988_749_894_8;
    let (mut c, mut d) = (b - R * (b - a), a + R * (b - a));
    let (mut fc, mut fd) = (m(c), m(d));
    for _ in 0..80 {
        if fc < fd {
            (b, d, fd) = (d, c, fc);
            c = b - R * (b - a);
            fc = m(c);
        } else {
            (a, c, fc) = (c, d, fd);
            d = a + R * (b - a);
            fd = m(d);
        }
    }
    Ok(best.min(fc).min(fd))
}

/// The gap's onset v̄_GP: the lowest speed in [v_lo, v_hi] at which the map stumbles
/// somewhere inside the touchdown range ((2.26) fails; the points with no liftoff energy are
/// not part of the gap). Scanned on `scan` geometric steps, then the least stumble margin
/// over δ is bisected to zero in v to a relative 1e-10. `None` if the gap is open at `v_lo`
/// already or nowhere in the range.
pub fn gap_onset_speed<S: Spring + Clone>(
    hopper: &Hopper<S>,
    model: &Model,
    v_lo: f64,
    v_hi: f64,
    scan: usize,
    grid: usize,
    exec: &Executor,
) -> Result<Option<f64>, Error> {
    if !(16..=MAX_GRID).contains(&grid) {
        return Err(Error::InvalidParameter {
            name: "grid",
            value: grid as f64,
            range: "an integer in [16, 10000000]",
        });
    }
    model.check()?;
    lowest_speed(v_lo, v_hi, scan, exec, &|v| {
        Ok(least_margin(hopper, v, model, grid, exec)? < 0.0)
    })
}

/// The most speeds of a critical-speed scan.
pub const MAX_SCAN: usize = 1_000_000;

/// The lowest speed in [v_lo, v_hi] where `holds` becomes true: a geometric scan of `scan`
/// steps (1 ≤ scan ≤ [`MAX_SCAN`]), then bisection to a relative 1e-10. `None` if it holds at
/// `v_lo` or nowhere. The scan records its speeds done in `exec`'s control.
fn lowest_speed(
    v_lo: f64,
    v_hi: f64,
    scan: usize,
    exec: &Executor,
    holds: &dyn Fn(f64) -> Result<bool, Error>,
) -> Result<Option<f64>, Error> {
    if !(v_lo.is_finite() && v_lo > 0.0 && v_hi.is_finite() && v_hi > v_lo) {
        return Err(Error::InvalidParameter {
            name: "v_range",
            value: v_lo,
            range: "0 < v_min < v_max, finite",
        });
    }
    if !(1..=MAX_SCAN).contains(&scan) {
        return Err(Error::InvalidParameter {
            name: "scan",
            value: scan as f64,
            range: "an integer in [1, 1000000]",
        });
    }
    if holds(v_lo)? {
        return Ok(None);
    }
    let ratio = (v_hi / v_lo).powf(1.0 / scan as f64);
    let (mut below, mut above) = (v_lo, None);
    let mut v = v_lo;
    for i in 0..scan {
        exec.check()?;
        exec.record(i);
        v *= ratio;
        if holds(v)? {
            above = Some(v);
            break;
        }
        below = v;
    }
    let Some(mut above) = above else {
        return Ok(None);
    };
    while above - below > 1e-10 * above {
        exec.check()?;
        let mid = 0.5 * (below + above);
        if holds(mid)? {
            above = mid;
        } else {
            below = mid;
        }
    }
    Ok(Some(above))
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::maps::gravity_free;
    use crate::model::hopper::Params;
    use crate::model::spring::LinearSpring;

    fn exec() -> Executor {
        Executor::default()
    }

    fn fig7() -> Hopper<LinearSpring> {
        Hopper::new(LinearSpring { k: 100.0 }, Params::new(1.0, 1.5, 1.25)).unwrap()
    }

    #[test]
    fn fixed_points_are_fixed_and_symmetric() {
        let h = fig7();
        let fps = fixed_points(&h, 5.0, &Model::GravityFree, DEFAULT_GRID, &exec()).unwrap();
        assert!(!fps.is_empty());
        for fp in &fps {
            let step = gravity_free::return_map(&h, 5.0, fp.delta);
            assert!(
                (step.delta - fp.delta).abs() < 1e-13,
                "{fp:?} {}",
                step.delta
            );
            // Symmetric stance: Δψ = π − 2β (2.22).
            let sweep = crate::model::sweep::sweep_angle(&h, 5.0, fp.delta);
            assert!((sweep - (std::f64::consts::PI - 2.5)).abs() < 1e-12);
        }
    }

    #[test]
    fn the_saddle_node_is_where_the_pair_is_born() {
        let h = fig7();
        let v = saddle_node_speed(
            &h,
            &Model::GravityFree,
            1.0,
            20.0,
            64,
            DEFAULT_GRID,
            &exec(),
        )
        .unwrap()
        .unwrap();
        let above = fixed_points(
            &h,
            v * (1.0 + 1e-8),
            &Model::GravityFree,
            DEFAULT_GRID,
            &exec(),
        )
        .unwrap();
        let below = fixed_points(
            &h,
            v * (1.0 - 1e-8),
            &Model::GravityFree,
            DEFAULT_GRID,
            &exec(),
        )
        .unwrap();
        assert!(below.is_empty() && above.len() == 2, "{below:?} {above:?}");
        // λ = 1 at the fold (2.27).
        assert!(
            above.iter().all(|f| (f.multiplier - 1.0).abs() < 1e-2),
            "{above:?}"
        );
    }

    #[test]
    fn slow_hoppers_have_no_gait() {
        let fps = fixed_points(&fig7(), 1.75, &Model::GravityFree, DEFAULT_GRID, &exec()).unwrap();
        assert!(fps.is_empty(), "{fps:?}");
    }

    #[test]
    fn an_integrator_out_of_range_is_refused_on_entry() {
        let mut opts = crate::model::hybrid::StanceOptions::default();
        opts.tol.rtol = 2.0;
        let r = fixed_points(&fig7(), 5.0, &Model::Gravity(opts), DEFAULT_GRID, &exec());
        assert!(
            matches!(r, Err(Error::InvalidParameter { name: "rtol", .. })),
            "{r:?}"
        );
        opts.tol.rtol = 1e-10;
        opts.limits.max_steps = 0;
        let r = gap_onset_speed(&fig7(), &Model::Gravity(opts), 1.0, 5.0, 8, 64, &exec());
        assert!(
            matches!(
                r,
                Err(Error::InvalidParameter {
                    name: "max_steps",
                    ..
                })
            ),
            "{r:?}"
        );
    }
}
