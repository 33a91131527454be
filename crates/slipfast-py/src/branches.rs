//! Conversion of continuation results (branches, diagrams) into plain Python values.

use slip_core::analysis::continuation::{Branch, Diagram};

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
