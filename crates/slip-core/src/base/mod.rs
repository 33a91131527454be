//! The base layer: what every other layer uses. Errors and step statuses, the stop flag and
//! progress of long work, fallible allocation, and the executor that runs work in parallel.

pub mod batch;
pub mod control;
pub mod error;
pub mod memory;
pub mod status;
