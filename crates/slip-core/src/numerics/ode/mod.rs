//! Ordinary differential equations: the Dormand–Prince 5(4) integrator with dense output and
//! event location, used for the stance with gravity (2.6) and the pitching body (2.4).

//!
//! In layers: [`scheme`] (the problem and the scheme trait) below the two schemes ([`dopri5`],
//! [`dop853`] with their tableaus) below [`solver`] (the integration loop that runs either).

pub mod dop853;
mod dop853_tableau;
pub mod dopri5;
pub mod scheme;
pub mod solver;
pub mod tableau;

pub use scheme::{
    DenseStep, Direction, Event, EventHit, Limits, Measure, Method, Observation, OdeError, Plain,
    Solution, State, Stats, Tolerances,
};
pub use solver::{solve, solve_measured, solve_with};
