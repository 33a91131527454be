//! The settings every long call shares (the stance model, the integrator, the threads) as one
//! immutable Python object, checked once when it is made.

use crate::errors::to_py;
use pyo3::prelude::*;
use slip_core::Executor;
use slip_core::analysis::fixed_points::Model as FixedPointModel;
use slip_core::maps::evaluate::check_stance_options;
use slip_core::maps::simulate::StanceModel;
use slip_core::model::hybrid::StanceOptions;
use slip_core::numerics::ode::{Limits, Method, Tolerances};

/// How a call integrates and where it runs: the stance model, the integrator's tolerances, step
/// bound and method, and the threads.
///
/// The names are checked when the options are made, and the integrator's settings too when
/// the stance is integrated ("gravity"): the gravity-free map has no integrator, so its
/// searches and sweeps accept any tolerances. The exact maps and the pitching body's searches
/// integrate whatever the stance says, and the core checks their settings there.
#[pyclass(frozen, module = "slipfast._core", name = "Options")]
pub struct PyOptions {
    stance: StanceModel,
    integrator: StanceOptions,
    n_threads: Option<usize>,
    /// Made here so that a bad thread count is refused with the other settings; each call
    /// gives it a control of its own.
    exec: Executor,
}

#[pymethods]
impl PyOptions {
    #[new]
    #[pyo3(signature = (
        stance = "gravity-free",
        rtol = StanceOptions::default().tol.rtol,
        atol = StanceOptions::default().tol.atol,
        max_steps = StanceOptions::default().limits.max_steps,
        method = "dop853",
        n_threads = None,
    ))]
    fn new(
        stance: &str,
        rtol: f64,
        atol: f64,
        max_steps: usize,
        method: &str,
        n_threads: Option<usize>,
    ) -> PyResult<Self> {
        // In the order the calls checked them one by one: the stance, the method, the
        // integrator's ranges, the threads.
        let stance = parse_stance(stance)?;
        let integrator = stance_options(rtol, atol, max_steps, method)?;
        if stance == StanceModel::Gravity {
            check_stance_options(&integrator).map_err(to_py)?;
        }
        let exec = Executor::new(n_threads).map_err(to_py)?;
        Ok(Self {
            stance,
            integrator,
            n_threads,
            exec,
        })
    }

    /// "gravity-free" or "gravity".
    #[getter]
    fn stance(&self) -> &'static str {
        match self.stance {
            StanceModel::GravityFree => "gravity-free",
            StanceModel::Gravity => "gravity",
        }
    }

    #[getter]
    fn rtol(&self) -> f64 {
        self.integrator.tol.rtol
    }

    #[getter]
    fn atol(&self) -> f64 {
        self.integrator.tol.atol
    }

    #[getter]
    fn max_steps(&self) -> usize {
        self.integrator.limits.max_steps
    }

    /// "dop853" or "dopri5".
    #[getter]
    fn method(&self) -> &'static str {
        match self.integrator.method {
            Method::Dop853 => "dop853",
            Method::Dopri5 => "dopri5",
        }
    }

    #[getter]
    fn n_threads(&self) -> Option<usize> {
        self.n_threads
    }

    fn __repr__(&self) -> String {
        let threads = self.n_threads.map_or("None".to_owned(), |n| n.to_string());
        format!(
            "Options(stance={:?}, rtol={:?}, atol={:?}, max_steps={}, method={:?}, n_threads={threads})",
            self.stance(),
            self.rtol(),
            self.atol(),
            self.max_steps(),
            self.method(),
        )
    }
}

impl PyOptions {
    /// The stance model of a simulation.
    pub fn stance_model(&self) -> StanceModel {
        self.stance
    }

    /// The integrator's settings (checked by the core where it integrates).
    pub fn integrator(&self) -> &StanceOptions {
        &self.integrator
    }

    /// The map whose gaits a search or sweep finds.
    pub fn fixed_point_model(&self) -> FixedPointModel {
        match self.stance {
            StanceModel::GravityFree => FixedPointModel::GravityFree,
            StanceModel::Gravity => FixedPointModel::Gravity(self.integrator),
        }
    }

    /// The threads asked for (rayon's global pool for None).
    pub fn executor(&self) -> Executor {
        self.exec.clone()
    }
}

fn parse_stance(stance: &str) -> PyResult<StanceModel> {
    match stance {
        "gravity-free" => Ok(StanceModel::GravityFree),
        "gravity" => Ok(StanceModel::Gravity),
        other => Err(to_py(slip_core::Error::InvalidOption {
            name: "stance",
            value: other.to_owned(),
            allowed: "'gravity-free', 'gravity'",
        })),
    }
}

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
