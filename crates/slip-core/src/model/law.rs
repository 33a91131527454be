//! The spring law chosen at run time: the built-in laws and the custom ones in one type, so
//! that a front end (the bindings) holds one kind of hopper. It sits above [`crate::model::spring`]
//! (the trait and the built-in laws) and [`crate::model::custom`] (formulas and host functions).

use crate::base::error::{Error, positive};
use crate::model::custom::{CallableSpring, CustomSpring};
use crate::model::spring::{AirSpring, AirSpringLls, Kinetic, LinearSpring, Spring};
use crate::numerics::scalar::Scalar;

/// Any of the available laws, chosen at run time (what the bindings hold).
#[derive(Debug, Clone, PartialEq)]
pub enum SpringLaw {
    /// [`LinearSpring`].
    Linear(LinearSpring),
    /// [`AirSpring`].
    Air(AirSpring),
    /// [`AirSpringLls`].
    AirLls(AirSpringLls),
    /// [`CustomSpring`]: a formula.
    Custom(CustomSpring),
    /// [`CallableSpring`]: functions of the host language.
    Callable(CallableSpring),
}

impl SpringLaw {
    /// The law at rest length `eta0`, checked there as a hopper checks it (`eta0` finite and
    /// > 0 first).
    pub fn at_rest_length(&self, eta0: f64) -> Result<Self, Error> {
        positive("eta0", eta0)?;
        self.clone().bind(eta0)
    }

    /// V (`order` 0), V′ (1) or V″ (2 and above) of a law bound at `eta0` (see
    /// [`at_rest_length`](Self::at_rest_length)) at each leg length of `eta`, into `out`.
    pub fn evaluate(&self, eta0: f64, order: u8, eta: &[f64], out: &mut [f64]) {
        for (o, &e) in out.iter_mut().zip(eta) {
            let s = eta0 - e;
            *o = match order {
                0 => self.potential(e, s, eta0),
                1 => self.dpotential(e, s, eta0),
                _ => self.d2potential(e, s, eta0),
            };
        }
    }
}

macro_rules! dispatch {
    ($self:ident, $law:ident => $e:expr) => {
        match $self {
            SpringLaw::Linear($law) => $e,
            SpringLaw::Air($law) => $e,
            SpringLaw::AirLls($law) => $e,
            SpringLaw::Custom($law) => $e,
            SpringLaw::Callable($law) => $e,
        }
    };
}

impl Spring for SpringLaw {
    fn constant(&self, name: &str) -> Option<f64> {
        dispatch!(self, l => l.constant(name))
    }

    fn with_constant(&self, name: &str, value: f64) -> Option<Result<Self, Error>> {
        match self {
            SpringLaw::Linear(l) => l
                .with_constant(name, value)
                .map(|r| r.map(SpringLaw::Linear)),
            SpringLaw::Air(l) => l.with_constant(name, value).map(|r| r.map(SpringLaw::Air)),
            SpringLaw::AirLls(l) => l
                .with_constant(name, value)
                .map(|r| r.map(SpringLaw::AirLls)),
            SpringLaw::Custom(l) => l
                .with_constant(name, value)
                .map(|r| r.map(SpringLaw::Custom)),
            SpringLaw::Callable(_) => None,
        }
    }

    #[inline]
    fn in_units(&self, length: i32, energy: i32) -> Option<Self> {
        match self {
            SpringLaw::Linear(l) => l.in_units(length, energy).map(SpringLaw::Linear),
            SpringLaw::Air(l) => l.in_units(length, energy).map(SpringLaw::Air),
            SpringLaw::AirLls(l) => l.in_units(length, energy).map(SpringLaw::AirLls),
            SpringLaw::Custom(_) | SpringLaw::Callable(_) => None,
        }
    }

    fn bind(self, eta0: f64) -> Result<Self, Error> {
        Ok(match self {
            SpringLaw::Linear(l) => SpringLaw::Linear(l.bind(eta0)?),
            SpringLaw::Air(l) => SpringLaw::Air(l.bind(eta0)?),
            SpringLaw::AirLls(l) => SpringLaw::AirLls(l.bind(eta0)?),
            SpringLaw::Custom(l) => SpringLaw::Custom(l.bind(eta0)?),
            SpringLaw::Callable(l) => SpringLaw::Callable(l.bind(eta0)?),
        })
    }

    #[inline]
    fn potential<T: Scalar>(&self, eta: T, s: T, eta0: f64) -> T {
        dispatch!(self, l => l.potential(eta, s, eta0))
    }

    #[inline]
    fn dpotential<T: Scalar>(&self, eta: T, s: T, eta0: f64) -> T {
        dispatch!(self, l => l.dpotential(eta, s, eta0))
    }

    #[inline]
    fn d2potential<T: Scalar>(&self, eta: T, s: T, eta0: f64) -> T {
        dispatch!(self, l => l.d2potential(eta, s, eta0))
    }

    #[inline]
    fn w_divided_difference<T: Scalar>(&self, x: T, sx: T, y: T, sy: T, eta0: f64) -> T {
        dispatch!(self, l => l.w_divided_difference(x, sx, y, sy, eta0))
    }

    #[inline]
    fn stance_constant<T: Scalar>(&self, eta0: f64, m: f64, v: T) -> T {
        dispatch!(self, l => l.stance_constant(eta0, m, v))
    }

    #[inline]
    fn kinetic_factor<T: Scalar>(&self, k: &Kinetic<T>, eta: T, s: T, eta0: f64) -> T {
        dispatch!(self, l => l.kinetic_factor(k, eta, s, eta0))
    }

    #[inline]
    fn g_divided_difference<T: Scalar>(
        &self,
        k: &Kinetic<T>,
        x: T,
        sx: T,
        y: T,
        sy: T,
        eta0: f64,
    ) -> T {
        dispatch!(self, l => l.g_divided_difference(k, x, sx, y, sy, eta0))
    }

    #[inline]
    fn g_divided_difference_panel<T: Scalar, const N: usize>(
        &self,
        k: &Kinetic<T>,
        x: &[T; N],
        sx: &[T; N],
        y: T,
        sy: T,
        eta0: f64,
    ) -> [T; N] {
        dispatch!(self, l => l.g_divided_difference_panel(k, x, sx, y, sy, eta0))
    }

    #[inline]
    fn potential_and_derivative(&self, eta: f64, s: f64, eta0: f64) -> (f64, f64) {
        dispatch!(self, l => l.potential_and_derivative(eta, s, eta0))
    }
}
