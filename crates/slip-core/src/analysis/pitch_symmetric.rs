//! Symmetric period-1 gaits of the pitching body, bracketed on a grid (section 2.3: the gaits
//! of Figure 5 are "symmetric 1:1 motions").
//!
//! Stance (2.4) and flight are reversible under the reflection
//! R (x, y, θ, ẋ, ẏ, θ̇) = (−x, y, −θ, ẋ, −ẏ, θ̇) with time reversed (x from the foot in stance;
//! the hip G + d (−sin θ, cos θ) is reflected with the centre of mass). A gait is symmetric when
//! its flight's apex and its stance's middle are fixed by R: at the apex (ẏ = 0) θ ∈ {0, π},
//! and as the centre of mass passes over the foot (x = 0) θ ∈ {0, π} and ẏ = 0. Flight and
//! stance are then each the mirror image of themselves in time, the liftoff is the touchdown
//! reflected, and the stride returns to its touchdown.
//!
//! A touchdown after a symmetric apex is fixed by two numbers (δ, s), s the pitch turned since
//! the apex: θ_TD = θ_apex + s, and the fall from the apex lasts v sin δ / g, so
//! θ̇ = s g / (v sin δ). At a given speed that is the whole touchdown; on an energy level v
//! solves ½ m v² + ½ I θ̇² = E − m g y_G(θ_TD), a quadratic in v² with two roots. The stance
//! from that touchdown to the passage over the foot leaves two residuals, the pitch θ there
//! (continued from the touchdown's, not wrapped) less a multiple of π, and ẏ / v; they vanish
//! together exactly at the symmetric gaits. They are evaluated on a grid over δ ∈ (0, β) and
//! s ∈ [−π, π] (up to a whole turn per flight, the window of the pitch-rate starts of
//! [`crate::analysis::pitch_gaits`]; two more cells at each end), for each apex pitch and root, with the
//! residuals' derivatives at every node. A cell where both residuals may vanish is halved, up to
//! [`MAX_DEPTH`] times, until they are resolved on it: linear along its edges to the trapezoid
//! rule's accuracy, and without a fold (a sign change of their Jacobian's determinant, which
//! can put two gaits in one cell, as near a saddle node). Every resolved cell where both change
//! sign, for any multiple of π between its corners' pitches, is refined by Newton's method in
//! (δ, s) and handed on as a start of the gait search, whose Newton iteration on the full map
//! decides.
//!
//! The scan is certified over its [`Window`]: every symmetric gait with δ between the grid's
//! first and last node, at most [`TURNS_PER_FLIGHT`] turns per flight (|s| ≤ π) and multipliers
//! of modulus at most [`MAX_MULTIPLIER`] is bracketed on the adaptively resolved grid, but
//! where cells stay unresolved after [`MAX_DEPTH`] halvings ([`Window::unresolved`] counts
//! them). Figure 5's four hoppers give the same symmetric gaits in the window from base grids
//! of 24 to 48 nodes per axis; gaits with larger multipliers vary on scales the halvings do not
//! reach (Figure 5(b) with the inertial protocol: a pair with multipliers 4.4·10⁵ and 4.6·10⁵
//! at δ ≈ 0.104, 8·10⁻⁴ apart, of which a base grid of 32 finds one, also at rtol = 1e-12: the
//! grid's resolution, not the integration's). A stiff pitch (Figure 5(b): m d² / I = 100) makes
//! θ at the passage oscillate in s on a scale of 0.1 rad: the halving resolves it. Near δ = 0
//! gaits accumulate, with ever faster spin; no grid finds them all, and the window stops at the
//! grid's first node.

use crate::analysis::fixed_points::clustered;
use crate::base::batch::Executor;
use crate::base::error::Error;
use crate::model::gravity::step_capped;
use crate::model::hopper::{Hopper, Params};
use crate::model::hybrid::{StanceOptions, stance_time_bound};
use crate::model::hybrid::{StanceSystem, integrate};
use crate::model::pitch::{self, RigidBody, Touchdown};
use crate::model::pitch_level::{Level, PitchOrbit, same_start, touchdown_height, wrap};
use crate::model::spring::Spring;
use crate::numerics::ode::State;
use std::f64::consts::PI;

/// The grid of the symmetric scan.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Scan {
    /// Touchdown angles δ, clustered towards both ends of (0, β) (at least 4).
    pub deltas: usize,
    /// Pitch angles s turned from the apex to the touchdown, over [−π, π] (at least 4).
    pub turns: usize,
}

impl Default for Scan {
    fn default() -> Self {
        Self {
            deltas: DEFAULT_NODES,
            turns: DEFAULT_NODES,
        }
    }
}

/// Grid nodes per axis of the default scan.
pub const DEFAULT_NODES: usize = 32;

/// Whole turns of the body per flight, each way, that the scan is certified over: the pitch s
/// turned from the apex to the touchdown (half the flight's) within ±π.
pub const TURNS_PER_FLIGHT: f64 = 1.0;

/// The largest multiplier modulus the scan is certified over (see the module's documentation).
pub const MAX_MULTIPLIER: f64 = 1e5;

/// How far a touchdown's apex pitch may be from 0 or π for its gait to count as symmetric: the
/// gaits are solved to the integration's error (~1e-9 rad, 1e-10 to 1e-12 for Figure 5's), and
/// an asymmetric gait this close to the symmetric set is met only next to a bifurcation that
/// breaks the symmetry.
const SYMMETRIC: f64 = 1e-6;

/// What the symmetric scan searched: every symmetric period-1 gait inside it is bracketed,
/// but where the grid stayed unresolved.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Window {
    /// Touchdown angles δ from the grid's first node to its last.
    pub delta: [f64; 2],
    /// Whole turns of the body per flight, each way ([`TURNS_PER_FLIGHT`]).
    pub turns_per_flight: f64,
    /// The largest multiplier modulus ([`MAX_MULTIPLIER`]).
    pub max_multiplier: f64,
    /// The base grid's nodes in δ and in s.
    pub nodes: [usize; 2],
    /// Halvings of a cell at most ([`MAX_DEPTH`]).
    pub halvings: usize,
    /// Cells where both residuals may vanish that were still unresolved after the last halving
    /// (a fold or a curvature finer than the finest cell, or the pitch spanning too many
    /// multiples of π): a symmetric gait there may be missed.
    pub unresolved: usize,
}

impl Window {
    /// Whether `orbit` is a symmetric period-1 gait inside the window: a symmetric apex
    /// (θ − s ∈ {0, π}, s = θ̇ v sin δ / g the pitch turned in the fall from it), δ, s and the
    /// multipliers within the window's bounds.
    pub fn contains(&self, p: &Params, orbit: &PitchOrbit) -> bool {
        let [td] = orbit.points.as_slice() else {
            return false;
        };
        let largest = orbit
            .multipliers
            .iter()
            .map(|m| m.norm())
            .fold(0.0, f64::max);
        let s = td.omega * td.v * td.delta.sin() / p.g;
        let apex = wrap(td.theta - s).abs();
        apex.min(PI - apex) < SYMMETRIC
            && s.abs() <= PI * self.turns_per_flight
            && (self.delta[0]..=self.delta[1]).contains(&td.delta)
            && largest <= self.max_multiplier
    }
}

/// The scan's starts and the window they were searched in.
#[derive(Debug, Clone, PartialEq)]
pub struct Scanned {
    /// Starting points (δ, θ, θ̇) of the symmetric gaits, in a fixed order.
    pub starts: Vec<[f64; 3]>,
    /// What was searched.
    pub window: Window,
}

/// One sheet of touchdowns after a symmetric apex: the apex pitch (0 or π) and, on an energy
/// level, the root of the quadratic in v² (+1 the fast root, −1 the slow one).
#[derive(Debug, Clone, Copy)]
struct Sheet {
    apex: f64,
    root: f64,
}

fn sheets(level: Level) -> Vec<Sheet> {
    let roots: &[f64] = match level {
        Level::Speed(_) => &[1.0],
        Level::Energy(_) => &[1.0, -1.0],
    };
    [0.0, PI]
        .iter()
        .flat_map(|&apex| roots.iter().map(move |&root| Sheet { apex, root }))
        .collect()
}

/// The touchdown after a symmetric apex on `sheet` with touchdown angle δ and pitch s turned
/// since the apex, or `None` where there is none on the level (or it leaves d |θ̇| < v).
fn touchdown(p: &Params, level: Level, sheet: Sheet, delta: f64, s: f64) -> Option<Touchdown> {
    let sd = delta.sin();
    if sd <= 0.0 || p.g <= 0.0 {
        return None;
    }
    let theta = sheet.apex + s;
    // θ̇ v = s g / sin δ
    let spin = s * p.g / sd;
    let v = match level {
        Level::Speed(v) => v,
        Level::Energy(e) => {
            let inertia = p.inertia?;
            let (y, _) = touchdown_height(p, theta);
            // ½ m u² − E′ u + ½ I spin² = 0 in u = v²
            let ep = e - p.m * p.g * y;
            let q = p.m * inertia * spin * spin;
            let disc = ep * ep - q;
            if ep <= 0.0 || disc.is_nan() || disc < 0.0 {
                return None;
            }
            let fast = (ep + disc.sqrt()) / p.m;
            // The product of the roots is q / m²: no cancellation in the slow one.
            let u = if sheet.root > 0.0 {
                fast
            } else {
                q / (p.m * p.m * fast)
            };
            if u.is_nan() || u <= 0.0 {
                return None;
            }
            u.sqrt()
        }
    };
    let omega = spin / v;
    (p.d * omega.abs() < v).then_some(Touchdown {
        v,
        delta,
        theta,
        omega,
    })
}

/// The stance whose "leg" event is the passage of the centre of mass over the foot: x rises
/// through zero.
struct MidStance<'a, S: Spring>(RigidBody<'a, S>);

impl<S: Spring> StanceSystem<8> for MidStance<'_, S> {
    fn rhs<T: crate::numerics::scalar::Scalar>(&self, y: &[T; 8]) -> [T; 8] {
        self.0.rhs(y)
    }
    fn leg<T: crate::numerics::scalar::Scalar>(&self, y: &[T; 8]) -> T {
        y[0]
    }
    fn height(&self, y: &[f64; 8]) -> f64 {
        self.0.height(y)
    }
    fn eta0(&self) -> f64 {
        self.0.eta0()
    }
}

/// (θ, ẏ / v) as the centre of mass passes over the foot, in a stance from `td` (θ continued
/// from the touchdown's, not wrapped: it is smooth in the touchdown, where sin θ oscillates
/// faster than any grid at the spin of a grazing touchdown); `None`
/// where the stance is not entered, or ends or turns back before that passage.
fn residual<S: Spring>(
    hopper: &Hopper<S>,
    td: &Touchdown,
    opts: &StanceOptions,
) -> Option<[f64; 2]> {
    let p = hopper.params();
    let s0 = pitch::touchdown_state(hopper, [td.v, td.delta, td.theta, td.omega]);
    if !pitch::enters_stance(hopper, td.theta, &s0) || s0[1] <= 0.0 || s0[0] >= 0.0 {
        return None;
    }
    let sys = MidStance(RigidBody::new(hopper));
    let t_end = stance_time_bound(p.eta0, p.g, td.v, opts.max_crossings);
    let be = pitch::placement_angle(p.protocol, p.beta, td.theta);
    let opts = step_capped(opts, hopper, td.v, td.delta, be);
    let start = State::<8>::from(pitch::to_stance(&s0));
    let mid = integrate(&sys, &start, t_end, &opts, None).ok()?;
    let y: [f64; 8] = mid.y.into();
    // Past the foot with the leg still compressed and the body moving forwards.
    if sys.0.leg(&y) >= 0.0 || y[5] <= 0.0 {
        return None;
    }
    Some([y[2], y[6] / td.v])
}

/// Nodes of the pitch turned past each end of [−π, π].
const PAD: i64 = 2;

/// The grid's nodes: δ clustered towards both ends of (0, β), s uniform over [−π, π] (the
/// window's [`TURNS_PER_FLIGHT`]) and [`PAD`] nodes beyond.
fn nodes(p: &Params, scan: &Scan) -> (Vec<f64>, Vec<f64>) {
    let n = scan.deltas;
    let deltas = (1..=n)
        .map(|i| clustered(0.0, p.beta, i as f64 / (n + 1) as f64))
        .collect();
    // Two cells past each end: a gait at the window's edge is then inside a cell, not on the
    // grid's boundary (the body protocol's somersaults cluster at s = ±π).
    let m = scan.turns as i64;
    let half = PI * TURNS_PER_FLIGHT;
    let turns = (-PAD..m + PAD)
        .map(|j| -half + 2.0 * half * j as f64 / (m - 1) as f64)
        .collect();
    (deltas, turns)
}

/// The scan's work in units of its progress: each row of the grid (one δ on one sheet) is
/// counted twice, once for its nodes and once for its share of the cells refined after all
/// rows.
pub fn scan_rows(level: Level, scan: &Scan) -> usize {
    2 * sheets(level).len() * scan.deltas
}

pub(crate) fn check_scan(scan: &Scan) -> Result<(), Error> {
    for (name, n) in [("scan deltas", scan.deltas), ("scan turns", scan.turns)] {
        if !(4..=4096).contains(&n) {
            return Err(Error::InvalidParameter {
                name,
                value: n as f64,
                range: "an integer in [4, 4096]",
            });
        }
    }
    Ok(())
}

/// Rows evaluated between progress records.
const CHUNK: usize = 8;
/// Cells refined between progress records.
const REFINE_CHUNK: usize = 64;
/// Multiples of π a cell's pitches may span; beyond, the cell is not resolved and is skipped.
const MAX_LEVELS: usize = 64;
/// Newton steps of a cell's refinement.
const REFINE_ITERATIONS: usize = 20;

/// Starting points (δ, θ, θ̇) of the symmetric period-1 gaits on `level`, in a fixed order, and
/// the window searched: the grid's cells are halved until the residuals are resolved (see
/// [`resolved`]), and every resolved cell where both residuals change sign is refined in (δ, s)
/// (see the module's documentation). The grid's rows, then its cells, are evaluated in
/// parallel, in chunks, after each of which the work done (of [`scan_rows`]) is recorded in
/// `exec`. The result does not depend on the thread count.
pub fn symmetric_starts<S: Spring>(
    hopper: &Hopper<S>,
    level: Level,
    opts: &StanceOptions,
    scan: &Scan,
    exec: &Executor,
) -> Result<Scanned, Error> {
    check_scan(scan)?;
    let p = *hopper.params();
    let (deltas, turns) = nodes(&p, scan);
    let sheets = sheets(level);
    let rows: Vec<(usize, usize)> = (0..sheets.len())
        .flat_map(|k| (0..deltas.len()).map(move |i| (k, i)))
        .collect();
    let eval = |sheet: Sheet, delta: f64, s: f64| -> Option<[f64; 2]> {
        let td = touchdown(&p, level, sheet, delta, s)?;
        residual(hopper, &td, opts)
    };
    let mut values: Vec<Vec<Option<Node>>> = Vec::with_capacity(rows.len());
    let row = |&(sheet, i): &(usize, usize)| -> Vec<Option<Node>> {
        let f = |d: f64, s: f64| eval(sheets[sheet], d, s);
        turns.iter().map(|&s| node(&f, deltas[i], s)).collect()
    };
    for (k, chunk) in rows.chunks(CHUNK).enumerate() {
        values.extend(exec.map(chunk, &row)?);
        exec.record(k * CHUNK + chunk.len());
    }
    let at = |sheet: usize, i: usize, j: usize| values[sheet * deltas.len() + i][j];
    let cells: Vec<(usize, [f64; 4], [Option<Node>; 4])> = (0..sheets.len())
        .flat_map(|sheet| {
            let (n, m) = (deltas.len(), turns.len());
            (0..n - 1).flat_map(move |i| (0..m - 1).map(move |j| (sheet, i, j)))
        })
        .map(|(sheet, i, j)| {
            let cell = [deltas[i], deltas[i + 1], turns[j], turns[j + 1]];
            let corners = [
                at(sheet, i, j),
                at(sheet, i + 1, j),
                at(sheet, i, j + 1),
                at(sheet, i + 1, j + 1),
            ];
            (sheet, cell, corners)
        })
        .filter(|(_, _, corners)| corners.iter().any(|c| c.is_some()))
        .collect();
    let mut refined: Vec<(bool, [f64; 3])> = Vec::new();
    let total_cells = cells.len().max(1);
    let refine_cell = |&(sheet, cell, corners): &(usize, [f64; 4], [Option<Node>; 4])| {
        let sheet = sheets[sheet];
        let f = |d: f64, s: f64| eval(sheet, d, s);
        let mut leaves = Vec::new();
        resolve(&f, cell, corners, 0, &mut leaves);
        let mut found = Vec::new();
        let mut unresolved = 0;
        for leaf in leaves {
            let levels = bracket_levels(&f, leaf.cell, leaf.values, &mut found);
            unresolved += usize::from(!(leaf.resolved && levels));
        }
        let starts = found
            .into_iter()
            .filter_map(|(converged, delta, s)| {
                let td = touchdown(&p, level, sheet, delta, s)?;
                Some((converged, [td.delta, td.theta, td.omega]))
            })
            .collect::<Vec<_>>();
        (starts, unresolved)
    };
    let mut unresolved = 0;
    for (k, chunk) in cells.chunks(REFINE_CHUNK).enumerate() {
        let done = (k * REFINE_CHUNK + chunk.len()) * rows.len() / total_cells;
        for (starts, n) in exec.map(chunk, &refine_cell)? {
            refined.extend(starts);
            unresolved += n;
        }
        exec.record(rows.len() + done);
    }
    if cells.is_empty() {
        exec.record(2 * rows.len());
    }
    // Neighbouring cells of one crossing refine to one gait: it is solved once.
    let mut out: Vec<[f64; 3]> = Vec::with_capacity(refined.len());
    for (converged, x) in refined {
        let repeated = converged && out.iter().any(|y| same_start(&x, y));
        if !repeated {
            out.push(x);
        }
    }
    let window = Window {
        delta: [deltas[0], deltas[deltas.len() - 1]],
        turns_per_flight: TURNS_PER_FLIGHT,
        max_multiplier: MAX_MULTIPLIER,
        nodes: [scan.deltas, scan.turns],
        halvings: MAX_DEPTH,
        unresolved,
    };
    Ok(Scanned {
        starts: out,
        window,
    })
}

/// A grid node: the residuals and their forward-difference derivatives, `dr[k][i]` = ∂rᵢ/∂xₖ
/// in x = (δ, s).
#[derive(Debug, Clone, Copy)]
struct Node {
    r: [f64; 2],
    dr: [[f64; 2]; 2],
}

/// The difference step of a node's derivatives: the residuals' integration error (~1e-10) over
/// it leaves a relative error of ~1e-3, ample for judging resolution.
const NODE_STEP: f64 = 1e-7;

fn node(f: &dyn Fn(f64, f64) -> Option<[f64; 2]>, d: f64, s: f64) -> Option<Node> {
    let r = f(d, s)?;
    let slope = |at: Option<[f64; 2]>, h: f64| at.map(|q| [(q[0] - r[0]) / h, (q[1] - r[1]) / h]);
    let along_d =
        slope(f(d + NODE_STEP, s), NODE_STEP).or_else(|| slope(f(d - NODE_STEP, s), -NODE_STEP))?;
    let along_s =
        slope(f(d, s + NODE_STEP), NODE_STEP).or_else(|| slope(f(d, s - NODE_STEP), -NODE_STEP))?;
    Some(Node {
        r,
        dr: [along_d, along_s],
    })
}

/// Whether the residuals are resolved on a cell: along each edge the change of each residual is
/// the trapezoid rule's of its derivatives at the ends, to [`CONSISTENCY`] of the change the
/// derivatives span over the cell. A residual that curves or oscillates within the cell (the
/// stiff pitch's θ at the passage, Figure 5(b)) or jumps (where the stance changes type) fails,
/// and so does a cell with a fold inside.
fn resolved(cell: [f64; 4], c: [Node; 4]) -> bool {
    let [d0, d1, s0, s1] = cell;
    let (wd, ws) = (d1 - d0, s1 - s0);
    // A fold of (δ, s) ↦ residuals inside (the Jacobian's determinant changes sign between
    // corners) can put two crossings in the cell, as near a saddle node, where refining it
    // finds one.
    let det = c.map(|n| n.dr[0][0] * n.dr[1][1] - n.dr[1][0] * n.dr[0][1]);
    if det.iter().any(|&x| x > 0.0) && det.iter().any(|&x| x < 0.0) {
        return false;
    }
    // (a, b, direction, width) of the four edges, corners in the order (00, 10, 01, 11).
    let edges = [(0, 1, 0, wd), (2, 3, 0, wd), (0, 2, 1, ws), (1, 3, 1, ws)];
    (0..2).all(|i| {
        let span = c
            .iter()
            .map(|n| n.dr[0][i].abs() * wd + n.dr[1][i].abs() * ws)
            .fold(0.0, f64::max);
        edges.iter().all(|&(a, b, k, w)| {
            let change = c[b].r[i] - c[a].r[i];
            let trapezoid = 0.5 * (c[a].dr[k][i] + c[b].dr[k][i]) * w;
            (change - trapezoid).abs() <= CONSISTENCY * span + 1e-9
        })
    })
}

/// Whether both residuals may vanish in a cell: each residual's corner values, widened by the
/// change its derivatives span over the cell, reach zero (θ: a multiple of π). Cells where one
/// stays away are not halved: most of the grid, where ẏ at the passage is far from zero.
fn may_vanish(cell: [f64; 4], c: [Node; 4]) -> bool {
    let [d0, d1, s0, s1] = cell;
    let (wd, ws) = (d1 - d0, s1 - s0);
    let hull = |i: usize| {
        let span = c
            .iter()
            .map(|n| n.dr[0][i].abs() * wd + n.dr[1][i].abs() * ws)
            .fold(0.0, f64::max);
        let lo = c.iter().map(|n| n.r[i]).fold(f64::INFINITY, f64::min);
        let hi = c.iter().map(|n| n.r[i]).fold(f64::NEG_INFINITY, f64::max);
        (lo - span, hi + span)
    };
    let (t0, t1) = hull(0);
    let (y0, y1) = hull(1);
    (t0 / PI).ceil() <= (t1 / PI).floor() && y0 <= 0.0 && y1 >= 0.0
}

/// The trapezoid rule's allowed defect, in units of the cell's derivative span.
const CONSISTENCY: f64 = 0.2;
/// Halvings of a cell whose residuals are not resolved on it.
pub const MAX_DEPTH: usize = 6;
/// Halvings of a cell with corners off the map's domain (the passage over the foot not
/// reached, or d |θ̇| ≥ v): enough to bring the grid to the domain's edge.
const EDGE_DEPTH: usize = 2;

/// The four quarters of a cell `[δ0, δ1, s0, s1]` with their corners' values (corners in the
/// order (00, 10, 01, 11)): the cell's own at its corners, `at` at the five new nodes.
fn quarters<T: Copy>(
    cell: [f64; 4],
    corners: [T; 4],
    at: impl Fn(f64, f64) -> T,
) -> [([f64; 4], [T; 4]); 4] {
    let [d0, d1, s0, s1] = cell;
    let (dm, sm) = (0.5 * (d0 + d1), 0.5 * (s0 + s1));
    let [c00, c10, c01, c11] = corners;
    let (m0, m1) = (at(dm, s0), at(dm, s1));
    let (l, r, c) = (at(d0, sm), at(d1, sm), at(dm, sm));
    [
        ([d0, dm, s0, sm], [c00, m0, l, c]),
        ([dm, d1, s0, sm], [m0, c10, c, r]),
        ([d0, dm, sm, s1], [l, c, c01, m1]),
        ([dm, d1, sm, s1], [c, r, m1, c11]),
    ]
}

/// A leaf of a cell's quadtree.
struct Leaf {
    cell: [f64; 4],
    /// The residuals at its corners.
    values: [[f64; 2]; 4],
    /// Whether they are resolved on it, or it is only [`MAX_DEPTH`] deep.
    resolved: bool,
}

/// The leaves of a cell's quadtree: the cell itself when its residuals are resolved on it (or it
/// is [`MAX_DEPTH`] deep), else the leaves of its quarters. Only leaves with four defined corners
/// are kept.
fn resolve(
    f: &dyn Fn(f64, f64) -> Option<[f64; 2]>,
    cell: [f64; 4],
    corners: [Option<Node>; 4],
    depth: usize,
    out: &mut Vec<Leaf>,
) {
    let defined = corners.iter().filter(|c| c.is_some()).count();
    let full = match corners {
        [Some(a), Some(b), Some(c), Some(d)] => Some([a, b, c, d]),
        _ => None,
    };
    match full {
        Some(c) if !may_vanish(cell, c) => return,
        Some(c) => {
            let ok = resolved(cell, c);
            if ok || depth >= MAX_DEPTH {
                out.push(Leaf {
                    cell,
                    values: c.map(|n| n.r),
                    resolved: ok,
                });
                return;
            }
        }
        None if depth >= EDGE_DEPTH || defined == 0 => return,
        None => {}
    }
    for (quarter, values) in quarters(cell, corners, |d, s| node(f, d, s)) {
        resolve(f, quarter, values, depth + 1, out);
    }
}

/// The starts of a leaf cell: for each multiple kπ between its corners' pitches (θ at the
/// passage is in πℤ at a symmetric gait), when both θ − kπ and ẏ / v change sign among the
/// corners, the refined crossing (see [`cell_starts`]). False when the cell is skipped: its
/// pitches span more than [`MAX_LEVELS`] multiples of π.
fn bracket_levels(
    f: &dyn Fn(f64, f64) -> Option<[f64; 2]>,
    cell: [f64; 4],
    corners: [[f64; 2]; 4],
    out: &mut Vec<(bool, f64, f64)>,
) -> bool {
    let theta = corners.map(|c| c[0]);
    let lo = theta.iter().fold(f64::INFINITY, |m, &t| m.min(t));
    let hi = theta.iter().fold(f64::NEG_INFINITY, |m, &t| m.max(t));
    if hi - lo > MAX_LEVELS as f64 * PI {
        // The pitch is not resolved at all here: a cell would bracket every level.
        return false;
    }
    for level in (lo / PI).ceil() as i64..=(hi / PI).floor() as i64 {
        let pitch = level as f64 * PI;
        let shifted = corners.map(|c| Some([c[0] - pitch, c[1]]));
        if let Some(shifted) = brackets(shifted) {
            let g = |d: f64, s: f64| f(d, s).map(|r| [r[0] - pitch, r[1]]);
            cell_starts(&g, cell, shifted, SUBDIVISIONS, out);
        }
    }
    true
}

/// The residuals at a cell's corners (δ0 s0, δ1 s0, δ0 s1, δ1 s1), the pitch's from one level,
/// when all are defined and both change sign among them.
fn brackets(corners: [Option<[f64; 2]>; 4]) -> Option<[[f64; 2]; 4]> {
    let [a, b, c, d] = corners;
    let c = [a?, b?, c?, d?];
    let changes = |r: usize| {
        let lo = c.iter().map(|x| x[r]).fold(f64::INFINITY, f64::min);
        let hi = c.iter().map(|x| x[r]).fold(f64::NEG_INFINITY, f64::max);
        lo <= 0.0 && hi >= 0.0
    };
    (changes(0) && changes(1)).then_some(c)
}

/// Halvings of a cell whose refinement failed.
const SUBDIVISIONS: usize = 2;

/// Starts from a bracketing cell: its refinement when that converges. Otherwise the cell is
/// halved in both directions and its bracketing quarters are tried, `depth` times (both
/// residuals changing sign among the corners does not put their zero curves' crossing inside:
/// near-parallel curves bracket a row of cells, and where the passage over the foot changes from
/// one stance to the next the residuals jump). A smallest cell whose refinement neither
/// converged nor left it, and whose residuals are smooth on its scale (the centre's value close
/// to the corners' mean), hands on its centre for the full map's iteration to decide.
fn cell_starts(
    f: &dyn Fn(f64, f64) -> Option<[f64; 2]>,
    cell: [f64; 4],
    corners: [[f64; 2]; 4],
    depth: usize,
    out: &mut Vec<(bool, f64, f64)>,
) {
    let refined = refine(f, cell);
    if let Refined::Converged(d, s) = refined {
        out.push((true, d, s));
        return;
    }
    let [d0, d1, s0, s1] = cell;
    let (dm, sm) = (0.5 * (d0 + d1), 0.5 * (s0 + s1));
    let Some(centre) = f(dm, sm) else {
        return;
    };
    if depth == 0 {
        let smooth = (0..2).all(|r| {
            let values = corners.map(|c| c[r]);
            let mean = 0.25 * values.iter().sum::<f64>();
            let spread = values.iter().fold(0.0_f64, |m, v| m.max((v - mean).abs()));
            (centre[r] - mean).abs() <= SMOOTH * spread
        });
        if smooth && refined == Refined::Stalled {
            out.push((false, dm, sm));
        }
        return;
    }
    // The centre is known: it is not evaluated again.
    let at = |d: f64, s: f64| {
        if (d, s) == (dm, sm) {
            Some(centre)
        } else {
            f(d, s)
        }
    };
    for (quarter, values) in quarters(cell, corners.map(Some), at) {
        if let Some(values) = brackets(values) {
            cell_starts(f, quarter, values, depth - 1, out);
        }
    }
}

/// How far (in units of the corners' spread about their mean) a smooth cell's centre may lie
/// from the mean: a linear function puts it on the mean, a jump through the cell at a corner's
/// value, a spread away.
const SMOOTH: f64 = 0.5;

/// How a cell's refinement ended.
#[derive(Debug, Clone, Copy, PartialEq)]
enum Refined {
    /// At a crossing (δ, s).
    Converged(f64, f64),
    /// The iteration left the cell by more than its width: the crossing is not in it.
    Left,
    /// Not converged, or the residuals undefined on the way.
    Stalled,
}

/// Newton's method in (δ, s) on the residuals from the centre of a cell `[δ0, δ1, s0, s1]`, with
/// a forward-difference Jacobian.
fn refine(f: &dyn Fn(f64, f64) -> Option<[f64; 2]>, cell: [f64; 4]) -> Refined {
    let [d0, d1, s0, s1] = cell;
    let (wd, ws) = (d1 - d0, s1 - s0);
    let inside = |d: f64, s: f64| d > d0 - wd && d < d1 + wd && s > s0 - ws && s < s1 + ws;
    let (mut d, mut s) = (0.5 * (d0 + d1), 0.5 * (s0 + s1));
    for _ in 0..REFINE_ITERATIONS {
        let Some(r) = f(d, s) else {
            return Refined::Stalled;
        };
        if r[0].abs().max(r[1].abs()) < 1e-14 {
            return Refined::Converged(d, s);
        }
        let (hd, hs) = (1e-7 * wd.max(1e-3), 1e-7 * ws.max(1e-3));
        let (Some(rd), Some(rs)) = (f(d + hd, s), f(d, s + hs)) else {
            return Refined::Stalled;
        };
        let j = [
            [(rd[0] - r[0]) / hd, (rs[0] - r[0]) / hs],
            [(rd[1] - r[1]) / hd, (rs[1] - r[1]) / hs],
        ];
        let det = j[0][0] * j[1][1] - j[0][1] * j[1][0];
        if det == 0.0 || !det.is_finite() {
            return Refined::Stalled;
        }
        let step_d = -(j[1][1] * r[0] - j[0][1] * r[1]) / det;
        let step_s = -(-j[1][0] * r[0] + j[0][0] * r[1]) / det;
        (d, s) = (d + step_d, s + step_s);
        if !inside(d, s) {
            return Refined::Left;
        }
        // A step a millionth of the cell: the next would be at the integration's noise, and the
        // full map's iteration polishes the start.
        if step_d.abs() < 1e-6 * wd && step_s.abs() < 1e-6 * ws {
            return Refined::Converged(d, s);
        }
    }
    Refined::Stalled
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::analysis::pitch_gaits::{energy, solve};
    use crate::base::control::Control;
    use crate::model::hopper::Protocol;
    use crate::model::spring::LinearSpring;
    use nalgebra::Vector3;

    fn figure5a(protocol: Protocol) -> Hopper<LinearSpring> {
        let p = Params {
            d: 0.015,
            inertia: Some(2.25e-2),
            protocol,
            ..Params::new(1.0, 1.5, 1.0)
        };
        Hopper::new(LinearSpring { k: 100.0 }, p).unwrap()
    }

    #[test]
    fn touchdowns_on_an_energy_level_have_its_energy_and_a_symmetric_apex() {
        for protocol in [Protocol::Inertial, Protocol::Body] {
            let h = figure5a(protocol);
            let p = *h.params();
            let e = 45.0;
            let mut checked = 0;
            for sheet in sheets(Level::Energy(e)) {
                for (delta, s) in [(0.1, 0.3), (0.5, -2.0), (0.9, 3.0)] {
                    let Some(td) = touchdown(&p, Level::Energy(e), sheet, delta, s) else {
                        continue;
                    };
                    assert!((energy(&h, &td) - e).abs() < 1e-12 * e, "{td:?}");
                    // The fall from the apex lasts v sin δ / g, turning the body through s.
                    let turned = td.omega * td.v * delta.sin() / p.g;
                    assert!(
                        (turned - s).abs() < 1e-12 && (td.theta - sheet.apex - s).abs() < 1e-15
                    );
                    checked += 1;
                }
            }
            // The fast root exists at every point (the slow one may spin beyond d |θ̇| < v).
            assert!(checked >= 6, "{checked}");
        }
    }

    #[test]
    fn figure_5a_gait_is_bracketed_by_a_coarse_scan() {
        let h = figure5a(Protocol::Inertial);
        let opts = StanceOptions::default();
        let level = Level::Speed(7.93);
        let start = Vector3::new(0.147, -0.0103, -0.0871);
        let (x, _) = solve(&h, level, 1, start, &opts, &Control::new()).unwrap();
        let scan = Scan {
            deltas: 16,
            turns: 16,
        };
        let exec = Executor::default();
        let Scanned { starts, window } = symmetric_starts(&h, level, &opts, &scan, &exec).unwrap();
        assert_eq!(exec.control().done(), scan_rows(level, &scan));
        // The window is the grid's: its first and last δ, the base nodes given.
        let beta = h.params().beta;
        let first = clustered(0.0, beta, 1.0 / 17.0);
        assert_eq!(window.delta, [first, clustered(0.0, beta, 16.0 / 17.0)]);
        assert_eq!(window.nodes, [16, 16]);
        // The refined start is the gait to the integration's accuracy.
        let nearest = starts
            .iter()
            .map(|s| (0..3).map(|k| (s[k] - x[k]).abs()).fold(0.0, f64::max))
            .fold(f64::INFINITY, f64::min);
        assert!(nearest < 1e-7, "{nearest} {starts:?}");
    }

    #[test]
    fn the_window_holds_the_symmetric_gaits_within_its_bounds_only() {
        let h = figure5a(Protocol::Inertial);
        let p = *h.params();
        let opts = StanceOptions::default();
        let start = Vector3::new(0.147, -0.0103, -0.0871);
        let level = Level::Speed(7.93);
        let (_, e) = solve(&h, level, 1, start, &opts, &Control::new()).unwrap();
        let gait = crate::analysis::pitch_gaits::orbit(&h, e);
        let td = gait.points[0];
        let window = Window {
            delta: [0.1, 0.2],
            turns_per_flight: TURNS_PER_FLIGHT,
            max_multiplier: MAX_MULTIPLIER,
            nodes: [16, 16],
            halvings: MAX_DEPTH,
            unresolved: 0,
        };
        let with = |td: Touchdown| PitchOrbit {
            points: vec![td],
            ..gait.clone()
        };
        assert!(window.contains(&p, &gait));
        // The other apex pitch is symmetric too.
        let flipped = Touchdown {
            theta: wrap(td.theta + PI),
            ..td
        };
        assert!(window.contains(&p, &with(flipped)));
        // Off the symmetric set, off the δ range, beyond the multiplier bound.
        let tilted = Touchdown {
            theta: td.theta + 1e-3,
            ..td
        };
        assert!(!window.contains(&p, &with(tilted)));
        let narrow = Window {
            delta: [0.15, 0.2],
            ..window
        };
        assert!(!narrow.contains(&p, &gait));
        let steep = PitchOrbit {
            multipliers: gait.multipliers.map(|m| m * (2.0 * MAX_MULTIPLIER)),
            ..gait.clone()
        };
        assert!(!window.contains(&p, &steep));
        // A symmetric apex with more than a turn per flight (s = 4 > π).
        let s = 4.0;
        let spinning = Touchdown {
            theta: wrap(s),
            omega: s * p.g / (td.v * td.delta.sin()),
            ..td
        };
        assert!(!window.contains(&p, &with(spinning)));
        let wide = Window {
            turns_per_flight: 2.0,
            ..window
        };
        assert!(wide.contains(&p, &with(spinning)));
    }

    #[test]
    fn bad_scans_are_refused() {
        for (deltas, turns) in [(3, 64), (64, 5000)] {
            assert!(check_scan(&Scan { deltas, turns }).is_err());
        }
    }
}
