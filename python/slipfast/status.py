"""Outcomes of one step of a map."""

from __future__ import annotations

from enum import IntEnum


class Status(IntEnum):
    """Why a step of a map is defined or not.

    Batch results carry an ``int8`` array of these codes; wherever the status is not ``OK`` the
    state is NaN. The codes are stable.
    """

    OK = 0
    """The step is defined."""
    TOUCHDOWN_OUT_OF_RANGE = 1
    """The touchdown angle is outside the open range (β − π/2, β) in which a stance is entered."""
    NO_LIFTOFF_ENERGY = 2
    """The liftoff point is higher than the energy allows: v_LO² < 0 in (2.14) (SPEC §4.7)."""
    REVERSAL = 3
    """The body lifts off moving backwards (δ_LO ≥ π/2, horizontal velocity ≤ 0)."""
    STUMBLE = 4
    """The flight never reaches the touchdown height while descending: (2.26) fails."""
    NAN_INPUT = 5
    """An input state was NaN (for instance fed back from an undefined step)."""
    NUMERICAL_FAILURE = 6
    """The parameters are so extreme that the computation left floating-point range."""
    FALL = 7
    """The body falls in stance: the centre of mass (or the hip) reaches the ground."""
    NO_LIFTOFF = 8
    """The stance did not end within the integrator's bounds (time, steps, step size)."""
