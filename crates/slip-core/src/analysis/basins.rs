//! Domains of attraction (Figure 13): the fate of each start (v̄, δ0) under the return map.

use crate::analysis::fixed_points::Model;
use crate::analysis::starts;
use crate::base::batch::Executor;
use crate::base::control::{Control, poll_due};
use crate::base::error::Error;
use crate::base::status::Status;
use crate::maps::point_mass::PointMass;
use crate::maps::return_map::{ReturnMap, State};
use crate::model::hopper::Hopper;
use crate::model::spring::Spring;

/// Where an orbit went.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Fate {
    /// The period k ≥ 1 of the orbit it settled on, 0 if it did not settle (or left the
    /// domain).
    pub period: u32,
    /// [`Status::Ok`] while the orbit stays in the map's domain; else why it left (a stumble,
    /// a reversal, …).
    pub status: Status,
    /// Strides taken (to the settling or the failure, or `n_max`).
    pub strides: u32,
    /// A point of the settled orbit (its smallest δ), NaN otherwise.
    pub delta: f64,
}

impl Default for Fate {
    fn default() -> Self {
        Self {
            period: 0,
            status: Status::NanInput,
            strides: 0,
            delta: f64::NAN,
        }
    }
}

/// How to judge an orbit: at most `n_max` strides; settled on period k ≤ `k_max` when
/// |δ_n − δ_{n−k}| < `tol` for k consecutive n.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Settling {
    /// Stride bound.
    pub n_max: usize,
    /// Longest period looked for (at most 64).
    pub k_max: usize,
    /// Tolerance on δ.
    pub tol: f64,
}

const RING: usize = 128;

/// The fate of the orbit of (v, δ0). A stop asked of `control` ends the orbit early (its fate
/// is then meaningless).
pub fn fate<S: Spring + Clone>(
    hopper: &Hopper<S>,
    v: f64,
    delta0: f64,
    model: &Model,
    how: &Settling,
    control: &Control,
) -> Fate {
    if v.is_nan() {
        return Fate::default();
    }
    fate_of(
        &PointMass::new(hopper, v, model),
        &State::<1>::new(delta0),
        how,
        control,
    )
    .0
}

/// The fate of the orbit of x0 under any map, with the settled orbit's point of smallest first
/// coordinate (NaN where it did not settle); [`Fate::delta`] is that coordinate. Two states
/// are one when their [`ReturnMap::difference`] is below the tolerance in every coordinate.
pub fn fate_of<const N: usize, M: ReturnMap<N>>(
    map: &M,
    x0: &State<N>,
    how: &Settling,
    control: &Control,
) -> (Fate, State<N>) {
    let unsettled = State::<N>::repeat(f64::NAN);
    if x0.iter().any(|x| x.is_nan()) {
        return (Fate::default(), unsettled);
    }
    let mut ring = [unsettled; RING];
    let mut streak = [0u32; 65];
    let mut x = *x0;
    ring[0] = x;
    let close = |a: &State<N>, b: &State<N>, tol: f64| map.difference(a, b).amax() < tol;
    for n in 1..=how.n_max {
        if poll_due(n) && control.stopped() {
            return (Fate::default(), unsettled);
        }
        x = match map.step(&x) {
            Ok(next) => next,
            Err(status) => {
                let fate = Fate {
                    period: 0,
                    status,
                    strides: n as u32,
                    delta: f64::NAN,
                };
                return (fate, unsettled);
            }
        };
        ring[n % RING] = x;
        for k in 1..=how.k_max.min(n) {
            let back = ring[(n + RING - k) % RING];
            if close(&x, &back, how.tol) {
                streak[k] += 1;
                if streak[k] as usize >= k {
                    // An orbit still converging with λ < 0 meets the period-2k test before the
                    // period-k one: reduce to the smallest divisor whose cycle matches too.
                    let at = |i: usize| ring[(n + RING - i) % RING];
                    let period = (1..=k)
                        .filter(|j| k % j == 0)
                        .find(|&j| (0..k - j).all(|i| close(&at(i), &at(i + j), 100.0 * how.tol)))
                        .unwrap_or(k);
                    let smallest = (0..period)
                        .map(at)
                        .reduce(|a, b| if b[0] < a[0] { b } else { a })
                        .unwrap_or(unsettled);
                    let fate = Fate {
                        period: period as u32,
                        status: Status::Ok,
                        strides: n as u32,
                        delta: smallest[0],
                    };
                    return (fate, smallest);
                }
            } else {
                streak[k] = 0;
            }
        }
    }
    let fate = Fate {
        period: 0,
        status: Status::Ok,
        strides: how.n_max as u32,
        delta: f64::NAN,
    };
    (fate, unsettled)
}

/// Starts per chunk between progress records (a start takes up to n_max strides of ~0.3 µs
/// gravity-free, ~4 µs with gravity in stance).
pub fn chunk(model: &Model) -> usize {
    match model {
        Model::GravityFree => 64,
        Model::Gravity(_) => 8,
    }
}

/// The fates of every start (v[i], δ0[i]), in parallel, into `out`.
#[allow(clippy::too_many_arguments)]
pub fn fates<S: Spring + Clone>(
    hopper: &Hopper<S>,
    v: &[f64],
    delta0: &[f64],
    model: &Model,
    how: &Settling,
    exec: &Executor,
    out: &mut [Fate],
) -> Result<(), Error> {
    starts::check_lengths(v, delta0, out.len())?;
    crate::analysis::fixed_points::check_period("k_max", how.k_max)?;
    starts::check_tolerance("tol", how.tol)?;
    if how.n_max < 1 || how.n_max > u32::MAX as usize {
        return Err(Error::InvalidParameter {
            name: "n_max",
            value: how.n_max as f64,
            range: "an integer in [1, 2^32)",
        });
    }
    let pitching = "basins of the pitching map (d > 0) are not available";
    let one = |i: usize| fate(hopper, v[i], delta0[i], model, how, exec.control());
    starts::each(
        hopper,
        model,
        v,
        delta0,
        pitching,
        exec,
        chunk(model),
        &one,
        out,
    )
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::model::hopper::Params;
    use crate::model::spring::LinearSpring;

    #[test]
    fn starts_settle_on_the_stable_gait_or_stumble() {
        let h = Hopper::new(LinearSpring { k: 100.0 }, Params::new(1.0, 1.5, 1.25)).unwrap();
        let how = Settling {
            n_max: 2000,
            k_max: 16,
            tol: 1e-10,
        };
        let c = Control::new();
        let settled = fate(&h, 5.0, 0.1, &Model::GravityFree, &how, &c);
        assert_eq!((settled.period, settled.status), (1, Status::Ok));
        let fps = crate::analysis::fixed_points::fixed_points(
            &h,
            5.0,
            &Model::GravityFree,
            512,
            &Executor::default(),
        )
        .unwrap();
        assert!(fps.iter().any(|f| (f.delta - settled.delta).abs() < 1e-9));
        let stumbled = fate(&h, 6.0, 0.1, &Model::GravityFree, &how, &c);
        assert_eq!(stumbled.status, Status::Stumble);
    }
}
