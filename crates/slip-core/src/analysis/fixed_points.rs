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
use crate::base::error::Error;
use crate::base::status::Status;
use crate::maps::gravity_free;
use crate::model::gravity;
use crate::model::hopper::Hopper;
use crate::model::hybrid::StanceOptions;
use crate::model::spring::Spring;
use crate::numerics::roots::newton_bracketed;
use crate::numerics::scalar::{gradient, seeded};
use num_dual::Dual64;

/// Which map's gaits.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Model {
    /// The gravity-free map (2.20).
    GravityFree,
    /// The exact map with gravity in stance (2.6), d = 0.
    Gravity(StanceOptions),
}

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

impl Model {
    /// One step δ ↦ P(v, δ) of the one-dimensional map with dP/dδ (exact), or the status where
    /// it is undefined.
    pub fn step_with_slope<S: Spring>(
        &self,
        hopper: &Hopper<S>,
        v: f64,
        delta: f64,
    ) -> Result<(f64, f64), Status> {
        match self {
            Model::GravityFree => {
                let s = gravity_free::return_map(
                    hopper,
                    Dual64::from_re(v),
                    Dual64::from_re(delta).derivative(),
                );
                match s.status {
                    Status::Ok => finite([s.delta.re, s.delta.eps]).map(|[x, d]| (x, d)),
                    other => Err(other),
                }
            }
            Model::Gravity(opts) => {
                let j = gravity::return_map_jacobian(hopper, v, delta, opts);
                match j.step.status {
                    Status::Ok => finite([j.step.delta, j.map[(1, 1)]]).map(|[x, d]| (x, d)),
                    other => Err(other),
                }
            }
        }
    }

    /// One step with both partial derivatives: (P, ∂P/∂δ, ∂P/∂v), exact.
    pub fn step_with_gradient<S: Spring>(
        &self,
        hopper: &Hopper<S>,
        v: f64,
        delta: f64,
    ) -> Result<(f64, f64, f64), Status> {
        match self {
            Model::GravityFree => {
                use nalgebra::SVector;
                let s = gravity_free::return_map(
                    hopper,
                    seeded(v, SVector::from([1.0, 0.0])),
                    seeded(delta, SVector::from([0.0, 1.0])),
                );
                match s.status {
                    Status::Ok => {
                        let d = gradient(&s.delta);
                        finite([s.delta.re, d[1], d[0]]).map(|[x, a, b]| (x, a, b))
                    }
                    other => Err(other),
                }
            }
            Model::Gravity(opts) => {
                let j = gravity::return_map_jacobian(hopper, v, delta, opts);
                match j.step.status {
                    Status::Ok => finite([j.step.delta, j.map[(1, 1)], j.map[(1, 0)]])
                        .map(|[x, a, b]| (x, a, b)),
                    other => Err(other),
                }
            }
        }
    }

    /// One step δ ↦ P(v, δ) without the derivative (cheaper for the exact map).
    pub fn step<S: Spring>(&self, hopper: &Hopper<S>, v: f64, delta: f64) -> Result<f64, Status> {
        let (status, next) = match self {
            Model::GravityFree => {
                let s = gravity_free::return_map(hopper, v, delta);
                (s.status, s.delta)
            }
            Model::Gravity(opts) => {
                let s = gravity::return_map(hopper, v, delta, opts);
                (s.status, s.delta)
            }
        };
        if status == Status::Ok {
            finite([next]).map(|[next]| next)
        } else {
            Err(status)
        }
    }
}

/// A step and its derivatives, or NUMERICAL_FAILURE where one is not finite (constants of
/// extreme magnitude): what the maps report there too, so the analyses never meet an OK step
/// they cannot use.
fn finite<const N: usize>(x: [f64; N]) -> Result<[f64; N], Status> {
    if x.iter().all(|x| x.is_finite()) {
        Ok(x)
    } else {
        Err(Status::NumericalFailure)
    }
}

/// F = Pⁿ(δ) − δ and F′ = (Pⁿ)′(δ) − 1 at δ (n = `period`), or the status where an iterate
/// is undefined.
fn residual<S: Spring>(
    hopper: &Hopper<S>,
    v: f64,
    delta: f64,
    model: &Model,
    period: usize,
) -> Result<(f64, f64), Status> {
    let (mut x, mut slope) = (delta, 1.0);
    for _ in 0..period {
        let (next, d) = model.step_with_slope(hopper, v, x)?;
        (x, slope) = (next, slope * d);
    }
    Ok((x - delta, slope - 1.0))
}

/// F = Pⁿ(δ) − δ alone (no derivative: cheaper for the exact map), or `None`.
fn value<S: Spring>(
    hopper: &Hopper<S>,
    v: f64,
    delta: f64,
    model: &Model,
    period: usize,
) -> Option<f64> {
    let mut x = delta;
    for _ in 0..period {
        x = model.step(hopper, v, x).ok()?;
    }
    Some(x - delta)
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
pub fn fixed_points<S: Spring>(
    hopper: &Hopper<S>,
    v: f64,
    model: &Model,
    n: usize,
    exec: &Executor,
) -> Result<Vec<FixedPoint>, Error> {
    roots_of_iterate(hopper, v, model, n, 1, exec)
}

/// The roots δ ∈ (0, β) of Pⁿ(δ) = δ (n = `period`) with (Pⁿ)′ there.
fn roots_of_iterate<S: Spring>(
    hopper: &Hopper<S>,
    v: f64,
    model: &Model,
    n: usize,
    period: usize,
    exec: &Executor,
) -> Result<Vec<FixedPoint>, Error> {
    if v.is_nan() {
        return Err(Error::InvalidParameter {
            name: "v",
            value: v,
            range: "finite and > 0",
        });
    }
    crate::maps::evaluate::check_speeds(hopper.params().m, &[v])?;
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
    if hopper.params().d != 0.0 {
        return Err(Error::InvalidInput(
            "the pitching map (d > 0) has four dimensions: its gaits are pitch_gaits::pitch_orbits",
        ));
    }
    let beta = hopper.params().beta;
    let f = |d: f64| residual(hopper, v, d, model, period).ok();
    // The grid's maps are independent: evaluated in parallel (most of the search's time).
    let mut points = crate::base::memory::with_capacity(n)?;
    points.extend(grid(beta, n));
    let samples: Vec<Sample> =
        exec.map(&points, &|&d| (d, residual(hopper, v, d, model, period)))?;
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
            let g = |d: f64| value(hopper, v, d, model, period);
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

/// The zero of F′ in [a, b] (F′(a) has the sign of `da`, F′(b) the other), by Illinois
/// iterations on F′ (F″ is not available), or `None` if F is undefined on the way.
fn extremum(f: &dyn Fn(f64) -> Option<(f64, f64)>, mut a: f64, mut b: f64, da: f64) -> Option<f64> {
    let mut fa = da;
    let mut fb = f(b)?.1;
    let mut side = 0;
    for _ in 0..100 {
        let c = (a * fb - b * fa) / (fb - fa);
        let c = if c > a.min(b) && c < a.max(b) {
            c
        } else {
            0.5 * (a + b)
        };
        let fc = f(c)?.1;
        if fc == 0.0 || (b - a).abs() <= 4.0 * f64::EPSILON * c.abs() {
            return Some(c);
        }
        if (fc < 0.0) == (fb < 0.0) {
            (b, fb) = (c, fc);
            if side == -1 {
                fa *= 0.5;
            }
            side = -1;
        } else {
            (a, fa) = (c, fc);
            if side == 1 {
                fb *= 0.5;
            }
            side = 1;
        }
    }
    Some(0.5 * (a + b))
}

/// The saddle-node speed v̄_SN (2.27): the lowest speed in [v_lo, v_hi] at which period-1
/// gaits exist. The range is scanned on `scan` geometric steps for the first speed with a gait,
/// then the speed is bisected between it and the last without one to a relative 1e-10 (the
/// pair born at the fold is found by the extremum test of [`fixed_points`]). `None` if gaits
/// exist at `v_lo` already or nowhere in the range.
pub fn saddle_node_speed<S: Spring>(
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
pub fn periodic_orbits<S: Spring>(
    hopper: &Hopper<S>,
    v: f64,
    model: &Model,
    period: usize,
    n: usize,
    exec: &Executor,
) -> Result<Vec<PeriodicOrbit>, Error> {
    check_period("period", period)?;
    let roots = roots_of_iterate(hopper, v, model, n.saturating_mul(period), period, exec)?;
    let mut orbits: Vec<PeriodicOrbit> = Vec::new();
    for root in roots {
        let mut points = vec![root.delta];
        let mut x = root.delta;
        for _ in 1..period {
            match model.step(hopper, v, x) {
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

/// How far the flight after a stance at (v, δ) is from stumbling: positive when it reaches the
/// touchdown height on a descending branch (or lifts off above it), negative when it stumbles,
/// and, for an upward liftoff below the touchdown height, the discriminant of (2.26) (its
/// apex's excess over the touchdown height, times 2g) in units of v², which passes zero where
/// the gap opens. `None` where the stance itself is undefined.
pub(crate) fn stumble_margin<S: Spring>(
    hopper: &Hopper<S>,
    v: f64,
    delta: f64,
    model: &Model,
) -> Option<f64> {
    let p = hopper.params();
    match model {
        Model::GravityFree => {
            let l = gravity_free::stance_map(hopper, v, delta);
            if l.status != Status::Ok {
                return None;
            }
            let half = 0.5 * l.sweep;
            let below = (p.beta + half).cos() * half.sin() < 0.0;
            if !below {
                return Some(1.0);
            }
            let theta = l.delta_lo;
            if theta <= 0.0 {
                return Some(-1.0);
            }
            // (2.26): sin²θ + (1 − S) cos²θ, 1 − S = (4gη0/v²) cos(β + Δψ/2) sin(Δψ/2)
            let oms = (half + p.beta).cos() * half.sin() * (4.0 * p.g * p.eta0 / (v * v));
            Some(theta.sin().powi(2) + oms * theta.cos().powi(2))
        }
        Model::Gravity(opts) => {
            let l = gravity::stance_map(hopper, v, delta, opts);
            if l.status != Status::Ok {
                return None;
            }
            let (y, vy) = (l.state[1], l.state[3]);
            let y_td = p.eta0 * p.beta.sin();
            if y >= y_td {
                return Some(1.0);
            }
            if vy <= 0.0 {
                return Some(-1.0);
            }
            Some((vy * vy + 2.0 * p.g * (y - y_td)) / (v * v))
        }
    }
}

/// The smallest stumble margin over the touchdown range at speed v: a grid of `n` points
/// clustered at both ends (evaluated on `exec`), refined around its smallest value by
/// golden-section search.
pub(crate) fn least_margin<S: Spring>(
    hopper: &Hopper<S>,
    v: f64,
    model: &Model,
    n: usize,
    exec: &Executor,
) -> Result<f64, Error> {
    let beta = hopper.params().beta;
    let lo = beta - std::f64::consts::FRAC_PI_2;
    let at = |u: f64| clustered(lo, beta, u);
    let m = |u: f64| stumble_margin(hopper, v, at(u), model).unwrap_or(f64::INFINITY);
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
pub fn gap_onset_speed<S: Spring>(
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
}
