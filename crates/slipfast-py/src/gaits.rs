//! Periodic gaits: the point mass's fixed points, periodic orbits and critical speeds, and the
//! pitching body's gaits, with their conversion into plain Python values.

use crate::hopper::PyHopper;
use crate::options::PyOptions;
use crate::run::run_watched;
use pyo3::prelude::*;
use slip_core::analysis::fixed_points;
use slip_core::analysis::pitch_gaits::{Gaits, Level, Phases, PitchOrbit, Search};
use slip_core::analysis::pitch_symmetric::{Scan, Window};
use slip_core::for_law;

/// The period-1 fixed points at speed `v` as (delta, multiplier) lists, increasing δ̄.
pub fn fixed_points(
    h: &PyHopper,
    py: Python<'_>,
    v: f64,
    grid: usize,
    options: &PyOptions,
) -> PyResult<(Vec<f64>, Vec<f64>)> {
    let model = options.fixed_point_model();
    let fps = run_watched(
        py,
        h.work(options),
        None,
        |exec| for_law!(h.hopper, h => fixed_points::fixed_points(h, v, &model, grid, exec)),
    )?;
    Ok(fps.iter().map(|f| (f.delta, f.multiplier)).unzip())
}

/// The orbits of least period `period` at speed `v`: (points, multiplier) pairs.
pub fn periodic_orbits(
    h: &PyHopper,
    py: Python<'_>,
    (v, period): (f64, usize),
    grid: usize,
    options: &PyOptions,
) -> PyResult<Vec<(Vec<f64>, f64)>> {
    let model = options.fixed_point_model();
    let orbits = run_watched(
        py,
        h.work(options),
        None,
        |exec| for_law!(h.hopper, h => fixed_points::periodic_orbits(h, v, &model, period, grid, exec)),
    )?;
    Ok(orbits
        .into_iter()
        .map(|o| (o.points, o.multiplier))
        .collect())
}

/// Which critical speed a search finds.
#[derive(Clone, Copy)]
pub enum Speed {
    SaddleNode,
    GapOnset,
}

/// A critical speed in [v_lo, v_hi] from a scan of `scan` steps, or None.
pub fn critical_speed(
    h: &PyHopper,
    py: Python<'_>,
    which: Speed,
    (v_lo, v_hi, scan): (f64, f64, usize),
    grid: usize,
    options: &PyOptions,
) -> PyResult<Option<f64>> {
    let model = options.fixed_point_model();
    run_watched(py, h.work(options), None, |exec| {
        for_law!(h.hopper, h => match which {
            Speed::SaddleNode => fixed_points::saddle_node_speed(h, &model, v_lo, v_hi, scan, grid, exec),
            Speed::GapOnset => fixed_points::gap_onset_speed(h, &model, v_lo, v_hi, scan, grid, exec),
        })
    })
}

/// What the pitching body's gait search is asked for: its level ("v" or "energy", at a value),
/// the least period, the pitch rates per point-mass orbit, the guesses (δ, θ, θ̇) and the
/// symmetric scan's nodes.
pub struct PitchSearch {
    pub level: String,
    pub value: f64,
    pub period: usize,
    pub rates: usize,
    pub guesses: Vec<[f64; 3]>,
    pub scan: Option<(usize, usize)>,
}

/// The pitching body's orbits (see `slip_core::analysis::pitch_gaits`), each with its source
/// and certificate, and the scan's window. `progress(total, unit)` returns the callback that
/// is then called with the number of starts done (or None).
pub fn pitch_orbits(
    h: &PyHopper,
    py: Python<'_>,
    asked: PitchSearch,
    options: &PyOptions,
    progress: Option<Bound<'_, PyAny>>,
) -> PyResult<GaitsTuple> {
    let PitchSearch {
        level,
        value,
        period,
        rates,
        guesses,
        scan,
    } = asked;
    let level = match level.as_str() {
        "v" => Level::Speed(value),
        "energy" => Level::Energy(value),
        other => {
            return Err(crate::errors::to_py(slip_core::Error::InvalidOption {
                name: "level",
                value: other.to_owned(),
                allowed: "'v', 'energy'",
            }));
        }
    };
    let opts = options.integrator();
    let scan = scan.map(|(deltas, turns)| Scan { deltas, turns });
    let search = Search {
        rates,
        guesses,
        scan,
    };
    // `progress(total, unit)` makes each phase's callback once its total is known.
    let bar = |total: usize, unit: &str| -> PyResult<Option<Bound<'_, PyAny>>> {
        Ok(match &progress {
            Some(make) => Some(make.call1((total, unit))?).filter(|cb| !cb.is_none()),
            None => None,
        })
    };
    let hp = h;
    let gaits = for_law!(hp.hopper, h => {
        let mut phases = run_watched(py, hp.work(options), None, |exec| {
            Phases::new(h, level, period, opts, &search, exec)
        })?;
        if let Some(rows) = phases.scan_rows() {
            let callback = bar(rows, "row")?;
            run_watched(py, hp.work(options), callback.as_ref(), |exec| phases.scan(exec))?;
        }
        let callback = bar(phases.starts(), "start")?;
        run_watched(py, hp.work(options), callback.as_ref(), |exec| phases.solve(exec))?
    });
    Ok(gaits_tuple(&gaits))
}

/// A gait as (touchdown states (v, δ, θ, θ̇) per stride, turns, energy, eigenvalues (re, im),
/// multipliers (re, im)).
pub type OrbitTuple = (Vec<[f64; 4]>, i64, f64, Vec<(f64, f64)>, Vec<(f64, f64)>);

pub fn orbit_tuple(o: &PitchOrbit) -> OrbitTuple {
    (
        o.points
            .iter()
            .map(|t| [t.v, t.delta, t.theta, t.omega])
            .collect(),
        o.turns,
        o.energy,
        o.eigenvalues.iter().map(|z| (z.re, z.im)).collect(),
        o.multipliers.iter().map(|z| (z.re, z.im)).collect(),
    )
}

/// The symmetric scan's window as ((δ_lo, δ_hi), turns per flight, multiplier bound,
/// (nodes in δ, in s), halvings, unresolved cells).
pub type WindowTuple = ((f64, f64), f64, f64, (usize, usize), usize, usize);

/// A search's gaits as (orbit, source, certified) and its scan's window.
pub type GaitsTuple = (Vec<(OrbitTuple, &'static str, bool)>, Option<WindowTuple>);

fn window_tuple(w: &Window) -> WindowTuple {
    (
        (w.delta[0], w.delta[1]),
        w.turns_per_flight,
        w.max_multiplier,
        (w.nodes[0], w.nodes[1]),
        w.halvings,
        w.unresolved,
    )
}

pub fn gaits_tuple(g: &Gaits) -> GaitsTuple {
    (
        g.gaits
            .iter()
            .map(|x| (orbit_tuple(&x.orbit), x.source.name(), x.certified))
            .collect(),
        g.window.as_ref().map(window_tuple),
    )
}
