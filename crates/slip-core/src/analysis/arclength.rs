//! Pseudo-arclength continuation of fixed points, once for every map: the curve
//! G(x, q) = P(x; p(q)) − x = 0 of a [`Family`] of N-dimensional return maps, followed through
//! folds, with its bifurcations located on the way.
//!
//! The curve lives in u = (x / w, q): the state in the family's scale w and the parameter as
//! q = (p − p_lo)/(p_hi − p_lo), so every coordinate is of order one. Its tangent is the null
//! vector of the N × (N + 1) Jacobian [G_x · diag(w) | G_q], from the cofactors; each predicted
//! point is corrected by Newton's method on G = 0 and the hyperplane normal to the tangent.
//! G_x is the map's exact Jacobian; G_q is exact where the family carries it (the speed) and
//! a central difference otherwise. That derivative only steers the predictor and the
//! corrector: every point is a root of G to the corrector's tolerance whatever its accuracy.
//!
//! Bifurcations are zeros of test functions of the multipliers μ (the eigenvalues of the map's
//! Jacobian on its energy level, M): det(M − I) (μ = 1: a saddle node, located where the branch
//! turns in the parameter when the map's coordinates are its level's), det(M + I) (μ = −1: a
//! period doubling) and, for N ≥ 2, ∏_{i<j} (μ_i μ_j − 1) (a complex pair on the unit circle:
//! a torus, or Neimark–Sacker, bifurcation; a real pair with μ_i μ_j = 1 is a neutral saddle
//! and is skipped). Each is located by Illinois iteration on the arclength between the two
//! branch points it lies between.

use crate::base::batch::Executor;
use crate::base::error::Error;
use crate::base::status::Status;
use crate::maps::return_map::{Boundary, Family, Jacobian, Linearisation, ReturnMap, State};
use crate::numerics::roots::illinois;
use crate::numerics::small;
use nalgebra::{Complex, DMatrix, DVector};

/// The corrector's tolerance on its last Newton update (scaled units).
const NEWTON_TOL: f64 = 1e-12;
const NEWTON_MAX: usize = 12;
/// The step below which a branch is declared ended at the last failure.
const STEP_MIN: f64 = 1e-10;
/// Successive tangents must turn by less than this angle's cosine (about 25°).
const TURN_COS: f64 = 0.9;
/// A branch whose steps stay below `CRAWL_STEP` times the largest for `CRAWL_MAX` points in a
/// row ends there.
const CRAWL_STEP: f64 = 1e-4;
const CRAWL_MAX: usize = 200;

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

/// The kind of a located bifurcation.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Kind {
    /// A multiplier 1: for the point mass a fold of the branch in the parameter, λ = 1
    /// (2.27).
    SaddleNode,
    /// A multiplier −1: a period-2 orbit is born.
    PeriodDoubling,
    /// A complex pair of multipliers crosses the unit circle (maps of two or more
    /// dimensions): a torus (Neimark–Sacker) bifurcation.
    Torus,
}

/// A located bifurcation point on a branch.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SpecialPoint<P> {
    /// Which bifurcation.
    pub kind: Kind,
    /// The point (a multiplier is ±1, or on the unit circle, to the location's accuracy).
    pub at: P,
}

/// A branch of fixed points, ordered along its arclength.
#[derive(Debug, Clone, PartialEq)]
pub struct Branch<P> {
    /// The points, at most [`Settings::step`] apart in the scaled (x, q) space.
    pub points: Vec<P>,
    /// The bifurcations on it, in branch order.
    pub special: Vec<SpecialPoint<P>>,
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
    /// The touchdown angle δ̄ at the end (0 for that limit).
    pub delta: f64,
}

/// How branches are followed.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Settings {
    /// The largest arclength step in the scaled (x, q) space.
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
            grid: crate::analysis::fixed_points::DEFAULT_GRID,
        }
    }
}

impl Kind {
    /// Its name in the Python API.
    pub fn name(self) -> &'static str {
        match self {
            Kind::SaddleNode => "saddle-node",
            Kind::PeriodDoubling => "period-doubling",
            Kind::Torus => "torus",
        }
    }
}

/// The bifurcations of the test functions: det(M − I), det(M + I), ∏_{i<j} (μ_i μ_j − 1).
const TESTS: [Kind; 3] = [Kind::SaddleNode, Kind::PeriodDoubling, Kind::Torus];

/// A point of the extended space: the scaled state and the scaled parameter.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) struct Point<const N: usize> {
    pub(crate) y: State<N>,
    pub(crate) q: f64,
}

impl<const N: usize> Point<N> {
    fn dot(&self, other: &Self) -> f64 {
        self.y.dot(&other.y) + self.q * other.q
    }
    fn plus(&self, s: f64, t: &Self) -> Self {
        Self {
            y: self.y + t.y * s,
            q: self.q + s * t.q,
        }
    }
    fn minus(&self, other: &Self) -> Self {
        Self {
            y: self.y - other.y,
            q: self.q - other.q,
        }
    }
    fn neg(&self) -> Self {
        Self {
            y: -self.y,
            q: -self.q,
        }
    }
}

/// A corrected point with what was computed there.
#[derive(Clone)]
pub(crate) struct Node<const N: usize, L> {
    pub(crate) u: Point<N>,
    /// The map's linearisation at the point.
    pub(crate) lin: L,
    /// G_x · diag(w) and G_q.
    gy: Jacobian<N>,
    gq: State<N>,
    /// Whether the map's coordinates there are its level's.
    level: bool,
}

impl<const N: usize, L: Linearisation<N>> Node<N, L> {
    /// The unit tangent, the null vector of [G_y | G_q], turned to agree with `along`.
    fn tangent(&self, along: &Point<N>) -> Option<Point<N>> {
        let t = null_vector(&self.gy, &self.gq)?;
        Some(if t.dot(along) < 0.0 { t.neg() } else { t })
    }

    /// The multipliers: eigenvalues of the Jacobian on the level.
    pub(crate) fn multipliers(&self) -> Vec<Complex<f64>> {
        small::eigenvalues(&self.lin.on_level())
    }

    /// The value of a test function.
    fn test(&self, test: Kind) -> f64 {
        let m = self.lin.on_level();
        match test {
            // For N = 1 these are λ − 1 and λ + 1 to the last bit.
            Kind::SaddleNode => small::determinant(&(m - Jacobian::<N>::identity())),
            Kind::PeriodDoubling => small::determinant(&(m + Jacobian::<N>::identity())),
            Kind::Torus => {
                let mu = self.multipliers();
                let one = Complex::new(1.0, 0.0);
                let mut product = one;
                for i in 0..mu.len() {
                    for j in i + 1..mu.len() {
                        product *= mu[i] * mu[j] - one;
                    }
                }
                product.re
            }
        }
    }
}

/// The unit null vector of the N × (N + 1) matrix [a | b], from its cofactors.
fn null_vector<const N: usize>(a: &Jacobian<N>, b: &State<N>) -> Option<Point<N>> {
    if N == 1 {
        // (−G_q, G_y) normalised with the hypotenuse.
        let n = b[0].hypot(a[(0, 0)]);
        let t = Point {
            y: State::<N>::repeat(-b[0] / n),
            q: a[(0, 0)] / n,
        };
        return (n > 0.0 && n.is_finite()).then_some(t);
    }
    // Column j of [a | b] left out: the minor's determinant with sign (−1)^j.
    let minor = |skip: usize| -> f64 {
        small::determinant(&Jacobian::<N>::from_fn(|r, c| {
            let col = if c < skip { c } else { c + 1 };
            if col < N { a[(r, col)] } else { b[r] }
        }))
    };
    let sign = |j: usize| if j.is_multiple_of(2) { 1.0 } else { -1.0 };
    let y = State::<N>::from_fn(|j, _| sign(j) * minor(j));
    let q = sign(N) * minor(N);
    let t = Point { y, q };
    let n = t.dot(&t).sqrt();
    (n > 0.0 && n.is_finite()).then(|| Point {
        y: t.y / n,
        q: t.q / n,
    })
}

/// Solves [G_y | G_q ; tᵀ] d = [−g ; r].
fn bordered<const N: usize>(
    gy: &Jacobian<N>,
    gq: &State<N>,
    t: &Point<N>,
    g: &State<N>,
    r: f64,
) -> Option<Point<N>> {
    if N == 1 {
        // Cramer's rule on the 2 × 2 system.
        let (fd, fq) = (gy[(0, 0)], gq[0]);
        let det = fd * t.q - fq * t.y[0];
        let r0 = g[0];
        let d0 = (-r0 * t.q + fq * r) / det;
        let d1 = (-fd * r + t.y[0] * r0) / det;
        return Some(Point {
            y: State::<N>::repeat(d0),
            q: d1,
        });
    }
    let mut m = DMatrix::<f64>::zeros(N + 1, N + 1);
    let mut rhs = DVector::<f64>::zeros(N + 1);
    for i in 0..N {
        for j in 0..N {
            m[(i, j)] = gy[(i, j)];
        }
        m[(i, N)] = gq[i];
        m[(N, i)] = t.y[i];
        rhs[i] = -g[i];
    }
    m[(N, N)] = t.q;
    rhs[N] = r;
    let d = m.lu().solve(&rhs)?;
    Some(Point {
        y: State::<N>::from_fn(|i, _| d[i]),
        q: d[N],
    })
}

impl<N> Branch<N> {
    /// The branch with each point made another by `point` (the engine's nodes into the public
    /// points).
    pub(crate) fn public<P>(&self, point: impl Fn(&N) -> P) -> Branch<P> {
        Branch {
            points: self.points.iter().map(&point).collect(),
            special: self
                .special
                .iter()
                .map(|s| SpecialPoint {
                    kind: s.kind,
                    at: point(&s.at),
                })
                .collect(),
            ends: self.ends,
        }
    }
}

/// One continuation problem: a family over [lo, hi], in the scale w.
pub(crate) struct Problem<'a, F, const N: usize> {
    pub(crate) family: &'a F,
    pub(crate) lo: f64,
    pub(crate) hi: f64,
    pub(crate) w: State<N>,
    /// Polled at every step of a branch.
    pub(crate) exec: &'a Executor,
}

type Lin<'a, F, const N: usize> = <<F as Family<N>>::Map<'a> as ReturnMap<N>>::Linear;
/// A node of a family's branch.
type At<'a, F, const N: usize> = Node<N, Lin<'a, F, N>>;
/// One direction of a branch: its nodes, its bifurcations and why it ended.
type Half<'a, F, const N: usize> = (Vec<At<'a, F, N>>, Vec<SpecialPoint<At<'a, F, N>>>, End);

impl<'a, F: Family<N>, const N: usize> Problem<'a, F, N> {
    pub(crate) fn p(&self, q: f64) -> f64 {
        self.lo + q * (self.hi - self.lo)
    }

    pub(crate) fn q(&self, p: f64) -> f64 {
        (p - self.lo) / (self.hi - self.lo)
    }

    pub(crate) fn x(&self, y: &State<N>) -> State<N> {
        y.component_mul(&self.w)
    }

    pub(crate) fn y(&self, x: &State<N>) -> State<N> {
        x.component_div(&self.w)
    }

    fn map_at(&self, p: f64) -> Result<F::Map<'a>, End> {
        self.family.at(p).map_err(|_| End::InvalidParameter)
    }

    /// P(x) at p, without derivatives.
    fn step_at(&self, x: &State<N>, p: f64) -> Result<State<N>, End> {
        self.map_at(p)?.step(x).map_err(End::Undefined)
    }

    /// The node at u (uncorrected), with the map there for its domain.
    fn eval(&self, u: &Point<N>) -> Result<(At<'a, F, N>, State<N>, F::Map<'a>), End> {
        let p = self.p(u.q);
        let x = self.x(&u.y);
        let scale = self.hi - self.lo;
        let map = self.map_at(p)?;
        let (lin, d_p) = match self.family.with_parameter_derivative(p, &x) {
            Some(exact) => exact.map_err(End::Undefined)?,
            None => {
                let lin = map.linearise(&x).map_err(End::Undefined)?;
                let next = lin.next();
                // Central difference in p, one-sided where a neighbour leaves the valid range
                // (g = 0) or the map's domain. The step is small because a branch's end can be
                // a boundary layer (the change of type): the end is located to about the step.
                let dp = self.family.difference_step() * p.abs().max(scale.abs());
                let d_p = match (self.step_at(&x, p + dp), self.step_at(&x, p - dp)) {
                    (Ok(a), Ok(b)) => map.difference(&a, &b) / (2.0 * dp),
                    (Ok(a), Err(_)) => map.difference(&a, &next) / dp,
                    (Err(_), Ok(b)) => map.difference(&next, &b) / dp,
                    (Err(e), Err(_)) => return Err(e),
                };
                (lin, d_p)
            }
        };
        let g = map.difference(&lin.next(), &x);
        let mut gy = lin.residual_jacobian();
        for c in 0..N {
            for r in 0..N {
                gy[(r, c)] *= self.w[c];
            }
        }
        let node = Node {
            u: *u,
            lin,
            gy,
            gq: d_p * scale,
            level: map.coordinates_on_level(),
        };
        Ok((node, g, map))
    }

    /// Newton's iteration in x at fixed q (a seed, or the point where a branch meets a bound).
    pub(crate) fn settle(&self, x: State<N>, q: f64) -> Result<At<'a, F, N>, End> {
        let mut u = Point { y: self.y(&x), q };
        let mut last = f64::INFINITY;
        let noise = self.family.noise();
        for _ in 0..NEWTON_MAX * 3 {
            let (node, g, map) = self.eval(&u)?;
            let Some(step) = small::solve(&node.gy, &(-g)) else {
                return Err(End::NoConvergence);
            };
            if !step.iter().all(|s| s.is_finite()) {
                return Err(End::NoConvergence);
            }
            u.y += step;
            if !map.inside(&self.x(&u.y)) {
                return Err(End::TouchdownRange);
            }
            let size = step.amax();
            if size <= NEWTON_TOL || (size <= noise && size >= last) {
                return Ok(Node { u, ..node });
            }
            last = size;
        }
        Err(End::NoConvergence)
    }

    /// The pseudo-arclength corrector: the root of G on the hyperplane through a + s t normal
    /// to t, with the number of Newton iterations it took.
    fn correct(&self, a: &Point<N>, t: &Point<N>, s: f64) -> Result<(At<'a, F, N>, usize), End> {
        let mut u = a.plus(s, t);
        let mut last = f64::INFINITY;
        let noise = self.family.noise();
        for it in 1..=NEWTON_MAX {
            let (node, g, map) = self.eval(&u)?;
            let r = t.dot(&u.minus(a)) - s;
            let Some(d) = bordered(&node.gy, &node.gq, t, &g, r) else {
                return Err(End::NoConvergence);
            };
            if !(d.y.iter().all(|x| x.is_finite()) && d.q.is_finite()) {
                return Err(End::NoConvergence);
            }
            u = u.plus(1.0, &d);
            let size = d.y.amax().max(d.q.abs());
            if size <= NEWTON_TOL || (size <= noise && size >= 0.5 * last) {
                if !map.inside(&self.x(&u.y)) {
                    return Err(End::TouchdownRange);
                }
                // The derivatives from before the last (tiny) update serve for the tangent and
                // the multipliers.
                return Ok((Node { u, ..node }, it));
            }
            if it > 3 && size > 0.5 * last {
                return Err(End::NoConvergence);
            }
            last = size;
        }
        Err(End::NoConvergence)
    }

    /// The point between `a` (s = 0) and the accepted step's end (s = `h`) where test `test`
    /// vanishes, by Illinois iterations on s with the corrector; `gb` is its value at s = `h`.
    fn locate(
        &self,
        a: &At<'a, F, N>,
        t: &Point<N>,
        h: f64,
        test: Kind,
        gb: f64,
    ) -> Option<At<'a, F, N>> {
        let narrow = |s0: f64, s1: f64, _| (s1 - s0).abs() <= 1e-13;
        let at = |s: f64| self.correct(&a.u, t, s).ok().map(|(n, _)| n);
        let s = illinois(
            |s| at(s).map(|n| n.test(test)),
            (0.0, a.test(test)),
            (h, gb),
            narrow,
            80,
        )?;
        at(s)
    }

    /// Locates the bifurcations between two consecutive nodes `a` and `b` of a branch, with
    /// tangents `t` and `tb` there.
    fn detect(
        &self,
        a: &At<'a, F, N>,
        t: &Point<N>,
        b: &At<'a, F, N>,
        tb: &Point<N>,
        special: &mut Vec<SpecialPoint<At<'a, F, N>>>,
    ) {
        let h = t.dot(&b.u.minus(&a.u));
        // Where the map's coordinates are its level's, a multiplier 1 is a fold: the branch
        // turns back in the parameter there.
        let on_level = b.level;
        let turns = (t.q < 0.0) != (tb.q < 0.0);
        for test in TESTS {
            if test == Kind::Torus && N < 2 {
                continue;
            }
            let (ga, gb) = (a.test(test), b.test(test));
            if !(ga.is_finite() && gb.is_finite()) || (ga < 0.0) == (gb < 0.0) {
                continue;
            }
            if test == Kind::SaddleNode && on_level && !turns {
                continue;
            }
            let Some(n) = self.locate(a, t, h, test, gb) else {
                continue;
            };
            if test == Kind::Torus && !complex_pair_on_circle(&n.multipliers()) {
                continue;
            }
            special.push(SpecialPoint { kind: test, at: n });
        }
    }

    /// Follows the branch through `seed` in one direction (`dir` = ±1: the sign of the
    /// parameter's initial change).
    fn trace(
        &self,
        seed: &At<'a, F, N>,
        dir: f64,
        settings: &Settings,
    ) -> Result<Half<'a, F, N>, Error> {
        let mut nodes = vec![seed.clone()];
        let mut special = Vec::new();
        let mut x = seed.clone();
        let along = Point {
            y: State::<N>::zeros(),
            q: dir,
        };
        let Some(mut t) = seed.tangent(&along) else {
            return Ok((nodes, special, End::NoConvergence));
        };
        if t.q == 0.0 {
            let along = Point {
                y: State::<N>::repeat(dir),
                q: 0.0,
            };
            t = seed.tangent(&along).unwrap_or(t);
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
            let trial = self.correct(&x.u, &t, h).and_then(|(y, its)| {
                let t_new = y.tangent(&t).ok_or(End::NoConvergence)?;
                if t_new.dot(&t) < TURN_COS {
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
            if !(0.0..=1.0).contains(&y.u.q) {
                let bound = if y.u.q > 1.0 { 1.0 } else { 0.0 };
                let tau = (bound - x.u.q) / (y.u.q - x.u.q);
                let guess = x.u.y + (y.u.y - x.u.y) * tau;
                if let Ok(b) = self.settle(self.x(&guess), bound)
                    && let Some(tb) = b.tangent(&t)
                {
                    self.detect(&x, &t, &b, &tb, &mut special);
                    nodes.push(b);
                }
                return Ok((nodes, special, End::Bound));
            }
            self.detect(&x, &t, &y, &t_new, &mut special);
            nodes.push(y.clone());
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

    /// Why a traced half ends and where. A failure at the edge of the map's domain is the
    /// branch leaving it there; where the map's derivative diverges towards the edge and the
    /// steps crawl, the branch's limit is the parameter value where the map at the edge
    /// becomes undefined, located by bisection from the last point outwards.
    fn finish(&self, nodes: &[At<'a, F, N>], end: End) -> BranchEnd {
        let last = &nodes[nodes.len() - 1];
        let x_last = self.x(&last.u.y);
        let plain = BranchEnd {
            why: end,
            p: self.p(last.u.q),
            delta: x_last[0],
        };
        if !matches!(
            end,
            End::Undefined(_) | End::NoConvergence | End::TouchdownRange
        ) {
            return plain;
        }
        let edge = match self.family.boundary(&x_last, self.p(last.u.q)) {
            Boundary::None => return plain,
            Boundary::Reached => {
                return BranchEnd {
                    why: End::TouchdownRange,
                    ..plain
                };
            }
            Boundary::Limit { at } => at,
        };
        if nodes.len() < 2 {
            return plain;
        }
        let defined = |q: f64| self.step_at(&edge, self.p(q)).is_ok();
        let q_in = last.u.q;
        if !defined(q_in) {
            return plain;
        }
        let dir = (last.u.q - nodes[nodes.len() - 2].u.q).signum();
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
            delta: edge[0],
        }
    }

    /// The whole branch through `seed`: both directions, joined.
    pub(crate) fn branch(
        &self,
        seed: &At<'a, F, N>,
        settings: &Settings,
    ) -> Result<Branch<At<'a, F, N>>, Error> {
        let mut half = *settings;
        half.max_points = settings.max_points.div_ceil(2).max(2);
        let (back, back_special, back_end) = self.trace(seed, -1.0, &half)?;
        let (fwd, fwd_special, fwd_end) = self.trace(seed, 1.0, &half)?;
        let ends = [self.finish(&back, back_end), self.finish(&fwd, fwd_end)];
        let mut nodes: Vec<_> = back.into_iter().rev().collect();
        nodes.extend(fwd.into_iter().skip(1));
        let mut special: Vec<_> = back_special.into_iter().rev().collect();
        special.extend(fwd_special);
        Ok(Branch {
            points: nodes,
            special,
            ends,
        })
    }

    /// Whether the traced points `(p, x)` pass through the fixed point x at scaled parameter q.
    pub(crate) fn passes_through(&self, points: &[(f64, State<N>)], x: &State<N>, q: f64) -> bool {
        points.windows(2).any(|w| {
            let (qa, qb) = (self.q(w[0].0), self.q(w[1].0));
            if (qa - q) * (qb - q) > 0.0 || qa == qb {
                return false;
            }
            let tau = (q - qa) / (qb - qa);
            let guess = w[0].1 + (w[1].1 - w[0].1) * tau;
            matches!(self.settle(guess, q), Ok(n) if (self.x(&n.u.y) - x).amax() <= 1e-7)
        })
    }

    /// The state and parameter of a node.
    pub(crate) fn at(&self, n: &At<'a, F, N>) -> (f64, State<N>) {
        (self.p(n.u.q), self.x(&n.u.y))
    }
}

/// Whether the multipliers have a complex pair near the unit circle (a torus bifurcation,
/// not a neutral saddle).
fn complex_pair_on_circle(mu: &[Complex<f64>]) -> bool {
    mu.iter()
        .any(|z| z.im.abs() > 1e-9 * z.norm().max(1.0) && (z.norm() - 1.0).abs() < 1e-4)
}

/// The analyses over maps that are not the model's: what a new map (a section, a policy) gets
/// by implementing the trait, checked against closed forms.
#[cfg(test)]
mod tests {
    use super::*;
    use crate::analysis::basins::{Settling, fate_of};
    use crate::analysis::fixed_points::{bracketed_roots, newton};
    use crate::analysis::lyapunov::{Rule, largest_exponent};
    use crate::base::control::Control;
    use crate::maps::return_map::Linearised;

    /// The logistic map x ↦ r x (1 − x).
    struct Logistic(f64);

    impl ReturnMap<1> for Logistic {
        type Linear = Linearised<1>;
        type Full = f64;
        fn step(&self, x: &State<1>) -> Result<State<1>, Status> {
            Ok(State::<1>::new(self.0 * x[0] * (1.0 - x[0])))
        }
        fn linearise(&self, x: &State<1>) -> Result<Linearised<1>, Status> {
            Ok(Linearised {
                next: self.step(x)?,
                jacobian: Jacobian::<1>::new(self.0 * (1.0 - 2.0 * x[0])),
            })
        }
        fn full(&self, x: &State<1>) -> Option<f64> {
            Some(x[0])
        }
        fn reduce(&self, full: &f64) -> Option<State<1>> {
            Some(State::<1>::new(*full))
        }
    }

    /// The delayed logistic map (x, y) ↦ (y, r y (1 − x)): its fixed point x = y = 1 − 1/r
    /// loses stability to an invariant circle at r = 2, where det M = r − 1 = 1.
    struct Delayed(f64);

    impl ReturnMap<2> for Delayed {
        type Linear = Linearised<2>;
        type Full = [f64; 2];
        fn step(&self, x: &State<2>) -> Result<State<2>, Status> {
            Ok(State::<2>::new(x[1], self.0 * x[1] * (1.0 - x[0])))
        }
        fn linearise(&self, x: &State<2>) -> Result<Linearised<2>, Status> {
            let r = self.0;
            Ok(Linearised {
                next: self.step(x)?,
                jacobian: Jacobian::<2>::new(0.0, 1.0, -r * x[1], r * (1.0 - x[0])),
            })
        }
        fn full(&self, x: &State<2>) -> Option<[f64; 2]> {
            Some([x[0], x[1]])
        }
        fn reduce(&self, full: &[f64; 2]) -> Option<State<2>> {
            Some(State::<2>::new(full[0], full[1]))
        }
    }

    /// A map family in r, with ∂P/∂r from the central difference.
    struct InR<M>(fn(f64) -> M);

    impl<const N: usize, M: ReturnMap<N> + Sync> Family<N> for InR<M> {
        type Map<'a>
            = M
        where
            Self: 'a;
        fn at(&self, p: f64) -> Result<M, Error> {
            Ok((self.0)(p))
        }
        fn difference_step(&self) -> f64 {
            1e-7
        }
        fn noise(&self) -> f64 {
            1e-12
        }
    }

    fn specials<const N: usize, M: ReturnMap<N> + Sync>(
        family: &InR<M>,
        range: (f64, f64),
        at: f64,
        start: State<N>,
    ) -> Vec<(Kind, f64)> {
        let exec = Executor::default();
        let e = Problem {
            family,
            lo: range.0,
            hi: range.1,
            w: State::<N>::repeat(1.0),
            exec: &exec,
        };
        let seed = e.settle(start, e.q(at)).unwrap();
        let traced = e.branch(&seed, &Settings::default()).unwrap();
        assert_eq!(traced.ends.map(|end| end.why), [End::Bound, End::Bound]);
        traced
            .special
            .iter()
            .map(|s| (s.kind, e.at(&s.at).0))
            .collect()
    }

    #[test]
    fn the_logistic_map_doubles_its_period_at_three() {
        let found = specials(&InR(Logistic), (2.5, 3.5), 2.8, State::<1>::new(0.6));
        assert_eq!(found.len(), 1, "{found:?}");
        assert_eq!(found[0].0, Kind::PeriodDoubling);
        assert!((found[0].1 - 3.0).abs() < 1e-9, "{found:?}");
    }

    #[test]
    fn the_delayed_logistic_map_has_a_torus_bifurcation_at_two() {
        let x = 1.0 - 1.0 / 1.8;
        let found = specials(&InR(Delayed), (1.5, 2.5), 1.8, State::<2>::new(x, x));
        assert_eq!(found.len(), 1, "{found:?}");
        assert_eq!(found[0].0, Kind::Torus);
        assert!((found[0].1 - 2.0).abs() < 1e-9, "{found:?}");
    }

    #[test]
    fn fixed_points_exponents_and_fates_of_any_map() {
        let exec = Executor::default();
        // 0 and 1 − 1/r by bracketing, and the delayed map's by Newton from a start.
        let roots = bracketed_roots(&Logistic(2.8), 1.0, 64, 1, &exec).unwrap();
        assert_eq!(roots.len(), 2, "{roots:?}");
        assert_eq!((roots[0].delta, roots[0].multiplier), (0.0, 2.8));
        assert!((roots[1].delta - (1.0 - 1.0 / 2.8)).abs() < 1e-15);
        assert!((roots[1].multiplier - (2.0 - 2.8)).abs() < 1e-14);
        // Period 2 past the doubling: the roots of P² include the 2-cycle's two points.
        let cycle = bracketed_roots(&Logistic(3.2), 1.0, 256, 2, &exec).unwrap();
        let (a, b) = ((4.2 - 0.84f64.sqrt()) / 6.4, (4.2 + 0.84f64.sqrt()) / 6.4);
        for p in [a, b] {
            assert!(
                cycle.iter().any(|r| (r.delta - p).abs() < 1e-14),
                "{cycle:?} {p}"
            );
        }
        let (x, _) = newton(
            &Delayed(1.8),
            State::<2>::new(0.4, 0.5),
            1e-14,
            &Control::new(),
        )
        .unwrap();
        assert!((x - State::<2>::repeat(1.0 - 1.0 / 1.8)).amax() < 1e-14);
        // The fully chaotic logistic map's exponent is ln 2.
        let rule = Rule {
            n_max: 200_000,
            tol: 1e-9,
            full: true,
        };
        let e = largest_exponent(
            &Logistic(4.0),
            &State::<1>::new(0.3),
            &rule,
            &Control::new(),
        );
        assert!((e.exponent - 2f64.ln()).abs() < 1e-2, "{e:?}");
        // Past the torus bifurcation the fixed point repels; below it orbits settle on it.
        let how = Settling {
            n_max: 10_000,
            k_max: 8,
            tol: 1e-12,
        };
        let (fate, point) = fate_of(
            &Delayed(1.8),
            &State::<2>::new(0.4, 0.5),
            &how,
            &Control::new(),
        );
        assert_eq!((fate.period, fate.status), (1, Status::Ok));
        assert!((point - State::<2>::repeat(1.0 - 1.0 / 1.8)).amax() < 1e-10);
        let (fate, _) = fate_of(
            &Delayed(2.1),
            &State::<2>::new(0.4, 0.5),
            &how,
            &Control::new(),
        );
        assert_eq!(fate.period, 0);
    }
}
