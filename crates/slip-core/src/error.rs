//! The one error type of the core.

use thiserror::Error;

/// Why a computation could not start or finish.
///
/// Physical outcomes (a stumble, a reversal, ...) are not errors: they are a
/// [`Status`](crate::Status) on a result.
#[derive(Debug, Clone, PartialEq, Error)]
pub enum Error {
    /// A model parameter or an argument is outside its valid range.
    #[error("{name} must be {range}; got {value}")]
    InvalidParameter {
        /// The parameter's public name.
        name: &'static str,
        /// The offending value.
        value: f64,
        /// The valid range, in words.
        range: &'static str,
    },
    /// An option string is not one of the accepted names.
    #[error("{name} must be one of {allowed}; got {value:?}")]
    InvalidOption {
        /// The option's public name.
        name: &'static str,
        /// The offending value.
        value: String,
        /// The accepted values.
        allowed: &'static str,
    },
    /// A user-defined spring law is malformed or unfit (the message says where and why).
    #[error("{0}")]
    InvalidLaw(String),
    /// The inputs do not fit together (a model the map does not cover, arrays of unequal length).
    #[error("{0}")]
    InvalidInput(&'static str),
    /// A result left floating-point range although the inputs were valid (extreme parameters).
    #[error(
        "{what} is not representable in floating point at v = {v}, delta = {delta}; the parameters are too extreme"
    )]
    Overflow {
        /// The quantity.
        what: &'static str,
        /// The speed.
        v: f64,
        /// The touchdown angle.
        delta: f64,
    },
    /// The operating system refused the threads of a pool.
    #[error("could not start a pool of {0} threads")]
    ThreadPool(usize),
    /// The computation was interrupted (Ctrl-C).
    #[error("interrupted")]
    Interrupted,
}

/// `Ok(x)` when `x` is finite and strictly positive.
pub(crate) fn positive(name: &'static str, x: f64) -> Result<f64, Error> {
    if x.is_finite() && x > 0.0 {
        Ok(x)
    } else {
        Err(Error::InvalidParameter {
            name,
            value: x,
            range: "finite and > 0",
        })
    }
}

/// `Ok(x)` when `x` is finite and not negative.
pub(crate) fn non_negative(name: &'static str, x: f64) -> Result<f64, Error> {
    if x.is_finite() && x >= 0.0 {
        Ok(x)
    } else {
        Err(Error::InvalidParameter {
            name,
            value: x,
            range: "finite and >= 0",
        })
    }
}
