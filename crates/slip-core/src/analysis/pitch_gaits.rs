//! Periodic gaits of the pitching body (section 2.3, Figure 5): the orbits of least period n of
//! the four-dimensional touchdown map (v, δ, θ, θ̇) ↦ (v, δ, θ, θ̇)′ of (2.4)–(2.5), each with
//! its four eigenvalues.
//!
//! Energy is conserved, so every orbit lies on one energy level and one of its eigenvalues is 1.
//! On a level the touchdown speed is a function of the pitch state,
//! ½ m v² = E − ½ I θ̇² − m g y_G(θ) (y_G the height of the centre of mass at touchdown, which
//! depends on θ through the hip and the protocol), and the map reduces to three dimensions in
//! (δ, θ, θ̇). Its orbits are solved there by a damped Newton iteration with the exact Jacobian
//! of [`pitch::return_map_jacobian`]; the reduced map's three multipliers are the eigenvalues
//! other than the energy's 1, and decide stability. Solving at a given touchdown speed instead
//! ([`Level::Speed`]) finds the gaits through that speed: the same orbits, since a state that
//! returns in (δ, θ, θ̇) returns in v by energy conservation.
//!
//! θ is an angle: the maps of both protocols are 2π-periodic in it, so an orbit may turn the
//! body by whole turns (a somersault per stride); [`PitchOrbit::turns`] counts them.
//!
//! The iteration starts from the symmetric gaits bracketed by [`crate::analysis::pitch_symmetric`]'s scan
//! (period 1: every gait symmetric under the stance's and flight's reversibility, within the
//! scan's [`Window`]), from the point-mass gaits (d = 0, the same spring, mass, leg
//! and g) of every period dividing n, combined with pitch rates on a grid and the pitch angle a
//! time-symmetric stride would have at that rate (θ_TD = θ̇ t_flight / 2: the body turns through
//! θ = 0 at the apex), from a few touchdown angles at rest, and from the caller's guesses.
//! Asymmetric gaits, and gaits of period n > 1, far from all of these can be missed: for them
//! the search is a multi-start, not a bracketing. [`pitch_gaits`] says of each gait which it
//! came from ([`Source`]) and whether the scan's window certifies it ([`Gait::certified`]).
//!
//! The search's domain is d |θ̇| < v at every touchdown: the hip's speed from pitching stays
//! below the centre of mass's. Beyond it the hip's height in flight is driven by the spin, not
//! the fall, and the map's strides shrink to touch-and-go contacts of a spinning body, where
//! the iteration would otherwise end up (the map is then near the identity in pitch).

use crate::analysis::fixed_points::{self, Model};
use crate::analysis::pitch_symmetric::{Scan, Scanned, Window, scan_rows, symmetric_starts};
use crate::base::batch::Executor;
use crate::base::control::Control;
use crate::base::error::Error;
use crate::maps::pitching::{Evaluation, PitchingMap};
use crate::model::gravity;
use crate::model::hopper::{Hopper, Params, Protocol};
use crate::model::hybrid::StanceOptions;
use crate::model::pitch::Touchdown;
pub use crate::model::pitch_level::{Level, PitchOrbit, energy, speed_at};
use crate::model::pitch_level::{level_speed, same_start, wrap};
use crate::model::spring::Spring;
use nalgebra::{Complex, Vector3};
use std::f64::consts::TAU;

/// How the gaits are searched for.
#[derive(Debug, Clone, PartialEq)]
pub struct Search {
    /// Pitch rates per point-mass orbit (at least 1): a grid over ±2π / t_flight, so that the
    /// symmetric pitch angles θ̇ t_flight / 2 cover a whole turn, and θ̇ = 0 (added when the
    /// count is even).
    pub rates: usize,
    /// Further starting points (δ, θ, θ̇) for the first stride.
    pub guesses: Vec<[f64; 3]>,
    /// The grid bracketing the symmetric gaits (period 1 only; see [`crate::analysis::pitch_symmetric`]),
    /// or `None` to search from the other starts alone.
    pub scan: Option<Scan>,
}

impl Default for Search {
    fn default() -> Self {
        Self {
            rates: DEFAULT_RATES,
            guesses: Vec::new(),
            scan: Some(Scan::default()),
        }
    }
}

/// Pitch rates per point-mass orbit in the default search.
pub const DEFAULT_RATES: usize = 64;

/// Touchdown angles tried at rest (θ = θ̇ = 0), on a grid over (0, β).
const REST_STARTS: usize = 16;

/// Which starts of the search reached a gait.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Source {
    /// A start of the symmetric scan (other starts may reach it too).
    Scan,
    /// Only the multi-start's: point-mass gaits with pitch rates, touchdowns at rest, guesses.
    MultiStart,
}

impl Source {
    /// Its name in the Python API.
    pub fn name(self) -> &'static str {
        match self {
            Source::Scan => "symmetric scan",
            Source::MultiStart => "multi-start",
        }
    }
}

/// A periodic gait and how it was found.
#[derive(Debug, Clone, PartialEq)]
pub struct Gait {
    /// The gait.
    pub orbit: PitchOrbit,
    /// Which starts reached it.
    pub source: Source,
    /// Reached by the scan and inside its window ([`Window::contains`]): a symmetric gait of
    /// the window, where none is missed.
    pub certified: bool,
}

/// The gaits of a search and the window of its symmetric scan (`None` without one).
#[derive(Debug, Clone, PartialEq)]
pub struct Gaits {
    /// Ordered by their first point's (δ, θ, θ̇).
    pub gaits: Vec<Gait>,
    /// What the scan searched.
    pub window: Option<Window>,
}

/// The period-n orbit on a level from `start`, by the fixed-point layer's damped Newton
/// iteration ([`fixed_points::newton`]) at the integration's noise level.
pub(crate) fn solve<S: Spring + Clone>(
    hopper: &Hopper<S>,
    level: Level,
    period: usize,
    start: Vector3<f64>,
    opts: &StanceOptions,
    control: &Control,
) -> Option<(Vector3<f64>, Evaluation)> {
    let noise = 1e3 * opts.tol.rtol.max(f64::EPSILON);
    let map = PitchingMap::new(hopper, level, period, opts);
    fixed_points::newton(&map, start, noise, control)
}

/// Sorted by decreasing modulus; of a conjugate pair, the positive imaginary part first.
pub(crate) fn sorted<const D: usize>(ev: &[Complex<f64>]) -> [Complex<f64>; D] {
    let mut out: [Complex<f64>; D] = std::array::from_fn(|i| ev[i]);
    out.sort_by(|a, b| b.norm().total_cmp(&a.norm()).then(b.im.total_cmp(&a.im)));
    out
}

/// The orbit through a converged first stride, canonical: θ wrapped, started at its smallest δ.
pub(crate) fn orbit<S: Spring>(hopper: &Hopper<S>, e: Evaluation) -> PitchOrbit {
    let level_energy = energy(hopper, &e.points[0]);
    let mut points: Vec<Touchdown> = e
        .points
        .iter()
        .map(|t| Touchdown {
            theta: wrap(t.theta),
            ..*t
        })
        .collect();
    let start = (0..points.len())
        .min_by(|&a, &b| points[a].delta.total_cmp(&points[b].delta))
        .unwrap_or(0);
    points.rotate_left(start);
    PitchOrbit {
        points,
        turns: e.turns,
        energy: level_energy,
        eigenvalues: sorted(e.map.complex_eigenvalues().as_slice()),
        multipliers: sorted(e.on_level.complex_eigenvalues().as_slice()),
    }
}

fn same_state(a: &Touchdown, b: &Touchdown) -> bool {
    same_start(&[a.delta, a.theta, a.omega], &[b.delta, b.theta, b.omega])
}

/// The search's starting points (δ, θ, θ̇) for the first stride, in a fixed order.
pub fn starts<S: Spring + Clone>(
    hopper: &Hopper<S>,
    level: Level,
    period: usize,
    opts: &StanceOptions,
    search: &Search,
    exec: &Executor,
) -> Result<Vec<[f64; 3]>, Error> {
    check(hopper, level, period, opts, &search.guesses)?;
    if let Some(scan) = &search.scan {
        crate::analysis::pitch_symmetric::check_scan(scan)?;
    }
    if !(1..=100_000).contains(&search.rates) {
        return Err(Error::InvalidParameter {
            name: "rates",
            value: search.rates as f64,
            range: "an integer in [1, 100000]",
        });
    }
    let p = *hopper.params();
    let point_mass = Hopper::new(
        hopper.spring().clone(),
        Params {
            d: 0.0,
            inertia: None,
            protocol: Protocol::Inertial,
            ..p
        },
    )?;
    let v = match level {
        Level::Speed(v) => Some(v),
        Level::Energy(e) => level_speed(&p, e, 0.0, 0.0).map(|(v, _, _)| v),
    };
    let mut out: Vec<[f64; 3]> = Vec::new();
    if let Some(v) = v {
        let model = Model::Gravity(*opts);
        let grid = fixed_points::DEFAULT_GRID / 4;
        for m in (1..=period).filter(|m| period.is_multiple_of(*m)) {
            for o in fixed_points::periodic_orbits(&point_mass, v, &model, m, grid, exec)? {
                let delta = o.points[0];
                let t_flight = gravity::return_map(&point_mass, v, delta, opts).t_flight;
                if !(t_flight.is_finite() && t_flight > 0.0) {
                    continue;
                }
                let max_rate = TAU / t_flight;
                let n = search.rates;
                let rates = (0..n).map(|i| {
                    if n == 1 {
                        0.0
                    } else {
                        -max_rate + 2.0 * max_rate * i as f64 / (n - 1) as f64
                    }
                });
                // θ̇ = 0 always: the gaits of a slightly offset hip pitch slowly.
                let zero = n.is_multiple_of(2).then_some(0.0);
                for rate in rates.chain(zero) {
                    out.push([delta, wrap(0.5 * rate * t_flight), rate]);
                }
            }
        }
    }
    for i in 1..=REST_STARTS {
        let delta = fixed_points::clustered(0.0, p.beta, i as f64 / (REST_STARTS + 1) as f64);
        out.push([delta, 0.0, 0.0]);
    }
    out.extend_from_slice(&search.guesses);
    Ok(out)
}

fn check<S: Spring>(
    hopper: &Hopper<S>,
    level: Level,
    period: usize,
    opts: &StanceOptions,
    starts: &[[f64; 3]],
) -> Result<(), Error> {
    let p = hopper.params();
    if p.d <= 0.0 {
        return Err(Error::InvalidInput(
            "the pitching gaits need a hip offset d > 0; for d = 0 use the point-mass fixed points",
        ));
    }
    let (name, value) = match level {
        Level::Speed(v) => ("v", v),
        Level::Energy(e) => ("energy", e),
    };
    if !(value.is_finite() && value > 0.0) {
        return Err(Error::InvalidParameter {
            name,
            value,
            range: "finite and > 0",
        });
    }
    crate::maps::evaluate::check_stance_options(opts)?;
    fixed_points::check_period("period", period)?;
    if let Some(bad) = starts.iter().flatten().find(|g| !g.is_finite()) {
        return Err(Error::InvalidParameter {
            name: "guess",
            value: *bad,
            range: "finite (δ, θ, θ̇) rows",
        });
    }
    Ok(())
}

/// Starts solved per chunk between progress records.
const CHUNK: usize = 32;

/// Every orbit of least period `period` found from the search's [`starts`] on `level` and, for
/// period 1, the [`symmetric_starts`] of its scan, each once, ordered by its first point's
/// (δ, θ, θ̇). The progress recorded is the solving of the starts (the scan records none).
pub fn pitch_orbits<S: Spring + Clone>(
    hopper: &Hopper<S>,
    level: Level,
    period: usize,
    opts: &StanceOptions,
    search: &Search,
    exec: &Executor,
) -> Result<Vec<PitchOrbit>, Error> {
    let found = pitch_gaits(hopper, level, period, opts, search, exec)?;
    Ok(found.gaits.into_iter().map(|g| g.orbit).collect())
}

/// The orbits of [`pitch_orbits`], each with the starts that reached it and whether the scan's
/// window certifies it, and that window.
pub fn pitch_gaits<S: Spring + Clone>(
    hopper: &Hopper<S>,
    level: Level,
    period: usize,
    opts: &StanceOptions,
    search: &Search,
    exec: &Executor,
) -> Result<Gaits, Error> {
    let mut phases = Phases::new(hopper, level, period, opts, search, &exec.quiet())?;
    phases.scan(&exec.quiet())?;
    phases.solve(exec)
}

/// A gait search in its phases, for a caller that watches each with its own progress: the
/// multi-start's starts ([`Phases::new`]), the symmetric scan ([`Phases::scan`], period 1
/// with a scan), and the solving of every start ([`Phases::solve`]).
pub struct Phases<'a, S: Spring + Clone> {
    hopper: &'a Hopper<S>,
    level: Level,
    period: usize,
    opts: &'a StanceOptions,
    scan: Option<Scan>,
    starts: Vec<[f64; 3]>,
    /// The first `scanned` starts are the scan's.
    scanned: usize,
    window: Option<Window>,
}

impl<'a, S: Spring + Clone> Phases<'a, S> {
    /// The search checked, and the multi-start's starts.
    pub fn new(
        hopper: &'a Hopper<S>,
        level: Level,
        period: usize,
        opts: &'a StanceOptions,
        search: &Search,
        exec: &Executor,
    ) -> Result<Self, Error> {
        Ok(Self {
            starts: starts(hopper, level, period, opts, search, exec)?,
            hopper,
            level,
            period,
            opts,
            scan: search.scan.filter(|_| period == 1),
            scanned: 0,
            window: None,
        })
    }

    /// The rows the symmetric scan records as its progress, `None` without a scan.
    pub fn scan_rows(&self) -> Option<usize> {
        self.scan.map(|scan| scan_rows(self.level, &scan))
    }

    /// The symmetric scan's starts, put before the others (a gait they reach is the scan's).
    pub fn scan(&mut self, exec: &Executor) -> Result<(), Error> {
        let Some(scan) = self.scan else {
            return Ok(());
        };
        let Scanned { mut starts, window } =
            symmetric_starts(self.hopper, self.level, self.opts, &scan, exec)?;
        self.scanned = starts.len();
        starts.append(&mut self.starts);
        self.starts = starts;
        self.window = Some(window);
        Ok(())
    }

    /// The starts to solve.
    pub fn starts(&self) -> usize {
        self.starts.len()
    }

    /// Every start solved (the progress recorded is the starts done), and the gaits certified.
    pub fn solve(self, exec: &Executor) -> Result<Gaits, Error> {
        let found = sourced_orbits_from(
            self.hopper,
            self.level,
            self.period,
            self.opts,
            &self.starts,
            self.scanned,
            exec,
        )?;
        Ok(certify(self.hopper, self.window, found))
    }
}

/// The gaits of `found` with their certificates from the scan's `window`.
pub fn certify<S: Spring>(
    hopper: &Hopper<S>,
    window: Option<Window>,
    found: Vec<(PitchOrbit, Source)>,
) -> Gaits {
    let gaits = found
        .into_iter()
        .map(|(orbit, source)| {
            let certified = source == Source::Scan
                && window.is_some_and(|w| w.contains(hopper.params(), &orbit));
            Gait {
                orbit,
                source,
                certified,
            }
        })
        .collect();
    Gaits { gaits, window }
}

/// Every orbit of least period `period` reached from `starts` (δ, θ, θ̇) on `level`, each once,
/// ordered by its first point's (δ, θ, θ̇). Starts are solved in parallel, in chunks, after each
/// of which the number of starts done is recorded in `exec`. The result does not depend on the
/// thread count of `exec`.
pub fn pitch_orbits_from<S: Spring + Clone>(
    hopper: &Hopper<S>,
    level: Level,
    period: usize,
    opts: &StanceOptions,
    starts: &[[f64; 3]],
    exec: &Executor,
) -> Result<Vec<PitchOrbit>, Error> {
    let found = sourced_orbits_from(hopper, level, period, opts, starts, 0, exec)?;
    Ok(found.into_iter().map(|(o, _)| o).collect())
}

/// The orbits of [`pitch_orbits_from`], each with its [`Source`]: the first `scanned` starts
/// are the symmetric scan's, and an orbit one of them reaches is the scan's.
pub fn sourced_orbits_from<S: Spring + Clone>(
    hopper: &Hopper<S>,
    level: Level,
    period: usize,
    opts: &StanceOptions,
    starts: &[[f64; 3]],
    scanned: usize,
    exec: &Executor,
) -> Result<Vec<(PitchOrbit, Source)>, Error> {
    check(hopper, level, period, opts, starts)?;
    let mut solved: Vec<Option<PitchOrbit>> = Vec::with_capacity(starts.len());
    let one = |s: &[f64; 3]| {
        solve(
            hopper,
            level,
            period,
            Vector3::from(*s),
            opts,
            exec.control(),
        )
        .map(|(_, e)| orbit(hopper, e))
    };
    for (k, chunk) in starts.chunks(CHUNK).enumerate() {
        solved.extend(exec.map(chunk, &one)?);
        exec.record(k * CHUNK + chunk.len());
    }
    let mut orbits: Vec<(PitchOrbit, Source)> = Vec::new();
    for (k, solution) in solved.into_iter().enumerate() {
        let Some(o) = solution else {
            continue;
        };
        let source = if k < scanned {
            Source::Scan
        } else {
            Source::MultiStart
        };
        if (1..period).any(|j| same_state(&o.points[j], &o.points[0])) {
            continue;
        }
        // The scan's starts come first: a gait the scan reaches is the scan's, whatever else
        // reaches it.
        let seen = orbits.iter().any(|(q, _)| {
            q.points
                .iter()
                .zip(&o.points)
                .all(|(a, b)| same_state(a, b))
        });
        if !seen {
            orbits.push((o, source));
        }
    }
    orbits.sort_by(|(a, _), (b, _)| {
        let (x, y) = (&a.points[0], &b.points[0]);
        x.delta
            .total_cmp(&y.delta)
            .then(x.theta.total_cmp(&y.theta))
            .then(x.omega.total_cmp(&y.omega))
    });
    Ok(orbits)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::model::spring::LinearSpring;
    use std::f64::consts::PI;

    fn figure5(d: f64, inertia: f64, protocol: Protocol) -> Hopper<LinearSpring> {
        let p = Params {
            d,
            inertia: Some(inertia),
            protocol,
            ..Params::new(1.0, 1.5, 1.0)
        };
        Hopper::new(LinearSpring { k: 100.0 }, p).unwrap()
    }

    #[test]
    fn orbits_return_to_themselves_with_an_energy_eigenvalue_of_one() {
        // Tight tolerances: the somersaulting gaits' multipliers reach −200, and the map's error
        // at the default rtol = 1e-10 is a few 1e-8 there.
        let mut opts = StanceOptions::default();
        opts.tol.rtol = 1e-12;
        opts.tol.atol = 1e-14;
        // Figure 5(a) with the whole search, 5(b) (stiff pitch, slow in a debug build) from its
        // gait's neighbourhood only.
        let cases = [
            (0.015, 2.25e-2, 7.93, None),
            (0.15, 2.25e-4, 8.26, Some([0.124, -0.3184, -3.048])),
        ];
        for (d, inertia, v, guess) in cases {
            let h = figure5(d, inertia, Protocol::Inertial);
            let level = Level::Speed(v);
            let starts = match guess {
                Some(g) => vec![g],
                None => starts(
                    &h,
                    level,
                    1,
                    &opts,
                    &Search::default(),
                    &Executor::default(),
                )
                .unwrap(),
            };
            let found =
                pitch_orbits_from(&h, level, 1, &opts, &starts, &Executor::default()).unwrap();
            assert!(!found.is_empty());
            for o in &found {
                let td = o.points[0];
                assert!((td.v - v).abs() < 1e-12);
                // The map without the variational equations is another integration.
                let next = crate::model::pitch::return_map(&h, &td, &opts).next;
                assert!((next.delta - td.delta).abs() < 1e-8, "{o:?}");
                assert!(wrap(next.theta - td.theta).abs() < 1e-8, "{o:?} {next:?}");
                assert!((next.omega - td.omega).abs() < 1e-8 * (1.0 + td.omega.abs()));
                assert!((next.v - v).abs() < 1e-8);
                let one = o
                    .eigenvalues
                    .iter()
                    .map(|l| (l - Complex::new(1.0, 0.0)).norm())
                    .fold(f64::INFINITY, f64::min);
                assert!(one < 1e-7, "{:?}", o.eigenvalues);
            }
        }
    }

    #[test]
    fn the_energy_level_finds_the_gaits_of_the_speed() {
        let opts = StanceOptions::default();
        let h = figure5(0.015, 2.25e-2, Protocol::Body);
        let at_speed = pitch_orbits(
            &h,
            Level::Speed(7.93),
            1,
            &opts,
            &Search::default(),
            &Executor::default(),
        )
        .unwrap();
        for o in &at_speed {
            let on_level = pitch_orbits(
                &h,
                Level::Energy(o.energy),
                1,
                &opts,
                &Search {
                    rates: 1,
                    guesses: vec![[o.points[0].delta, o.points[0].theta, o.points[0].omega]],
                    scan: None,
                },
                &Executor::default(),
            )
            .unwrap();
            let same = on_level
                .iter()
                .find(|q| same_state(&q.points[0], &o.points[0]))
                .expect("the gait on its own energy level");
            assert!((same.points[0].v - 7.93).abs() < 1e-9);
            for (a, b) in same.multipliers.iter().zip(&o.multipliers) {
                assert!((a - b).norm() < 1e-9);
            }
        }
    }

    #[test]
    fn a_gait_reached_from_the_scan_is_the_scans() {
        let opts = StanceOptions::default();
        let h = figure5(0.015, 2.25e-2, Protocol::Inertial);
        let level = Level::Speed(7.93);
        let start = [0.147, -0.0103, -0.0871];
        let exec = Executor::default();
        let sources = |starts: &[[f64; 3]], scanned| {
            sourced_orbits_from(&h, level, 1, &opts, starts, scanned, &exec)
                .unwrap()
                .into_iter()
                .map(|(_, s)| s)
                .collect::<Vec<_>>()
        };
        assert_eq!(sources(&[start], 1), [Source::Scan]);
        assert_eq!(sources(&[start], 0), [Source::MultiStart]);
        // Reached by both: the scan's.
        assert_eq!(sources(&[start, start], 1), [Source::Scan]);
    }

    #[test]
    fn wrap_is_into_the_half_open_circle() {
        assert_eq!(wrap(PI), PI);
        assert_eq!(wrap(-PI), PI);
        assert!((wrap(3.0 * PI + 0.1) - (-PI + 0.1)).abs() < 1e-12);
        assert!((wrap(-0.2) + 0.2).abs() < 1e-15);
    }

    #[test]
    fn a_point_mass_is_refused() {
        let h = Hopper::new(LinearSpring { k: 100.0 }, Params::new(1.0, 1.5, 1.0)).unwrap();
        let r = pitch_orbits(
            &h,
            Level::Speed(8.0),
            1,
            &StanceOptions::default(),
            &Search::default(),
            &Executor::default(),
        );
        assert!(matches!(r, Err(Error::InvalidInput(_))));
    }
}
