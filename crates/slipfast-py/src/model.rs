//! Spring laws and hoppers as immutable Python objects.

use crate::errors::to_py;
use crate::run::run_detached;
use numpy::{IntoPyArray, PyArray1, PyReadonlyArray1};
use pyo3::prelude::*;
use pyo3::types::PyDict;
use slip_core::evaluate::{self, Stage, StepRecord};
use slip_core::{AirSpring, AirSpringLls, Executor, Hopper, LinearSpring, Params, SpringLaw};

/// A leg-spring law (built by `slipfast.LinearSpring`, `AirSpring`, `AirSpringLLS`).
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

    fn __repr__(&self) -> String {
        format!("{:?}", self.law)
    }
}

/// A validated hopper; the numerics behind `slipfast.Hopper`.
#[pyclass(frozen, module = "slipfast._core", name = "Hopper")]
pub struct PyHopper {
    hopper: Hopper<SpringLaw>,
}

/// Values and, when asked for, their derivatives.
type ValuesAndDerivatives<'py> = (Bound<'py, PyArray1<f64>>, Option<Bound<'py, PyArray1<f64>>>);

fn executor(n_threads: Option<usize>) -> PyResult<Executor> {
    Executor::new(n_threads).map_err(to_py)
}

fn records_to_dict<'py>(
    py: Python<'py>,
    records: &[StepRecord],
    derivative: bool,
) -> PyResult<Bound<'py, PyDict>> {
    let col = |f: fn(&StepRecord) -> f64| records.iter().map(f).collect::<Vec<f64>>();
    let dict = PyDict::new(py);
    let status: Vec<i8> = records.iter().map(|r| r.status).collect();
    dict.set_item("status", status.into_pyarray(py))?;
    dict.set_item("v", col(|r| r.v).into_pyarray(py))?;
    dict.set_item("delta", col(|r| r.delta).into_pyarray(py))?;
    dict.set_item("v_lo", col(|r| r.v_lo).into_pyarray(py))?;
    dict.set_item("delta_lo", col(|r| r.delta_lo).into_pyarray(py))?;
    dict.set_item("sweep", col(|r| r.sweep).into_pyarray(py))?;
    if derivative {
        dict.set_item("ddelta", col(|r| r.ddelta).into_pyarray(py))?;
        dict.set_item("dsweep", col(|r| r.dsweep).into_pyarray(py))?;
    }
    Ok(dict)
}

#[pymethods]
impl PyHopper {
    #[new]
    #[pyo3(signature = (spring, m, eta0, beta, g, d, inertia, protocol))]
    #[allow(clippy::too_many_arguments)]
    fn new(
        spring: &PySpring,
        m: f64,
        eta0: f64,
        beta: f64,
        g: f64,
        d: f64,
        inertia: Option<f64>,
        protocol: &str,
    ) -> PyResult<Self> {
        let params = Params {
            m,
            eta0,
            beta,
            g,
            d,
            inertia,
            protocol: protocol.parse().map_err(to_py)?,
        };
        let hopper = Hopper::new(spring.law.clone(), params).map_err(to_py)?;
        Ok(Self { hopper })
    }

    /// Δψ (and ∂Δψ/∂δ when `derivative`) at each point; 1-D float64 arrays of equal length.
    #[pyo3(signature = (v, delta, derivative, n_threads=None, progress=None))]
    fn sweep_angle<'py>(
        &self,
        py: Python<'py>,
        v: PyReadonlyArray1<'py, f64>,
        delta: PyReadonlyArray1<'py, f64>,
        derivative: bool,
        n_threads: Option<usize>,
        progress: Option<Bound<'py, PyAny>>,
    ) -> PyResult<ValuesAndDerivatives<'py>> {
        let (v, delta) = (v.as_slice()?, delta.as_slice()?);
        let exec = executor(n_threads)?;
        let mut out = vec![(f64::NAN, f64::NAN); v.len()];
        run_detached(py, progress.as_ref(), |between| {
            evaluate::sweep_batch(&self.hopper, v, delta, derivative, &exec, &mut out, between)
        })?;
        let values: Vec<f64> = out.iter().map(|p| p.0).collect();
        let derivs = derivative.then(|| out.iter().map(|p| p.1).collect::<Vec<f64>>());
        Ok((values.into_pyarray(py), derivs.map(|d| d.into_pyarray(py))))
    }

    /// The midstance leg length ζ_b at each point.
    #[pyo3(signature = (v, delta, n_threads=None, progress=None))]
    fn turning_point<'py>(
        &self,
        py: Python<'py>,
        v: PyReadonlyArray1<'py, f64>,
        delta: PyReadonlyArray1<'py, f64>,
        n_threads: Option<usize>,
        progress: Option<Bound<'py, PyAny>>,
    ) -> PyResult<Bound<'py, PyArray1<f64>>> {
        let (v, delta) = (v.as_slice()?, delta.as_slice()?);
        let exec = executor(n_threads)?;
        let mut out = vec![f64::NAN; v.len()];
        run_detached(py, progress.as_ref(), |between| {
            evaluate::turning_point_batch(&self.hopper, v, delta, &exec, &mut out, between)
        })?;
        Ok(out.into_pyarray(py))
    }

    /// The gravity-free stance map (`stage="stance"`) or return map (`"return"`) as a dict of
    /// arrays: status (int8), v, delta, v_lo, delta_lo, sweep, and ddelta, dsweep on request.
    #[pyo3(signature = (stage, v, delta, derivative, n_threads=None, progress=None))]
    #[allow(clippy::too_many_arguments)]
    fn gravity_free<'py>(
        &self,
        py: Python<'py>,
        stage: &str,
        v: PyReadonlyArray1<'py, f64>,
        delta: PyReadonlyArray1<'py, f64>,
        derivative: bool,
        n_threads: Option<usize>,
        progress: Option<Bound<'py, PyAny>>,
    ) -> PyResult<Bound<'py, PyDict>> {
        let stage = match stage {
            "stance" => Stage::Stance,
            "return" => Stage::Return,
            other => {
                return Err(to_py(slip_core::Error::InvalidOption {
                    name: "stage",
                    value: other.to_owned(),
                    allowed: "'stance', 'return'",
                }));
            }
        };
        let (v, delta) = (v.as_slice()?, delta.as_slice()?);
        let exec = executor(n_threads)?;
        let mut out = vec![StepRecord::default(); v.len()];
        run_detached(py, progress.as_ref(), |between| {
            evaluate::gravity_free_batch(
                &self.hopper,
                stage,
                v,
                delta,
                derivative,
                &exec,
                &mut out,
                between,
            )
        })?;
        records_to_dict(py, &out, derivative)
    }
}
