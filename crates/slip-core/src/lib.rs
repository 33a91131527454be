//! # slip-core
//!
//! The spring-loaded inverted pendulum (SLIP) running model of Ghigliazza, Altendorfer, Holmes &
//! Koditschek, *A Simply Stabilized Running Model* (SIAM J. Applied Dynamical Systems 2, 2003):
//! spring laws, the gravity-free stance quadrature (2.10) and the touchdown-to-touchdown return map
//! (2.20), generic over [`Scalar`] so that dual numbers give exact derivatives.
//!
//! ```
//! use slip_core::{Hopper, LinearSpring, Params, gravity_free};
//! let hopper = Hopper::new(LinearSpring::new(100.0)?, Params::new(1.0, 1.5, 1.25))?;
//! let step = gravity_free::return_map(&hopper, 5.0, 0.3);
//! assert!(step.status.is_ok() && step.v == 5.0);
//! # Ok::<(), slip_core::Error>(())
//! ```

pub mod basins;
pub mod batch;
pub mod continuation;
pub mod control;
pub mod custom;
pub mod eft;
pub mod error;
pub mod evaluate;
pub mod exact;
pub mod fixed_points;
pub mod gravity;
pub mod gravity_free;
pub mod hopper;
pub mod hybrid;
pub mod law;
pub mod lyapunov;
pub mod memory;
pub mod ode;
pub mod orbit_diagram;
pub mod pitch;
pub mod pitch_branches;
pub mod pitch_gaits;
pub mod pitch_level;
pub mod pitch_symmetric;
pub mod quadrature;
pub mod roots;
pub mod scalar;
pub mod simulate;
pub mod spring;
pub mod status;
pub mod sweep;
pub mod units;

pub use batch::Executor;
pub use control::Control;
pub use custom::{CallableSpring, CustomSpring, Potential};
pub use error::Error;
pub use hopper::{Hopper, Params, Protocol};
pub use law::SpringLaw;
pub use num_dual::Dual64;
pub use scalar::Scalar;
pub use spring::{AirSpring, AirSpringLls, LinearSpring, Spring};
pub use status::Status;
pub use sweep::{TurningPoint, sweep_angle, turning_point};
