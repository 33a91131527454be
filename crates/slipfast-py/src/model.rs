//! Spring laws and hoppers as immutable Python objects.

use crate::branches::{BranchTuple, DiagramTuple, branch_tuple, diagram_tuple};
use crate::callable::{PyPotential, scoped};
use crate::errors::{IntegrationError, to_py};
use crate::gaits::{GaitsTuple, PitchBranchTuple, gaits_tuple, pitch_branch_tuple};
use crate::run::{Work, run_here, run_watched, unpanicked};
use numpy::{Element, PyArray1, PyReadonlyArray1};
use pyo3::prelude::*;
use pyo3::types::PyDict;
use slip_core::analysis::basins::{self, Fate, Settling};
use slip_core::analysis::continuation::{self, Parameter, Sampling, Settings};
use slip_core::analysis::fixed_points::{self, Model as FixedPointModel};
use slip_core::analysis::lyapunov::{self, Exponent, Rule as LyapunovRule};
use slip_core::analysis::orbit_diagram;
use slip_core::analysis::pitch_branches::{self, PitchParameter};
use slip_core::analysis::pitch_gaits::{self, Level, Search};
use slip_core::analysis::pitch_symmetric::{self, Scan};
use slip_core::maps::evaluate::{self, CHUNK, Stage, StepColumns};
use slip_core::maps::exact::{
    EXACT_CHUNK, ExactColumns, ExactInputs, check_exact, exact_batch, exact_point, state_dimension,
};
use slip_core::maps::simulate::{self, Sample, StanceModel};
use slip_core::model::hybrid::StanceOptions;
use slip_core::model::pitch::Touchdown;
use slip_core::numerics::ode::{Limits, Method, Tolerances};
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
        if !(eta0.is_finite() && eta0 > 0.0) {
            return Err(to_py(slip_core::Error::InvalidParameter {
                name: "eta0",
                value: eta0,
                range: "finite and > 0",
            }));
        }
        let eta = eta.as_slice()?;
        let out = scoped(|| {
            let law = self.law.clone().bind(eta0).map_err(to_py)?;
            let mut out = filled_checked(py, eta.len(), f64::NAN)?;
            for (o, &e) in out.iter_mut().zip(eta) {
                let s = eta0 - e;
                *o = match order {
                    0 => law.potential(e, s, eta0),
                    1 => law.dpotential(e, s, eta0),
                    _ => law.d2potential(e, s, eta0),
                };
            }
            Ok(out)
        })?;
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

/// `n` copies of `value` in a vector allocated fallibly (the size comes from the user) and
/// filled a block at a time, with the GIL released, and a check for Ctrl-C after each: touching
/// gigabytes of output takes a while.
fn filled_checked<T: Clone + Send + Sync>(py: Python<'_>, n: usize, value: T) -> PyResult<Vec<T>> {
    const BLOCK: usize = 1 << 20;
    let mut out = slip_core::base::memory::with_capacity(n).map_err(to_py)?;
    while out.len() < n {
        let k = (n - out.len()).min(BLOCK);
        py.detach(|| out.extend(std::iter::repeat_n(value.clone(), k)));
        py.check_signals()?;
    }
    Ok(out)
}

/// A vector as a numpy array, without a copy (numpy's own allocation would panic on failure;
/// the vector's is fallible).
fn column<T: Element>(py: Python<'_>, values: Vec<T>) -> PyResult<Bound<'_, PyArray1<T>>> {
    Ok(PyArray1::from_vec(py, values))
}

/// `f` of each item as a numpy array, allocated fallibly (the item count comes from the user).
fn column_of<'py, T: Element, I>(
    py: Python<'py>,
    items: &[I],
    f: impl Fn(&I) -> T,
) -> PyResult<Bound<'py, PyArray1<T>>> {
    let mut out = slip_core::base::memory::with_capacity(items.len()).map_err(to_py)?;
    out.extend(items.iter().map(f));
    column(py, out)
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
            slip_core::maps::evaluate::check_stance_options(&opts).map_err(to_py)?;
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

/// The output columns of a map batch of `n` points, allocated fallibly.
struct MapColumns {
    status: Vec<i8>,
    floats: [Vec<f64>; 5],
    derivs: Option<[Vec<f64>; 2]>,
}

const MAP_COLUMNS: [&str; 5] = ["v", "delta", "v_lo", "delta_lo", "sweep"];

impl MapColumns {
    fn new(py: Python<'_>, n: usize, derivative: bool) -> PyResult<Self> {
        let f = || filled_checked(py, n, 0.0);
        Ok(Self {
            status: filled_checked(py, n, 0i8)?,
            floats: [f()?, f()?, f()?, f()?, f()?],
            derivs: if derivative { Some([f()?, f()?]) } else { None },
        })
    }

    fn view(&mut self) -> StepColumns<'_> {
        let [v, delta, v_lo, delta_lo, sweep] = &mut self.floats;
        let (ddelta, dsweep) = match &mut self.derivs {
            Some([a, b]) => (Some(&mut a[..]), Some(&mut b[..])),
            None => (None, None),
        };
        StepColumns {
            status: &mut self.status,
            v,
            delta,
            v_lo,
            delta_lo,
            sweep,
            ddelta,
            dsweep,
        }
    }

    fn into_dict(self, py: Python<'_>) -> PyResult<Bound<'_, PyDict>> {
        let dict = PyDict::new(py);
        dict.set_item("status", column(py, self.status)?)?;
        for (name, c) in MAP_COLUMNS.iter().zip(self.floats) {
            dict.set_item(*name, column(py, c)?)?;
        }
        for (name, c) in ["ddelta", "dsweep"]
            .iter()
            .zip(self.derivs.into_iter().flatten())
        {
            dict.set_item(*name, column(py, c)?)?;
        }
        Ok(dict)
    }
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
        let hopper = scoped(|| Hopper::new(spring.law.clone(), params).map_err(to_py))?;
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
        let mut values = filled_checked(py, v.len(), 0.0)?;
        let mut derivs = match derivative {
            true => Some(filled_checked(py, v.len(), 0.0)?),
            false => None,
        };
        self.batch(py, v.len(), CHUNK, n_threads, progress, |exec| {
            for_law!(self.hopper, h => evaluate::sweep_batch(
                h, v, delta, exec, &mut values, derivs.as_deref_mut()
            ))
        })?;
        Ok((
            column(py, values)?,
            derivs.map(|d| column(py, d)).transpose()?,
        ))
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
        let mut out = filled_checked(py, v.len(), 0.0)?;
        self.batch(py, v.len(), CHUNK, n_threads, progress, |exec| {
            for_law!(self.hopper, h => evaluate::turning_point_batch(h, v, delta, exec, &mut out))
        })?;
        column(py, out)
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
        let mut out = MapColumns::new(py, v.len(), derivative)?;
        let mut cols = out.view();
        self.batch(py, v.len(), CHUNK, n_threads, progress, |exec| {
            for_law!(self.hopper, h => evaluate::gravity_free_batch(
                h, stage, v, delta, exec, &mut cols
            ))
        })?;
        out.into_dict(py)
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
        let n = inputs.v.len();
        let dim = state_dimension(&self.hopper);
        let pitch_n = if dim == 4 { n } else { 0 };
        let f = |k: usize| filled_checked(py, k, 0.0);
        let mut status = filled_checked(py, n, 0i8)?;
        let mut evaluations = filled_checked(py, n, 0u64)?;
        let names = [
            "v", "delta", "theta", "omega", "v_lo", "delta_lo", "sweep", "t_stance", "t_flight",
        ];
        let mut next = [f(n)?, f(n)?, f(pitch_n)?, f(pitch_n)?];
        let mut liftoff = [f(n)?, f(n)?, f(n)?];
        let mut times = [f(n)?, f(n)?];
        let mut derivs: Vec<Vec<f64>> = match derivative {
            true => vec![f(n * dim * dim)?, f(n * 3 * dim)?],
            false => Vec::new(),
        };
        {
            let mut de = derivs.iter_mut().map(|d| &mut d[..]);
            let [v1, d1, t1, o1] = &mut next;
            let [vlo, dlo, sw] = &mut liftoff;
            let [ts, tf] = &mut times;
            let mut cols = ExactColumns {
                status: &mut status,
                next: [v1, d1, t1, o1],
                liftoff: [vlo, dlo, sw],
                times: [ts, tf],
                evaluations: &mut evaluations,
                jacobian: de.next(),
                dliftoff: de.next(),
            };
            // A chunk of exact maps takes ~1 ms: a batch of fewer runs on the calling thread.
            self.batch(py, n, EXACT_CHUNK / 8, n_threads, progress, |exec| {
                for_law!(self.hopper, h => exact_batch(h, stage, inputs, &opts, exec, &mut cols))
            })?;
        }
        let dict = PyDict::new(py);
        dict.set_item("status", column(py, status)?)?;
        dict.set_item("evaluations", column(py, evaluations)?)?;
        let floats = next.into_iter().chain(liftoff).chain(times);
        for (name, c) in names.iter().zip(floats) {
            dict.set_item(*name, column(py, c)?)?;
        }
        for (name, c) in ["jacobian", "dliftoff"].iter().zip(derivs) {
            dict.set_item(*name, column(py, c)?)?;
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
        py: Python<'_>,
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
        let r = run_here(py, self.scalar_work(), false, |_| {
            Ok(for_law!(self.hopper, h => exact_point(h, stage, &inputs, 0, derivative, &opts)))
        })?;
        if r.status == slip_core::Status::NoLiftoff.code() {
            let why = r.error.map_or_else(
                || "the stance did not end within its time bound".to_owned(),
                |e| e.to_string(),
            );
            // The exact state: near the ends of the touchdown range every digit matters.
            return Err(IntegrationError::new_err(format!(
                "no liftoff from v = {v:?}, delta = {delta:?}: {why}"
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
        let run = run_watched(
            py,
            self.work(None)?,
            None,
            |exec| for_law!(self.hopper, h => simulate::run(h, td, strides, model, &opts, points, exec.control())),
        )?;
        let columns = |xs: &[Sample]| -> PyResult<Bound<'py, PyDict>> {
            let d = PyDict::new(py);
            d.set_item("t", column_of(py, xs, |s| s.t)?)?;
            d.set_item("stride", column_of(py, xs, |s| s.stride)?)?;
            d.set_item("phase", column_of(py, xs, |s| s.phase as u8)?)?;
            for (k, name) in ["x", "y", "theta", "vx", "vy", "omega"].iter().enumerate() {
                d.set_item(*name, column_of(py, xs, |s| s.state[k])?)?;
            }
            d.set_item("foot", column_of(py, xs, |s| s.foot)?)?;
            Ok(d)
        };
        let out = PyDict::new(py);
        out.set_item("status", run.status.code())?;
        out.set_item("samples", columns(&run.samples)?)?;
        out.set_item("events", columns(&run.events)?)?;
        let tds = PyDict::new(py);
        let t = &run.touchdowns;
        tds.set_item("v", column_of(py, t, |x| x.v)?)?;
        tds.set_item("delta", column_of(py, t, |x| x.delta)?)?;
        tds.set_item("theta", column_of(py, t, |x| x.theta)?)?;
        tds.set_item("omega", column_of(py, t, |x| x.omega)?)?;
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
        let fps = run_watched(
            py,
            self.work(None)?,
            None,
            |exec| for_law!(self.hopper, h => fixed_points::fixed_points(h, v, &model, grid, exec)),
        )?;
        Ok(fps.iter().map(|f| (f.delta, f.multiplier)).unzip())
    }

    /// The pitching body's orbits of least period `period` on a level (`level` "v" or
    /// "energy", at `value`), searched from `rates` pitch rates per point-mass orbit, the
    /// `guesses` (δ, θ, θ̇) and, for period 1, the symmetric `scan`; see
    /// `slip_core::analysis::pitch_gaits`. Each orbit comes with its source and certificate, and the
    /// scan's window with them. `progress(total)` returns the callback that is then called
    /// with the number of starts done (or None).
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
    ) -> PyResult<GaitsTuple> {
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
        slip_core::maps::evaluate::check_stance_options(&opts).map_err(to_py)?;
        let scan = scan.map(|(deltas, turns)| Scan { deltas, turns });
        let search = Search {
            rates,
            guesses,
            scan,
        };
        let mut starts = run_watched(
            py,
            self.work(n_threads)?,
            None,
            |exec| for_law!(self.hopper, h => pitch_gaits::starts(h, level, period, &opts, &search, exec)),
        )?;
        // `progress(total, unit)` makes each phase's callback once its total is known.
        let bar = |total: usize, unit: &str| -> PyResult<Option<Bound<'_, PyAny>>> {
            Ok(match &progress {
                Some(make) => Some(make.call1((total, unit))?).filter(|cb| !cb.is_none()),
                None => None,
            })
        };
        let mut window = None;
        let mut scanned = 0;
        if let Some(scan) = scan.filter(|_| period == 1) {
            let callback = bar(pitch_symmetric::scan_rows(level, &scan), "row")?;
            let mut symmetric = run_watched(
                py,
                self.work(n_threads)?,
                callback.as_ref(),
                |exec| for_law!(self.hopper, h => pitch_symmetric::symmetric_starts(h, level, &opts, &scan, exec)),
            )?;
            window = Some(symmetric.window);
            scanned = symmetric.starts.len();
            symmetric.starts.append(&mut starts);
            starts = symmetric.starts;
        }
        let callback = bar(starts.len(), "start")?;
        let found = run_watched(
            py,
            self.work(n_threads)?,
            callback.as_ref(),
            |exec| for_law!(self.hopper, h => pitch_gaits::sourced_orbits_from(h, level, period, &opts, &starts, scanned, exec)),
        )?;
        let gaits = for_law!(self.hopper, h => pitch_gaits::certify(h, window, found));
        Ok(gaits_tuple(&gaits))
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
        let orbits = run_watched(
            py,
            self.work(None)?,
            None,
            |exec| for_law!(self.hopper, h => fixed_points::periodic_orbits(h, v, &model, period, grid, exec)),
        )?;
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
        let b = run_watched(py, self.work(None)?, None, |exec| {
            for_law!(self.hopper, h => continuation::branch(
                h, v, &parameter, &model, range, at, delta, &settings, exec
            ))
        })?;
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
        slip_core::maps::evaluate::check_stance_options(&opts).map_err(to_py)?;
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
        let found = run_watched(py, self.work(None)?, None, |exec| {
            for_law!(self.hopper, h => pitch_branches::pitch_branch(
                h, &parameter, v, start, at, range, &opts, &settings, exec
            ))
        })?;
        Ok(pitch_branch_tuple(&found))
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
        let out = run_watched(py, self.work(n_threads)?, progress.as_ref(), |exec| {
            for_law!(self.hopper, h => continuation::diagram(
                h, v, &parameter, &model, range, &settings, &sampling, exec
            ))
        })?;
        Ok(diagram_tuple(&out))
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
        let out = run_watched(py, self.work(n_threads)?, progress.as_ref(), |exec| {
            for_law!(self.hopper, h => continuation::sheet(
                h, v, &parameter, &model, range, &g_values, &settings, &sampling, exec
            ))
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
        let mut out = filled_checked(py, v.len(), Exponent::default())?;
        run_watched(py, self.work(n_threads)?, progress.as_ref(), |exec| {
            for_law!(self.hopper, h => lyapunov::exponents(
                h, v, delta0, &model, &rule, exec, &mut out
            ))
        })?;
        Ok((
            column_of(py, &out, |e| e.exponent)?,
            column_of(py, &out, |e| e.iterations as u64)?,
            column_of(py, &out, |e| e.status.code())?,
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
        orbit_diagram::check_size(v.len(), &sampling).map_err(to_py)?;
        let mut points = filled_checked(py, v.len() * keep, f64::NAN)?;
        let mut status = filled_checked(py, v.len(), slip_core::Status::NanInput)?;
        run_watched(py, self.work(n_threads)?, progress.as_ref(), |exec| {
            for_law!(self.hopper, h => orbit_diagram::orbits(
                h, v, delta0, &model, &sampling, exec, &mut points, &mut status
            ))
        })?;
        Ok((column(py, points)?, column_of(py, &status, |s| s.code())?))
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
        let mut out = filled_checked(py, v.len(), Fate::default())?;
        run_watched(
            py,
            self.work(n_threads)?,
            progress.as_ref(),
            |exec| for_law!(self.hopper, h => basins::fates(h, v, delta0, &model, &how, exec, &mut out)),
        )?;
        Ok((
            column_of(py, &out, |f| f.period)?,
            column_of(py, &out, |f| f.status.code())?,
            column_of(py, &out, |f| f.strides)?,
            column_of(py, &out, |f| f.delta)?,
        ))
    }

    /// Δψ and ∂Δψ/∂δ (NaN unless `derivative`) at one point, without numpy.
    fn sweep_angle_scalar(
        &self,
        py: Python<'_>,
        v: f64,
        delta: f64,
        derivative: bool,
    ) -> PyResult<(f64, f64)> {
        let (mut x, mut dx) = ([f64::NAN], [f64::NAN]);
        let dx_out = derivative.then_some(&mut dx[..]);
        run_here(
            py,
            self.scalar_work(),
            false,
            |exec| for_law!(self.hopper, h => evaluate::sweep_batch(h, &[v], &[delta], exec, &mut x, dx_out)),
        )?;
        Ok((x[0], dx[0]))
    }

    /// ζ_b at one point, without numpy.
    fn turning_point_scalar(&self, py: Python<'_>, v: f64, delta: f64) -> PyResult<f64> {
        let mut z = [f64::NAN];
        run_here(
            py,
            self.scalar_work(),
            false,
            |exec| for_law!(self.hopper, h => evaluate::turning_point_batch(h, &[v], &[delta], exec, &mut z)),
        )?;
        Ok(z[0])
    }

    /// One gravity-free step as (status, v, delta, v_lo, delta_lo, sweep, ddelta, dsweep).
    fn gravity_free_scalar(
        &self,
        py: Python<'_>,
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
        run_here(py, self.scalar_work(), false, |exec| {
            for_law!(self.hopper, h => evaluate::gravity_free_batch(
                h, stage, &[v], &[delta], exec, &mut cols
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
    /// Where a call's work runs: on `n_threads` threads, or on one for a law of Python
    /// functions. Those hold the GIL for every evaluation, so other threads gain nothing, and
    /// each call from a thread Python does not know sets up and tears down a thread state.
    fn work(&self, n_threads: Option<usize>) -> PyResult<Work> {
        let exec = Executor::new(n_threads).map_err(to_py)?;
        Ok(match self.hopper.spring() {
            SpringLaw::Callable(_) => Work {
                exec: Executor::inline(),
                python_law: true,
            },
            _ => Work {
                exec,
                python_law: false,
            },
        })
    }

    /// Where one point runs: on the calling thread.
    fn scalar_work(&self) -> Work {
        Work {
            exec: Executor::inline(),
            python_law: matches!(self.hopper.spring(), SpringLaw::Callable(_)),
        }
    }

    /// Runs a batch of `n` points: on the calling thread when it is at most `small` points
    /// (too short to need a watch) and no progress is asked for, else watched.
    fn batch<T: Send>(
        &self,
        py: Python<'_>,
        n: usize,
        small: usize,
        n_threads: Option<usize>,
        progress: Option<Bound<'_, PyAny>>,
        job: impl FnOnce(&Executor) -> Result<T, slip_core::Error> + Send,
    ) -> PyResult<T> {
        let work = self.work(n_threads)?;
        match progress {
            None if n <= small => run_here(py, work, true, job),
            _ => run_watched(py, work, progress.as_ref(), job),
        }
    }

    /// A critical-speed search in the core, watched.
    fn speed(
        &self,
        py: Python<'_>,
        which: Speed,
        model: &FixedPointModel,
        (v_lo, v_hi, scan, grid): (f64, f64, usize, usize),
    ) -> PyResult<Option<f64>> {
        run_watched(py, self.work(None)?, None, |exec| {
            for_law!(self.hopper, h => match which {
                Speed::SaddleNode => fixed_points::saddle_node_speed(h, model, v_lo, v_hi, scan, grid, exec),
                Speed::GapOnset => fixed_points::gap_onset_speed(h, model, v_lo, v_hi, scan, grid, exec),
            })
        })
    }
}
