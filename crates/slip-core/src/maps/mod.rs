//! The maps layer: the stance and return maps built on the model, for one point and for
//! batches (the input rules every front end shares), their exact Jacobians, and trajectories;
//! and the one abstraction the analyses are written over ([`return_map::ReturnMap`]) with its
//! implementations: the point mass's two maps and the pitching body's.

pub mod evaluate;
pub mod exact;
pub mod gravity_free;
pub mod pitching;
pub mod point_mass;
pub mod return_map;
pub mod simulate;
