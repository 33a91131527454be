//! The hopper as an immutable Python object: its methods, each converting its arguments and
//! delegating to the module of its topic.
//!
//! pyo3 takes one `#[pymethods]` block per class (more need its `multiple-pymethods` feature
//! and another dependency), so every method's Python signature is here, and the work of each
//! in `maps`, `simulate`, `gaits`, `branches`, `sweeps` and `touchdown`.

use crate::branches::{self, BranchTuple, DiagramTuple, PitchBranchTuple, Start};
use crate::callable::scoped;
use crate::errors::to_py;
use crate::gaits::{self, GaitsTuple, PitchSearch, Speed};
use crate::maps::{self, ExactTuple, StepTuple, ValuesAndDerivatives};
use crate::options::PyOptions;
use crate::run::{Work, run_here, run_watched};
use crate::simulate;
use crate::springs::PySpring;
use crate::sweeps::{self, AtlasArrays, FateArrays, LyapunovArrays, OrbitArrays};
use crate::touchdown::{self, RangeTuple};
use numpy::{PyArray1, PyReadonlyArray1};
use pyo3::prelude::*;
use pyo3::types::PyDict;
use slip_core::analysis::basins::Settling;
use slip_core::analysis::continuation::Settings;
use slip_core::analysis::lyapunov::Rule;
use slip_core::analysis::orbit_diagram::Sampling;
use slip_core::model::pitch::Touchdown;
use slip_core::{Executor, Hopper, Params, SpringLaw};

/// A validated hopper; the numerics behind `slipfast.Hopper`.
#[pyclass(frozen, module = "slipfast._core", name = "Hopper")]
pub struct PyHopper {
    pub hopper: Hopper<SpringLaw>,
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

    // ------------------------------------------------------------------ maps (`maps`)

    /// Δψ (and ∂Δψ/∂δ when `derivative`) at each point; 1-D float64 arrays of equal length.
    #[pyo3(signature = (v, delta, derivative, options, progress=None))]
    fn sweep_angle<'py>(
        &self,
        py: Python<'py>,
        v: PyReadonlyArray1<'py, f64>,
        delta: PyReadonlyArray1<'py, f64>,
        derivative: bool,
        options: &PyOptions,
        progress: Option<Bound<'py, PyAny>>,
    ) -> PyResult<ValuesAndDerivatives<'py>> {
        maps::sweep_angle(self, py, (v, delta), derivative, options, progress)
    }

    /// The midstance leg length ζ_b at each point.
    #[pyo3(signature = (v, delta, options, progress=None))]
    fn turning_point<'py>(
        &self,
        py: Python<'py>,
        v: PyReadonlyArray1<'py, f64>,
        delta: PyReadonlyArray1<'py, f64>,
        options: &PyOptions,
        progress: Option<Bound<'py, PyAny>>,
    ) -> PyResult<Bound<'py, PyArray1<f64>>> {
        maps::turning_point(self, py, (v, delta), options, progress)
    }

    /// The gravity-free stance map (`stage="stance"`) or return map (`"return"`) as a dict of
    /// arrays: status (int8), v, delta, v_lo, delta_lo, sweep, and ddelta, dsweep on request.
    #[pyo3(signature = (stage, v, delta, derivative, options, progress=None))]
    #[allow(clippy::too_many_arguments)]
    fn gravity_free<'py>(
        &self,
        py: Python<'py>,
        stage: &str,
        v: PyReadonlyArray1<'py, f64>,
        delta: PyReadonlyArray1<'py, f64>,
        derivative: bool,
        options: &PyOptions,
        progress: Option<Bound<'py, PyAny>>,
    ) -> PyResult<Bound<'py, PyDict>> {
        maps::gravity_free(self, py, stage, (v, delta), derivative, options, progress)
    }

    /// The exact stance or return map (gravity in stance) as a dict of 1-D arrays: status, v,
    /// delta, theta, omega (empty for d = 0), v_lo, delta_lo, sweep, t_stance, t_flight, and on
    /// request jacobian (n·D·D, row-major) and dliftoff (n·3·D). Integrator bounds give status
    /// NO_LIFTOFF.
    #[pyo3(signature = (stage, v, delta, theta, omega, derivative, options, progress=None))]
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
        options: &PyOptions,
        progress: Option<Bound<'py, PyAny>>,
    ) -> PyResult<Bound<'py, PyDict>> {
        let (points, pitch) = ((v, delta), (theta, omega));
        maps::exact(
            self, py, stage, points, pitch, derivative, options, progress,
        )
    }

    /// One exact step, without numpy: (status, (v, delta, theta, omega), (v_lo, delta_lo, sweep),
    /// (t_stance, t_flight), evaluations, jacobian or None, dliftoff or None), flat row-major
    /// derivatives.
    /// The integrator's bounds raise `IntegrationError` instead of returning NO_LIFTOFF.
    #[pyo3(signature = (stage, v, delta, theta, omega, derivative, options))]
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
        options: &PyOptions,
    ) -> PyResult<ExactTuple> {
        let (point, pitch) = ((v, delta), (theta, omega));
        maps::exact_scalar(self, py, stage, point, pitch, derivative, options)
    }

    /// Δψ and ∂Δψ/∂δ (NaN unless `derivative`) at one point, without numpy.
    fn sweep_angle_scalar(
        &self,
        py: Python<'_>,
        v: f64,
        delta: f64,
        derivative: bool,
    ) -> PyResult<(f64, f64)> {
        maps::sweep_angle_scalar(self, py, (v, delta), derivative)
    }

    /// ζ_b at one point, without numpy.
    fn turning_point_scalar(&self, py: Python<'_>, v: f64, delta: f64) -> PyResult<f64> {
        maps::turning_point_scalar(self, py, (v, delta))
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
        maps::gravity_free_scalar(self, py, stage, (v, delta), derivative)
    }

    // ------------------------------------------------------------ motion (`simulate`)

    /// A simulated run as a dict: status (int), samples and events (dicts of 1-D arrays: t,
    /// stride, phase, x, y, theta, vx, vy, omega, foot) and touchdowns (v, delta, theta, omega),
    /// in the stance model of `options`.
    #[pyo3(signature = (v, delta, theta, omega, strides, points, options))]
    #[allow(clippy::too_many_arguments)]
    fn simulate<'py>(
        &self,
        py: Python<'py>,
        v: f64,
        delta: f64,
        theta: f64,
        omega: f64,
        strides: usize,
        points: usize,
        options: &PyOptions,
    ) -> PyResult<Bound<'py, PyDict>> {
        let td = Touchdown {
            v,
            delta,
            theta,
            omega,
        };
        simulate::simulate(self, py, td, (strides, points), options)
    }

    // ------------------------------------------------------------- touchdowns (`touchdown`)

    /// The total mechanical energy at a touchdown (v, θ, θ̇), the potential from the ground.
    fn touchdown_energy(&self, v: f64, theta: f64, omega: f64) -> f64 {
        touchdown::energy(self, v, theta, omega)
    }

    /// The touchdown speed at energy `energy` with pitch state (θ, θ̇), or None where the energy
    /// does not reach the touchdown.
    fn touchdown_speed(&self, energy: f64, theta: f64, omega: f64) -> Option<f64> {
        touchdown::speed(self, energy, theta, omega)
    }

    /// The touchdown angles at which the pitching body enters a stance from speed v and pitch
    /// state (θ, θ̇): (the leg's angle where it points up from the hip, else None; the open
    /// intervals of δ, increasing).
    fn touchdown_range(&self, v: f64, theta: f64, omega: f64) -> RangeTuple {
        touchdown::range(self, v, theta, omega)
    }

    // ------------------------------------------------------------------ gaits (`gaits`)

    /// The period-1 fixed points at speed `v` as (delta, multiplier) lists, increasing δ̄.
    fn fixed_points(
        &self,
        py: Python<'_>,
        v: f64,
        grid: usize,
        options: &PyOptions,
    ) -> PyResult<(Vec<f64>, Vec<f64>)> {
        gaits::fixed_points(self, py, v, grid, options)
    }

    /// The orbits of least period `period` at speed `v`: (points, multiplier) pairs.
    fn periodic_orbits(
        &self,
        py: Python<'_>,
        v: f64,
        period: usize,
        grid: usize,
        options: &PyOptions,
    ) -> PyResult<Vec<(Vec<f64>, f64)>> {
        gaits::periodic_orbits(self, py, (v, period), grid, options)
    }

    /// The pitching body's orbits of least period `period` on a level (`level` "v" or
    /// "energy", at `value`), searched from `rates` pitch rates per point-mass orbit, the
    /// `guesses` (δ, θ, θ̇) and, for period 1, the symmetric `scan`; see
    /// `slip_core::analysis::pitch_gaits`. Each orbit comes with its source and certificate, and
    /// the scan's window with them. `progress(total, unit)` returns the callback that is then
    /// called with the number of starts done (or None).
    #[pyo3(signature = (level, value, period, rates, guesses, scan, options, progress=None))]
    #[allow(clippy::too_many_arguments)]
    fn pitch_orbits(
        &self,
        py: Python<'_>,
        level: String,
        value: f64,
        period: usize,
        rates: usize,
        guesses: Vec<[f64; 3]>,
        scan: Option<(usize, usize)>,
        options: &PyOptions,
        progress: Option<Bound<'_, PyAny>>,
    ) -> PyResult<GaitsTuple> {
        let asked = PitchSearch {
            level,
            value,
            period,
            rates,
            guesses,
            scan,
        };
        gaits::pitch_orbits(self, py, asked, options, progress)
    }

    /// The saddle-node speed in [v_lo, v_hi], or None.
    fn saddle_node_speed(
        &self,
        py: Python<'_>,
        v_lo: f64,
        v_hi: f64,
        scan: usize,
        grid: usize,
        options: &PyOptions,
    ) -> PyResult<Option<f64>> {
        let speeds = (v_lo, v_hi, scan);
        gaits::critical_speed(self, py, Speed::SaddleNode, speeds, grid, options)
    }

    /// The gap's onset speed in [v_lo, v_hi], or None.
    fn gap_onset_speed(
        &self,
        py: Python<'_>,
        v_lo: f64,
        v_hi: f64,
        scan: usize,
        grid: usize,
        options: &PyOptions,
    ) -> PyResult<Option<f64>> {
        let speeds = (v_lo, v_hi, scan);
        gaits::critical_speed(self, py, Speed::GapOnset, speeds, grid, options)
    }

    // ------------------------------------------------------------ branches (`branches`)

    /// The branch of fixed points through `delta` at parameter value `at`, over `range`.
    #[pyo3(signature = (parameter, v, range, at, delta, step, max_points, grid, options))]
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
        grid: usize,
        options: &PyOptions,
    ) -> PyResult<BranchTuple> {
        let start = Start {
            parameter,
            v,
            range,
            at,
        };
        let settings = Settings {
            step,
            max_points,
            grid,
        };
        branches::branch(self, py, start, delta, settings, options)
    }

    /// The branch of pitching gaits through the one near `start` (δ, θ, θ̇) at `at`, over
    /// `range` of `parameter` ("v", "energy", or a hopper parameter at speed `v`).
    #[pyo3(signature = (parameter, v, range, at, start, step, max_points, options))]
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
        options: &PyOptions,
    ) -> PyResult<PitchBranchTuple> {
        let from = Start {
            parameter,
            v,
            range,
            at,
        };
        let settings = Settings {
            step,
            max_points,
            ..Settings::default()
        };
        branches::pitch_branch(self, py, from, start, settings, options)
    }

    /// The bifurcation diagram of period-1 gaits over `range` of `parameter`.
    #[pyo3(signature = (parameter, v, range, step, max_points, seeds, gap_samples, grid, options, progress=None))]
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
        grid: usize,
        options: &PyOptions,
        progress: Option<Bound<'py, PyAny>>,
    ) -> PyResult<DiagramTuple> {
        let how = branches::diagram_settings((step, max_points, grid), (seeds, gap_samples));
        let over = (parameter, v, range);
        branches::bifurcation_diagram(self, py, over, how, options, progress)
    }

    /// A two-parameter sheet: one bifurcation diagram in `parameter` per value of g.
    #[pyo3(signature = (parameter, v, range, g_values, step, max_points, seeds, gap_samples, grid, options, progress=None))]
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
        grid: usize,
        options: &PyOptions,
        progress: Option<Bound<'py, PyAny>>,
    ) -> PyResult<Vec<DiagramTuple>> {
        let how = branches::diagram_settings((step, max_points, grid), (seeds, gap_samples));
        let over = (parameter, v, range);
        branches::sheet(self, py, over, g_values, how, options, progress)
    }

    // ---------------------------------------------------------------- sweeps (`sweeps`)

    /// Lyapunov exponents (3.1)–(3.2) at every (v[i], delta0[i]): (exponent, iterations,
    /// status) arrays.
    #[pyo3(signature = (v, delta0, n_max, tol, full, options, progress=None))]
    #[allow(clippy::too_many_arguments)]
    fn lyapunov<'py>(
        &self,
        py: Python<'py>,
        v: PyReadonlyArray1<'py, f64>,
        delta0: PyReadonlyArray1<'py, f64>,
        n_max: usize,
        tol: f64,
        full: bool,
        options: &PyOptions,
        progress: Option<Bound<'py, PyAny>>,
    ) -> PyResult<LyapunovArrays<'py>> {
        let rule = Rule { n_max, tol, full };
        sweeps::lyapunov(self, py, (v, delta0), rule, options, progress)
    }

    /// Orbit-diagram points: `keep` per speed after `transient` strides (row-major), and a
    /// status per speed.
    #[pyo3(signature = (v, delta0, transient, keep, options, progress=None))]
    #[allow(clippy::too_many_arguments)]
    fn orbit_diagram<'py>(
        &self,
        py: Python<'py>,
        v: PyReadonlyArray1<'py, f64>,
        delta0: PyReadonlyArray1<'py, f64>,
        transient: usize,
        keep: usize,
        options: &PyOptions,
        progress: Option<Bound<'py, PyAny>>,
    ) -> PyResult<OrbitArrays<'py>> {
        let sampling = Sampling { transient, keep };
        sweeps::orbit_diagram(self, py, (v, delta0), sampling, options, progress)
    }

    /// Atlas cells at every (v[i], delta0[i]): gait counts, δ̄ and multipliers (`max_gaits()`
    /// per speed, row-major), the search's status, the gap, and the exponent's columns.
    #[pyo3(signature = (v, delta0, grid, n_max, tol, full, options, progress=None))]
    #[allow(clippy::too_many_arguments)]
    fn atlas<'py>(
        &self,
        py: Python<'py>,
        v: PyReadonlyArray1<'py, f64>,
        delta0: PyReadonlyArray1<'py, f64>,
        grid: usize,
        n_max: usize,
        tol: f64,
        full: bool,
        options: &PyOptions,
        progress: Option<Bound<'py, PyAny>>,
    ) -> PyResult<AtlasArrays<'py>> {
        let rule = Rule { n_max, tol, full };
        let settings = slip_core::analysis::atlas::Settings { grid, rule };
        sweeps::atlas(self, py, (v, delta0), settings, options, progress)
    }

    /// The most gaits an atlas cell keeps (it counts them all).
    #[staticmethod]
    fn max_gaits() -> usize {
        slip_core::analysis::atlas::MAX_GAITS
    }

    /// Fates of the starts (v[i], delta0[i]): (period, status, strides, delta) arrays.
    #[pyo3(signature = (v, delta0, n_max, k_max, tol, options, progress=None))]
    #[allow(clippy::too_many_arguments)]
    fn basins<'py>(
        &self,
        py: Python<'py>,
        v: PyReadonlyArray1<'py, f64>,
        delta0: PyReadonlyArray1<'py, f64>,
        n_max: usize,
        k_max: usize,
        tol: f64,
        options: &PyOptions,
        progress: Option<Bound<'py, PyAny>>,
    ) -> PyResult<FateArrays<'py>> {
        let how = Settling { n_max, k_max, tol };
        sweeps::basins(self, py, (v, delta0), how, options, progress)
    }
}

impl PyHopper {
    /// Where a call's work runs: on the threads of `options`, or on one for a law of Python
    /// functions. Those hold the GIL for every evaluation, so other threads gain nothing, and
    /// each call from a thread Python does not know sets up and tears down a thread state.
    pub fn work(&self, options: &PyOptions) -> Work {
        match self.hopper.spring() {
            SpringLaw::Callable(_) => Work {
                exec: Executor::inline(),
                python_law: true,
            },
            _ => Work {
                exec: options.executor(),
                python_law: false,
            },
        }
    }

    /// Where one point runs: on the calling thread.
    pub fn scalar_work(&self) -> Work {
        Work {
            exec: Executor::inline(),
            python_law: matches!(self.hopper.spring(), SpringLaw::Callable(_)),
        }
    }

    /// Runs a batch of `n` points: on the calling thread when it is at most `small` points
    /// (too short to need a watch) and no progress is asked for, else watched.
    pub fn batch<T: Send>(
        &self,
        py: Python<'_>,
        n: usize,
        small: usize,
        options: &PyOptions,
        progress: Option<Bound<'_, PyAny>>,
        job: impl FnOnce(&Executor) -> Result<T, slip_core::Error> + Send,
    ) -> PyResult<T> {
        let work = self.work(options);
        match progress {
            None if n <= small => run_here(py, work, true, job),
            _ => run_watched(py, work, progress.as_ref(), job),
        }
    }
}
