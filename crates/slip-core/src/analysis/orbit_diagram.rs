//! Orbit diagrams: the attractor of δ ↦ P(v̄, δ) sampled after a transient, speed by speed
//! (the picture behind Figures 8, 9 and 12: period doublings, windows and chaos before the
//! gap).

use crate::analysis::fixed_points::Model;
use crate::base::batch::Executor;
use crate::base::control::{Control, poll_due};
use crate::base::error::Error;
use crate::base::status::Status;
use crate::maps::point_mass::PointMass;
use crate::maps::return_map::{ReturnMap, State};
use crate::model::hopper::Hopper;
use crate::model::spring::Spring;

/// How many strides to discard and how many to keep per speed.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Sampling {
    /// Strides iterated before any point is kept.
    pub transient: usize,
    /// Points kept after the transient.
    pub keep: usize,
}

/// One speed's orbit: `keep` points after `transient` strides from δ0, into `points`; NaN
/// from the stride where the map became undefined, whose status is returned (`Ok` otherwise).
/// A stop asked of `control` ends the orbit early (its points are then meaningless).
pub fn orbit<S: Spring + Clone>(
    hopper: &Hopper<S>,
    v: f64,
    delta0: f64,
    model: &Model,
    sampling: &Sampling,
    points: &mut [f64],
    control: &Control,
) -> Status {
    if v.is_nan() {
        points.fill(f64::NAN);
        return Status::NanInput;
    }
    let map = PointMass::new(hopper, v, model);
    orbit_of(&map, &State::<1>::new(delta0), sampling, points, control)
}

/// The attractor of any map from x0: `keep` states after `transient` strides, into `points`
/// (N values each, row-major); NaN from the stride where the map became undefined, whose
/// status is returned (`Ok` otherwise).
pub fn orbit_of<const N: usize, M: ReturnMap<N>>(
    map: &M,
    x0: &State<N>,
    sampling: &Sampling,
    points: &mut [f64],
    control: &Control,
) -> Status {
    points.fill(f64::NAN);
    if x0.iter().any(|x| x.is_nan()) {
        return Status::NanInput;
    }
    let mut x = *x0;
    for n in 0..sampling.transient {
        if poll_due(n) && control.stopped() {
            return Status::NanInput;
        }
        match map.step(&x) {
            Ok(next) => x = next,
            Err(status) => return status,
        }
    }
    for (n, p) in points.chunks_exact_mut(N).enumerate() {
        if poll_due(n) && control.stopped() {
            return Status::NanInput;
        }
        match map.step(&x) {
            Ok(next) => x = next,
            Err(status) => return status,
        }
        p.copy_from_slice(x.as_slice());
    }
    Status::Ok
}

/// The most points an orbit diagram holds (8 bytes each).
pub const MAX_POINTS: usize = 100_000_000;

/// Checks that `n` speeds of `sampling.keep` points each fit in [`MAX_POINTS`]: callers check
/// before they allocate the output.
pub fn check_size(n: usize, sampling: &Sampling) -> Result<(), Error> {
    let keep = sampling.keep;
    if sampling.transient > crate::maps::evaluate::MAX_ITERATIONS {
        return Err(Error::InvalidParameter {
            name: "transient",
            value: sampling.transient as f64,
            range: "an integer in [0, 1e12]",
        });
    }
    if keep == 0 || keep > MAX_POINTS {
        return Err(Error::InvalidParameter {
            name: "keep",
            value: keep as f64,
            range: "an integer in [1, 100000000]",
        });
    }
    if n.saturating_mul(keep) > MAX_POINTS {
        return Err(Error::InvalidParameter {
            name: "keep",
            value: keep as f64,
            range: "such that len(v) * keep <= 100000000 (split the speeds into several calls)",
        });
    }
    Ok(())
}

/// The orbits at every (v[i], δ0[i]), in parallel, into the rows of `points` (row-major,
/// `keep` per speed) and `status`.
#[allow(clippy::too_many_arguments)]
pub fn orbits<S: Spring + Clone>(
    hopper: &Hopper<S>,
    v: &[f64],
    delta0: &[f64],
    model: &Model,
    sampling: &Sampling,
    exec: &Executor,
    points: &mut [f64],
    status: &mut [Status],
) -> Result<(), Error> {
    check_size(v.len(), sampling)?;
    let keep = sampling.keep;
    if v.len() != delta0.len() || status.len() != v.len() || points.len() != v.len() * keep {
        return Err(Error::InvalidInput(
            "v, delta0 and the outputs must have matching lengths",
        ));
    }
    crate::analysis::starts::check_starts(
        hopper,
        model,
        v,
        delta0,
        "orbit diagrams of the pitching map (d > 0) are not available",
    )?;
    // Chunks of about 2·10⁴ gravity-free strides (a few ms) or 200 integrated ones between
    // progress records.
    let strides = (sampling.transient + keep).max(1);
    let budget = match model {
        Model::GravityFree => 20_000,
        Model::Gravity(_) => 200,
    };
    let chunk = (budget / strides).max(1);
    let mut start = 0;
    while start < v.len() {
        let end = (start + chunk).min(v.len());
        let mut rows: Vec<(&mut [f64], &mut Status)> = points[start * keep..end * keep]
            .chunks_mut(keep)
            .zip(status[start..end].iter_mut())
            .collect();
        exec.for_each_mut(&mut rows, &|i, (row, code)| {
            let k = start + i;
            **code = orbit(
                hopper,
                v[k],
                delta0[k],
                model,
                sampling,
                row,
                exec.control(),
            );
        })?;
        start = end;
        exec.record(end);
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::maps::gravity_free;
    use crate::model::hopper::Params;
    use crate::model::spring::LinearSpring;

    #[test]
    fn kept_points_continue_the_orbit() {
        let h = Hopper::new(LinearSpring { k: 10.0 }, Params::new(1.0, 1.5, 0.785)).unwrap();
        let s = Sampling {
            transient: 5,
            keep: 4,
        };
        let mut row = [0.0; 4];
        assert_eq!(
            orbit(
                &h,
                3.9,
                0.3,
                &Model::GravityFree,
                &s,
                &mut row,
                &Control::new()
            ),
            Status::Ok
        );
        let mut d = 0.3;
        for _ in 0..5 {
            d = gravity_free::return_map(&h, 3.9, d).delta;
        }
        for x in row {
            d = gravity_free::return_map(&h, 3.9, d).delta;
            assert_eq!(x, d);
        }
    }
}
