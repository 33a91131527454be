//! Orbit diagrams: the attractor of δ ↦ P(v̄, δ) sampled after a transient, speed by speed
//! (the picture behind Figures 8, 9 and 12: period doublings, windows and chaos before the
//! gap).

use crate::analysis::fixed_points::Model;
use crate::base::batch::Executor;
use crate::base::control::{Control, poll_due};
use crate::base::error::Error;
use crate::base::status::Status;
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
pub fn orbit<S: Spring>(
    hopper: &Hopper<S>,
    v: f64,
    delta0: f64,
    model: &Model,
    sampling: &Sampling,
    points: &mut [f64],
    control: &Control,
) -> Status {
    points.fill(f64::NAN);
    if v.is_nan() || delta0.is_nan() {
        return Status::NanInput;
    }
    let mut delta = delta0;
    for n in 0..sampling.transient {
        if poll_due(n) && control.stopped() {
            return Status::NanInput;
        }
        match model.step(hopper, v, delta) {
            Ok(next) => delta = next,
            Err(status) => return status,
        }
    }
    for (n, p) in points.iter_mut().enumerate() {
        if poll_due(n) && control.stopped() {
            return Status::NanInput;
        }
        match model.step(hopper, v, delta) {
            Ok(next) => delta = next,
            Err(status) => return status,
        }
        *p = delta;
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
pub fn orbits<S: Spring>(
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
    crate::maps::evaluate::check_speeds(hopper.params().m, v)?;
    crate::maps::evaluate::check_angles(delta0)?;
    if hopper.params().d != 0.0 {
        return Err(Error::InvalidInput(
            "orbit diagrams of the pitching map (d > 0) are not available",
        ));
    }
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
