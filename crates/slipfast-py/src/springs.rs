//! Spring laws as immutable Python objects.

use crate::arrays::filled_checked;
use crate::callable::{PyPotential, scoped};
use crate::errors::to_py;
use crate::run::unpanicked;
use numpy::{PyArray1, PyReadonlyArray1};
use pyo3::prelude::*;
use slip_core::{AirSpring, AirSpringLls, CallableSpring, CustomSpring, LinearSpring, SpringLaw};
use std::sync::Arc;

/// A leg-spring law (built by `slipfast.LinearSpring`, `AirSpring`, `AirSpringLLS`,
/// `CustomSpring` and `CustomSpring.from_callables`).
#[pyclass(
    frozen,
    skip_from_py_object,
    module = "slipfast._core",
    name = "Spring"
)]
#[derive(Clone)]
pub struct PySpring {
    pub law: SpringLaw,
}

#[pymethods]
impl PySpring {
    /// V(η) = k/2 (η − η0)².
    #[staticmethod]
    fn linear(k: f64) -> PyResult<Self> {
        Ok(Self {
            law: SpringLaw::Linear(LinearSpring::new(k).map_err(to_py)?),
        })
    }

    /// V(η) = c/2 (1/η² − 1/η0²).
    #[staticmethod]
    fn air(c: f64) -> PyResult<Self> {
        Ok(Self {
            law: SpringLaw::Air(AirSpring::new(c).map_err(to_py)?),
        })
    }

    /// V(η) = c/2 (1/η − 1/η0)².
    #[staticmethod]
    fn air_lls(c: f64) -> PyResult<Self> {
        Ok(Self {
            law: SpringLaw::AirLls(AirSpringLls::new(c).map_err(to_py)?),
        })
    }

    /// V(η) given by `expression` in eta, eta0 and the parameters `names` = `values`.
    #[staticmethod]
    fn custom(
        expression: &str,
        names: Vec<String>,
        values: Vec<f64>,
        checked: bool,
    ) -> PyResult<Self> {
        let params: Vec<(&str, f64)> = names.iter().map(String::as_str).zip(values).collect();
        let law = unpanicked(|| CustomSpring::new(expression, &params, checked).map_err(to_py))?;
        Ok(Self {
            law: SpringLaw::Custom(law),
        })
    }

    /// V(η) given by Python callables V(eta), dV(eta) and optionally d2V(eta).
    #[staticmethod]
    #[pyo3(signature = (v, dv, d2v, checked))]
    fn callable(v: Py<PyAny>, dv: Py<PyAny>, d2v: Option<Py<PyAny>>, checked: bool) -> Self {
        let f = Arc::new(PyPotential { v, dv, d2v });
        Self {
            law: SpringLaw::Callable(CallableSpring::new(f, checked)),
        }
    }

    /// V (order 0), V′ (1) or V″ (2) at each leg length, for rest length `eta0` (the law is
    /// checked there first, as a hopper would).
    fn evaluate<'py>(
        &self,
        py: Python<'py>,
        eta: PyReadonlyArray1<'py, f64>,
        eta0: f64,
        order: u8,
    ) -> PyResult<Bound<'py, PyArray1<f64>>> {
        let eta = eta.as_slice()?;
        // In a scope: checking and evaluating a law of Python functions calls them.
        let out = scoped(|| {
            let law = self.law.at_rest_length(eta0).map_err(to_py)?;
            let mut out = filled_checked(py, eta.len(), f64::NAN)?;
            law.evaluate(eta0, order, eta, &mut out);
            Ok(out)
        })?;
        Ok(PyArray1::from_vec(py, out))
    }

    fn __repr__(&self) -> String {
        format!("{:?}", self.law)
    }
}
