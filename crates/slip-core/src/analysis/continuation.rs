//! Branches of period-1 gaits followed through a parameter: pseudo-arclength continuation of
//! F(δ, p) = P(δ; p) − δ = 0 in the (δ, p) plane, through folds, with the saddle nodes (2.27),
//! period doublings (λ = −1) and the ends of branches located on the way (sections 2.1.5–2.1.6,
//! 3.1; Figures 8, 14 and 15), and the gap (2.26) over the parameter range.
//!
//! The arclength is measured in (δ, q) with q = (p − p_lo)/(p_hi − p_lo), so both coordinates
//! are of order one. ∂F/∂δ is exact (dual numbers or the variational equations), and so is
//! ∂F/∂v̄; the partial derivative in any other parameter is a central difference. That
//! derivative only steers the predictor and the corrector's Newton iteration: every point of a
//! branch is a root of F to the corrector's tolerance whatever its accuracy, and the special
//! points are located on the multiplier λ = ∂P/∂δ, which is exact.

pub use crate::analysis::arclength::{BranchEnd, End, Kind, Settings};
use crate::analysis::arclength::{Node, Problem};
use crate::analysis::fixed_points::{self, Model, least_margin};
use crate::base::batch::Executor;
use crate::base::error::Error;
use crate::base::status::Status;
use crate::maps::point_mass::{Gap, PointMass};
use crate::maps::return_map::{Boundary, Family, Jacobian, Linearised, State};
use crate::model::hopper::Hopper;
use crate::model::spring::Spring;
use std::borrow::Cow;

/// The parameter a branch is followed in.
#[derive(Debug, Clone, PartialEq)]
pub enum Parameter {
    /// The touchdown speed v̄.
    Speed,
    /// The touchdown leg angle β.
    Beta,
    /// The leg's rest length η0.
    Eta0,
    /// The mass m.
    Mass,
    /// The gravitational acceleration g.
    Gravity,
    /// A constant of the spring law, by name (`"k"`, `"c"`).
    Spring(String),
}

impl Parameter {
    /// The parameter of a public name: `"v"`, `"beta"`, `"eta0"`, `"m"`, `"g"`, or the spring
    /// law's constant (`"k"` for the linear spring, `"c"` for the air springs).
    pub fn parse(name: &str) -> Self {
        match name {
            "v" => Parameter::Speed,
            "beta" => Parameter::Beta,
            "eta0" => Parameter::Eta0,
            "m" => Parameter::Mass,
            "g" => Parameter::Gravity,
            other => Parameter::Spring(other.to_owned()),
        }
    }

    fn unknown(name: &str) -> Error {
        Error::InvalidOption {
            name: "parameter",
            value: name.to_owned(),
            allowed: "'v', 'beta', 'eta0', 'm', 'g' or the spring law's constant ('k' for the linear spring, 'c' for the air springs)",
        }
    }

    /// The parameter's value for `hopper` at speed `v`.
    pub fn value<S: Spring>(&self, hopper: &Hopper<S>, v: f64) -> Result<f64, Error> {
        let p = hopper.params();
        Ok(match self {
            Parameter::Speed => v,
            Parameter::Beta => p.beta,
            Parameter::Eta0 => p.eta0,
            Parameter::Mass => p.m,
            Parameter::Gravity => p.g,
            Parameter::Spring(name) => hopper
                .spring()
                .constant(name)
                .ok_or_else(|| Self::unknown(name))?,
        })
    }

    /// A speed checked as a value of [`Parameter::Speed`].
    pub(crate) fn apply_speed(value: f64) -> Result<(), Error> {
        if value.is_finite() && value > 0.0 {
            return Ok(());
        }
        Err(Error::InvalidParameter {
            name: "v",
            value,
            range: "finite and > 0",
        })
    }

    /// The hopper and speed with this parameter set to `value` (validated).
    pub fn apply<S: Spring + Clone>(
        &self,
        hopper: &Hopper<S>,
        v: f64,
        value: f64,
    ) -> Result<(Hopper<S>, f64), Error> {
        let mut p = *hopper.params();
        let mut spring = hopper.spring().clone();
        match self {
            Parameter::Speed => {
                Self::apply_speed(value)?;
                return Ok((hopper.clone(), value));
            }
            Parameter::Beta => p.beta = value,
            Parameter::Eta0 => p.eta0 = value,
            Parameter::Mass => p.m = value,
            Parameter::Gravity => p.g = value,
            Parameter::Spring(name) => {
                spring = hopper
                    .spring()
                    .with_constant(name, value)
                    .ok_or_else(|| Self::unknown(name))??;
            }
        }
        Ok((Hopper::new(spring, p)?, v))
    }
}

/// A branch of the point mass's gaits.
pub type Branch = crate::analysis::arclength::Branch<BranchPoint>;

/// A located bifurcation on a branch of the point mass's gaits.
pub type SpecialPoint = crate::analysis::arclength::SpecialPoint<BranchPoint>;

/// A point of a branch.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct BranchPoint {
    /// The parameter's value.
    pub p: f64,
    /// The fixed point δ̄.
    pub delta: f64,
    /// Its multiplier λ = ∂P/∂δ.
    pub multiplier: f64,
}

/// The point mass's maps along a parameter: the family its branches are followed in.
pub(crate) struct Line<'a, S: Spring + Clone> {
    pub(crate) hopper: &'a Hopper<S>,
    pub(crate) v: f64,
    pub(crate) parameter: &'a Parameter,
    pub(crate) model: &'a Model,
}

impl<S: Spring + Clone> Family<1> for Line<'_, S> {
    type Map<'b>
        = PointMass<'b, S>
    where
        Self: 'b;

    fn at(&self, p: f64) -> Result<PointMass<'_, S>, Error> {
        if *self.parameter == Parameter::Speed {
            // The hopper itself, borrowed: only the speed changes.
            Parameter::apply_speed(p)?;
            return Ok(PointMass::new(self.hopper, p, self.model));
        }
        let (h, v) = self.parameter.apply(self.hopper, self.v, p)?;
        Ok(PointMass {
            hopper: Cow::Owned(h),
            v,
            model: *self.model,
        })
    }

    fn with_parameter_derivative(
        &self,
        p: f64,
        x: &State<1>,
    ) -> Option<Result<(Linearised<1>, State<1>), Status>> {
        (*self.parameter == Parameter::Speed).then(|| {
            let (next, d_delta, d_v) =
                PointMass::new(self.hopper, p, self.model).step_with_gradient(x[0])?;
            Ok((
                Linearised {
                    next: State::<1>::new(next),
                    jacobian: Jacobian::<1>::new(d_delta),
                },
                State::<1>::new(d_v),
            ))
        })
    }

    fn difference_step(&self) -> f64 {
        // Larger for the integrated map, whose rounding level is the integrator's tolerance.
        match self.model {
            Model::GravityFree => 1e-9,
            Model::Gravity(_) => 1e-7,
        }
    }

    fn noise(&self) -> f64 {
        NOISE_TOL
    }

    /// δ̄ → β is the change of type (section 2.1.6); δ̄ → 0 is where a gait meets the gap's
    /// edge, where P's derivative diverges: the limit is where P(0; p) becomes undefined.
    fn boundary(&self, x: &State<1>, p: f64) -> Boundary<1> {
        let Ok(map) = self.at(p) else {
            return Boundary::None;
        };
        let beta = map.hopper.params().beta;
        if x[0] > beta * (1.0 - 1e-6) {
            Boundary::Reached
        } else if x[0] <= 1e-3 * beta {
            Boundary::Limit {
                at: State::<1>::new(0.0),
            }
        } else {
            Boundary::None
        }
    }
}

/// The largest Newton update accepted when the corrector stalls at the map's rounding level
/// (integrated maps).
const NOISE_TOL: f64 = 1e-9;

type Engine<'a, S> = Problem<'a, Line<'a, S>, 1>;

fn engine<'a, S: Spring + Clone>(
    line: &'a Line<'a, S>,
    range: (f64, f64),
    exec: &'a Executor,
) -> Engine<'a, S> {
    Problem {
        family: line,
        lo: range.0,
        hi: range.1,
        w: State::<1>::new(1.0),
        exec,
    }
}

fn point<S: Spring + Clone>(e: &Engine<'_, S>, n: &Node<1, Linearised<1>>) -> BranchPoint {
    let (p, x) = e.at(n);
    BranchPoint {
        p,
        delta: x[0],
        multiplier: n.lin.jacobian[(0, 0)],
    }
}

/// The branch through a corrected seed, in the public types.
fn follow<S: Spring + Clone>(
    e: &Engine<'_, S>,
    seed: &Node<1, Linearised<1>>,
    settings: &Settings,
) -> Result<Branch, Error> {
    Ok(e.branch(seed, settings)?.public(|n| point(e, n)))
}

/// A finite parameter range (lo, hi) with lo < hi, and `at` inside it.
pub(crate) fn check_interval(range: (f64, f64), at: f64) -> Result<(), Error> {
    let (lo, hi) = range;
    if !(lo.is_finite() && hi.is_finite() && lo < hi) {
        return Err(Error::InvalidParameter {
            name: "range",
            value: lo,
            range: "finite, with range[0] < range[1]",
        });
    }
    if !(at >= lo && at <= hi) {
        return Err(Error::InvalidParameter {
            name: "at",
            value: at,
            range: "inside the range",
        });
    }
    Ok(())
}

/// The range checked, and the parameter valid at both its ends.
pub(crate) fn check_range<S: Spring + Clone>(
    hopper: &Hopper<S>,
    v: f64,
    parameter: &Parameter,
    range: (f64, f64),
) -> Result<(), Error> {
    let (lo, hi) = range;
    check_interval(range, lo)?;
    parameter.value(hopper, v)?;
    parameter.apply(hopper, v, lo)?;
    parameter.apply(hopper, v, hi)?;
    Ok(())
}

/// The most points of a branch.
pub const MAX_POINTS: usize = 10_000_000;

pub(crate) fn check_settings(s: &Settings) -> Result<(), Error> {
    if !(s.step.is_finite() && s.step > 0.0 && s.step <= 0.5) {
        return Err(Error::InvalidParameter {
            name: "step",
            value: s.step,
            range: "in (0, 0.5]",
        });
    }
    if !(2..=MAX_POINTS).contains(&s.max_points) {
        return Err(Error::InvalidParameter {
            name: "max_points",
            value: s.max_points as f64,
            range: "an integer in [2, 10000000]",
        });
    }
    Ok(())
}

/// The branch of fixed points through the one near `delta` at parameter value `at`, followed in
/// both directions over `range` of `parameter`. The hopper's own value of the parameter is
/// replaced by `at` (and by the branch's values along it); `v` is the speed unless the
/// parameter is the speed.
#[allow(clippy::too_many_arguments)]
pub fn branch<S: Spring + Clone>(
    hopper: &Hopper<S>,
    v: f64,
    parameter: &Parameter,
    model: &Model,
    range: (f64, f64),
    at: f64,
    delta: f64,
    settings: &Settings,
    exec: &Executor,
) -> Result<Branch, Error> {
    check_range(hopper, v, parameter, range)?;
    check_settings(settings)?;
    check_interval(range, at)?;
    model.check()?;
    let line = Line {
        hopper,
        v,
        parameter,
        model,
    };
    let e = engine(&line, range, exec);
    let seed = e
        .settle(State::<1>::new(delta), e.q(at))
        .map_err(|_| Error::InvalidInput("no fixed point near delta at that parameter value"))?;
    follow(&e, &seed, settings)
}

/// The stumble intervals of the touchdown range at one parameter value.
#[derive(Debug, Clone, PartialEq)]
pub struct GapSlice {
    /// The parameter's value.
    pub p: f64,
    /// The intervals (δ_lo, δ_hi) of touchdown angles whose stance ends in a stumble ((2.26)
    /// fails), within (β − π/2, β), in increasing order.
    pub intervals: Vec<(f64, f64)>,
}

/// Where the gap opens or closes as the parameter increases.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct GapChange {
    /// The parameter's value (to a relative 1e-10 of the range).
    pub p: f64,
    /// `true` where the gap opens with increasing p (v̄_GP for the speed), `false` where it
    /// closes.
    pub opening: bool,
}

/// A bifurcation diagram over a parameter range.
#[derive(Debug, Clone, PartialEq)]
pub struct Diagram {
    /// Every branch found, in the order of their seeds.
    pub branches: Vec<Branch>,
    /// The gap at evenly spaced parameter values.
    pub gap: Vec<GapSlice>,
    /// The gap's onsets and closings, located.
    pub gap_changes: Vec<GapChange>,
}

/// How a diagram is sampled.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Sampling {
    /// Parameter values (evenly spaced, cell-centred) where fixed points are searched to seed
    /// branches: a branch that exists at none of them is missed.
    pub seeds: usize,
    /// Parameter values (evenly spaced, with both ends) where the gap is computed; 0 for none.
    pub gap_samples: usize,
    /// Touchdown angles per gap slice (clustered towards both ends of the range).
    pub gap_grid: usize,
}

impl Default for Sampling {
    fn default() -> Self {
        Self {
            seeds: 8,
            gap_samples: 101,
            gap_grid: 256,
        }
    }
}

/// The intervals of (β − π/2, β) where the stance ends in a stumble, with edges bisected to a
/// few ulps.
fn stumble_intervals<S: Spring + Clone>(
    hopper: &Hopper<S>,
    v: f64,
    model: &Model,
    n: usize,
) -> Vec<(f64, f64)> {
    let beta = hopper.params().beta;
    let lo = beta - std::f64::consts::FRAC_PI_2;
    let at = |i: usize| fixed_points::clustered(lo, beta, i as f64 / n as f64);
    // NaN where the stance itself is undefined: neither gap nor gait.
    let map = PointMass::new(hopper, v, model);
    let margin = |d: f64| map.stumble_margin(d).unwrap_or(f64::NAN);
    let xs: Vec<f64> = (1..n).map(at).collect();
    let ms: Vec<f64> = xs.iter().map(|&d| margin(d)).collect();
    let inside = |m: f64| m < 0.0;
    let edge = |mut a: f64, mut b: f64| {
        // a is in the gap, b is not.
        for _ in 0..64 {
            let mid = 0.5 * (a + b);
            if mid == a || mid == b {
                break;
            }
            if inside(margin(mid)) {
                a = mid;
            } else {
                b = mid;
            }
        }
        a
    };
    let mut out = Vec::new();
    let mut start: Option<f64> = None;
    for i in 0..xs.len() {
        let now = inside(ms[i]);
        match (start, now) {
            (None, true) => {
                start = Some(if i == 0 {
                    xs[0]
                } else {
                    edge(xs[i], xs[i - 1])
                })
            }
            (Some(s), false) => {
                out.push((s, edge(xs[i - 1], xs[i])));
                start = None;
            }
            _ => {}
        }
    }
    if let Some(s) = start {
        out.push((s, xs[xs.len() - 1]));
    }
    out
}

/// The bifurcation diagram of period-1 gaits over `range` of `parameter`: branches seeded by
/// fixed-point searches at `sampling.seeds` parameter values (evenly spaced, or geometrically
/// over a positive range of a decade or more) and each followed over the whole
/// range (a seed already on a branch seeds nothing), the gap on `sampling.gap_samples`
/// slices, and the gap's onsets and closings between them located by bisection.
/// The work done is recorded in `exec` after each seed search, each branch and each chunk of gap
/// slices, out of 2 · seeds + gap_samples units.
#[allow(clippy::too_many_arguments)]
pub fn diagram<S: Spring + Clone>(
    hopper: &Hopper<S>,
    v: f64,
    parameter: &Parameter,
    model: &Model,
    range: (f64, f64),
    settings: &Settings,
    sampling: &Sampling,
    exec: &Executor,
) -> Result<Diagram, Error> {
    check_range(hopper, v, parameter, range)?;
    check_settings(settings)?;
    model.check()?;
    if sampling.seeds == 0 || sampling.seeds > 10_000 {
        return Err(Error::InvalidParameter {
            name: "seeds",
            value: sampling.seeds as f64,
            range: "an integer in [1, 10000]",
        });
    }
    if sampling.gap_samples == 1 || sampling.gap_samples > 100_000 {
        return Err(Error::InvalidParameter {
            name: "gap_samples",
            value: sampling.gap_samples as f64,
            range: "0 or an integer in [2, 100000]",
        });
    }
    if sampling.gap_grid < 16 {
        return Err(Error::InvalidParameter {
            name: "gap_grid",
            value: sampling.gap_grid as f64,
            range: "at least 16",
        });
    }
    let line = Line {
        hopper,
        v,
        parameter,
        model,
    };
    let problem = engine(&line, range, exec);
    let n_seeds = sampling.seeds;
    // Over a positive range of a decade or more (a stiffness group's, say), the seeds are
    // spaced geometrically: evenly spaced ones over (0.02, 10) all fell above the air spring's
    // branch at β = 1, which ends at c̃ = 0.32.
    let (lo, hi) = range;
    let geometric = lo > 0.0 && hi >= 10.0 * lo;
    let seed_q = |i: usize| {
        let u = (i as f64 + 0.5) / n_seeds as f64;
        if geometric {
            (lo * (hi / lo).powf(u) - lo) / (hi - lo)
        } else {
            u
        }
    };
    // Seeds: every fixed point at each seed value.
    let mut seeds: Vec<(f64, f64)> = Vec::new();
    for i in 0..n_seeds {
        let q = seed_q(i);
        let (h, vs) = parameter.apply(hopper, v, problem.p(q))?;
        let fps = fixed_points::fixed_points(&h, vs, model, settings.grid, exec)?;
        seeds.extend(fps.iter().map(|f| (q, f.delta)));
        exec.record(i + 1);
    }
    let mut covered = vec![false; seeds.len()];
    let mut branches: Vec<Branch> = Vec::new();
    for i in 0..n_seeds {
        let q = seed_q(i);
        for j in 0..seeds.len() {
            if covered[j] || seeds[j].0 != q {
                continue;
            }
            covered[j] = true;
            let Ok(seed) = problem.settle(State::<1>::new(seeds[j].1), q) else {
                continue;
            };
            let b = follow(&problem, &seed, settings)?;
            let traced: Vec<(f64, State<1>)> = b
                .points
                .iter()
                .map(|p| (p.p, State::<1>::new(p.delta)))
                .collect();
            for k in 0..seeds.len() {
                if !covered[k]
                    && problem.passes_through(&traced, &State::<1>::new(seeds[k].1), seeds[k].0)
                {
                    covered[k] = true;
                }
            }
            branches.push(b);
        }
        exec.record(n_seeds + i + 1);
    }
    // The gap, slice by slice, in parallel within chunks.
    let n_gap = sampling.gap_samples;
    let mut gap: Vec<GapSlice> = Vec::with_capacity(n_gap);
    let mut open: Vec<bool> = Vec::with_capacity(n_gap);
    let slice_q = |k: usize| k as f64 / (n_gap - 1) as f64;
    // The slices' own searches run inline: the slices are what is spread over the threads.
    let inner = exec.serial();
    let slice = |&k: &usize| -> Result<(GapSlice, bool), Error> {
        let p = problem.p(slice_q(k));
        Ok(match parameter.apply(hopper, v, p) {
            Ok((h, vs)) => (
                GapSlice {
                    p,
                    intervals: stumble_intervals(&h, vs, model, sampling.gap_grid),
                },
                least_margin(&h, vs, model, fixed_points::DEFAULT_GRID, &inner)? < 0.0,
            ),
            Err(_) => (
                GapSlice {
                    p,
                    intervals: Vec::new(),
                },
                false,
            ),
        })
    };
    let mut k0 = 0;
    while k0 < n_gap {
        let k1 = (k0 + 16).min(n_gap);
        let ks: Vec<usize> = (k0..k1).collect();
        for part in exec.map(&ks, &slice)? {
            let (s, o) = part?;
            gap.push(s);
            open.push(o);
        }
        exec.record(2 * n_seeds + k1);
        k0 = k1;
    }
    let is_open = |p: f64| -> Result<bool, Error> {
        Ok(match parameter.apply(hopper, v, p) {
            Ok((h, vs)) => least_margin(&h, vs, model, fixed_points::DEFAULT_GRID, exec)? < 0.0,
            Err(_) => false,
        })
    };
    let mut gap_changes = Vec::new();
    for k in 1..open.len() {
        if open[k] == open[k - 1] {
            continue;
        }
        let (mut a, mut b) = (gap[k - 1].p, gap[k].p);
        let tol = 1e-10 * (range.1 - range.0).abs().max(b.abs());
        while (b - a).abs() > tol {
            let mid = 0.5 * (a + b);
            if is_open(mid)? == open[k] {
                b = mid;
            } else {
                a = mid;
            }
        }
        gap_changes.push(GapChange {
            p: b,
            opening: open[k],
        });
    }
    Ok(Diagram {
        branches,
        gap,
        gap_changes,
    })
}

/// A two-parameter sheet (Figures 14, 15): the bifurcation diagram in `parameter` over
/// `range` at each gravitational acceleration of `g_values`, for the unit hopper of the
/// nondimensional form (4.3) (m = η0 = 1 at v̄ = 1, so that the spring constant is k̃ or c̃
/// and g is g̃). Slices run in parallel, a pool's width at a time; the number of slices done
/// is recorded in `exec` after each batch.
#[allow(clippy::too_many_arguments)]
pub fn sheet<S: Spring + Clone>(
    hopper: &Hopper<S>,
    v: f64,
    parameter: &Parameter,
    model: &Model,
    range: (f64, f64),
    g_values: &[f64],
    settings: &Settings,
    sampling: &Sampling,
    exec: &Executor,
) -> Result<Vec<Diagram>, Error> {
    if *parameter == Parameter::Gravity {
        return Err(Error::InvalidInput(
            "a sheet's parameter must not be g, which varies across its slices",
        ));
    }
    let slices: Vec<Hopper<S>> = g_values
        .iter()
        .map(|&g| Parameter::Gravity.apply(hopper, v, g).map(|(h, _)| h))
        .collect::<Result<_, _>>()?;
    check_range(hopper, v, parameter, range)?;
    let width = exec.threads().max(1);
    let nested = exec.quiet();
    let one = |h: &Hopper<S>| diagram(h, v, parameter, model, range, settings, sampling, &nested);
    let mut out: Vec<Diagram> = Vec::with_capacity(slices.len());
    for (i, batch) in slices.chunks(width).enumerate() {
        for d in exec.map(batch, &one)? {
            out.push(d?);
        }
        exec.record((i * width + batch.len()).min(slices.len()));
    }
    Ok(out)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::maps::gravity_free;
    use crate::model::hopper::Params;
    use crate::model::spring::LinearSpring;

    /// Figure 8(a): k = 50, η0 = 1.5, β = 0.8; the change of type at v_c = η0 √(k/m).
    fn fig8a() -> Hopper<LinearSpring> {
        Hopper::new(LinearSpring { k: 50.0 }, Params::new(1.0, 1.5, 0.8)).unwrap()
    }

    fn exec() -> Executor {
        Executor::default()
    }

    #[test]
    fn branch_points_are_fixed_points_and_the_fold_is_the_saddle_node() {
        let h = fig8a();
        let model = Model::GravityFree;
        let fps = fixed_points::fixed_points(&h, 9.0, &model, 512, &exec()).unwrap();
        let b = branch(
            &h,
            9.0,
            &Parameter::Speed,
            &model,
            (6.0, 14.0),
            9.0,
            fps[0].delta,
            &Settings::default(),
            &exec(),
        )
        .unwrap();
        for p in &b.points {
            // The distance to the root in δ, |F| / |F′| (F′ is huge at the change of type).
            let s = gravity_free::return_map(&h, p.p, p.delta);
            let distance = (s.delta - p.delta).abs() / (p.multiplier - 1.0).abs();
            assert!(distance < 1e-12, "{p:?} {}", s.delta);
        }
        // The upper branch ends at the change of type (section 2.1.6; docs/paper-notes.md, "The end of the upper branch"): δ̄ → β at
        // v_c = η0 √(k/m).
        let v_c = 1.5 * 50.0_f64.sqrt();
        assert_eq!(b.ends.map(|e| e.why), [End::TouchdownRange, End::Bound]);
        assert!(
            (b.points[0].p - v_c).abs() < 1e-8 * v_c,
            "{:?}",
            b.points[0]
        );
        assert!((b.points[0].delta - 0.8).abs() < 1e-8);
        let folds: Vec<_> = b
            .special
            .iter()
            .filter(|s| s.kind == Kind::SaddleNode)
            .collect();
        assert_eq!(folds.len(), 1, "{:?}", b.special);
        let v_sn = fixed_points::saddle_node_speed(&h, &model, 6.0, 14.0, 64, 512, &exec())
            .unwrap()
            .unwrap();
        assert!(
            (folds[0].at.p - v_sn).abs() < 1e-8 * v_sn,
            "{folds:?} {v_sn}"
        );
        assert!((folds[0].at.multiplier - 1.0).abs() < 1e-9);
    }

    #[test]
    fn a_spring_constant_is_a_parameter() {
        let h = fig8a();
        let b = branch(
            &h,
            10.0,
            &Parameter::parse("k"),
            &Model::GravityFree,
            (40.0, 200.0),
            50.0,
            fixed_points::fixed_points(&h, 10.0, &Model::GravityFree, 512, &exec()).unwrap()[0]
                .delta,
            &Settings::default(),
            &exec(),
        )
        .unwrap();
        assert!(b.points.len() > 10);
        for p in b.points.iter().step_by(7) {
            let hk = Hopper::new(LinearSpring { k: p.p }, *h.params()).unwrap();
            let s = gravity_free::return_map(&hk, 10.0, p.delta);
            let distance = (s.delta - p.delta).abs() / (p.multiplier - 1.0).abs();
            assert!(distance < 1e-12, "{p:?}");
        }
        // It ends at the change of type, k_c = m v² / η0², to about the difference step.
        let k_c = 100.0 / 2.25;
        let last = b.points[b.points.len() - 1];
        assert_eq!(b.ends[0].why, End::Bound);
        assert!((last.p - k_c).abs() < 1e-7 * k_c, "{:?} {last:?}", b.ends);
        assert!(Parameter::parse("c").value(&h, 1.0).is_err());
    }

    #[test]
    fn the_diagram_finds_both_branches_once() {
        let h = fig8a();
        let d = diagram(
            &h,
            1.0,
            &Parameter::Speed,
            &Model::GravityFree,
            (7.0, 10.0),
            &Settings::default(),
            &Sampling {
                seeds: 4,
                gap_samples: 0,
                gap_grid: 64,
            },
            &Executor::default(),
        )
        .unwrap();
        // One curve through the fold carries both branches.
        assert_eq!(d.branches.len(), 1, "{:?}", d.branches.len());
        assert_eq!(d.branches[0].ends.map(|e| e.why), [End::Bound, End::Bound]);
    }
}
