//! The maps at many points (numpy columns in, a dict of columns out) and at one point (plain
//! floats): the gravity-free sweep, turning point and maps, and the exact maps.

use crate::arrays::{column, filled_checked};
use crate::errors::{IntegrationError, to_py};
use crate::hopper::PyHopper;
use crate::options::PyOptions;
use crate::run::run_here;
use numpy::{PyArray1, PyReadonlyArray1};
use pyo3::prelude::*;
use pyo3::types::PyDict;
use slip_core::for_law;
use slip_core::maps::evaluate::{self, CHUNK, Stage, StepColumns};
use slip_core::maps::exact::{
    EXACT_CHUNK, ExactColumns, ExactInputs, check_exact, exact_batch, exact_point, state_dimension,
};

/// Values and, when asked for, their derivatives.
pub type ValuesAndDerivatives<'py> = (Bound<'py, PyArray1<f64>>, Option<Bound<'py, PyArray1<f64>>>);

/// One step as a tuple (status, v, delta, v_lo, delta_lo, sweep, ddelta, dsweep).
pub type StepTuple = (i8, f64, f64, f64, f64, f64, f64, f64);

/// One exact step: status, next state, liftoff fields, times, and optional derivatives.
pub type ExactTuple = (
    i8,
    [f64; 4],
    [f64; 3],
    [f64; 2],
    u64,
    Option<Vec<f64>>,
    Option<Vec<f64>>,
);

/// The optional pitch columns of an exact batch.
pub type PitchColumns<'py> = (
    Option<PyReadonlyArray1<'py, f64>>,
    Option<PyReadonlyArray1<'py, f64>>,
);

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

pub fn sweep_angle<'py>(
    h: &PyHopper,
    py: Python<'py>,
    (v, delta): (PyReadonlyArray1<'py, f64>, PyReadonlyArray1<'py, f64>),
    derivative: bool,
    options: &PyOptions,
    progress: Option<Bound<'py, PyAny>>,
) -> PyResult<ValuesAndDerivatives<'py>> {
    let (v, delta) = (v.as_slice()?, delta.as_slice()?);
    let mut values = filled_checked(py, v.len(), 0.0)?;
    let mut derivs = match derivative {
        true => Some(filled_checked(py, v.len(), 0.0)?),
        false => None,
    };
    h.batch(py, v.len(), CHUNK, options, progress, |exec| {
        for_law!(h.hopper, h => evaluate::sweep_batch(
            h, v, delta, exec, &mut values, derivs.as_deref_mut()
        ))
    })?;
    Ok((
        column(py, values)?,
        derivs.map(|d| column(py, d)).transpose()?,
    ))
}

pub fn turning_point<'py>(
    h: &PyHopper,
    py: Python<'py>,
    (v, delta): (PyReadonlyArray1<'py, f64>, PyReadonlyArray1<'py, f64>),
    options: &PyOptions,
    progress: Option<Bound<'py, PyAny>>,
) -> PyResult<Bound<'py, PyArray1<f64>>> {
    let (v, delta) = (v.as_slice()?, delta.as_slice()?);
    let mut out = filled_checked(py, v.len(), 0.0)?;
    h.batch(
        py,
        v.len(),
        CHUNK,
        options,
        progress,
        |exec| for_law!(h.hopper, h => evaluate::turning_point_batch(h, v, delta, exec, &mut out)),
    )?;
    column(py, out)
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

pub fn gravity_free<'py>(
    h: &PyHopper,
    py: Python<'py>,
    stage: &str,
    (v, delta): (PyReadonlyArray1<'py, f64>, PyReadonlyArray1<'py, f64>),
    derivative: bool,
    options: &PyOptions,
    progress: Option<Bound<'py, PyAny>>,
) -> PyResult<Bound<'py, PyDict>> {
    let stage = parse_stage(stage)?;
    let (v, delta) = (v.as_slice()?, delta.as_slice()?);
    let mut out = MapColumns::new(py, v.len(), derivative)?;
    let mut cols = out.view();
    h.batch(py, v.len(), CHUNK, options, progress, |exec| {
        for_law!(h.hopper, h => evaluate::gravity_free_batch(
            h, stage, v, delta, exec, &mut cols
        ))
    })?;
    out.into_dict(py)
}

#[allow(clippy::too_many_arguments)]
pub fn exact<'py>(
    h: &PyHopper,
    py: Python<'py>,
    stage: &str,
    (v, delta): (PyReadonlyArray1<'py, f64>, PyReadonlyArray1<'py, f64>),
    (theta, omega): PitchColumns<'py>,
    derivative: bool,
    options: &PyOptions,
    progress: Option<Bound<'py, PyAny>>,
) -> PyResult<Bound<'py, PyDict>> {
    let stage = parse_stage(stage)?;
    let opts = options.integrator();
    let inputs = ExactInputs {
        v: v.as_slice()?,
        delta: delta.as_slice()?,
        theta: theta.as_ref().map(|a| a.as_slice()).transpose()?,
        omega: omega.as_ref().map(|a| a.as_slice()).transpose()?,
    };
    let n = inputs.v.len();
    let dim = state_dimension(&h.hopper);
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
        h.batch(
            py,
            n,
            EXACT_CHUNK / 8,
            options,
            progress,
            |exec| for_law!(h.hopper, h => exact_batch(h, stage, inputs, opts, exec, &mut cols)),
        )?;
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

pub fn exact_scalar(
    h: &PyHopper,
    py: Python<'_>,
    stage: &str,
    (v, delta): (f64, f64),
    (theta, omega): (Option<f64>, Option<f64>),
    derivative: bool,
    options: &PyOptions,
) -> PyResult<ExactTuple> {
    let stage = parse_stage(stage)?;
    let opts = options.integrator();
    let (th, om) = (theta.map(|x| [x]), omega.map(|x| [x]));
    let inputs = ExactInputs {
        v: &[v],
        delta: &[delta],
        theta: th.as_ref().map(|a| &a[..]),
        omega: om.as_ref().map(|a| &a[..]),
    };
    // The same checks as a batch, then the point itself (keeping the integrator's error).
    check_exact(&h.hopper, &inputs, opts).map_err(to_py)?;
    let dim = state_dimension(&h.hopper);
    let r = run_here(py, h.scalar_work(), false, |_| {
        Ok(for_law!(h.hopper, h => exact_point(h, stage, &inputs, 0, derivative, opts)))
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

pub fn sweep_angle_scalar(
    h: &PyHopper,
    py: Python<'_>,
    (v, delta): (f64, f64),
    derivative: bool,
) -> PyResult<(f64, f64)> {
    let (mut x, mut dx) = ([f64::NAN], [f64::NAN]);
    let dx_out = derivative.then_some(&mut dx[..]);
    run_here(
        py,
        h.scalar_work(),
        false,
        |exec| for_law!(h.hopper, h => evaluate::sweep_batch(h, &[v], &[delta], exec, &mut x, dx_out)),
    )?;
    Ok((x[0], dx[0]))
}

pub fn turning_point_scalar(h: &PyHopper, py: Python<'_>, (v, delta): (f64, f64)) -> PyResult<f64> {
    let mut z = [f64::NAN];
    run_here(
        py,
        h.scalar_work(),
        false,
        |exec| for_law!(h.hopper, h => evaluate::turning_point_batch(h, &[v], &[delta], exec, &mut z)),
    )?;
    Ok(z[0])
}

pub fn gravity_free_scalar(
    h: &PyHopper,
    py: Python<'_>,
    stage: &str,
    (v, delta): (f64, f64),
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
    run_here(py, h.scalar_work(), false, |exec| {
        for_law!(h.hopper, h => evaluate::gravity_free_batch(
            h, stage, &[v], &[delta], exec, &mut cols
        ))
    })?;
    Ok((
        status[0], c[0][0], c[1][0], c[2][0], c[3][0], c[4][0], c[5][0], c[6][0],
    ))
}
