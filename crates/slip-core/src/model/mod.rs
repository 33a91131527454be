//! The model layer: spring laws (built-in, formulas, host functions), the hopper's parameters,
//! and its stances: the gravity-free sweep quadrature (2.10), the stance with gravity (2.6) of
//! the point mass and of the pitching body (2.4), integrated as ODEs with events, and the
//! pitching map's energy level.

pub mod custom;
pub mod gravity;
pub mod hopper;
pub mod hybrid;
pub mod law;
pub mod pitch;
pub mod pitch_level;
pub mod spring;
pub mod sweep;
pub mod touchdown_range;
