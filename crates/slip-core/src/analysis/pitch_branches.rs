//! Branches of the pitching body's period-1 gaits (section 2.3): pseudo-arclength continuation
//! of the gaits of [`crate::analysis::pitch_gaits`] in the touchdown speed, the energy, or a parameter of
//! the hopper at a fixed speed, with the gaits' bifurcations located on the way.
//!
//! The branch is the curve G(δ, θ, θ̇; p) = P(x; p) − x = 0 in the scaled coordinates
//! u = (δ, θ, θ̇ / w, q), w = 1 + |θ̇| at the start and q = (p − p_min)/(p_max − p_min). Its
//! tangent is the null vector of the 3 × 4 Jacobian [∂G/∂x · diag(1, 1, w) | ∂G/∂q], from the
//! cofactors; each predicted point is corrected by Newton's method on G = 0 and the hyperplane
//! normal to the tangent, so the branch goes through folds in p. ∂G/∂x is the exact Jacobian;
//! ∂G/∂p is exact for the speed and the energy and a central difference for the hopper's
//! parameters, where it only steers the steps.
//!
//! Bifurcations are zeros of test functions of the map on the energy level (its Jacobian M,
//! with multipliers μ): a saddle node where det(M − I) = 0 (μ = 1: the gaits fold in energy),
//! a period doubling where det(M + I) = 0 (μ = −1), and a torus (Neimark–Sacker) bifurcation
//! where ∏_{i<j} (μ_i μ_j − 1) = 0 with a complex pair on the unit circle, where quasi-periodic
//! pitching motions like those of section 2.3 are born (a real pair with μ_i μ_j = 1 is a
//! neutral saddle, not a bifurcation, and is skipped). Each is located by Illinois iteration on
//! the arclength between the two branch points it lies between.

use crate::analysis::continuation::{self, End, Parameter, Settings};
use crate::analysis::pitch_gaits::{self, Evaluation, Level};
use crate::base::batch::Executor;
use crate::base::error::Error;
use crate::base::status::Status;
use crate::model::hopper::Hopper;
use crate::model::hybrid::StanceOptions;
use crate::model::pitch::Touchdown;
use crate::model::spring::Spring;
use nalgebra::{Complex, Matrix3, Matrix3x4, Matrix4, Vector3, Vector4};

/// What a pitching branch is continued in.
#[derive(Debug, Clone, PartialEq)]
pub enum PitchParameter {
    /// The touchdown speed v.
    Speed,
    /// The total mechanical energy (see [`pitch_gaits::energy`]).
    Energy,
    /// A parameter of the hopper, at a fixed touchdown speed.
    Hopper(Parameter),
}

/// A point of a pitching branch.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PitchBranchPoint {
    /// The parameter's value.
    pub p: f64,
    /// The gait's touchdown state, θ in (−π, π].
    pub state: Touchdown,
    /// Its multipliers on the energy level, in decreasing modulus.
    pub multipliers: [Complex<f64>; 3],
}

/// The kind of a located bifurcation of a pitching gait.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum PitchKind {
    /// A multiplier passes through 1.
    SaddleNode,
    /// A multiplier passes through −1.
    PeriodDoubling,
    /// A complex pair of multipliers crosses the unit circle.
    Torus,
}

/// A located bifurcation on a pitching branch.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PitchSpecialPoint {
    /// Which bifurcation.
    pub kind: PitchKind,
    /// The point.
    pub at: PitchBranchPoint,
}

/// One end of a pitching branch.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PitchBranchEnd {
    /// Why it ends.
    pub why: End,
    /// The parameter at the end.
    pub p: f64,
}

/// A branch of pitching gaits, ordered along its arclength.
#[derive(Debug, Clone, PartialEq)]
pub struct PitchBranch {
    /// The points.
    pub points: Vec<PitchBranchPoint>,
    /// The bifurcations on it, in branch order.
    pub special: Vec<PitchSpecialPoint>,
    /// Why the branch ends where it does: before its first point and after its last.
    pub ends: [PitchBranchEnd; 2],
}

/// The corrector's tolerance on its last update (scaled units) and its iteration bound.
const NEWTON_TOL: f64 = 1e-11;
const NEWTON_MAX: usize = 15;
/// The step below which a branch is declared ended at the last failure.
const STEP_MIN: f64 = 1e-9;
/// Successive tangents must turn by less than this angle's cosine (about 25°).
const TURN_COS: f64 = 0.9;
/// Relative step of the central difference in a hopper parameter.
const FD_STEP: f64 = 1e-6;

/// The continuation problem: the branch's scaling and how a parameter value becomes a map.
struct Problem<'a, S: Spring + Clone> {
    hopper: &'a Hopper<S>,
    parameter: &'a PitchParameter,
    v: f64,
    lo: f64,
    span: f64,
    w: f64,
    opts: &'a StanceOptions,
}

/// A corrected branch point in scaled coordinates with what was computed there.
struct Here {
    u: Vector4<f64>,
    eval: Evaluation,
    /// The Jacobian [∂G/∂x · diag(1, 1, w) | ∂G/∂q].
    a: Matrix3x4<f64>,
}

enum Failure {
    Undefined(Status),
    Invalid,
    NoConvergence,
}

impl<S: Spring + Clone> Problem<'_, S> {
    fn p(&self, q: f64) -> f64 {
        self.lo + self.span * q
    }

    fn x(&self, u: &Vector4<f64>) -> Vector3<f64> {
        Vector3::new(u[0], u[1], u[2] * self.w)
    }

    fn evaluate(&self, u: &Vector4<f64>) -> Result<Evaluation, Failure> {
        let p = self.p(u[3]);
        let x = self.x(u);
        let run = |h: &Hopper<S>, level| {
            pitch_gaits::evaluate(h, level, 1, &x, self.opts).map_err(Failure::Undefined)
        };
        match self.parameter {
            PitchParameter::Speed => run(self.hopper, Level::Speed(p)),
            PitchParameter::Energy => run(self.hopper, Level::Energy(p)),
            PitchParameter::Hopper(par) => {
                let (h, _) = par
                    .apply(self.hopper, self.v, p)
                    .map_err(|_| Failure::Invalid)?;
                run(&h, Level::Speed(self.v))
            }
        }
    }

    /// ∂G/∂q at a point already evaluated.
    fn dq(&self, u: &Vector4<f64>, e: &Evaluation) -> Result<Vector3<f64>, Failure> {
        let m = self.hopper.params().m;
        Ok(match self.parameter {
            PitchParameter::Speed => e.speed_column() * self.span,
            PitchParameter::Energy => e.speed_column() * (self.span / (m * e.points[0].v)),
            PitchParameter::Hopper(_) => {
                let dqs = FD_STEP * (1.0 + self.p(u[3]).abs()) / self.span;
                let shifted = |s: f64| {
                    let mut w = *u;
                    w[3] += s;
                    self.evaluate(&w).map(|e| e.residual)
                };
                (shifted(dqs)? - shifted(-dqs)?) / (2.0 * dqs)
            }
        })
    }

    fn jacobian(&self, u: &Vector4<f64>, e: &Evaluation) -> Result<Matrix3x4<f64>, Failure> {
        let mut a = Matrix3x4::zeros();
        let mut jx = e.jacobian;
        for r in 0..3 {
            jx[(r, 2)] *= self.w;
        }
        a.fixed_view_mut::<3, 3>(0, 0).copy_from(&jx);
        a.set_column(3, &self.dq(u, e)?);
        Ok(a)
    }

    /// Newton's method on G(u) = 0 and n · (u − anchor) = s from `guess`.
    fn correct(
        &self,
        guess: Vector4<f64>,
        n: &Vector4<f64>,
        anchor: &Vector4<f64>,
        s: f64,
    ) -> Result<Here, Failure> {
        let noise = 1e3 * self.opts.tol.rtol.max(f64::EPSILON);
        let mut u = guess;
        let mut last = f64::INFINITY;
        for _ in 0..NEWTON_MAX {
            let e = self.evaluate(&u)?;
            let a = self.jacobian(&u, &e)?;
            let mut m = Matrix4::zeros();
            m.fixed_view_mut::<3, 4>(0, 0).copy_from(&a);
            m.set_row(3, &n.transpose());
            let rhs = Vector4::new(
                -e.residual[0],
                -e.residual[1],
                -e.residual[2],
                s - n.dot(&(u - anchor)),
            );
            let du = m.lu().solve(&rhs).ok_or(Failure::NoConvergence)?;
            if !du.iter().all(|x| x.is_finite()) {
                return Err(Failure::NoConvergence);
            }
            let size = du.amax();
            if size <= NEWTON_TOL || (size >= last && e.residual.amax() <= noise) {
                return Ok(Here { u, eval: e, a });
            }
            last = size;
            u += du;
        }
        let e = self.evaluate(&u)?;
        if e.residual.amax() <= noise {
            let a = self.jacobian(&u, &e)?;
            return Ok(Here { u, eval: e, a });
        }
        Err(Failure::NoConvergence)
    }

    fn point(&self, here: &Here) -> PitchBranchPoint {
        let o = pitch_gaits::orbit(self.hopper, here.eval.clone());
        PitchBranchPoint {
            p: self.p(here.u[3]),
            state: o.points[0],
            multipliers: o.multipliers,
        }
    }
}

/// The unit null vector of a 3 × 4 matrix, from its cofactors.
fn null_vector(a: &Matrix3x4<f64>) -> Option<Vector4<f64>> {
    let minor = |skip: usize| -> f64 {
        let cols: Vec<usize> = (0..4).filter(|&c| c != skip).collect();
        Matrix3::from_fn(|r, c| a[(r, cols[c])]).determinant()
    };
    let t = Vector4::new(minor(0), -minor(1), minor(2), -minor(3));
    let n = t.norm();
    (n > 0.0 && n.is_finite()).then(|| t / n)
}

/// The three test functions at a point: det(M − I), det(M + I), ∏_{i<j}(μ_i μ_j − 1).
fn test_functions(e: &Evaluation) -> [f64; 3] {
    let m = e.on_level;
    let mu = m.complex_eigenvalues();
    let one = Complex::new(1.0, 0.0);
    let pairs = (mu[0] * mu[1] - one) * (mu[0] * mu[2] - one) * (mu[1] * mu[2] - one);
    [
        (m - Matrix3::identity()).determinant(),
        (m + Matrix3::identity()).determinant(),
        pairs.re,
    ]
}

/// Whether the multipliers have a complex pair near the unit circle (a torus bifurcation,
/// not a neutral saddle).
fn complex_pair_on_circle(mu: &[Complex<f64>; 3]) -> bool {
    mu.iter()
        .any(|z| z.im.abs() > 1e-9 * z.norm().max(1.0) && (z.norm() - 1.0).abs() < 1e-4)
}

/// Follows one direction from `start` until an end; returns the points after the start (with
/// their scaled coordinates) and why it ended.
fn follow<S: Spring + Clone>(
    pb: &Problem<'_, S>,
    start: &Here,
    direction: f64,
    settings: &Settings,
    budget: usize,
    exec: &Executor,
) -> Result<(Vec<Here>, End), Error> {
    let mut out: Vec<Here> = Vec::new();
    let Some(t0) = null_vector(&start.a) else {
        return Ok((out, End::NoConvergence));
    };
    let mut t = t0 * direction;
    let mut h = settings.step * 0.25;
    let mut cur_u = start.u;
    loop {
        if out.len() >= budget {
            return Ok((out, End::MaxPoints));
        }
        exec.check()?;
        let pred = cur_u + t * h;
        // The range's end: the last point is corrected onto the bound itself.
        if !(0.0..=1.0).contains(&pred[3]) {
            let bound = if pred[3] > 1.0 { 1.0 } else { 0.0 };
            let n = Vector4::new(0.0, 0.0, 0.0, 1.0);
            let frac = (bound - cur_u[3]) / (pred[3] - cur_u[3]);
            let guess = cur_u + (pred - cur_u) * frac;
            match pb.correct(guess, &n, &Vector4::zeros(), bound) {
                Ok(here) => {
                    out.push(here);
                    return Ok((out, End::Bound));
                }
                Err(_) if h > STEP_MIN => {
                    h *= 0.5;
                    continue;
                }
                Err(f) => return Ok((out, end_of(f))),
            }
        }
        match pb.correct(pred, &t, &cur_u, h) {
            Ok(here) => {
                let Some(mut tn) = null_vector(&here.a) else {
                    return Ok((out, End::NoConvergence));
                };
                if tn.dot(&t) < 0.0 {
                    tn = -tn;
                }
                if tn.dot(&t) < TURN_COS {
                    if h > STEP_MIN {
                        h *= 0.5;
                        continue;
                    }
                    return Ok((out, End::NoConvergence));
                }
                cur_u = here.u;
                t = tn;
                out.push(here);
                h = (h * 1.5).min(settings.step);
            }
            Err(f) => {
                if h > STEP_MIN {
                    h *= 0.5;
                    continue;
                }
                return Ok((out, end_of(f)));
            }
        }
    }
}

fn end_of(f: Failure) -> End {
    match f {
        Failure::Undefined(s) => End::Undefined(s),
        Failure::Invalid => End::InvalidParameter,
        Failure::NoConvergence => End::NoConvergence,
    }
}

/// Locates a zero of test `k` between branch points `a` and `b` by Illinois iteration on the
/// arclength along a's tangent.
fn locate<S: Spring + Clone>(pb: &Problem<'_, S>, a: &Here, b: &Here, k: usize) -> Option<Here> {
    let t = null_vector(&a.a)?;
    let t = if t.dot(&(b.u - a.u)) < 0.0 { -t } else { t };
    let (mut s0, mut s1) = (0.0, t.dot(&(b.u - a.u)));
    let (mut f0, mut f1) = (test_functions(&a.eval)[k], test_functions(&b.eval)[k]);
    let mut side = 0;
    let mut best = None;
    for _ in 0..60 {
        if f1 == f0 {
            break;
        }
        let s = (s0 * f1 - s1 * f0) / (f1 - f0);
        let here = pb.correct(a.u + t * s, &t, &a.u, s).ok()?;
        let f = test_functions(&here.eval)[k];
        let done = (s1 - s0).abs() < 1e-13 || f == 0.0;
        if (f < 0.0) == (f0 < 0.0) {
            (s0, f0) = (s, f);
            if side == -1 {
                f1 *= 0.5;
            }
            side = -1;
        } else {
            (s1, f1) = (s, f);
            if side == 1 {
                f0 *= 0.5;
            }
            side = 1;
        }
        best = Some(here);
        if done || (s1 - s0).abs() < 1e-12 {
            break;
        }
    }
    best
}

/// The branch of period-1 pitching gaits through the one near `start` (δ, θ, θ̇) at parameter
/// value `at`, over `range`, in both directions. `v` is the touchdown speed when the parameter
/// is the hopper's. A stop asked of `exec` is honoured at every point.
#[allow(clippy::too_many_arguments)]
pub fn pitch_branch<S: Spring + Clone>(
    hopper: &Hopper<S>,
    parameter: &PitchParameter,
    v: f64,
    start: [f64; 3],
    at: f64,
    range: (f64, f64),
    opts: &StanceOptions,
    settings: &Settings,
    exec: &Executor,
) -> Result<PitchBranch, Error> {
    let (lo, hi) = range;
    continuation::check_interval(range, at)?;
    continuation::check_settings(settings)?;
    match parameter {
        PitchParameter::Speed => {
            continuation::check_range(hopper, at, &Parameter::Speed, range)?;
        }
        PitchParameter::Energy => {}
        PitchParameter::Hopper(par) => continuation::check_range(hopper, v, par, range)?,
    }
    // The start: the gait near `start` at `at`, solved at the parameter's value.
    let (level_hopper, level) = match parameter {
        PitchParameter::Speed => (hopper.clone(), Level::Speed(at)),
        PitchParameter::Energy => (hopper.clone(), Level::Energy(at)),
        PitchParameter::Hopper(Parameter::Speed) => {
            return Err(Error::InvalidInput(
                "continue in the speed with PitchParameter::Speed",
            ));
        }
        PitchParameter::Hopper(par) => (par.apply(hopper, v, at)?.0, Level::Speed(v)),
    };
    let found =
        pitch_gaits::pitch_orbits_from(&level_hopper, level, 1, opts, &[start], &exec.quiet())?;
    let Some(gait) = found.first() else {
        return Err(Error::InvalidInput(
            "no pitching gait converged from the start: give a gait from fixed_points",
        ));
    };
    let x0 = gait.points[0];
    let pb = Problem {
        hopper,
        parameter,
        v,
        lo,
        span: hi - lo,
        w: 1.0 + x0.omega.abs(),
        opts,
    };
    let u0 = Vector4::new(x0.delta, x0.theta, x0.omega / pb.w, (at - lo) / (hi - lo));
    let first = pb
        .correct(
            u0,
            &Vector4::new(0.0, 0.0, 0.0, 1.0),
            &Vector4::zeros(),
            u0[3],
        )
        .map_err(|_| Error::InvalidInput("the start gait does not converge at `at`"))?;
    let budget = settings.max_points;
    let (back, back_end) = follow(&pb, &first, -1.0, settings, budget / 2, exec)?;
    let (fwd, fwd_end) = follow(&pb, &first, 1.0, settings, budget / 2, exec)?;
    let mut chain: Vec<Here> = back.into_iter().rev().collect();
    chain.push(first);
    chain.extend(fwd);
    let mut special = Vec::new();
    for w in chain.windows(2) {
        let (ta, tb) = (test_functions(&w[0].eval), test_functions(&w[1].eval));
        for k in 0..3 {
            if (ta[k] < 0.0) == (tb[k] < 0.0) || !ta[k].is_finite() || !tb[k].is_finite() {
                continue;
            }
            let Some(here) = locate(&pb, &w[0], &w[1], k) else {
                continue;
            };
            let at = pb.point(&here);
            let kind = match k {
                0 => PitchKind::SaddleNode,
                1 => PitchKind::PeriodDoubling,
                _ if complex_pair_on_circle(&at.multipliers) => PitchKind::Torus,
                _ => continue,
            };
            special.push(PitchSpecialPoint { kind, at });
        }
    }
    let points: Vec<PitchBranchPoint> = chain.iter().map(|h| pb.point(h)).collect();
    let ends = [
        PitchBranchEnd {
            why: back_end,
            p: points[0].p,
        },
        PitchBranchEnd {
            why: fwd_end,
            p: points[points.len() - 1].p,
        },
    ];
    Ok(PitchBranch {
        points,
        special,
        ends,
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::model::hopper::{Params, Protocol};
    use crate::model::spring::LinearSpring;

    fn figure5a() -> Hopper<LinearSpring> {
        let p = Params {
            d: 0.015,
            inertia: Some(2.25e-2),
            protocol: Protocol::Inertial,
            ..Params::new(1.0, 1.5, 1.0)
        };
        Hopper::new(LinearSpring { k: 100.0 }, p).unwrap()
    }

    #[test]
    fn speed_branch_points_are_gaits_and_bifurcations_are_on_the_circle() {
        let h = figure5a();
        let opts = StanceOptions::default();
        let b = pitch_branch(
            &h,
            &PitchParameter::Speed,
            0.0,
            [0.147, -0.0103, -0.0871],
            7.93,
            (7.0, 9.0),
            &opts,
            &Settings::default(),
            &Executor::default(),
        )
        .unwrap();
        assert!(b.points.len() > 10);
        for pt in b.points.iter().step_by(7) {
            let next = crate::model::pitch::return_map(&h, &pt.state, &opts).next;
            assert!((pt.state.v - pt.p).abs() < 1e-12);
            assert!((next.delta - pt.state.delta).abs() < 1e-8, "{pt:?}");
            assert!((next.omega - pt.state.omega).abs() < 1e-8);
        }
        for s in &b.special {
            let on = match s.kind {
                PitchKind::SaddleNode => {
                    s.at.multipliers
                        .iter()
                        .any(|m| (m - Complex::new(1.0, 0.0)).norm() < 1e-6)
                }
                PitchKind::PeriodDoubling => {
                    s.at.multipliers
                        .iter()
                        .any(|m| (m + Complex::new(1.0, 0.0)).norm() < 1e-6)
                }
                PitchKind::Torus => {
                    s.at.multipliers
                        .iter()
                        .any(|m| (m.norm() - 1.0).abs() < 1e-6)
                }
            };
            assert!(on, "{s:?}");
        }
    }
}
