//! The maps layer: the stance and return maps built on the model, for one point and for
//! batches (the input rules every front end shares), their exact Jacobians, and trajectories.

pub mod evaluate;
pub mod exact;
pub mod gravity_free;
pub mod simulate;
