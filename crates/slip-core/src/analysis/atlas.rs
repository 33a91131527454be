//! An atlas of one hopper over many speeds: at each speed its period-1 gaits with their
//! multipliers (2.24), whether the gap is open ((2.26) fails somewhere in the touchdown range),
//! and the Lyapunov exponent (3.1) of one orbit. A study over parameter planes is many atlases,
//! one per hopper.

use crate::analysis::fixed_points::{self, FixedPoint, Model};
use crate::analysis::lyapunov::{self, Exponent, Rule};
use crate::analysis::starts;
use crate::base::batch::Executor;
use crate::base::control::Control;
use crate::base::error::Error;
use crate::base::status::Status;
use crate::model::hopper::Hopper;
use crate::model::spring::Spring;

/// The most gaits a cell keeps (it counts them all).
pub const MAX_GAITS: usize = 8;

/// What the atlas holds at one speed.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Cell {
    /// The period-1 gaits found (all of them, also past [`MAX_GAITS`]).
    pub count: usize,
    /// The first `min(count, MAX_GAITS)` gaits by increasing δ̄; NaN after them.
    pub gaits: [FixedPoint; MAX_GAITS],
    /// [`Status::Ok`], or why the search failed (`NanInput` for a NaN speed,
    /// `NumericalFailure` where the parameters left floating-point range).
    pub search: Status,
    /// Whether the gap is open at this speed; `None` where that could not be decided.
    pub gap_open: Option<bool>,
    /// The exponent of the orbit of the cell's start.
    pub exponent: Exponent,
}

impl Default for Cell {
    fn default() -> Self {
        let none = FixedPoint {
            delta: f64::NAN,
            multiplier: f64::NAN,
        };
        Self {
            count: 0,
            gaits: [none; MAX_GAITS],
            search: Status::NanInput,
            gap_open: None,
            exponent: Exponent::default(),
        }
    }
}

/// How each cell is computed: the fixed-point search's grid and the exponent's rule.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Settings {
    /// Grid points of the fixed-point search (as [`fixed_points::fixed_points`]).
    pub grid: usize,
    /// The Lyapunov exponent's rule (3.2).
    pub rule: Rule,
}

/// The cell at speed `v`, the exponent from `delta0`; the search and the gap run on this
/// thread (the cells are what runs in parallel).
pub fn cell<S: Spring + Clone>(
    hopper: &Hopper<S>,
    v: f64,
    delta0: f64,
    model: &Model,
    settings: &Settings,
    control: &Control,
) -> Cell {
    let mut out = Cell {
        exponent: lyapunov::exponent(hopper, v, delta0, model, &settings.rule, control),
        ..Cell::default()
    };
    if v.is_nan() {
        return out;
    }
    let serial = Executor::inline();
    match fixed_points::fixed_points(hopper, v, model, settings.grid, &serial) {
        Ok(found) => {
            out.count = found.len();
            for (slot, f) in out.gaits.iter_mut().zip(&found) {
                *slot = *f;
            }
            out.search = Status::Ok;
        }
        Err(_) => out.search = Status::NumericalFailure,
    }
    out.gap_open =
        fixed_points::least_margin(hopper, v, model, fixed_points::DEFAULT_GRID, &serial)
            .ok()
            .filter(|m| !m.is_nan())
            .map(|m| m < 0.0);
    out
}

/// The cells at every (v[i], δ0[i]), in parallel, into `out`.
pub fn cells<S: Spring + Clone>(
    hopper: &Hopper<S>,
    v: &[f64],
    delta0: &[f64],
    model: &Model,
    settings: &Settings,
    exec: &Executor,
    out: &mut [Cell],
) -> Result<(), Error> {
    starts::check_lengths(v, delta0, out.len())?;
    lyapunov::check_rule(&settings.rule)?;
    fixed_points::check_grid(settings.grid)?;
    let pitching = "an atlas of the pitching map (d > 0) is not available";
    let one = |i: usize| cell(hopper, v[i], delta0[i], model, settings, exec.control());
    starts::each(hopper, model, v, delta0, pitching, exec, 1, &one, out)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::maps::gravity_free;
    use crate::model::hopper::Params;
    use crate::model::spring::LinearSpring;

    fn rule() -> Rule {
        Rule {
            n_max: 2_000,
            tol: 1e-6,
            full: true,
        }
    }

    /// Figure 7's hopper (k = 100, η0 = 1.5, β = 1.25): at v = 5 two gaits, one stable; the
    /// exponent from the stable one's neighbourhood is the log of its multiplier.
    #[test]
    fn a_cell_holds_the_searchs_gaits_and_the_exponent_of_its_start() {
        let h = Hopper::new(LinearSpring { k: 100.0 }, Params::new(1.0, 1.5, 1.25)).unwrap();
        let model = Model::GravityFree;
        let settings = Settings {
            grid: 512,
            rule: rule(),
        };
        let found = fixed_points::fixed_points(&h, 5.0, &model, 512, &Executor::inline()).unwrap();
        let stable = found.iter().find(|f| f.stable()).unwrap();
        let c = cell(
            &h,
            5.0,
            stable.delta + 1e-4,
            &model,
            &settings,
            &Control::new(),
        );
        assert_eq!(c.search, Status::Ok);
        assert_eq!(c.count, found.len());
        assert_eq!(&c.gaits[..found.len()], &found[..]);
        assert!(c.gaits[found.len()..].iter().all(|g| g.delta.is_nan()));
        let expected = stable.multiplier.abs().ln();
        assert!((c.exponent.exponent - expected).abs() < 1e-6, "{c:?}");
        // The gap: open where some touchdown angle stumbles.
        let stumbles = (1..2000).any(|i| {
            let d = 1.25 - std::f64::consts::FRAC_PI_2 * (i as f64 / 2000.0);
            gravity_free::return_map(&h, 5.0, d).status == Status::Stumble
        });
        assert_eq!(c.gap_open, Some(stumbles));
    }

    #[test]
    fn cells_in_parallel_equal_cells_one_by_one() {
        let h = Hopper::new(LinearSpring { k: 100.0 }, Params::new(1.0, 1.5, 1.25)).unwrap();
        let model = Model::GravityFree;
        let settings = Settings {
            grid: 256,
            rule: rule(),
        };
        let v: Vec<f64> = (0..24).map(|i| 3.0 + 0.25 * i as f64).collect();
        let d0 = vec![0.6; v.len()];
        let mut out = vec![Cell::default(); v.len()];
        let exec = Executor::new(Some(2)).unwrap();
        cells(&h, &v, &d0, &model, &settings, &exec, &mut out).unwrap();
        for (i, c) in out.iter().enumerate() {
            let one = cell(&h, v[i], d0[i], &model, &settings, &Control::new());
            assert_eq!(format!("{c:?}"), format!("{one:?}"), "speed {}", v[i]);
        }
        let mut short = vec![Cell::default(); 3];
        assert!(cells(&h, &v, &d0, &model, &settings, &exec, &mut short).is_err());
    }
}
