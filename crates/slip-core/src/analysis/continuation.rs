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

use crate::analysis::fixed_points::{self, Model, least_margin, stumble_margin};
use crate::base::batch::Executor;
use crate::base::error::Error;
use crate::base::status::Status;
use crate::model::hopper::Hopper;
use crate::model::spring::Spring;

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
                if !(value.is_finite() && value > 0.0) {
                    return Err(Error::InvalidParameter {
                        name: "v",
                        value,
                        range: "finite and > 0",
                    });
                }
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

/// Why one end of a branch is where it is.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum End {
    /// The parameter reached the end of the requested range.
    Bound,
    /// The fixed point left the touchdown range (0, β): at δ̄ → β this is the change of type of
    /// section 2.1.6 (the linear spring's upper branch), at δ̄ → 0 the lower branch's limit.
    TouchdownRange,
    /// The map became undefined next to the branch (the status says why).
    Undefined(Status),
    /// The parameter left its valid range (β ∉ (0, π/2), k ≤ 0, ...).
    InvalidParameter,
    /// The corrector stopped converging although the map is defined.
    NoConvergence,
    /// The branch reached the requested number of points.
    MaxPoints,
}

impl End {
    /// A short public name.
    pub fn name(&self) -> &'static str {
        match self {
            End::Bound => "bound",
            End::TouchdownRange => "touchdown-range",
            End::Undefined(_) => "undefined",
            End::InvalidParameter => "invalid-parameter",
            End::NoConvergence => "no-convergence",
            End::MaxPoints => "max-points",
        }
    }

    /// The map's status for [`End::Undefined`], `Ok` otherwise.
    pub fn status(&self) -> Status {
        match self {
            End::Undefined(s) => *s,
            _ => Status::Ok,
        }
    }
}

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

/// The kind of a located bifurcation.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Kind {
    /// A fold of the branch in the parameter, λ = 1 (2.27).
    SaddleNode,
    /// λ = −1: a period-2 orbit is born.
    PeriodDoubling,
}

/// A located bifurcation point on a branch.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SpecialPoint {
    /// Which bifurcation.
    pub kind: Kind,
    /// The point (its multiplier is ±1 to the location's accuracy).
    pub at: BranchPoint,
}

/// A branch of fixed points, ordered along its arclength.
#[derive(Debug, Clone, PartialEq)]
pub struct Branch {
    /// The points, at most [`Settings::step`] apart in the scaled (δ, q) plane.
    pub points: Vec<BranchPoint>,
    /// The bifurcations on it, in branch order.
    pub special: Vec<SpecialPoint>,
    /// Why the branch ends where it does: before its first point and after its last.
    pub ends: [BranchEnd; 2],
}

/// One end of a branch.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct BranchEnd {
    /// Why it ends.
    pub why: End,
    /// The parameter at the end: the last point's, or the located limit where the branch
    /// leaves the touchdown range at δ̄ → 0.
    pub p: f64,
    /// δ̄ at the end (0 for that limit).
    pub delta: f64,
}

/// How branches are followed.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Settings {
    /// The largest arclength step in the scaled (δ, q) plane.
    pub step: f64,
    /// The most points per branch (both directions together).
    pub max_points: usize,
    /// The grid of the fixed-point searches that seed the branches.
    pub grid: usize,
}

impl Default for Settings {
    fn default() -> Self {
        Self {
            step: 0.01,
            max_points: 20_000,
            grid: fixed_points::DEFAULT_GRID,
        }
    }
}

/// The corrector's tolerance on its last Newton update (scaled units), and the largest update
/// accepted when the iteration stalls at the map's rounding level (integrated maps).
const NEWTON_TOL: f64 = 1e-12;
const NOISE_TOL: f64 = 1e-9;
const NEWTON_MAX: usize = 12;
/// The step below which a branch is declared ended at the last failure.
const STEP_MIN: f64 = 1e-10;
/// Successive tangents must turn by less than this angle's cosine (about 25°).
const TURN_COS: f64 = 0.9;
/// A branch whose steps stay below `CRAWL_STEP` times the largest for `CRAWL_MAX` points in a
/// row ends there.
const CRAWL_STEP: f64 = 1e-4;
const CRAWL_MAX: usize = 200;

/// F and its partial derivatives at one point.
#[derive(Debug, Clone, Copy)]
struct Eval {
    f: f64,
    f_delta: f64,
    f_q: f64,
    beta: f64,
}

impl Eval {
    fn multiplier(&self) -> f64 {
        self.f_delta + 1.0
    }

    /// The unit tangent (−F_q, F_δ), turned to agree with `along`.
    fn tangent(&self, along: [f64; 2]) -> [f64; 2] {
        let n = self.f_q.hypot(self.f_delta);
        let t = [-self.f_q / n, self.f_delta / n];
        if t[0] * along[0] + t[1] * along[1] < 0.0 {
            [-t[0], -t[1]]
        } else {
            t
        }
    }
}

/// A corrected point (δ, q) with F's derivatives there.
#[derive(Debug, Clone, Copy)]
struct Node {
    x: [f64; 2],
    e: Eval,
}

/// A traced half branch: its points, the bifurcations on it and why it ended.
type Traced = (Vec<Node>, Vec<SpecialPoint>, End);

/// One continuation problem: the map of a hopper with one parameter varied over [lo, hi].
struct Problem<'a, S: Spring> {
    hopper: &'a Hopper<S>,
    v: f64,
    parameter: &'a Parameter,
    model: &'a Model,
    lo: f64,
    hi: f64,
    /// Polled at every step of a branch.
    exec: &'a Executor,
}

impl<S: Spring + Clone> Problem<'_, S> {
    fn p(&self, q: f64) -> f64 {
        self.lo + q * (self.hi - self.lo)
    }

    fn q(&self, p: f64) -> f64 {
        (p - self.lo) / (self.hi - self.lo)
    }

    fn at(&self, p: f64) -> Result<(Hopper<S>, f64), End> {
        self.parameter
            .apply(self.hopper, self.v, p)
            .map_err(|_| End::InvalidParameter)
    }

    /// P(δ) at parameter p, without derivatives.
    fn map_at(&self, delta: f64, p: f64) -> Result<f64, End> {
        let (h, v) = self.at(p)?;
        self.model.step(&h, v, delta).map_err(End::Undefined)
    }

    fn eval(&self, delta: f64, q: f64) -> Result<Eval, End> {
        let p = self.p(q);
        let scale = self.hi - self.lo;
        if *self.parameter == Parameter::Speed {
            let (next, d_delta, d_v) = self
                .model
                .step_with_gradient(self.hopper, p, delta)
                .map_err(End::Undefined)?;
            return Ok(Eval {
                f: next - delta,
                f_delta: d_delta - 1.0,
                f_q: d_v * scale,
                beta: self.hopper.params().beta,
            });
        }
        let (h, v) = self.at(p)?;
        let (next, d_delta) = self
            .model
            .step_with_slope(&h, v, delta)
            .map_err(End::Undefined)?;
        // Central difference in p, one-sided where a neighbour leaves the valid range (g = 0)
        // or the map's domain. The step is small because a branch's end can be a boundary layer
        // (the change of type): the end is located to about the step. It is larger for the
        // integrated map, whose rounding level is the integrator's tolerance.
        let relative = match self.model {
            Model::GravityFree => 1e-9,
            Model::Gravity(_) => 1e-7,
        };
        let dp = relative * p.abs().max(scale.abs());
        let d_p = match (self.map_at(delta, p + dp), self.map_at(delta, p - dp)) {
            (Ok(a), Ok(b)) => (a - b) / (2.0 * dp),
            (Ok(a), Err(_)) => (a - next) / dp,
            (Err(_), Ok(b)) => (next - b) / dp,
            (Err(e), Err(_)) => return Err(e),
        };
        Ok(Eval {
            f: next - delta,
            f_delta: d_delta - 1.0,
            f_q: d_p * scale,
            beta: h.params().beta,
        })
    }

    /// Newton's iteration in δ at fixed q (a seed, or the point where a branch meets a bound).
    fn settle(&self, mut delta: f64, q: f64) -> Result<Node, End> {
        let mut last = f64::INFINITY;
        for _ in 0..NEWTON_MAX * 3 {
            let e = self.eval(delta, q)?;
            let step = -e.f / e.f_delta;
            if !step.is_finite() {
                return Err(End::NoConvergence);
            }
            delta += step;
            if !(delta > 0.0 && delta < e.beta) {
                return Err(End::TouchdownRange);
            }
            if step.abs() <= NEWTON_TOL || (step.abs() <= NOISE_TOL && step.abs() >= last) {
                return Ok(Node { x: [delta, q], e });
            }
            last = step.abs();
        }
        Err(End::NoConvergence)
    }

    /// The pseudo-arclength corrector: the root of F on the line through x + s t normal to t,
    /// with the number of Newton iterations it took.
    fn correct(&self, x: [f64; 2], t: [f64; 2], s: f64) -> Result<(Node, usize), End> {
        let mut y = [x[0] + s * t[0], x[1] + s * t[1]];
        let mut last = f64::INFINITY;
        for it in 1..=NEWTON_MAX {
            let e = self.eval(y[0], y[1])?;
            let r0 = e.f;
            let r1 = t[0] * (y[0] - x[0]) + t[1] * (y[1] - x[1]) - s;
            let det = e.f_delta * t[1] - e.f_q * t[0];
            let d0 = (-r0 * t[1] + e.f_q * r1) / det;
            let d1 = (-e.f_delta * r1 + t[0] * r0) / det;
            if !(d0.is_finite() && d1.is_finite()) {
                return Err(End::NoConvergence);
            }
            y = [y[0] + d0, y[1] + d1];
            let size = d0.abs().max(d1.abs());
            if size <= NEWTON_TOL || (size <= NOISE_TOL && size >= 0.5 * last) {
                if !(y[0] > 0.0 && y[0] < e.beta) {
                    return Err(End::TouchdownRange);
                }
                // The derivatives from before the last (tiny) update serve for the tangent and λ.
                return Ok((Node { x: y, e }, it));
            }
            if it > 3 && size > 0.5 * last {
                return Err(End::NoConvergence);
            }
            last = size;
        }
        Err(End::NoConvergence)
    }

    fn point(&self, n: &Node) -> BranchPoint {
        BranchPoint {
            p: self.p(n.x[1]),
            delta: n.x[0],
            multiplier: n.e.multiplier(),
        }
    }

    /// The point between `a` (s = 0) and the accepted step's end (s = `h`) where λ = `target`,
    /// by Illinois iterations on s with the corrector; `gb` is λ − target at s = `h`.
    fn locate(&self, a: &Node, t: [f64; 2], h: f64, target: f64, gb: f64) -> Option<Node> {
        let (mut s0, mut g0) = (0.0, a.e.multiplier() - target);
        let (mut s1, mut g1) = (h, gb);
        let mut best: Option<Node> = None;
        let mut side = 0;
        for _ in 0..80 {
            let s = if g1 != g0 {
                (s0 * g1 - s1 * g0) / (g1 - g0)
            } else {
                0.5 * (s0 + s1)
            };
            let s = if s > s0.min(s1) && s < s0.max(s1) {
                s
            } else {
                0.5 * (s0 + s1)
            };
            let (n, _) = self.correct(a.x, t, s).ok()?;
            let g = n.e.multiplier() - target;
            best = Some(n);
            if g == 0.0 || (s1 - s0).abs() <= 1e-13 {
                break;
            }
            if (g < 0.0) == (g1 < 0.0) {
                (s1, g1) = (s, g);
                if side == -1 {
                    g0 *= 0.5;
                }
                side = -1;
            } else {
                (s0, g0) = (s, g);
                if side == 1 {
                    g1 *= 0.5;
                }
                side = 1;
            }
            if (s1 - s0).abs() <= 1e-13 {
                break;
            }
        }
        best
    }

    /// Follows the branch through `seed` in one direction (`dir` = ±1: the sign of the
    /// parameter's initial change).
    fn trace(&self, seed: &Node, dir: f64, settings: &Settings) -> Result<Traced, Error> {
        let mut nodes = vec![*seed];
        let mut special = Vec::new();
        let mut x = *seed;
        let mut t = seed.e.tangent([0.0, dir]);
        if t[1] == 0.0 {
            t = seed.e.tangent([dir, 0.0]);
        }
        let h_max = settings.step;
        let mut h = 0.1 * h_max;
        // Accepted steps in a row far below the largest: a branch crawling into a singular
        // end (the derivative of P diverges where a gait meets the gap's edge at δ̄ → 0).
        let mut crawling = 0;
        let mut failure = End::NoConvergence;
        loop {
            self.exec.check()?;
            if nodes.len() >= settings.max_points {
                return Ok((nodes, special, End::MaxPoints));
            }
            if crawling > CRAWL_MAX {
                return Ok((nodes, special, failure));
            }
            let trial = self.correct(x.x, t, h).and_then(|(y, its)| {
                let t_new = y.e.tangent(t);
                if t_new[0] * t[0] + t_new[1] * t[1] < TURN_COS {
                    Err(End::NoConvergence)
                } else {
                    Ok((y, its, t_new))
                }
            });
            let (y, its, t_new) = match trial {
                Ok(ok) => ok,
                Err(why) => {
                    failure = why;
                    h *= 0.5;
                    if h < STEP_MIN {
                        return Ok((nodes, special, why));
                    }
                    continue;
                }
            };
            // Beyond the range: the last point is where the branch meets the bound.
            if !(0.0..=1.0).contains(&y.x[1]) {
                let bound = if y.x[1] > 1.0 { 1.0 } else { 0.0 };
                let tau = (bound - x.x[1]) / (y.x[1] - x.x[1]);
                let guess = x.x[0] + tau * (y.x[0] - x.x[0]);
                if let Ok(b) = self.settle(guess, bound) {
                    let tb = b.e.tangent(t);
                    self.detect(&x, t, &b, tb, &mut special);
                    nodes.push(b);
                }
                return Ok((nodes, special, End::Bound));
            }
            self.detect(&x, t, &y, t_new, &mut special);
            nodes.push(y);
            x = y;
            t = t_new;
            if its <= 3 {
                h = (1.5 * h).min(h_max);
            }
            crawling = if h < CRAWL_STEP * h_max {
                crawling + 1
            } else {
                0
            };
        }
    }

    /// Locates the bifurcations between two consecutive points `a` and `b` of a branch, with
    /// tangents `t` and `tb` there.
    fn detect(
        &self,
        a: &Node,
        t: [f64; 2],
        b: &Node,
        tb: [f64; 2],
        special: &mut Vec<SpecialPoint>,
    ) {
        let h = t[0] * (b.x[0] - a.x[0]) + t[1] * (b.x[1] - a.x[1]);
        let (la, lb) = (a.e.multiplier(), b.e.multiplier());
        // A fold: λ crosses 1 where the branch turns back in the parameter.
        let turns = (t[1] < 0.0) != (tb[1] < 0.0);
        if (la - 1.0).signum() != (lb - 1.0).signum()
            && turns
            && let Some(n) = self.locate(a, t, h, 1.0, lb - 1.0)
        {
            special.push(SpecialPoint {
                kind: Kind::SaddleNode,
                at: self.point(&n),
            });
        }
        if (la + 1.0).signum() != (lb + 1.0).signum()
            && let Some(n) = self.locate(a, t, h, -1.0, lb + 1.0)
        {
            special.push(SpecialPoint {
                kind: Kind::PeriodDoubling,
                at: self.point(&n),
            });
        }
    }

    /// Why a traced half ends and where: a failure next to δ = β or δ = 0 is the branch
    /// leaving the touchdown range. At δ̄ → 0 the gait meets the gap's edge, where P's
    /// derivative diverges and the steps crawl; its limit is the parameter value where P(0; p)
    /// becomes undefined, located by bisection from the last point outwards.
    fn finish(&self, nodes: &[Node], end: End) -> BranchEnd {
        let last = nodes[nodes.len() - 1];
        let at = |p: f64, delta: f64| BranchEnd { why: end, p, delta };
        let plain = at(self.p(last.x[1]), last.x[0]);
        if !matches!(
            end,
            End::Undefined(_) | End::NoConvergence | End::TouchdownRange
        ) {
            return plain;
        }
        let beta = last.e.beta;
        if last.x[0] > beta * (1.0 - 1e-6) {
            let mut b = at(self.p(last.x[1]), last.x[0]);
            b.why = End::TouchdownRange;
            return b;
        }
        if last.x[0] > 1e-3 * beta || nodes.len() < 2 {
            return plain;
        }
        let defined = |q: f64| self.map_at(0.0, self.p(q)).is_ok();
        let q_in = last.x[1];
        if !defined(q_in) {
            return plain;
        }
        let dir = (last.x[1] - nodes[nodes.len() - 2].x[1]).signum();
        let mut width = 1e-9;
        let q_out = loop {
            let q = q_in + dir * width;
            if !(0.0..=1.0).contains(&q) {
                return plain;
            }
            if !defined(q) {
                break q;
            }
            width *= 2.0;
            if width > 0.5 {
                return plain;
            }
        };
        let (mut a, mut b) = (q_in, q_out);
        while (b - a).abs() > 1e-13 {
            let mid = 0.5 * (a + b);
            if defined(mid) {
                a = mid;
            } else {
                b = mid;
            }
        }
        BranchEnd {
            why: End::TouchdownRange,
            p: self.p(a),
            delta: 0.0,
        }
    }

    /// The whole branch through `seed`: both directions, joined.
    fn branch(&self, seed: &Node, settings: &Settings) -> Result<Branch, Error> {
        let mut half = *settings;
        half.max_points = settings.max_points.div_ceil(2).max(2);
        let (back, back_special, back_end) = self.trace(seed, -1.0, &half)?;
        let (fwd, fwd_special, fwd_end) = self.trace(seed, 1.0, &half)?;
        let back_end = self.finish(&back, back_end);
        let fwd_end = self.finish(&fwd, fwd_end);
        let mut points: Vec<BranchPoint> = back.iter().rev().map(|n| self.point(n)).collect();
        points.extend(fwd.iter().skip(1).map(|n| self.point(n)));
        let mut special: Vec<SpecialPoint> = back_special.into_iter().rev().collect();
        special.extend(fwd_special);
        Ok(Branch {
            points,
            special,
            ends: [back_end, fwd_end],
        })
    }

    /// Whether the branch passes through the fixed point `delta` at scaled parameter `q`.
    fn passes_through(&self, branch: &Branch, delta: f64, q: f64) -> bool {
        branch.points.windows(2).any(|w| {
            let (qa, qb) = (self.q(w[0].p), self.q(w[1].p));
            if (qa - q) * (qb - q) > 0.0 || qa == qb {
                return false;
            }
            let tau = (q - qa) / (qb - qa);
            let guess = w[0].delta + tau * (w[1].delta - w[0].delta);
            matches!(self.settle(guess, q), Ok(n) if (n.x[0] - delta).abs() <= 1e-7)
        })
    }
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
    let problem = Problem {
        hopper,
        v,
        parameter,
        model,
        lo: range.0,
        hi: range.1,
        exec,
    };
    let seed = problem
        .settle(delta, problem.q(at))
        .map_err(|_| Error::InvalidInput("no fixed point near delta at that parameter value"))?;
    problem.branch(&seed, settings)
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
fn stumble_intervals<S: Spring>(
    hopper: &Hopper<S>,
    v: f64,
    model: &Model,
    n: usize,
) -> Vec<(f64, f64)> {
    let beta = hopper.params().beta;
    let lo = beta - std::f64::consts::FRAC_PI_2;
    let at = |i: usize| fixed_points::clustered(lo, beta, i as f64 / n as f64);
    // NaN where the stance itself is undefined: neither gap nor gait.
    let margin = |d: f64| stumble_margin(hopper, v, d, model).unwrap_or(f64::NAN);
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
    let problem = Problem {
        hopper,
        v,
        parameter,
        model,
        lo: range.0,
        hi: range.1,
        exec,
    };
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
            let Ok(seed) = problem.settle(seeds[j].1, q) else {
                continue;
            };
            let b = problem.branch(&seed, settings)?;
            for k in 0..seeds.len() {
                if !covered[k] && problem.passes_through(&b, seeds[k].1, seeds[k].0) {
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
