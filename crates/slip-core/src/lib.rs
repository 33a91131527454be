//! # slip-core
//!
//! The spring-loaded inverted pendulum (SLIP) running model of Ghigliazza, Altendorfer, Holmes &
//! Koditschek, *A Simply Stabilized Running Model* (SIAM J. Applied Dynamical Systems 2, 2003):
//! spring laws, the gravity-free stance quadrature (2.10) and the touchdown-to-touchdown return map
//! (2.20), generic over [`Scalar`] so that dual numbers give exact derivatives.
//!
//! ```
//! use slip_core::maps::gravity_free;
//! use slip_core::{Hopper, LinearSpring, Params};
//! let hopper = Hopper::new(LinearSpring::new(100.0)?, Params::new(1.0, 1.5, 1.25))?;
//! let step = gravity_free::return_map(&hopper, 5.0, 0.3);
//! assert!(step.status.is_ok() && step.v == 5.0);
//! # Ok::<(), slip_core::Error>(())
//! ```

pub mod analysis;
pub mod base;
pub mod maps;
pub mod model;
pub mod numerics;

pub use base::batch::Executor;
pub use base::control::Control;
pub use base::error::Error;
pub use base::status::Status;
pub use model::custom::{CallableSpring, CustomSpring, Potential};
pub use model::hopper::{Hopper, Params, Protocol};
pub use model::law::SpringLaw;
pub use model::spring::{AirSpring, AirSpringLls, LinearSpring, Spring};
pub use model::sweep::{TurningPoint, sweep_angle, turning_point};
pub use num_dual::Dual64;
pub use numerics::scalar::Scalar;
