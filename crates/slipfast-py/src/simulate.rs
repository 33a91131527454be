//! A simulated run of the hybrid motion as a dict of numpy columns.

use crate::arrays::column_of;
use crate::hopper::PyHopper;
use crate::options::PyOptions;
use crate::run::run_watched;
use pyo3::prelude::*;
use pyo3::types::PyDict;
use slip_core::for_law;
use slip_core::maps::simulate::{self, Sample};
use slip_core::model::pitch::Touchdown;

/// A run from the touchdown `td` over `strides` strides with `points` samples per phase.
pub fn simulate<'py>(
    h: &PyHopper,
    py: Python<'py>,
    td: Touchdown,
    (strides, points): (usize, usize),
    options: &PyOptions,
) -> PyResult<Bound<'py, PyDict>> {
    let (model, opts) = (options.stance_model(), options.integrator());
    let run = run_watched(
        py,
        h.work(options),
        None,
        |exec| for_law!(h.hopper, h => simulate::run(h, td, strides, model, opts, points, exec.control())),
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
