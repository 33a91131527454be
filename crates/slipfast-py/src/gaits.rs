//! Conversion of the pitching body's periodic gaits and their branches into plain Python
//! values.

use slip_core::analysis::pitch_branches::{PitchBranch, PitchBranchPoint};
use slip_core::analysis::pitch_gaits::{Gaits, PitchOrbit};
use slip_core::analysis::pitch_symmetric::Window;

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
