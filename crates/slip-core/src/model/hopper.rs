//! The hopper: a rigid body on a massless sprung leg (section 2, Figure 1), and its parameters.

use crate::base::error::{Error, non_negative, positive};
use crate::model::spring::Spring;
use std::f64::consts::FRAC_PI_2;

/// How the leg is placed for touchdown when the hip is off the centre of mass (section 2).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum Protocol {
    /// Touchdown when the hip is at height η0 sin β (leg angle fixed in the inertial frame).
    Inertial,
    /// Touchdown when the hip is at height η0 sin(β − θ) (leg angle fixed relative to the body).
    Body,
}

impl std::str::FromStr for Protocol {
    type Err = Error;

    fn from_str(s: &str) -> Result<Self, Error> {
        match s {
            "inertial" => Ok(Protocol::Inertial),
            "body" => Ok(Protocol::Body),
            other => Err(Error::InvalidOption {
                name: "protocol",
                value: other.to_owned(),
                allowed: "'inertial', 'body'",
            }),
        }
    }
}

/// The hopper's parameters other than the spring law, in SI units and radians.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Params {
    /// Mass m > 0.
    pub m: f64,
    /// Leg rest length η0 > 0.
    pub eta0: f64,
    /// Touchdown leg angle from the ground, β ∈ (0, π/2).
    pub beta: f64,
    /// Gravitational acceleration g ≥ 0.
    pub g: f64,
    /// Hip offset from the centre of mass, d ≥ 0.
    pub d: f64,
    /// Moment of inertia about the centre of mass, I > 0 (needed only when d > 0).
    pub inertia: Option<f64>,
    /// Leg placement protocol (matters only when d > 0).
    pub protocol: Protocol,
}

impl Params {
    /// Point-mass parameters (d = 0) with the paper's g = 9.81.
    pub fn new(m: f64, eta0: f64, beta: f64) -> Self {
        Self {
            m,
            eta0,
            beta,
            g: 9.81,
            d: 0.0,
            inertia: None,
            protocol: Protocol::Inertial,
        }
    }

    /// Checks every parameter against its valid range.
    pub fn validate(&self) -> Result<(), Error> {
        positive("m", self.m)?;
        positive("eta0", self.eta0)?;
        if !(self.beta.is_finite() && self.beta > 0.0 && self.beta < FRAC_PI_2) {
            return Err(Error::InvalidParameter {
                name: "beta",
                value: self.beta,
                range: "in the open interval (0, pi/2)",
            });
        }
        non_negative("g", self.g)?;
        non_negative("d", self.d)?;
        if let Some(i) = self.inertia {
            positive("inertia", i)?;
        }
        if self.d > 0.0 && self.inertia.is_none() {
            return Err(Error::InvalidParameter {
                name: "inertia",
                value: f64::NAN,
                range: "given (finite and > 0) when d > 0",
            });
        }
        Ok(())
    }
}

/// A hopper: spring law plus parameters, validated at construction and immutable after.
#[derive(Debug, Clone, PartialEq)]
pub struct Hopper<S: Spring> {
    spring: S,
    params: Params,
}

impl<S: Spring> Hopper<S> {
    /// A validated hopper.
    pub fn new(spring: S, params: Params) -> Result<Self, Error> {
        params.validate()?;
        let spring = spring.bind(params.eta0)?;
        Ok(Self { spring, params })
    }

    /// The spring law.
    #[inline]
    pub fn spring(&self) -> &S {
        &self.spring
    }

    /// The parameters.
    #[inline]
    pub fn params(&self) -> &Params {
        &self.params
    }

    /// The same parameters with another spring law (already validated: no check).
    #[inline]
    pub fn with_spring<T: Spring>(&self, spring: T) -> Hopper<T> {
        Hopper {
            spring,
            params: self.params,
        }
    }
}

/// Evaluates `$body` with `$h` bound to `$hopper` (a `Hopper<SpringLaw>`) as a hopper of its
/// law's concrete type: the law is matched once, and the maps compile for that law, instead of
/// matching it at every evaluation of the potential (a third of an integrated map's time).
#[macro_export]
macro_rules! for_law {
    ($hopper:expr, $h:ident => $body:expr) => {
        match $hopper.spring() {
            $crate::SpringLaw::Linear(s) => {
                let $h = &$hopper.with_spring(*s);
                $body
            }
            $crate::SpringLaw::Air(s) => {
                let $h = &$hopper.with_spring(*s);
                $body
            }
            $crate::SpringLaw::AirLls(s) => {
                let $h = &$hopper.with_spring(*s);
                $body
            }
            $crate::SpringLaw::Custom(s) => {
                let $h = &$hopper.with_spring(s.clone());
                $body
            }
            $crate::SpringLaw::Callable(s) => {
                let $h = &$hopper.with_spring(s.clone());
                $body
            }
        }
    };
}
