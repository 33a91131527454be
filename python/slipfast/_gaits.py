"""Periodic gaits behind :class:`slipfast.Hopper`, and the critical speeds where they appear.

Fixed points and periodic orbits of the point mass and of the pitching body, the levels
(speed or energy) they are searched on, and the saddle-node and gap-onset speeds.
"""

from __future__ import annotations

import math
from typing import Any, Literal

import numpy as np

from slipfast._hopper_view import HopperView
from slipfast._options import options, stance_of
from slipfast._progress import progress_callback
from slipfast._validate import (
    MAX_GRID,
    MAX_PERIOD,
    MAX_RATES,
    MAX_SCAN,
    finite_real,
    float_array,
    product_at_most,
    progress_flag,
    real_parameter,
    show,
    size_int,
    speed,
    thread_count,
)
from slipfast.exceptions import InvalidParameterError
from slipfast.pitching import (
    PitchingFixedPoints,
    PitchingOrbit,
    fixed_points_from_core,
    orbits_from_core,
)
from slipfast.results import FixedPoints, Orbit
from slipfast.springs import AirSpring, AirSpringLLS, LinearSpring

Settings = tuple[Any, Any, Any, Any]

# The symmetric scan's default base grid (the core halves its cells where it must).
SCAN_NODES = 32


def search_grid(stance: str, grid: Any) -> int:
    """Grid points of a fixed-point search: the given number (16 to 10^7), or the default.

    The default is 512 for the gravity-free map and 128 for the exact one (each point costs a
    stance integration there).
    """
    if grid is None:
        return 512 if stance == "gravity-free" else 128
    return size_int("grid", grid, 16, MAX_GRID)


def scan_nodes(scan: Any) -> tuple[int, int] | None:
    """The symmetric scan's nodes (in δ, in s), checked; None when ``scan`` is 0."""
    if scan is None:
        return (SCAN_NODES, SCAN_NODES)
    wrong = InvalidParameterError(f"scan must be an int or a pair of ints; got {show(scan)}")
    if isinstance(scan, bool):
        raise wrong
    if isinstance(scan, (int, np.integer)):
        pair: tuple[Any, ...] = (scan, scan)
    elif isinstance(scan, (tuple, list)) or (isinstance(scan, np.ndarray) and scan.ndim == 1):
        pair = tuple(scan)
    else:
        raise wrong
    if len(pair) != 2 or not all(
        isinstance(n, (int, np.integer)) and not isinstance(n, bool) for n in pair
    ):
        raise wrong
    if pair == (0, 0):
        return None
    if not all(4 <= n <= 4096 for n in pair):
        raise InvalidParameterError(
            f"scan must be 0 or have nodes in [4, 4096] in δ and in s; got {show(scan)}"
        )
    return int(pair[0]), int(pair[1])


def fixed_points(
    hopper: HopperView,
    level: tuple[Any, Any],
    stance: str | None,
    search: tuple[Any, Any, Any],
    settings: Settings,
    n_threads: Any,
    progress: Any,
) -> FixedPoints | PitchingFixedPoints:
    """Every period-1 gait: see :meth:`slipfast.Hopper.fixed_points`.

    ``level`` is (v, energy) and ``search`` is (grid, guess, scan).
    """
    v, energy = level
    grid, guess, scan = search
    stance = stance_of(hopper, stance)
    thread_count(n_threads)
    progress_flag(progress)
    if hopper.pitching:
        raw = pitch_orbits(
            hopper,
            (level_speed(hopper, v, energy), energy, 1),
            stance,
            (grid, guess, scan_nodes(scan)),
            settings,
            n_threads,
            progress,
        )
        return fixed_points_from_core(raw)
    if guess is not None:
        raise InvalidParameterError("guess is for a pitching hopper (d > 0) only")
    if scan is not None:
        raise InvalidParameterError("scan is for a pitching hopper (d > 0) only")
    at = point_mass_speed(hopper, v, energy)
    delta, mult = hopper._core.fixed_points(
        at, search_grid(stance, grid), options(stance, settings)
    )
    return FixedPoints(at, np.asarray(delta, dtype=np.float64), np.asarray(mult, dtype=np.float64))


def periodic_orbits(
    hopper: HopperView,
    level: tuple[Any, Any],
    period: Any,
    stance: str | None,
    search: tuple[Any, Any],
    settings: Settings,
    n_threads: Any,
    progress: Any,
) -> list[Orbit] | list[PitchingOrbit]:
    """Every orbit of least period ``period``: see :meth:`slipfast.Hopper.periodic_orbits`.

    ``level`` is (v, energy) and ``search`` is (grid, guess).
    """
    v, energy = level
    grid, guess = search
    stance = stance_of(hopper, stance)
    period = size_int("period", period, 1, MAX_PERIOD)
    thread_count(n_threads)
    progress_flag(progress)
    if hopper.pitching:
        raw = pitch_orbits(
            hopper,
            (level_speed(hopper, v, energy), energy, period),
            stance,
            # Period 1 is a fixed-point search: the symmetric gaits are bracketed as there.
            (grid, guess, scan_nodes(None) if period == 1 else None),
            settings,
            n_threads,
            progress,
        )
        return orbits_from_core([orbit for orbit, _, _ in raw[0]])
    if guess is not None:
        raise InvalidParameterError("guess is for a pitching hopper (d > 0) only")
    points = search_grid(stance, grid)
    product_at_most("grid * period", (points, period), MAX_GRID)
    found = hopper._core.periodic_orbits(
        point_mass_speed(hopper, v, energy), period, points, options(stance, settings)
    )
    return [Orbit(np.asarray(p, dtype=np.float64), float(m)) for p, m in found]


def energy(hopper: HopperView, v: Any, theta: Any, omega: Any) -> float:
    """The total mechanical energy at a touchdown: see :meth:`slipfast.Hopper.energy`."""
    v = finite_real("v", v, at_least=0.0)
    theta = finite_real("theta", theta)
    omega = finite_real("omega", omega)
    if not hopper.pitching and (theta != 0.0 or omega != 0.0):
        raise InvalidParameterError(
            "theta and omega are the pitch state of a pitching hopper (d > 0)"
        )
    e = float(hopper._core.touchdown_energy(v, theta, omega))
    if not math.isfinite(e):
        raise InvalidParameterError(
            f"v, theta, omega must give a finite energy; got v = {show(v)}, theta = "
            f"{show(theta)}, omega = {show(omega)} (energy {show(e)})"
        )
    return e


def level_speed(hopper: HopperView, v: Any, energy: Any) -> float | None:
    """The speed of a search, checked: ``v``, or for d = 0 the speed at ``energy``.

    None for a pitching hopper searched at an energy: its speed varies from gait to gait.
    """
    if (v is None) == (energy is None):
        raise InvalidParameterError("give exactly one of v and energy")
    if v is not None:
        return speed("v", v, hopper.m)
    e = real_parameter("energy", energy)
    if not (math.isfinite(e) and e > 0.0):
        raise InvalidParameterError(f"energy must be finite and > 0; got {show(e)}")
    if hopper.pitching:
        return None
    reached = hopper._core.touchdown_speed(e, 0.0, 0.0)
    if reached is None:
        floor = hopper._core.touchdown_energy(0.0, 0.0, 0.0)
        raise InvalidParameterError(
            f"energy must exceed the touchdown's potential energy m g η0 sin β = "
            f"{show(floor)}; got {show(e)}"
        )
    mv2 = hopper.m * reached * reached
    if not (1e-300 <= mv2 <= 1e300):
        raise InvalidParameterError(
            f"energy must give a touchdown speed with m v^2 in [1e-300, 1e300]; got "
            f"{show(e)} (m v^2 = {show(mv2)})"
        )
    return float(reached)


def point_mass_speed(hopper: HopperView, v: Any, energy: Any) -> float:
    """The speed of a point-mass search (d = 0), from ``v`` or ``energy``, checked."""
    at = level_speed(hopper, v, energy)
    if at is None:  # only a pitching hopper has no single speed
        raise InvalidParameterError("a pitching hopper's search has no single speed")
    return at


def pitch_orbits(
    hopper: HopperView,
    level: tuple[float | None, Any, int],
    stance: str,
    search: tuple[Any, Any, tuple[int, int] | None],
    settings: Settings,
    n_threads: Any,
    progress: bool | None,
) -> tuple[list[Any], Any]:
    """The core's pitching gaits and the symmetric scan's window.

    ``level`` is (v or None, energy, period) and ``search`` is (grid, guess, scan nodes).
    """
    v, energy, period = level
    grid, guess, scan = search
    if stance != "gravity":
        raise InvalidParameterError(
            "a pitching hopper (d > 0) has only the integrated stance: use stance='gravity'"
        )
    rates = 64 if grid is None else size_int("grid", grid, 1, MAX_RATES)
    threads = thread_count(n_threads)
    progress_flag(progress)
    guesses: list[list[float]] = []
    if guess is not None:
        g = float_array("guess", guess)
        if g.ndim == 1:
            g = g.reshape(1, -1)
        if g.ndim != 2 or g.shape[1] != 3:
            raise InvalidParameterError(
                f"guess must be (delta, theta, omega) rows, shape (k, 3); got {g.shape}"
            )
        if not np.all(np.isfinite(g)):
            raise InvalidParameterError("guess must be finite")
        guesses = g.tolist()
    on, value = ("v", v) if v is not None else ("energy", real_parameter("energy", energy))
    # A start costs ~10 Newton steps, each a stance integration with its sensitivities per
    # stride: 1 to 25 ms for Figure 5's hoppers, the time of ~10⁴ gravity-free maps.
    weight = 1e4 * period

    # A unit of the scan's work is a row of nodes, three half stances each, or a row's share
    # of the cells, about as much again.
    row_weight = 1.5 * (scan[1] if scan else 0)

    def bar(total: int, unit: str) -> Any:
        w = row_weight if unit == "row" else weight
        return progress_callback(progress, total, weight=w, unit=unit)

    gaits, window = hopper._core.pitch_orbits(
        on,
        float(value),
        period,
        rates,
        guesses,
        scan,
        options("gravity", settings, threads),
        bar,
    )
    return list(gaits), window


def natural_speed(hopper: HopperView) -> float:
    """The spring's speed scale: see :meth:`slipfast.Hopper.natural_speed`."""
    law = hopper.spring
    m, eta0 = hopper.m, hopper.eta0
    if isinstance(law, LinearSpring):
        return _scale(eta0, law.k / m, law.k, m)
    if isinstance(law, AirSpring | AirSpringLLS):
        return _scale(1.0 / eta0, law.c / m, law.c, m, eta0)
    stiffness = float(law.d2potential(eta0, eta0=eta0))
    if stiffness > 0.0 and math.isfinite(stiffness):
        return _scale(eta0, stiffness / m, stiffness, m)
    energy = float(law.potential(0.5 * eta0, eta0=eta0))
    if energy > 0.0 and math.isfinite(energy):
        return _scale(1.0, 2.0 * energy / m, 2.0 * energy, m)
    raise InvalidParameterError(
        "this spring law has no speed scale (V''(eta0) <= 0 and V(eta0/2) <= 0): "
        "give v_min and v_max"
    )


def _scale(length: float, ratio: float, numerator: float, mass: float, over: float = 1.0) -> float:
    """A speed scale ``length * sqrt(ratio)`` with ``ratio = numerator / mass``.

    Where the product or the ratio leaves float range, the speed is taken from logarithms
    (``over`` the length that ``length`` is the reciprocal of, for the air springs), and one
    that is itself beyond float range is refused: the parameters are too extreme for a scan
    by default.
    """
    v = length * math.sqrt(ratio)
    if math.isfinite(v) and v > 0.0:
        return v
    log_length = math.log(length) if over == 1.0 else -math.log(over)
    log_v = log_length + 0.5 * (math.log(numerator) - math.log(mass))
    if -700.0 < log_v < 700.0:
        v = math.exp(log_v)
        if math.isfinite(v) and v > 0.0:
            return v
    raise InvalidParameterError(
        f"this hopper's speed scale, about 10^{log_v / math.log(10.0):.0f}, is beyond float "
        "range: give v_min and v_max"
    )


def critical_speed(
    hopper: HopperView,
    which: Literal["saddle-node", "gap-onset"],
    what: tuple[float | None, float | None, str | None, Any, Any],
    settings: Settings,
) -> float | None:
    """The saddle-node or gap-onset speed: see :meth:`slipfast.Hopper.saddle_node_speed`.

    ``what`` is (v_min, v_max, stance, scan, grid).
    """
    v_min, v_max, stance, scan, grid = what
    stance = stance_of(hopper, stance)
    n_scan = size_int("scan", scan, 1, MAX_SCAN)
    lo = speed("v_min", 0.02 * natural_speed(hopper) if v_min is None else v_min, hopper.m)
    hi = speed("v_max", 20.0 * natural_speed(hopper) if v_max is None else v_max, hopper.m)
    core = hopper._core
    search = core.saddle_node_speed if which == "saddle-node" else core.gap_onset_speed
    return search(lo, hi, n_scan, search_grid(stance, grid), options(stance, settings))
