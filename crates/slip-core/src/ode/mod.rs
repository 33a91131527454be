//! Ordinary differential equations: the Dormand–Prince 5(4) integrator with dense output and
//! event location, used for the stance with gravity (2.6) and the pitching body (2.4).

pub mod dop853;
mod dop853_tableau;
pub mod dopri5;
pub mod tableau;

pub use dopri5::{
    DenseStep, Direction, Event, EventHit, Limits, Measure, Method, Observation, OdeError, Plain,
    Solution, State, Stats, Tolerances, solve, solve_measured, solve_with,
};
