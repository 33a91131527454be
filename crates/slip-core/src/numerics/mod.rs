//! The numerics layer, free of the model: scalars generic over dual numbers, error-free
//! transformations, unit scaling, root solving, Gauss–Kronrod quadrature and the Dormand–Prince
//! integrators with dense output and events.

pub mod eft;
pub mod ode;
pub mod quadrature;
pub mod roots;
pub mod scalar;
pub mod small;
pub mod units;
