//! Sweeps of the point mass's return map over many starts: Lyapunov exponents, orbit
//! diagrams and basins of attraction, as numpy columns.

use crate::arrays::{column, column_of, filled_checked};
use crate::errors::to_py;
use crate::hopper::PyHopper;
use crate::options::PyOptions;
use crate::run::run_watched;
use numpy::{PyArray1, PyReadonlyArray1};
use pyo3::prelude::*;
use slip_core::analysis::atlas::{self, Cell, MAX_GAITS};
use slip_core::analysis::basins::{self, Fate, Settling};
use slip_core::analysis::lyapunov::{self, Exponent, Rule};
use slip_core::analysis::orbit_diagram::{self, Sampling};
use slip_core::for_law;

/// The starts of a sweep: speeds and touchdown angles.
pub type Starts<'py> = (PyReadonlyArray1<'py, f64>, PyReadonlyArray1<'py, f64>);

/// Exponents, iterations and statuses of a Lyapunov batch.
pub type LyapunovArrays<'py> = (
    Bound<'py, PyArray1<f64>>,
    Bound<'py, PyArray1<u64>>,
    Bound<'py, PyArray1<i8>>,
);

/// Orbit-diagram points (row-major) and a status per speed.
pub type OrbitArrays<'py> = (Bound<'py, PyArray1<f64>>, Bound<'py, PyArray1<i8>>);

/// Periods, statuses, strides and orbit points of a basin batch.
pub type FateArrays<'py> = (
    Bound<'py, PyArray1<u32>>,
    Bound<'py, PyArray1<i8>>,
    Bound<'py, PyArray1<u32>>,
    Bound<'py, PyArray1<f64>>,
);

/// The columns of an atlas: gait counts, their δ̄ and multipliers (`MAX_GAITS` per speed,
/// row-major), the search's status, the gap (1 open, 0 closed, −1 undecided), and the
/// exponent, its iterations and status.
pub type AtlasArrays<'py> = (
    Bound<'py, PyArray1<u32>>,
    Bound<'py, PyArray1<f64>>,
    Bound<'py, PyArray1<f64>>,
    Bound<'py, PyArray1<i8>>,
    Bound<'py, PyArray1<i8>>,
    Bound<'py, PyArray1<f64>>,
    Bound<'py, PyArray1<u64>>,
    Bound<'py, PyArray1<i8>>,
);

/// The atlas cells at every start: gaits, gap and exponent.
pub fn atlas<'py>(
    h: &PyHopper,
    py: Python<'py>,
    (v, delta0): Starts<'py>,
    settings: atlas::Settings,
    options: &PyOptions,
    progress: Option<Bound<'py, PyAny>>,
) -> PyResult<AtlasArrays<'py>> {
    let model = options.fixed_point_model();
    let (v, delta0) = (v.as_slice()?, delta0.as_slice()?);
    let mut out = filled_checked(py, v.len(), Cell::default())?;
    run_watched(
        py,
        h.work(options),
        progress.as_ref(),
        |exec| for_law!(h.hopper, h => atlas::cells(h, v, delta0, &model, &settings, exec, &mut out)),
    )?;
    let gaits = |f: fn(&slip_core::analysis::fixed_points::FixedPoint) -> f64| {
        let mut col = filled_checked(py, out.len() * MAX_GAITS, f64::NAN)?;
        for (row, c) in col.chunks_mut(MAX_GAITS).zip(&out) {
            for (x, g) in row.iter_mut().zip(&c.gaits) {
                *x = f(g);
            }
        }
        column(py, col)
    };
    Ok((
        column_of(py, &out, |c| c.count as u32)?,
        gaits(|g| g.delta)?,
        gaits(|g| g.multiplier)?,
        column_of(py, &out, |c| c.search.code())?,
        column_of(py, &out, |c| c.gap_open.map_or(-1, i8::from))?,
        column_of(py, &out, |c| c.exponent.exponent)?,
        column_of(py, &out, |c| c.exponent.iterations as u64)?,
        column_of(py, &out, |c| c.exponent.status.code())?,
    ))
}

/// Lyapunov exponents (3.1)–(3.2) at every start.
pub fn lyapunov<'py>(
    h: &PyHopper,
    py: Python<'py>,
    (v, delta0): Starts<'py>,
    rule: Rule,
    options: &PyOptions,
    progress: Option<Bound<'py, PyAny>>,
) -> PyResult<LyapunovArrays<'py>> {
    let model = options.fixed_point_model();
    let (v, delta0) = (v.as_slice()?, delta0.as_slice()?);
    let mut out = filled_checked(py, v.len(), Exponent::default())?;
    run_watched(py, h.work(options), progress.as_ref(), |exec| {
        for_law!(h.hopper, h => lyapunov::exponents(
            h, v, delta0, &model, &rule, exec, &mut out
        ))
    })?;
    Ok((
        column_of(py, &out, |e| e.exponent)?,
        column_of(py, &out, |e| e.iterations as u64)?,
        column_of(py, &out, |e| e.status.code())?,
    ))
}

/// Orbit-diagram points: `sampling.keep` per speed after `sampling.transient` strides
/// (row-major), and a status per speed.
pub fn orbit_diagram<'py>(
    h: &PyHopper,
    py: Python<'py>,
    (v, delta0): Starts<'py>,
    sampling: Sampling,
    options: &PyOptions,
    progress: Option<Bound<'py, PyAny>>,
) -> PyResult<OrbitArrays<'py>> {
    let model = options.fixed_point_model();
    let (v, delta0) = (v.as_slice()?, delta0.as_slice()?);
    orbit_diagram::check_size(v.len(), &sampling).map_err(to_py)?;
    let mut points = filled_checked(py, v.len() * sampling.keep, f64::NAN)?;
    let mut status = filled_checked(py, v.len(), slip_core::Status::NanInput)?;
    run_watched(py, h.work(options), progress.as_ref(), |exec| {
        for_law!(h.hopper, h => orbit_diagram::orbits(
            h, v, delta0, &model, &sampling, exec, &mut points, &mut status
        ))
    })?;
    Ok((column(py, points)?, column_of(py, &status, |s| s.code())?))
}

/// The fates of the starts: (period, status, strides, delta) columns.
pub fn basins<'py>(
    h: &PyHopper,
    py: Python<'py>,
    (v, delta0): Starts<'py>,
    how: Settling,
    options: &PyOptions,
    progress: Option<Bound<'py, PyAny>>,
) -> PyResult<FateArrays<'py>> {
    let model = options.fixed_point_model();
    let (v, delta0) = (v.as_slice()?, delta0.as_slice()?);
    let mut out = filled_checked(py, v.len(), Fate::default())?;
    run_watched(
        py,
        h.work(options),
        progress.as_ref(),
        |exec| for_law!(h.hopper, h => basins::fates(h, v, delta0, &model, &how, exec, &mut out)),
    )?;
    Ok((
        column_of(py, &out, |f| f.period)?,
        column_of(py, &out, |f| f.status.code())?,
        column_of(py, &out, |f| f.strides)?,
        column_of(py, &out, |f| f.delta)?,
    ))
}
