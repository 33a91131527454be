//! The pitching body's touchdown map (2.4)–(2.5) as a [`ReturnMap`] of (δ, θ, θ̇) (N = 3).
//!
//! Energy is conserved, so on a level the touchdown speed is a function of the pitch state
//! ([`crate::model::pitch_level`]) and the four-dimensional map (v, δ, θ, θ̇) reduces to three
//! dimensions. On [`Level::Energy`] the map is the level's own return map. On [`Level::Speed`]
//! the first touchdown is at the given speed and the map returns the next (δ, θ, θ̇), whatever
//! its speed: its fixed points are the gaits through that speed (a state that returns in
//! (δ, θ, θ̇) returns in v by energy conservation), and its multipliers are still those of
//! the level ([`Linearisation::on_level`]).

use crate::base::status::Status;
use crate::maps::return_map::{Jacobian, Linearisation, ReturnMap, State};
use crate::model::hopper::{Hopper, Params};
use crate::model::hybrid::StanceOptions;
use crate::model::pitch::{self, Touchdown};
use crate::model::pitch_level::{Level, energy, level_speed, wrap};
use crate::model::spring::Spring;
use nalgebra::{Matrix3, Matrix4, Matrix4x3, RowVector3, Vector3};
use std::borrow::Cow;
use std::f64::consts::TAU;

/// The period-n pitching map on a level.
#[derive(Debug, Clone)]
pub struct PitchingMap<'a, S: Spring + Clone> {
    /// The hopper (d > 0).
    pub hopper: Cow<'a, Hopper<S>>,
    /// The level of the first touchdown.
    pub level: Level,
    /// Strides per step (n ≥ 1): the map is the n-th iterate.
    pub period: usize,
    /// The integration.
    pub opts: StanceOptions,
}

impl<'a, S: Spring + Clone> PitchingMap<'a, S> {
    /// The period-`period` map of `hopper` on `level`.
    pub fn new(hopper: &'a Hopper<S>, level: Level, period: usize, opts: &StanceOptions) -> Self {
        Self {
            hopper: Cow::Borrowed(hopper),
            level,
            period,
            opts: *opts,
        }
    }
}

/// The period-n map from the first stride's (δ, θ, θ̇) on a level, with the Newton Jacobian.
#[derive(Debug, Clone)]
pub struct Evaluation {
    /// The next (δ, θ, θ̇), θ unwrapped.
    pub(crate) next: Vector3<f64>,
    /// ∂residual/∂(δ, θ, θ̇) on the level.
    pub(crate) jacobian: Matrix3<f64>,
    /// The period-n map's Jacobian in (v, δ, θ, θ̇).
    pub(crate) map: Matrix4<f64>,
    /// The period-n map's Jacobian on the first point's energy level, in (δ, θ, θ̇).
    pub(crate) on_level: Matrix3<f64>,
    /// The touchdown states of the n strides.
    pub(crate) points: Vec<Touchdown>,
    /// Whole turns of the body over the n strides.
    pub(crate) turns: i64,
}

impl Evaluation {
    /// ∂residual/∂v at fixed (δ, θ, θ̇): the map's dependence on the first touchdown speed.
    pub(crate) fn speed_column(&self) -> Vector3<f64> {
        self.map.fixed_view::<3, 1>(1, 0).into_owned()
    }
}

impl Linearisation<3> for Evaluation {
    fn next(&self) -> State<3> {
        self.next
    }
    fn jacobian(&self) -> Jacobian<3> {
        self.jacobian + Matrix3::identity()
    }
    fn on_level(&self) -> Jacobian<3> {
        self.on_level
    }
    fn residual_jacobian(&self) -> Jacobian<3> {
        self.jacobian
    }
}

fn speed_gradient(p: &Params, level: Level, x: &Vector3<f64>) -> Option<(f64, RowVector3<f64>)> {
    match level {
        Level::Speed(v) => Some((v, RowVector3::zeros())),
        Level::Energy(e) => {
            level_speed(p, e, x[1], x[2]).map(|(v, dt, dw)| (v, RowVector3::new(0.0, dt, dw)))
        }
    }
}

/// ∂(v, δ, θ, θ̇)/∂(δ, θ, θ̇) of the first touchdown on a level.
fn chart(dv: RowVector3<f64>) -> Matrix4x3<f64> {
    let mut t = Matrix4x3::zeros();
    t.set_row(0, &dv);
    t.fixed_view_mut::<3, 3>(1, 0).fill_with_identity();
    t
}

/// The period-n map at x on `level` with its Jacobians.
pub(crate) fn evaluate<S: Spring>(
    hopper: &Hopper<S>,
    level: Level,
    period: usize,
    x: &Vector3<f64>,
    opts: &StanceOptions,
) -> Result<Evaluation, Status> {
    let p = hopper.params();
    // No touchdown on this level with this pitch rate: the energy does not reach it.
    let (v, dv) = speed_gradient(p, level, x).ok_or(Status::TouchdownOutOfRange)?;
    let first = Touchdown {
        v,
        delta: x[0],
        theta: x[1],
        omega: x[2],
    };
    let mut td = first;
    let mut map = Matrix4::identity();
    let mut points = Vec::with_capacity(period);
    for _ in 0..period {
        if p.d * td.omega.abs() >= td.v {
            return Err(Status::TouchdownOutOfRange);
        }
        let step = pitch::return_map_jacobian(hopper, &td, opts);
        if !step.step.status.is_ok() {
            return Err(step.step.status);
        }
        map = step.map * map;
        points.push(td);
        td = step.step.next;
    }
    let turned = td.theta - x[1];
    let residual = Vector3::new(td.delta - x[0], wrap(turned), td.omega - x[2]);
    if !residual.iter().all(|r| r.is_finite()) {
        return Err(Status::NumericalFailure);
    }
    let turns = ((turned - residual[1]) / TAU).round() as i64;
    let reduced = |dv: RowVector3<f64>| -> Matrix3<f64> {
        (map * chart(dv)).fixed_view::<3, 3>(1, 0).into_owned()
    };
    let jacobian = reduced(dv) - Matrix3::identity();
    let e = energy(hopper, &first);
    let level_dv = level_speed(p, e, first.theta, first.omega)
        .map_or(RowVector3::zeros(), |(_, dt, dw)| {
            RowVector3::new(0.0, dt, dw)
        });
    Ok(Evaluation {
        next: Vector3::new(td.delta, td.theta, td.omega),
        jacobian,
        map,
        on_level: reduced(level_dv),
        points,
        turns,
    })
}

impl<S: Spring + Clone> ReturnMap<3> for PitchingMap<'_, S> {
    type Linear = Evaluation;
    type Full = Touchdown;

    fn coordinates_on_level(&self) -> bool {
        matches!(self.level, Level::Energy(_))
    }

    fn step(&self, x: &State<3>) -> Result<State<3>, Status> {
        let p = self.hopper.params();
        let (v, _) = speed_gradient(p, self.level, x).ok_or(Status::TouchdownOutOfRange)?;
        let mut td = Touchdown {
            v,
            delta: x[0],
            theta: x[1],
            omega: x[2],
        };
        for _ in 0..self.period {
            if p.d * td.omega.abs() >= td.v {
                return Err(Status::TouchdownOutOfRange);
            }
            let step = pitch::return_map(self.hopper.as_ref(), &td, &self.opts);
            if !step.status.is_ok() {
                return Err(step.status);
            }
            td = step.next;
        }
        let next = Vector3::new(td.delta, td.theta, td.omega);
        if next.iter().all(|r| r.is_finite()) {
            Ok(next)
        } else {
            Err(Status::NumericalFailure)
        }
    }

    fn linearise(&self, x: &State<3>) -> Result<Evaluation, Status> {
        evaluate(self.hopper.as_ref(), self.level, self.period, x, &self.opts)
    }

    fn scale(&self, x: &State<3>) -> State<3> {
        Vector3::new(1.0, 1.0, 1.0 + x[2].abs())
    }

    fn difference(&self, a: &State<3>, b: &State<3>) -> State<3> {
        Vector3::new(a[0] - b[0], wrap(a[1] - b[1]), a[2] - b[2])
    }

    fn full(&self, x: &State<3>) -> Option<Touchdown> {
        let (v, _) = speed_gradient(self.hopper.params(), self.level, x)?;
        Some(Touchdown {
            v,
            delta: x[0],
            theta: x[1],
            omega: x[2],
        })
    }

    fn reduce(&self, full: &Touchdown) -> Option<State<3>> {
        let on = match self.level {
            Level::Speed(v) => full.v == v,
            Level::Energy(e) => {
                (energy(self.hopper.as_ref(), full) - e).abs() <= 1e-12 * e.abs().max(1.0)
            }
        };
        on.then(|| Vector3::new(full.delta, full.theta, full.omega))
    }
}
