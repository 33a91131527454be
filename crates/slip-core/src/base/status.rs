//! Outcomes of one step of a map.

/// Why a step of a map is (un)defined. Every undefined point carries one of these and NaN values.
///
/// The codes are stable: Python's `slipfast.Status` mirrors them.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
#[repr(i8)]
pub enum Status {
    /// The step is defined.
    Ok = 0,
    /// The touchdown angle is outside the open range (β − π/2, β) in which a stance is entered.
    TouchdownOutOfRange = 1,
    /// The liftoff point lies higher than the energy allows: v_LO² < 0 in (2.14) (docs/paper-notes.md, "Gaps at negative touchdown angles").
    NoLiftoffEnergy = 2,
    /// The body lifts off moving backwards (δ_LO ≥ π/2, horizontal velocity ≤ 0): locomotion
    /// reverses.
    Reversal = 3,
    /// The flight never reaches the touchdown height on a descending branch: inequality (2.26) fails.
    Stumble = 4,
    /// An input state was NaN (for instance fed back from an undefined step).
    NanInput = 5,
    /// The parameters are so extreme that the computation left floating-point range.
    NumericalFailure = 6,
    /// The body falls in stance: the centre of mass (or the hip) reaches the ground.
    Fall = 7,
    /// The stance did not end within the integrator's bounds (time, steps, step size).
    NoLiftoff = 8,
}

impl Status {
    /// Every status, in code order.
    pub const ALL: [Status; 9] = [
        Status::Ok,
        Status::TouchdownOutOfRange,
        Status::NoLiftoffEnergy,
        Status::Reversal,
        Status::Stumble,
        Status::NanInput,
        Status::NumericalFailure,
        Status::Fall,
        Status::NoLiftoff,
    ];

    /// The public name (Python's `slipfast.Status` member).
    pub fn name(self) -> &'static str {
        match self {
            Status::Ok => "OK",
            Status::TouchdownOutOfRange => "TOUCHDOWN_OUT_OF_RANGE",
            Status::NoLiftoffEnergy => "NO_LIFTOFF_ENERGY",
            Status::Reversal => "REVERSAL",
            Status::Stumble => "STUMBLE",
            Status::NanInput => "NAN_INPUT",
            Status::NumericalFailure => "NUMERICAL_FAILURE",
            Status::Fall => "FALL",
            Status::NoLiftoff => "NO_LIFTOFF",
        }
    }

    /// The code as stored in status arrays.
    #[inline]
    pub fn code(self) -> i8 {
        self as i8
    }

    /// `true` for [`Status::Ok`].
    #[inline]
    pub fn is_ok(self) -> bool {
        self == Status::Ok
    }
}
