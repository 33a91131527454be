//! Continuation: branches of gaits (of the point mass and of the pitching body) followed in a
//! parameter, bifurcation diagrams and two-parameter sheets, with their conversion into plain
//! Python values.

use crate::hopper::PyHopper;
use crate::options::PyOptions;
use crate::run::run_watched;
use pyo3::prelude::*;
use slip_core::analysis::continuation::{self, Branch, Diagram, Parameter, Sampling, Settings};
use slip_core::analysis::pitch_branches::{self, PitchBranch, PitchBranchPoint, PitchParameter};
use slip_core::for_law;

/// Where a branch starts: the parameter's name, the speed (for a parameter other than the
/// speed), the range, and the parameter's value at the start.
pub struct Start<'a> {
    pub parameter: &'a str,
    pub v: f64,
    pub range: (f64, f64),
    pub at: f64,
}

/// The branch of fixed points through `delta` at `start.at`, over the range.
pub fn branch(
    h: &PyHopper,
    py: Python<'_>,
    start: Start<'_>,
    delta: f64,
    settings: Settings,
    options: &PyOptions,
) -> PyResult<BranchTuple> {
    let model = options.fixed_point_model();
    let parameter = Parameter::parse(start.parameter);
    let (v, range, at) = (start.v, start.range, start.at);
    let b = run_watched(py, h.work(options), None, |exec| {
        for_law!(h.hopper, h => continuation::branch(
            h, v, &parameter, &model, range, at, delta, &settings, exec
        ))
    })?;
    Ok(branch_tuple(&b))
}

/// The branch of pitching gaits through the one near `state` (δ, θ, θ̇) at `start.at`, over
/// the range of the parameter ("v", "energy", or a hopper parameter at speed `start.v`).
pub fn pitch_branch(
    h: &PyHopper,
    py: Python<'_>,
    start: Start<'_>,
    state: [f64; 3],
    settings: Settings,
    options: &PyOptions,
) -> PyResult<PitchBranchTuple> {
    let opts = options.integrator();
    let parameter = match start.parameter {
        "v" => PitchParameter::Speed,
        "energy" => PitchParameter::Energy,
        other => PitchParameter::Hopper(Parameter::parse(other)),
    };
    let (v, range, at) = (start.v, start.range, start.at);
    let found = run_watched(py, h.work(options), None, |exec| {
        for_law!(h.hopper, h => pitch_branches::pitch_branch(
            h, &parameter, v, state, at, range, opts, &settings, exec
        ))
    })?;
    Ok(pitch_branch_tuple(&found))
}

/// How the branches of a diagram or sheet are followed and sampled (the gap's grid is the
/// core's default).
pub fn diagram_settings(
    (step, max_points, grid): (f64, usize, usize),
    (seeds, gap_samples): (usize, usize),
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

/// The bifurcation diagram of period-1 gaits over the range of `parameter` at speed `v`.
pub fn bifurcation_diagram<'py>(
    h: &PyHopper,
    py: Python<'py>,
    (parameter, v, range): (&str, f64, (f64, f64)),
    (settings, sampling): (Settings, Sampling),
    options: &PyOptions,
    progress: Option<Bound<'py, PyAny>>,
) -> PyResult<DiagramTuple> {
    let model = options.fixed_point_model();
    let parameter = Parameter::parse(parameter);
    let out = run_watched(py, h.work(options), progress.as_ref(), |exec| {
        for_law!(h.hopper, h => continuation::diagram(
            h, v, &parameter, &model, range, &settings, &sampling, exec
        ))
    })?;
    Ok(diagram_tuple(&out))
}

/// A two-parameter sheet: one bifurcation diagram in `parameter` per value of g.
pub fn sheet<'py>(
    h: &PyHopper,
    py: Python<'py>,
    (parameter, v, range): (&str, f64, (f64, f64)),
    g_values: Vec<f64>,
    (settings, sampling): (Settings, Sampling),
    options: &PyOptions,
    progress: Option<Bound<'py, PyAny>>,
) -> PyResult<Vec<DiagramTuple>> {
    let model = options.fixed_point_model();
    let parameter = Parameter::parse(parameter);
    let out = run_watched(py, h.work(options), progress.as_ref(), |exec| {
        for_law!(h.hopper, h => continuation::sheet(
            h, v, &parameter, &model, range, &g_values, &settings, &sampling, exec
        ))
    })?;
    Ok(out.iter().map(diagram_tuple).collect())
}

/// A branch as (p, delta, multiplier, [(kind, p, delta, multiplier)], [(end, status code, p,
/// delta); 2]).
pub type BranchTuple = (
    Vec<f64>,
    Vec<f64>,
    Vec<f64>,
    Vec<(&'static str, f64, f64, f64)>,
    [(&'static str, i8, f64, f64); 2],
);

/// A diagram as (branches, (gap p, gap lower, gap upper) rows, [(p, opening)]).
pub type DiagramTuple = (
    Vec<BranchTuple>,
    (Vec<f64>, Vec<f64>, Vec<f64>),
    Vec<(f64, bool)>,
);

pub fn branch_tuple(b: &Branch) -> BranchTuple {
    (
        b.points.iter().map(|p| p.p).collect(),
        b.points.iter().map(|p| p.delta).collect(),
        b.points.iter().map(|p| p.multiplier).collect(),
        b.special
            .iter()
            .map(|s| (s.kind.name(), s.at.p, s.at.delta, s.at.multiplier))
            .collect(),
        b.ends
            .map(|e| (e.why.name(), e.why.status().code(), e.p, e.delta)),
    )
}

pub fn diagram_tuple(d: &Diagram) -> DiagramTuple {
    let mut rows = (Vec::new(), Vec::new(), Vec::new());
    for slice in &d.gap {
        for &(lo, hi) in &slice.intervals {
            rows.0.push(slice.p);
            rows.1.push(lo);
            rows.2.push(hi);
        }
    }
    (
        d.branches.iter().map(branch_tuple).collect(),
        rows,
        d.gap_changes.iter().map(|c| (c.p, c.opening)).collect(),
    )
}

/// A pitching branch point as (p, (v, δ, θ, θ̇), multipliers (re, im)).
pub type PitchPointTuple = (f64, [f64; 4], Vec<(f64, f64)>);

/// A pitching branch as (points, [(kind, point)], [(end, status code, p); 2]).
pub type PitchBranchTuple = (
    Vec<PitchPointTuple>,
    Vec<(&'static str, PitchPointTuple)>,
    [(&'static str, i8, f64); 2],
);

fn point_tuple(p: &PitchBranchPoint) -> PitchPointTuple {
    let s = p.state;
    (
        p.p,
        [s.v, s.delta, s.theta, s.omega],
        p.multipliers.iter().map(|z| (z.re, z.im)).collect(),
    )
}

pub fn pitch_branch_tuple(b: &PitchBranch) -> PitchBranchTuple {
    (
        b.points.iter().map(point_tuple).collect(),
        b.special
            .iter()
            .map(|s| (s.kind.name(), point_tuple(&s.at)))
            .collect(),
        b.ends.map(|e| (e.why.name(), e.why.status().code(), e.p)),
    )
}
