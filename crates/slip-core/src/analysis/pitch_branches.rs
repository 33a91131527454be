//! Branches of the pitching body's period-1 gaits (section 2.3): the gaits of
//! [`crate::analysis::pitch_gaits`] continued in the touchdown speed, the energy, or a parameter
//! of the hopper at a fixed speed, by the one continuation engine of
//! [`crate::analysis::arclength`], with the gaits' bifurcations located on the way.
//!
//! The branch is the curve G(δ, θ, θ̇; p) = P(x; p) − x = 0 with θ on the circle, in the scale
//! (1, 1, 1 + |θ̇|) of the start. ∂G/∂x is the exact Jacobian; ∂G/∂p is exact for the speed
//! and the energy and a central difference for the hopper's parameters, where it only steers
//! the steps. The three test functions of the multipliers on the energy level locate saddle
//! nodes (μ = 1), period doublings (μ = −1) and torus (Neimark–Sacker) bifurcations, where
//! quasi-periodic pitching motions like those of section 2.3 are born.

use crate::analysis::arclength::{Branch, BranchEnd, Kind, Node, Problem, SpecialPoint};
use crate::analysis::continuation::{self, Parameter, Settings};
use crate::analysis::pitch_gaits::{self, Level};
use crate::base::batch::Executor;
use crate::base::error::Error;
use crate::base::status::Status;
use crate::maps::pitching::{Evaluation, PitchingMap, evaluate};
use crate::maps::return_map::{Family, ReturnMap, State};
use crate::model::hopper::Hopper;
use crate::model::hybrid::StanceOptions;
use crate::model::pitch::Touchdown;
use crate::model::spring::Spring;
use nalgebra::{Complex, Vector3};
use std::borrow::Cow;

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
pub type PitchKind = Kind;

/// A located bifurcation on a pitching branch.
pub type PitchSpecialPoint = SpecialPoint<PitchBranchPoint>;

/// One end of a pitching branch.
pub type PitchBranchEnd = BranchEnd;

/// A branch of pitching gaits, ordered along its arclength.
pub type PitchBranch = Branch<PitchBranchPoint>;

/// The pitching maps along a parameter: the family its branches are followed in.
struct Line<'a, S: Spring + Clone> {
    hopper: &'a Hopper<S>,
    parameter: &'a PitchParameter,
    v: f64,
    opts: &'a StanceOptions,
}

impl<S: Spring + Clone> Family<3> for Line<'_, S> {
    type Map<'b>
        = PitchingMap<'b, S>
    where
        Self: 'b;

    fn at(&self, p: f64) -> Result<PitchingMap<'_, S>, Error> {
        Ok(match self.parameter {
            PitchParameter::Speed => PitchingMap::new(self.hopper, Level::Speed(p), 1, self.opts),
            PitchParameter::Energy => PitchingMap::new(self.hopper, Level::Energy(p), 1, self.opts),
            PitchParameter::Hopper(par) => PitchingMap {
                hopper: Cow::Owned(par.apply(self.hopper, self.v, p)?.0),
                level: Level::Speed(self.v),
                period: 1,
                opts: *self.opts,
            },
        })
    }

    fn with_parameter_derivative(
        &self,
        p: f64,
        x: &State<3>,
    ) -> Option<Result<(Evaluation, State<3>), Status>> {
        let m = self.hopper.params().m;
        let run = |level| evaluate(self.hopper, level, 1, x, self.opts);
        match self.parameter {
            PitchParameter::Speed => Some(run(Level::Speed(p)).map(|e| {
                let d = e.speed_column();
                (e, d)
            })),
            // dv/dE = 1 / (m v) at fixed (θ, θ̇).
            PitchParameter::Energy => Some(run(Level::Energy(p)).map(|e| {
                let d = e.speed_column() / (m * e.points[0].v);
                (e, d)
            })),
            PitchParameter::Hopper(_) => None,
        }
    }

    fn difference_step(&self) -> f64 {
        1e-6
    }

    fn noise(&self) -> f64 {
        1e3 * self.opts.tol.rtol.max(f64::EPSILON)
    }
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
    let line = Line {
        hopper,
        parameter,
        v,
        opts,
    };
    let start = Vector3::new(x0.delta, x0.theta, x0.omega);
    let w = line.at(at)?.scale(&start);
    let e = Problem {
        family: &line,
        lo,
        hi,
        w,
        exec,
    };
    let first = e
        .settle(start, e.q(at))
        .map_err(|_| Error::InvalidInput("the start gait does not converge at `at`"))?;
    let traced = e.branch(&first, settings)?;
    Ok(traced.public(|n: &Node<3, Evaluation>| {
        let o = pitch_gaits::orbit(hopper, n.lin.clone());
        PitchBranchPoint {
            p: e.at(n).0,
            state: o.points[0],
            multipliers: o.multipliers,
        }
    }))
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
