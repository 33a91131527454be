//! The point mass's return maps as [`ReturnMap`]s of the touchdown angle δ at the conserved
//! speed v̄ (N = 1): the gravity-free map (2.20) and the exact map with gravity in stance (2.6).
//! Both have the touchdown range (0, β) as their domain and the gap (2.26) as a capability.

use crate::base::error::Error;
use crate::base::status::Status;
use crate::maps::gravity_free;
use crate::maps::return_map::{Jacobian, Linearised, ReturnMap, State};
use crate::model::gravity;
use crate::model::hopper::Hopper;
use crate::model::hybrid::StanceOptions;
use crate::model::spring::Spring;
use crate::numerics::scalar::{gradient, seeded};
use nalgebra::SVector;
use num_dual::Dual64;
use std::borrow::Cow;

/// Which of the point mass's maps.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Model {
    /// The gravity-free map (2.20).
    GravityFree,
    /// The exact map with gravity in stance (2.6), d = 0.
    Gravity(StanceOptions),
}

/// The map δ ↦ P(v̄, δ) of a point-mass hopper at one speed.
#[derive(Debug, Clone)]
pub struct PointMass<'a, S: Spring + Clone> {
    /// The hopper (borrowed, or owned when a parameter was changed).
    pub hopper: Cow<'a, Hopper<S>>,
    /// The touchdown speed.
    pub v: f64,
    /// Which map.
    pub model: Model,
}

impl Model {
    /// The integrator's options checked, for the exact map: analyses check them on entry.
    pub fn check(&self) -> Result<(), Error> {
        match self {
            Model::GravityFree => Ok(()),
            Model::Gravity(opts) => crate::maps::evaluate::check_stance_options(opts),
        }
    }
}

impl<'a, S: Spring + Clone> PointMass<'a, S> {
    /// The map of `hopper` at speed `v`.
    pub fn new(hopper: &'a Hopper<S>, v: f64, model: &Model) -> Self {
        Self {
            hopper: Cow::Borrowed(hopper),
            v,
            model: *model,
        }
    }

    /// One step δ ↦ P(δ) with dP/dδ (exact), or the status where it is undefined.
    pub fn step_with_slope(&self, delta: f64) -> Result<(f64, f64), Status> {
        let hopper = self.hopper.as_ref();
        match &self.model {
            Model::GravityFree => {
                let s = gravity_free::return_map(
                    hopper,
                    Dual64::from_re(self.v),
                    Dual64::from_re(delta).derivative(),
                );
                match s.status {
                    Status::Ok => finite([s.delta.re, s.delta.eps]).map(|[x, d]| (x, d)),
                    other => Err(other),
                }
            }
            Model::Gravity(opts) => {
                let j = gravity::return_map_jacobian(hopper, self.v, delta, opts);
                match j.step.status {
                    Status::Ok => finite([j.step.delta, j.map[(1, 1)]]).map(|[x, d]| (x, d)),
                    other => Err(other),
                }
            }
        }
    }

    /// One step with both partial derivatives: (P, ∂P/∂δ, ∂P/∂v), exact.
    pub fn step_with_gradient(&self, delta: f64) -> Result<(f64, f64, f64), Status> {
        let hopper = self.hopper.as_ref();
        match &self.model {
            Model::GravityFree => {
                let s = gravity_free::return_map(
                    hopper,
                    seeded(self.v, SVector::from([1.0, 0.0])),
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
                let j = gravity::return_map_jacobian(hopper, self.v, delta, opts);
                match j.step.status {
                    Status::Ok => finite([j.step.delta, j.map[(1, 1)], j.map[(1, 0)]])
                        .map(|[x, a, b]| (x, a, b)),
                    other => Err(other),
                }
            }
        }
    }

    /// One step δ ↦ P(δ) without the derivative (cheaper for the exact map).
    pub fn step_delta(&self, delta: f64) -> Result<f64, Status> {
        let hopper = self.hopper.as_ref();
        let (status, next) = match &self.model {
            Model::GravityFree => {
                let s = gravity_free::return_map(hopper, self.v, delta);
                (s.status, s.delta)
            }
            Model::Gravity(opts) => {
                let s = gravity::return_map(hopper, self.v, delta, opts);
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

impl<S: Spring + Clone> ReturnMap<1> for PointMass<'_, S> {
    type Linear = Linearised<1>;
    /// (v, δ).
    type Full = [f64; 2];

    fn step(&self, x: &State<1>) -> Result<State<1>, Status> {
        self.step_delta(x[0]).map(State::<1>::new)
    }

    fn linearise(&self, x: &State<1>) -> Result<Linearised<1>, Status> {
        let (next, slope) = self.step_with_slope(x[0])?;
        Ok(Linearised {
            next: State::<1>::new(next),
            jacobian: Jacobian::<1>::new(slope),
        })
    }

    fn inside(&self, x: &State<1>) -> bool {
        x[0] > 0.0 && x[0] < self.hopper.params().beta
    }

    fn full(&self, x: &State<1>) -> Option<[f64; 2]> {
        Some([self.v, x[0]])
    }

    fn reduce(&self, full: &[f64; 2]) -> Option<State<1>> {
        (full[0] == self.v).then(|| State::<1>::new(full[1]))
    }
}

/// The point mass's capability of a gap: where the flight after a stance stumbles, (2.26).
pub trait Gap {
    /// How far the flight after a stance at δ is from stumbling: positive when it reaches
    /// the touchdown height on a descending branch (or lifts off above it), negative when it
    /// stumbles, and, for an upward liftoff below the touchdown height, the discriminant of
    /// (2.26) (its apex's excess over the touchdown height, times 2g) in units of v², which
    /// passes zero where the gap opens. `None` where the stance itself is undefined.
    fn stumble_margin(&self, delta: f64) -> Option<f64>;
}

impl<S: Spring + Clone> Gap for PointMass<'_, S> {
    fn stumble_margin(&self, delta: f64) -> Option<f64> {
        let hopper = self.hopper.as_ref();
        let v = self.v;
        let p = hopper.params();
        match &self.model {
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
}
