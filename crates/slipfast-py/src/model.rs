//! Spring laws and hoppers as immutable Python objects.

use crate::branches::{BranchTuple, DiagramTuple, branch_tuple, diagram_tuple};
use crate::callable::{Pending, PyPotential, raise_pending};
use crate::errors::{IntegrationError, to_py};
use crate::gaits::{OrbitTuple, PitchBranchTuple, orbit_tuple, pitch_branch_tuple};
use crate::run::run_detached;
use numpy::{PyArray1, PyArrayMethods, PyReadonlyArray1};
use pyo3::exceptions::PyValueError;
use pyo3::prelude::*;
use pyo3::types::PyDict;
use slip_core::basins::{self, Fate, Settling};
use slip_core::continuation::{self, Parameter, Sampling, Settings};
use slip_core::evaluate::{self, Stage, StepColumns};
use slip_core::exact::{
    ExactColumns, ExactInputs, check_exact, exact_batch, exact_point, state_dimension,
};
use slip_core::fixed_points::{self, Model as FixedPointModel};
use slip_core::gravity::StanceOptions;
use slip_core::lyapunov::{self, Exponent, Rule as LyapunovRule};
use slip_core::ode::{Limits, Method, Tolerances};
use slip_core::orbit_diagram;
use slip_core::pitch::Touchdown;
use slip_core::pitch_branches::{self, PitchParameter};
use slip_core::pitch_gaits::{self, Level, Search};
use slip_core::pitch_symmetric::{self, Scan};
use slip_core::simulate::{self, Sample, StanceModel};
use slip_core::{
    AirSpring, AirSpringLls, CallableSpring, CustomSpring, Executor, Hopper, LinearSpring, Params,
    Spring, SpringLaw, for_law,
};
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
        Ok(Self {
            law: SpringLaw::Custom(CustomSpring::new(expression, &params, checked).map_err(to_py)?),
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
        if !(eta0.is_finite() && eta0 > 0.0) {
            return Err(to_py(slip_core::Error::InvalidParameter {
                name: "eta0",
                value: eta0,
                range: "finite and > 0",
            }));
        }
        let law = self.law.clone().bind(eta0);
        raise_pending()?;
        let law = law.map_err(to_py)?;
        let eta = eta.as_slice()?;
        let out: Vec<f64> = eta
            .iter()
            .map(|&e| {
                let s = eta0 - e;
                match order {
                    0 => law.potential(e, s, eta0),
                    1 => law.dpotential(e, s, eta0),
                    _ => law.d2potential(e, s, eta0),
                }
            })
            .collect();
        raise_pending()?;
        Ok(PyArray1::from_vec(py, out))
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

/// Orbit-diagram points (row-major) and a status per speed.
type OrbitArrays<'py> = (Bound<'py, PyArray1<f64>>, Bound<'py, PyArray1<i8>>);

/// Periods, statuses, strides and orbit points of a basin batch.
type FateArrays<'py> = (
    Bound<'py, PyArray1<u32>>,
    Bound<'py, PyArray1<i8>>,
    Bound<'py, PyArray1<u32>>,
    Bound<'py, PyArray1<f64>>,
);

/// Exponents, iterations and statuses of a Lyapunov batch.
type LyapunovArrays<'py> = (
    Bound<'py, PyArray1<f64>>,
    Bound<'py, PyArray1<u64>>,
    Bound<'py, PyArray1<i8>>,
);

/// Values and, when asked for, their derivatives.
type ValuesAndDerivatives<'py> = (Bound<'py, PyArray1<f64>>, Option<Bound<'py, PyArray1<f64>>>);

fn executor(n_threads: Option<usize>) -> PyResult<Executor> {
    Executor::new(n_threads).map_err(to_py)
}

fn parse_stage(stage: &str) -> PyResult<Stage> {
    match stage {
        "stance" => Ok(Stage::Stance),
        "return" => Ok(Stage::Return),
        other => Err(to_py(slip_core::Error::InvalidOption {
            name: "stage",
            value: other.to_owned(),
            allowed: "'stance', 'return'",
        })),
    }
}

/// Runs a one-point batch on the calling thread (no GIL release: it takes microseconds).
fn one_point(
    job: impl FnOnce(&Executor, slip_core::evaluate::Between<'_>) -> Result<(), slip_core::Error>,
) -> PyResult<()> {
    let exec = executor(None)?;
    job(&exec, &mut |work, _| {
        work();
        Ok(())
    })
    .map_err(to_py)
    .pending()
}

/// One step as a tuple (status, v, delta, v_lo, delta_lo, sweep, ddelta, dsweep).
type StepTuple = (i8, f64, f64, f64, f64, f64, f64, f64);

/// One exact step: status, next state, liftoff fields, times, and optional derivatives.
type ExactTuple = (
    i8,
    [f64; 4],
    [f64; 3],
    [f64; 2],
    u64,
    Option<Vec<f64>>,
    Option<Vec<f64>>,
);

fn stance_options(rtol: f64, atol: f64, max_steps: usize, method: &str) -> PyResult<StanceOptions> {
    let method = match method {
        "dop853" => Method::Dop853,
        "dopri5" => Method::Dopri5,
        other => {
            return Err(to_py(slip_core::Error::InvalidOption {
                name: "method",
                value: other.to_owned(),
                allowed: "'dop853', 'dopri5'",
            }));
        }
    };
    let defaults = StanceOptions::default();
    Ok(StanceOptions {
        tol: Tolerances { rtol, atol },
        limits: Limits {
            max_steps,
            ..defaults.limits
        },
        method,
        ..defaults
    })
}

fn fixed_point_model(
    stance: &str,
    rtol: f64,
    atol: f64,
    max_steps: usize,
    method: &str,
) -> PyResult<FixedPointModel> {
    match stance {
        "gravity-free" => Ok(FixedPointModel::GravityFree),
        "gravity" => {
            let opts = stance_options(rtol, atol, max_steps, method)?;
            slip_core::evaluate::check_stance_options(&opts).map_err(to_py)?;
            Ok(FixedPointModel::Gravity(opts))
        }
        other => Err(to_py(slip_core::Error::InvalidOption {
            name: "stance",
            value: other.to_owned(),
            allowed: "'gravity-free', 'gravity'",
        })),
    }
}

/// How the branches of a diagram or sheet are followed and sampled (the gap's grid is the
/// core's default).
fn continuation_settings(
    step: f64,
    max_points: usize,
    grid: usize,
    seeds: usize,
    gap_samples: usize,
) -> (Settings, Sampling) {
    let settings = Settings {
        step,
        max_points,
        grid,
    };
    let sampling = Sampling {
        seeds,
        gap_samples,
        ..Sampling::default()
    };
    (settings, sampling)
}

/// Allocates the output columns of a map batch of `n` points as numpy arrays, lets `fill` write
/// them (with the GIL released by the caller's helper) and returns them by name.
fn map_columns<'py>(
    py: Python<'py>,
    n: usize,
    derivative: bool,
    fill: impl FnOnce(&mut StepColumns<'_>) -> PyResult<()>,
) -> PyResult<Bound<'py, PyDict>> {
    let status = PyArray1::<i8>::zeros(py, n, false);
    let names = ["v", "delta", "v_lo", "delta_lo", "sweep"];
    let floats: Vec<_> = names.iter().map(|_| zeros(py, n)).collect();
    let derivs: Vec<_> = if derivative {
        vec![zeros(py, n), zeros(py, n)]
    } else {
        Vec::new()
    };
    {
        let mut st = status.readwrite();
        let mut fl: Vec<_> = floats.iter().map(|a| a.readwrite()).collect();
        let mut de: Vec<_> = derivs.iter().map(|a| a.readwrite()).collect();
        let fl: Vec<&mut [f64]> = fl
            .iter_mut()
            .map(|g| g.as_slice_mut())
            .collect::<Result<_, _>>()?;
        let [v_next, delta_next, v_lo, delta_lo, sweep]: [&mut [f64]; 5] = fl
            .try_into()
            .map_err(|_| PyValueError::new_err("internal: five output columns expected"))?;
        let mut de = de
            .iter_mut()
            .map(|g| g.as_slice_mut())
            .collect::<Result<Vec<_>, _>>()?
            .into_iter();
        let mut cols = StepColumns {
            status: st.as_slice_mut()?,
            v: v_next,
            delta: delta_next,
            v_lo,
            delta_lo,
            sweep,
            ddelta: de.next(),
            dsweep: de.next(),
        };
        fill(&mut cols)?;
    }
    let dict = PyDict::new(py);
    dict.set_item("status", status)?;
    for (name, arr) in names.iter().zip(floats) {
        dict.set_item(*name, arr)?;
    }
    for (name, arr) in ["ddelta", "dsweep"].iter().zip(derivs) {
        dict.set_item(*name, arr)?;
    }
    Ok(dict)
}

/// A fresh zeroed float64 array of length `n`.
fn zeros<'py>(py: Python<'py>, n: usize) -> Bound<'py, PyArray1<f64>> {
    PyArray1::zeros(py, n, false)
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
        let hopper = Hopper::new(spring.law.clone(), params);
        raise_pending()?;
        Ok(Self {
            hopper: hopper.map_err(to_py)?,
        })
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
        let exec = self.executor(n_threads)?;
        let values = zeros(py, v.len());
        let derivs = derivative.then(|| zeros(py, v.len()));
        {
            let mut vals = values.readwrite();
            let mut ders = derivs.as_ref().map(|d| d.readwrite());
            let vals = vals.as_slice_mut()?;
            let ders = match ders.as_mut() {
                Some(d) => Some(d.as_slice_mut()?),
                None => None,
            };
            run_detached(
                py,
                progress.as_ref(),
                |between| for_law!(self.hopper, h => evaluate::sweep_batch(h, v, delta, &exec, vals, ders, between)),
            )?;
        }
        Ok((values, derivs))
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
        let exec = self.executor(n_threads)?;
        let out = zeros(py, v.len());
        {
            let mut guard = out.readwrite();
            let slice = guard.as_slice_mut()?;
            run_detached(
                py,
                progress.as_ref(),
                |between| for_law!(self.hopper, h => evaluate::turning_point_batch(h, v, delta, &exec, slice, between)),
            )?;
        }
        Ok(out)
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
        let stage = parse_stage(stage)?;
        let (v, delta) = (v.as_slice()?, delta.as_slice()?);
        let exec = self.executor(n_threads)?;
        map_columns(py, v.len(), derivative, |cols| {
            run_detached(
                py,
                progress.as_ref(),
                |between| for_law!(self.hopper, h => evaluate::gravity_free_batch(h, stage, v, delta, &exec, cols, between)),
            )
        })
    }

    /// The exact stance or return map (gravity in stance) as a dict of 1-D arrays: status, v,
    /// delta, theta, omega (empty for d = 0), v_lo, delta_lo, sweep, t_stance, t_flight, and on
    /// request jacobian (n·D·D, row-major) and dliftoff (n·3·D). Integrator bounds give status
    /// NO_LIFTOFF.
    #[pyo3(signature = (stage, v, delta, theta, omega, derivative, rtol, atol, max_steps, method, n_threads=None, progress=None))]
    #[allow(clippy::too_many_arguments)]
    fn exact<'py>(
        &self,
        py: Python<'py>,
        stage: &str,
        v: PyReadonlyArray1<'py, f64>,
        delta: PyReadonlyArray1<'py, f64>,
        theta: Option<PyReadonlyArray1<'py, f64>>,
        omega: Option<PyReadonlyArray1<'py, f64>>,
        derivative: bool,
        rtol: f64,
        atol: f64,
        max_steps: usize,
        method: &str,
        n_threads: Option<usize>,
        progress: Option<Bound<'py, PyAny>>,
    ) -> PyResult<Bound<'py, PyDict>> {
        let stage = parse_stage(stage)?;
        let opts = stance_options(rtol, atol, max_steps, method)?;
        let inputs = ExactInputs {
            v: v.as_slice()?,
            delta: delta.as_slice()?,
            theta: theta.as_ref().map(|a| a.as_slice()).transpose()?,
            omega: omega.as_ref().map(|a| a.as_slice()).transpose()?,
        };
        let exec = self.executor(n_threads)?;
        let n = inputs.v.len();
        let dim = state_dimension(&self.hopper);
        let pitch_n = if dim == 4 { n } else { 0 };
        let status = PyArray1::<i8>::zeros(py, n, false);
        let evaluations = PyArray1::<u64>::zeros(py, n, false);
        let sizes = [n, n, pitch_n, pitch_n, n, n, n, n, n];
        let names = [
            "v", "delta", "theta", "omega", "v_lo", "delta_lo", "sweep", "t_stance", "t_flight",
        ];
        let floats: Vec<_> = sizes.iter().map(|&k| zeros(py, k)).collect();
        let derivs: Vec<_> = if derivative {
            vec![zeros(py, n * dim * dim), zeros(py, n * 3 * dim)]
        } else {
            Vec::new()
        };
        {
            let mut st = status.readwrite();
            let mut ev = evaluations.readwrite();
            let mut fl: Vec<_> = floats.iter().map(|a| a.readwrite()).collect();
            let mut de: Vec<_> = derivs.iter().map(|a| a.readwrite()).collect();
            let fl: Vec<&mut [f64]> = fl
                .iter_mut()
                .map(|g| g.as_slice_mut())
                .collect::<Result<_, _>>()?;
            let [v1, d1, t1, o1, vlo, dlo, sw, ts, tf]: [&mut [f64]; 9] = fl
                .try_into()
                .map_err(|_| PyValueError::new_err("internal: nine output columns expected"))?;
            let mut de = de
                .iter_mut()
                .map(|g| g.as_slice_mut())
                .collect::<Result<Vec<_>, _>>()?
                .into_iter();
            let mut cols = ExactColumns {
                status: st.as_slice_mut()?,
                next: [v1, d1, t1, o1],
                liftoff: [vlo, dlo, sw],
                times: [ts, tf],
                evaluations: ev.as_slice_mut()?,
                jacobian: de.next(),
                dliftoff: de.next(),
            };
            run_detached(py, progress.as_ref(), |between| {
                for_law!(self.hopper, h => exact_batch(
                    h, stage, inputs, &opts, &exec, &mut cols, between
                ))
            })?;
        }
        let dict = PyDict::new(py);
        dict.set_item("status", status)?;
        dict.set_item("evaluations", evaluations)?;
        for (name, arr) in names.iter().zip(floats) {
            dict.set_item(*name, arr)?;
        }
        for (name, arr) in ["jacobian", "dliftoff"].iter().zip(derivs) {
            dict.set_item(*name, arr)?;
        }
        dict.set_item("dim", dim)?;
        Ok(dict)
    }

    /// One exact step, without numpy: (status, (v, delta, theta, omega), (v_lo, delta_lo, sweep),
    /// (t_stance, t_flight), evaluations, jacobian or None, dliftoff or None), flat row-major
    /// derivatives.
    /// The integrator's bounds raise `IntegrationError` instead of returning NO_LIFTOFF.
    #[pyo3(signature = (stage, v, delta, theta, omega, derivative, rtol, atol, max_steps, method))]
    #[allow(clippy::too_many_arguments)]
    fn exact_scalar(
        &self,
        stage: &str,
        v: f64,
        delta: f64,
        theta: Option<f64>,
        omega: Option<f64>,
        derivative: bool,
        rtol: f64,
        atol: f64,
        max_steps: usize,
        method: &str,
    ) -> PyResult<ExactTuple> {
        let stage = parse_stage(stage)?;
        let opts = stance_options(rtol, atol, max_steps, method)?;
        let (th, om) = (theta.map(|x| [x]), omega.map(|x| [x]));
        let inputs = ExactInputs {
            v: &[v],
            delta: &[delta],
            theta: th.as_ref().map(|a| &a[..]),
            omega: om.as_ref().map(|a| &a[..]),
        };
        // The same checks as a batch, then the point itself (keeping the integrator's error).
        check_exact(&self.hopper, &inputs, &opts).map_err(to_py)?;
        let dim = state_dimension(&self.hopper);
        let r = for_law!(self.hopper, h => exact_point(h, stage, &inputs, 0, derivative, &opts));
        raise_pending()?;
        if r.status == slip_core::Status::NoLiftoff.code() {
            let why = r.error.map_or_else(
                || "the stance did not end within its time bound".to_owned(),
                |e| e.to_string(),
            );
            return Err(IntegrationError::new_err(format!(
                "no liftoff from v = {v}, delta = {delta}: {why}"
            )));
        }
        let jac = derivative.then(|| r.jacobian[..dim * dim].to_vec());
        let dlift = derivative.then(|| r.dliftoff[..3 * dim].to_vec());
        Ok((
            r.status,
            r.next,
            r.liftoff,
            r.times,
            r.evaluations,
            jac,
            dlift,
        ))
    }

    /// A simulated run as a dict: status (int), samples and events (dicts of 1-D arrays: t,
    /// stride, phase, x, y, theta, vx, vy, omega, foot) and touchdowns (v, delta, theta, omega).
    #[pyo3(signature = (stance, v, delta, theta, omega, strides, points, rtol, atol, max_steps, method))]
    #[allow(clippy::too_many_arguments)]
    fn simulate<'py>(
        &self,
        py: Python<'py>,
        stance: &str,
        v: f64,
        delta: f64,
        theta: f64,
        omega: f64,
        strides: usize,
        points: usize,
        rtol: f64,
        atol: f64,
        max_steps: usize,
        method: &str,
    ) -> PyResult<Bound<'py, PyDict>> {
        let model = match stance {
            "gravity" => StanceModel::Gravity,
            "gravity-free" => StanceModel::GravityFree,
            other => {
                return Err(to_py(slip_core::Error::InvalidOption {
                    name: "stance",
                    value: other.to_owned(),
                    allowed: "'gravity-free', 'gravity'",
                }));
            }
        };
        let opts = stance_options(rtol, atol, max_steps, method)?;
        let td = Touchdown {
            v,
            delta,
            theta,
            omega,
        };
        let run = py
            .detach(
                || for_law!(self.hopper, h => simulate::run(h, td, strides, model, &opts, points)),
            )
            .map_err(to_py)
            .pending()?;
        let columns = |xs: &[Sample]| -> PyResult<Bound<'py, PyDict>> {
            let d = PyDict::new(py);
            d.set_item("t", PyArray1::from_iter(py, xs.iter().map(|s| s.t)))?;
            d.set_item(
                "stride",
                PyArray1::from_iter(py, xs.iter().map(|s| s.stride)),
            )?;
            d.set_item(
                "phase",
                PyArray1::from_iter(py, xs.iter().map(|s| s.phase as u8)),
            )?;
            for (k, name) in ["x", "y", "theta", "vx", "vy", "omega"].iter().enumerate() {
                d.set_item(
                    *name,
                    PyArray1::from_iter(py, xs.iter().map(|s| s.state[k])),
                )?;
            }
            d.set_item("foot", PyArray1::from_iter(py, xs.iter().map(|s| s.foot)))?;
            Ok(d)
        };
        let out = PyDict::new(py);
        out.set_item("status", run.status.code())?;
        out.set_item("samples", columns(&run.samples)?)?;
        out.set_item("events", columns(&run.events)?)?;
        let tds = PyDict::new(py);
        let t = &run.touchdowns;
        tds.set_item("v", PyArray1::from_iter(py, t.iter().map(|x| x.v)))?;
        tds.set_item("delta", PyArray1::from_iter(py, t.iter().map(|x| x.delta)))?;
        tds.set_item("theta", PyArray1::from_iter(py, t.iter().map(|x| x.theta)))?;
        tds.set_item("omega", PyArray1::from_iter(py, t.iter().map(|x| x.omega)))?;
        out.set_item("touchdowns", tds)?;
        Ok(out)
    }

    /// The period-1 fixed points at speed `v` as (delta, multiplier) lists, increasing δ̄.
    #[pyo3(signature = (v, stance, grid, rtol, atol, max_steps, method))]
    #[allow(clippy::too_many_arguments)]
    fn fixed_points(
        &self,
        py: Python<'_>,
        v: f64,
        stance: &str,
        grid: usize,
        rtol: f64,
        atol: f64,
        max_steps: usize,
        method: &str,
    ) -> PyResult<(Vec<f64>, Vec<f64>)> {
        let model = fixed_point_model(stance, rtol, atol, max_steps, method)?;
        let fps = py
            .detach(|| for_law!(self.hopper, h => fixed_points::fixed_points(h, v, &model, grid)))
            .map_err(to_py)
            .pending()?;
        Ok(fps.iter().map(|f| (f.delta, f.multiplier)).unzip())
    }

    /// The pitching body's orbits of least period `period` on a level (`level` "v" or
    /// "energy", at `value`), searched from `rates` pitch rates per point-mass orbit and the
    /// `guesses` (δ, θ, θ̇); see `slip_core::pitch_gaits`. `progress(total)` returns the
    /// callback that is then called with the number of starts done (or None).
    #[pyo3(signature = (level, value, period, rates, guesses, scan, rtol, atol, max_steps, method, n_threads=None, progress=None))]
    #[allow(clippy::too_many_arguments)]
    fn pitch_orbits(
        &self,
        py: Python<'_>,
        level: &str,
        value: f64,
        period: usize,
        rates: usize,
        guesses: Vec<[f64; 3]>,
        scan: Option<(usize, usize)>,
        rtol: f64,
        atol: f64,
        max_steps: usize,
        method: &str,
        n_threads: Option<usize>,
        progress: Option<Bound<'_, PyAny>>,
    ) -> PyResult<Vec<OrbitTuple>> {
        let exec = self.executor(n_threads)?;
        let level = match level {
            "v" => Level::Speed(value),
            "energy" => Level::Energy(value),
            other => {
                return Err(to_py(slip_core::Error::InvalidOption {
                    name: "level",
                    value: other.to_owned(),
                    allowed: "'v', 'energy'",
                }));
            }
        };
        let opts = stance_options(rtol, atol, max_steps, method)?;
        slip_core::evaluate::check_stance_options(&opts).map_err(to_py)?;
        let scan = scan.map(|(deltas, turns)| Scan { deltas, turns });
        let search = Search {
            rates,
            guesses,
            scan,
        };
        let mut starts = py
            .detach(|| for_law!(self.hopper, h => pitch_gaits::starts(h, level, period, &opts, &search)))
            .map_err(to_py).pending()?;
        // `progress(total, unit)` makes each phase's callback once its total is known.
        let bar = |total: usize, unit: &str| -> PyResult<Option<Bound<'_, PyAny>>> {
            Ok(match &progress {
                Some(make) => Some(make.call1((total, unit))?).filter(|cb| !cb.is_none()),
                None => None,
            })
        };
        if let Some(scan) = scan.filter(|_| period == 1) {
            let callback = bar(pitch_symmetric::scan_rows(level, &scan), "row")?;
            let mut symmetric = Vec::new();
            run_detached(py, callback.as_ref(), |between| {
                symmetric = for_law!(self.hopper, h => pitch_symmetric::symmetric_starts(h, level, &opts, &scan, &exec, between))?;
                Ok(())
            })?;
            symmetric.append(&mut starts);
            starts = symmetric;
        }
        let callback = bar(starts.len(), "start")?;
        let mut found = Vec::new();
        run_detached(py, callback.as_ref(), |between| {
            found = for_law!(self.hopper, h => pitch_gaits::pitch_orbits_from(h, level, period, &opts, &starts, &exec, between))?;
            Ok(())
        })?;
        Ok(found.iter().map(orbit_tuple).collect())
    }

    /// The total mechanical energy at a touchdown (v, θ, θ̇), the potential from the ground.
    fn touchdown_energy(&self, v: f64, theta: f64, omega: f64) -> f64 {
        let td = Touchdown {
            v,
            delta: 0.0,
            theta,
            omega,
        };
        for_law!(self.hopper, h => pitch_gaits::energy(h, &td))
    }

    /// The touchdown speed at energy `energy` with pitch state (θ, θ̇), or None where the energy
    /// does not reach the touchdown.
    fn touchdown_speed(&self, energy: f64, theta: f64, omega: f64) -> Option<f64> {
        for_law!(self.hopper, h => pitch_gaits::speed_at(h, energy, theta, omega))
    }

    /// The orbits of least period `period` at speed `v`: (points, multiplier) pairs.
    #[pyo3(signature = (v, period, stance, grid, rtol, atol, max_steps, method))]
    #[allow(clippy::too_many_arguments)]
    fn periodic_orbits(
        &self,
        py: Python<'_>,
        v: f64,
        period: usize,
        stance: &str,
        grid: usize,
        rtol: f64,
        atol: f64,
        max_steps: usize,
        method: &str,
    ) -> PyResult<Vec<(Vec<f64>, f64)>> {
        let model = fixed_point_model(stance, rtol, atol, max_steps, method)?;
        let orbits = py
            .detach(|| {
                for_law!(self.hopper, h => fixed_points::periodic_orbits(h, v, &model, period, grid))
            })
            .map_err(to_py).pending()?;
        Ok(orbits
            .into_iter()
            .map(|o| (o.points, o.multiplier))
            .collect())
    }

    /// The branch of fixed points through `delta` at parameter value `at`, over `range`.
    #[pyo3(signature = (parameter, v, range, at, delta, step, max_points, stance, grid, rtol, atol, max_steps, method))]
    #[allow(clippy::too_many_arguments)]
    fn branch(
        &self,
        py: Python<'_>,
        parameter: &str,
        v: f64,
        range: (f64, f64),
        at: f64,
        delta: f64,
        step: f64,
        max_points: usize,
        stance: &str,
        grid: usize,
        rtol: f64,
        atol: f64,
        max_steps: usize,
        method: &str,
    ) -> PyResult<BranchTuple> {
        let model = fixed_point_model(stance, rtol, atol, max_steps, method)?;
        let parameter = Parameter::parse(parameter);
        let settings = Settings {
            step,
            max_points,
            grid,
        };
        let b = py
            .detach(|| {
                for_law!(self.hopper, h => continuation::branch(
                    h, v, &parameter, &model, range, at, delta, &settings
                ))
            })
            .map_err(to_py)
            .pending()?;
        Ok(branch_tuple(&b))
    }

    /// The branch of pitching gaits through the one near `start` (δ, θ, θ̇) at `at`, over
    /// `range` of `parameter` ("v", "energy", or a hopper parameter at speed `v`).
    #[pyo3(signature = (parameter, v, range, at, start, step, max_points, rtol, atol, max_steps, method))]
    #[allow(clippy::too_many_arguments)]
    fn pitch_branch(
        &self,
        py: Python<'_>,
        parameter: &str,
        v: f64,
        range: (f64, f64),
        at: f64,
        start: [f64; 3],
        step: f64,
        max_points: usize,
        rtol: f64,
        atol: f64,
        max_steps: usize,
        method: &str,
    ) -> PyResult<PitchBranchTuple> {
        let opts = stance_options(rtol, atol, max_steps, method)?;
        slip_core::evaluate::check_stance_options(&opts).map_err(to_py)?;
        let parameter = match parameter {
            "v" => PitchParameter::Speed,
            "energy" => PitchParameter::Energy,
            other => PitchParameter::Hopper(Parameter::parse(other)),
        };
        let settings = Settings {
            step,
            max_points,
            ..Settings::default()
        };
        let mut found = None;
        run_detached(py, None, |between| {
            found = Some(for_law!(self.hopper, h => pitch_branches::pitch_branch(
                h, &parameter, v, start, at, range, &opts, &settings, between
            ))?);
            Ok(())
        })?;
        Ok(found.as_ref().map(pitch_branch_tuple).unwrap_or_default())
    }

    /// The bifurcation diagram of period-1 gaits over `range` of `parameter`.
    #[pyo3(signature = (parameter, v, range, step, max_points, seeds, gap_samples, stance, grid, rtol, atol, max_steps, method, n_threads=None, progress=None))]
    #[allow(clippy::too_many_arguments)]
    fn bifurcation_diagram<'py>(
        &self,
        py: Python<'py>,
        parameter: &str,
        v: f64,
        range: (f64, f64),
        step: f64,
        max_points: usize,
        seeds: usize,
        gap_samples: usize,
        stance: &str,
        grid: usize,
        rtol: f64,
        atol: f64,
        max_steps: usize,
        method: &str,
        n_threads: Option<usize>,
        progress: Option<Bound<'py, PyAny>>,
    ) -> PyResult<DiagramTuple> {
        let model = fixed_point_model(stance, rtol, atol, max_steps, method)?;
        let parameter = Parameter::parse(parameter);
        let (settings, sampling) =
            continuation_settings(step, max_points, grid, seeds, gap_samples);
        let exec = self.executor(n_threads)?;
        let mut out = None;
        run_detached(py, progress.as_ref(), |between| {
            out = Some(for_law!(self.hopper, h => continuation::diagram(
                h, v, &parameter, &model, range, &settings, &sampling, &exec, between
            ))?);
            Ok(())
        })?;
        Ok(out.as_ref().map(diagram_tuple).unwrap_or_default())
    }

    /// A two-parameter sheet: one bifurcation diagram in `parameter` per value of g.
    #[pyo3(signature = (parameter, v, range, g_values, step, max_points, seeds, gap_samples, stance, grid, rtol, atol, max_steps, method, n_threads=None, progress=None))]
    #[allow(clippy::too_many_arguments)]
    fn sheet<'py>(
        &self,
        py: Python<'py>,
        parameter: &str,
        v: f64,
        range: (f64, f64),
        g_values: Vec<f64>,
        step: f64,
        max_points: usize,
        seeds: usize,
        gap_samples: usize,
        stance: &str,
        grid: usize,
        rtol: f64,
        atol: f64,
        max_steps: usize,
        method: &str,
        n_threads: Option<usize>,
        progress: Option<Bound<'py, PyAny>>,
    ) -> PyResult<Vec<DiagramTuple>> {
        let model = fixed_point_model(stance, rtol, atol, max_steps, method)?;
        let parameter = Parameter::parse(parameter);
        let (settings, sampling) =
            continuation_settings(step, max_points, grid, seeds, gap_samples);
        let exec = self.executor(n_threads)?;
        let mut out = Vec::new();
        run_detached(py, progress.as_ref(), |between| {
            out = for_law!(self.hopper, h => continuation::sheet(
                h, v, &parameter, &model, range, &g_values, &settings, &sampling, &exec, between
            ))?;
            Ok(())
        })?;
        Ok(out.iter().map(diagram_tuple).collect())
    }

    /// The saddle-node speed in [v_lo, v_hi], or None.
    #[pyo3(signature = (v_lo, v_hi, scan, stance, grid, rtol, atol, max_steps, method))]
    #[allow(clippy::too_many_arguments)]
    fn saddle_node_speed(
        &self,
        py: Python<'_>,
        v_lo: f64,
        v_hi: f64,
        scan: usize,
        stance: &str,
        grid: usize,
        rtol: f64,
        atol: f64,
        max_steps: usize,
        method: &str,
    ) -> PyResult<Option<f64>> {
        let model = fixed_point_model(stance, rtol, atol, max_steps, method)?;
        self.speed(py, Speed::SaddleNode, &model, (v_lo, v_hi, scan, grid))
    }

    /// The gap's onset speed in [v_lo, v_hi], or None.
    #[pyo3(signature = (v_lo, v_hi, scan, stance, grid, rtol, atol, max_steps, method))]
    #[allow(clippy::too_many_arguments)]
    fn gap_onset_speed(
        &self,
        py: Python<'_>,
        v_lo: f64,
        v_hi: f64,
        scan: usize,
        stance: &str,
        grid: usize,
        rtol: f64,
        atol: f64,
        max_steps: usize,
        method: &str,
    ) -> PyResult<Option<f64>> {
        let model = fixed_point_model(stance, rtol, atol, max_steps, method)?;
        self.speed(py, Speed::GapOnset, &model, (v_lo, v_hi, scan, grid))
    }

    /// Lyapunov exponents (3.1)–(3.2) at every (v[i], delta0[i]): (exponent, iterations,
    /// status) arrays.
    #[pyo3(signature = (v, delta0, n_max, tol, full, stance, rtol, atol, max_steps, method, n_threads=None, progress=None))]
    #[allow(clippy::too_many_arguments)]
    fn lyapunov<'py>(
        &self,
        py: Python<'py>,
        v: PyReadonlyArray1<'py, f64>,
        delta0: PyReadonlyArray1<'py, f64>,
        n_max: usize,
        tol: f64,
        full: bool,
        stance: &str,
        rtol: f64,
        atol: f64,
        max_steps: usize,
        method: &str,
        n_threads: Option<usize>,
        progress: Option<Bound<'py, PyAny>>,
    ) -> PyResult<LyapunovArrays<'py>> {
        let model = fixed_point_model(stance, rtol, atol, max_steps, method)?;
        let rule = LyapunovRule { n_max, tol, full };
        let (v, delta0) = (v.as_slice()?, delta0.as_slice()?);
        let exec = self.executor(n_threads)?;
        let mut out = vec![Exponent::default(); v.len()];
        run_detached(py, progress.as_ref(), |between| {
            for_law!(self.hopper, h => lyapunov::exponents(
                h, v, delta0, &model, &rule, &exec, &mut out, between
            ))
        })?;
        Ok((
            PyArray1::from_iter(py, out.iter().map(|e| e.exponent)),
            PyArray1::from_iter(py, out.iter().map(|e| e.iterations as u64)),
            PyArray1::from_iter(py, out.iter().map(|e| e.status.code())),
        ))
    }

    /// Orbit-diagram points: `keep` per speed after `transient` strides (row-major), and a
    /// status per speed.
    #[pyo3(signature = (v, delta0, transient, keep, stance, rtol, atol, max_steps, method, n_threads=None, progress=None))]
    #[allow(clippy::too_many_arguments)]
    fn orbit_diagram<'py>(
        &self,
        py: Python<'py>,
        v: PyReadonlyArray1<'py, f64>,
        delta0: PyReadonlyArray1<'py, f64>,
        transient: usize,
        keep: usize,
        stance: &str,
        rtol: f64,
        atol: f64,
        max_steps: usize,
        method: &str,
        n_threads: Option<usize>,
        progress: Option<Bound<'py, PyAny>>,
    ) -> PyResult<OrbitArrays<'py>> {
        let model = fixed_point_model(stance, rtol, atol, max_steps, method)?;
        let sampling = orbit_diagram::Sampling { transient, keep };
        let (v, delta0) = (v.as_slice()?, delta0.as_slice()?);
        let exec = self.executor(n_threads)?;
        orbit_diagram::check_size(v.len(), &sampling).map_err(to_py)?;
        let mut points = vec![f64::NAN; v.len() * keep];
        let mut status = vec![slip_core::Status::NanInput; v.len()];
        run_detached(py, progress.as_ref(), |between| {
            for_law!(self.hopper, h => orbit_diagram::orbits(
                h, v, delta0, &model, &sampling, &exec, &mut points, &mut status, between
            ))
        })?;
        Ok((
            PyArray1::from_vec(py, points),
            PyArray1::from_iter(py, status.iter().map(|s| s.code())),
        ))
    }

    /// Fates of the starts (v[i], delta0[i]): (period, status, strides, delta) arrays.
    #[pyo3(signature = (v, delta0, n_max, k_max, tol, stance, rtol, atol, max_steps, method, n_threads=None, progress=None))]
    #[allow(clippy::too_many_arguments)]
    fn basins<'py>(
        &self,
        py: Python<'py>,
        v: PyReadonlyArray1<'py, f64>,
        delta0: PyReadonlyArray1<'py, f64>,
        n_max: usize,
        k_max: usize,
        tol: f64,
        stance: &str,
        rtol: f64,
        atol: f64,
        max_steps: usize,
        method: &str,
        n_threads: Option<usize>,
        progress: Option<Bound<'py, PyAny>>,
    ) -> PyResult<FateArrays<'py>> {
        let model = fixed_point_model(stance, rtol, atol, max_steps, method)?;
        let how = Settling { n_max, k_max, tol };
        let (v, delta0) = (v.as_slice()?, delta0.as_slice()?);
        let exec = self.executor(n_threads)?;
        let mut out = vec![Fate::default(); v.len()];
        run_detached(
            py,
            progress.as_ref(),
            |between| for_law!(self.hopper, h => basins::fates(h, v, delta0, &model, &how, &exec, &mut out, between)),
        )?;
        Ok((
            PyArray1::from_iter(py, out.iter().map(|f| f.period)),
            PyArray1::from_iter(py, out.iter().map(|f| f.status.code())),
            PyArray1::from_iter(py, out.iter().map(|f| f.strides)),
            PyArray1::from_iter(py, out.iter().map(|f| f.delta)),
        ))
    }

    /// Δψ and ∂Δψ/∂δ (NaN unless `derivative`) at one point, without numpy.
    fn sweep_angle_scalar(&self, v: f64, delta: f64, derivative: bool) -> PyResult<(f64, f64)> {
        let (mut x, mut dx) = ([f64::NAN], [f64::NAN]);
        let dx_out = derivative.then_some(&mut dx[..]);
        one_point(
            |exec, between| for_law!(self.hopper, h => evaluate::sweep_batch(h, &[v], &[delta], exec, &mut x, dx_out, between)),
        )?;
        Ok((x[0], dx[0]))
    }

    /// ζ_b at one point, without numpy.
    fn turning_point_scalar(&self, v: f64, delta: f64) -> PyResult<f64> {
        let mut z = [f64::NAN];
        one_point(
            |exec, between| for_law!(self.hopper, h => evaluate::turning_point_batch(h, &[v], &[delta], exec, &mut z, between)),
        )?;
        Ok(z[0])
    }

    /// One gravity-free step as (status, v, delta, v_lo, delta_lo, sweep, ddelta, dsweep).
    fn gravity_free_scalar(
        &self,
        stage: &str,
        v: f64,
        delta: f64,
        derivative: bool,
    ) -> PyResult<StepTuple> {
        let stage = parse_stage(stage)?;
        let mut c = [[f64::NAN]; 7];
        let mut status = [0i8];
        let [cv, cd, clo, cdlo, csw, cdd, cds] = &mut c;
        let mut cols = StepColumns {
            status: &mut status,
            v: cv,
            delta: cd,
            v_lo: clo,
            delta_lo: cdlo,
            sweep: csw,
            ddelta: derivative.then_some(&mut cdd[..]),
            dsweep: derivative.then_some(&mut cds[..]),
        };
        one_point(|exec, between| {
            for_law!(self.hopper, h => evaluate::gravity_free_batch(
                h, stage, &[v], &[delta], exec, &mut cols, between
            ))
        })?;
        Ok((
            status[0], c[0][0], c[1][0], c[2][0], c[3][0], c[4][0], c[5][0], c[6][0],
        ))
    }
}

/// Which critical speed a search finds.
#[derive(Clone, Copy)]
enum Speed {
    SaddleNode,
    GapOnset,
}

impl PyHopper {
    /// The batch executor: `n_threads` threads, or the calling thread alone for a law of Python
    /// functions. Those hold the GIL for every evaluation, so other threads gain nothing, and
    /// each call from a thread Python does not know sets up and tears down a thread state.
    fn executor(&self, n_threads: Option<usize>) -> PyResult<Executor> {
        match self.hopper.spring() {
            SpringLaw::Callable(_) => executor(Some(1)),
            _ => executor(n_threads),
        }
    }

    /// A critical-speed search in the core, with the GIL released.
    fn speed(
        &self,
        py: Python<'_>,
        which: Speed,
        model: &FixedPointModel,
        (v_lo, v_hi, scan, grid): (f64, f64, usize, usize),
    ) -> PyResult<Option<f64>> {
        py.detach(|| {
            for_law!(self.hopper, h => match which {
                Speed::SaddleNode => fixed_points::saddle_node_speed(h, model, v_lo, v_hi, scan, grid),
                Speed::GapOnset => fixed_points::gap_onset_speed(h, model, v_lo, v_hi, scan, grid),
            })
        })
        .map_err(to_py).pending()
    }
}
