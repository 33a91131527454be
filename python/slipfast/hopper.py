"""The hopper (section 2, Figure 1) and its maps."""

from __future__ import annotations

import contextlib
import dataclasses
import math
from collections.abc import Iterator
from typing import Any, Literal, TypeGuard, cast, overload

import numpy as np
import numpy.typing as npt

from slipfast import _core as _ext
from slipfast._progress import progress_callback
from slipfast._validate import (
    MAX_BASIN_STRIDES,
    MAX_CONTINUATION_POINTS,
    MAX_GAP_SAMPLES,
    MAX_GRID,
    MAX_ITERATIONS,
    MAX_ORBIT_POINTS,
    MAX_PERIOD,
    MAX_PHASE_POINTS,
    MAX_RATES,
    MAX_RUN_SAMPLES,
    MAX_SCAN,
    MAX_SEEDS,
    MAX_STEPS,
    MAX_STRIDES,
    bound_text,
    broadcast_points,
    finite_real,
    flag,
    float_array,
    option,
    pickled_state,
    product_at_most,
    progress_flag,
    real_parameter,
    show,
    size_int,
    speed,
    text,
    thread_count,
    value_range,
)
from slipfast.bifurcation import (
    BifurcationDiagram,
    Branch,
    OrbitDiagram,
    branch_from_core,
    diagram_from_core,
)
from slipfast.exceptions import InvalidParameterError
from slipfast.labelled import hopper_attrs
from slipfast.nondimensional import Groups, groups_of, unit_hopper
from slipfast.pitching import (
    PitchingBranch,
    PitchingFixedPoints,
    PitchingOrbit,
    fixed_points_from_core,
    orbits_from_core,
)
from slipfast.pitching import branch_from_core as pitching_branch_from_core
from slipfast.results import (
    Basins,
    FixedPoints,
    LyapunovResult,
    MapResult,
    Orbit,
    StanceResult,
)
from slipfast.springs import (
    AirSpring,
    AirSpringLLS,
    CallableSpring,
    CustomSpring,
    LinearSpring,
    Spring,
)
from slipfast.status import Status
from slipfast.trajectory import Trajectory
from slipfast.trajectory import from_core as trajectory_from_core

ArrayLike = float | npt.ArrayLike
FloatOrArray = float | npt.NDArray[np.float64]
Stance = Literal["gravity-free", "gravity"]
_STANCES = ("gravity-free", "gravity")

DEFAULT_RTOL = 1e-10
"""Default relative tolerance of the stance integration (``stance="gravity"``).

With :data:`DEFAULT_ATOL` it gives the next touchdown state to about 1e-10 (δ, v/v) and 6e-10
(θ, θ̇) in the worst case and a few 1e-12 typically, measured against SciPy's DOP853 at 1e-13
over random hoppers (``benches/accuracy_exact_vs_dop853.py``, table in ``benches/README.md``).
"""
DEFAULT_ATOL = 1e-12
"""Default absolute tolerance of the stance integration."""
DEFAULT_MAX_STEPS = 100_000
"""Default step bound of the stance integration."""
Method = Literal["dop853", "dopri5"]
DEFAULT_METHOD: Method = "dop853"
UNITS = ("SI", "nondimensional")
"""How a hopper's numbers are read (``Hopper(units=...)``)."""
"""Default integrator of the stance: Dormand–Prince 8(5,3)."""


class Hopper:
    """A spring-loaded inverted pendulum: a rigid body on a massless sprung leg.

    Immutable and validated at construction. Equal parameters make equal hoppers; hoppers
    pickle and have a readable ``repr``.

    Parameters
    ----------
    spring : LinearSpring, AirSpring, AirSpringLLS, CustomSpring or CallableSpring
        The leg-spring law V(η).
    m : float, default 1.0
        Mass in kg, finite and > 0.
    eta0 : float
        Leg rest length η0 in m, finite and > 0.
    beta : float
        Touchdown leg angle β from the ground, in radians, in (0, π/2).
    g : float, default 9.81
        Gravitational acceleration in m/s², finite and ≥ 0.
    d : float, default 0.0
        Distance from the centre of mass to the hip, finite and ≥ 0 (section 2.3).
    inertia : float, optional
        Moment of inertia about the centre of mass, finite and > 0; required when d > 0.
    protocol : {"inertial", "body"}, default "inertial"
        Leg placement when d > 0 (section 2): touchdown at hip height η0 sin β ("inertial") or
        η0 sin(β − θ) ("body").
    units : {"SI", "nondimensional"}, default "SI"
        How the numbers are read: SI units, or the nondimensional system of section 4 (lengths
        in η0, speeds in a characteristic speed v0, times in t0 = η0/v0), which
        :meth:`from_groups` builds. It changes no result, only the axis labels of
        :mod:`slipfast.plot` and the ``units`` attribute of labelled results.

    Raises
    ------
    InvalidParameterError
        (a ``ValueError``) naming the parameter and its valid range.
    TypeError
        If a parameter is not a real number or ``spring`` is not a spring law.

    Examples
    --------
    >>> import slipfast
    >>> hopper = slipfast.Hopper(slipfast.LinearSpring(k=100.0), eta0=1.5, beta=1.25)
    >>> step = hopper.return_map(5.0, 0.3)
    >>> step.status
    <Status.OK: 0>

    """

    __slots__ = ("_core", "beta", "d", "eta0", "g", "inertia", "m", "protocol", "spring", "units")

    _core: _ext.Hopper
    spring: Spring
    m: float
    eta0: float
    beta: float
    g: float
    d: float
    inertia: float | None
    protocol: str
    units: str

    def __init__(
        self,
        spring: Spring,
        *,
        m: float = 1.0,
        eta0: float,
        beta: float,
        g: float = 9.81,
        d: float = 0.0,
        inertia: float | None = None,
        protocol: str = "inertial",
        units: str = "SI",
    ) -> None:
        if not isinstance(
            spring, LinearSpring | AirSpring | AirSpringLLS | CustomSpring | CallableSpring
        ):
            raise TypeError(
                "spring must be a slipfast spring law (LinearSpring, AirSpring, AirSpringLLS, "
                f"CustomSpring, CallableSpring); got {type(spring).__name__}"
            )
        if getattr(spring, "_core", None) is None:
            raise TypeError(f"spring {type(spring).__name__} was not built by its constructor")
        protocol = text("protocol", protocol)
        units = option("units", text("units", units), UNITS)
        values = {
            "m": real_parameter("m", m),
            "eta0": real_parameter("eta0", eta0),
            "beta": real_parameter("beta", beta),
            "g": real_parameter("g", g),
            "d": real_parameter("d", d),
        }
        inertia_f = None if inertia is None else real_parameter("inertia", inertia)
        d_f = values["d"]
        if inertia_f is None and math.isfinite(d_f) and d_f > 0.0:
            # The other parameters first, as the core orders its checks (d = 0 needs no I).
            m_, eta0_, beta_, g_ = (values[k] for k in ("m", "eta0", "beta", "g"))
            _ext.Hopper(spring._core, m_, eta0_, beta_, g_, 0.0, None, protocol)
            raise InvalidParameterError(
                "inertia is required when d > 0: give the body's moment of inertia about its "
                f"centre of mass (finite and > 0); got d = {show(d_f)} and no inertia"
            )
        core = _ext.Hopper(
            spring._core,
            values["m"],
            values["eta0"],
            values["beta"],
            values["g"],
            values["d"],
            inertia_f,
            protocol,
        )
        set_ = object.__setattr__
        set_(self, "spring", spring)
        for name, value in values.items():
            set_(self, name, value)
        set_(self, "inertia", inertia_f)
        set_(self, "protocol", protocol)
        set_(self, "units", units)
        set_(self, "_core", core)

    def __setattr__(self, name: str, value: Any) -> None:
        raise AttributeError(f"Hopper is immutable; use Hopper.replace(..., {name}=...)")

    def __delattr__(self, name: str) -> None:
        raise AttributeError("Hopper is immutable")

    def _key(self) -> tuple[Any, ...]:
        return (
            self.spring,
            self.m,
            self.eta0,
            self.beta,
            self.g,
            self.d,
            self.inertia,
            self.protocol,
            self.units,
        )

    def _kwargs(self) -> dict[str, Any]:
        return {
            "m": self.m,
            "eta0": self.eta0,
            "beta": self.beta,
            "g": self.g,
            "d": self.d,
            "inertia": self.inertia,
            "protocol": self.protocol,
            "units": self.units,
        }

    def __eq__(self, other: object) -> bool:
        if not isinstance(other, Hopper):
            return NotImplemented
        return self._key() == other._key()

    def __hash__(self) -> int:
        return hash(self._key())

    def __repr__(self) -> str:
        parts = [repr(self.spring), f"m={self.m!r}", f"eta0={self.eta0!r}", f"beta={self.beta!r}"]
        parts.append(f"g={self.g!r}")
        if self.d != 0.0:
            parts.append(f"d={self.d!r}")
        if self.inertia is not None:
            parts.append(f"inertia={self.inertia!r}")
        if self.protocol != "inertial":
            parts.append(f"protocol={self.protocol!r}")
        if self.units != "SI":
            parts.append(f"units={self.units!r}")
        return f"Hopper({', '.join(parts)})"

    def __reduce__(self) -> tuple[Any, ...]:
        return (_rebuild_hopper, (self.spring, self._kwargs()))

    def __setstate__(self, state: Any) -> None:
        # Only a crafted pickle has a state (``__reduce__`` rebuilds through the constructor):
        # it is checked as the constructor's arguments.
        required = tuple(s for s in self.__slots__ if s not in ("_core", "units"))
        fields = pickled_state(Hopper, state, required, optional=("units",))
        built = Hopper(fields.pop("spring"), **fields)
        for name in self.__slots__:
            object.__setattr__(self, name, getattr(built, name))

    def replace(self, **changes: Any) -> Hopper:
        """Return a copy with some parameters (or the spring) changed."""
        kwargs = self._kwargs()
        spring = changes.pop("spring", self.spring)
        unknown = set(changes) - set(kwargs)
        if unknown:
            raise TypeError(f"unknown Hopper parameter(s): {', '.join(sorted(unknown))}")
        kwargs.update(changes)
        return Hopper(spring, **kwargs)

    @classmethod
    def from_groups(
        cls,
        *,
        beta: float,
        g_tilde: float,
        k_tilde: float | None = None,
        c_tilde: float | None = None,
        air_lls: bool = False,
        inertia_tilde: float | None = None,
        d_tilde: float = 0.0,
        protocol: str = "inertial",
    ) -> Hopper:
        """The nondimensional hopper of section 4 from its groups.

        Give ``k_tilde`` = k̃ (linear spring, (4.2)) or ``c_tilde`` = c̃ (air spring, (4.5);
        with ``air_lls=True`` the air spring of ref. [17]). The result has m = 1, η0 = 1,
        g = g̃, I = Ĩ, d = d̃ and ``units="nondimensional"``: its maps at touchdown speed 1 are
        the nondimensional maps, and
        for a dimensional hopper ``h`` at speed v, ``h.groups(v).hopper()`` maps (1, δ) to
        (v_{n+1}/v, δ_{n+1}) (and θ̇ in units of v/η0).

        Examples
        --------
        >>> import slipfast
        >>> unit = slipfast.Hopper.from_groups(k_tilde=2.0, g_tilde=0.2, beta=1.25)
        >>> unit.groups(1.0).gamma
        10.0

        """
        air_lls = flag("air_lls", air_lls)
        if (k_tilde is None) == (c_tilde is None):
            raise InvalidParameterError("give exactly one of k_tilde (linear) or c_tilde (air)")
        spring: Spring
        if k_tilde is not None:
            if air_lls:
                raise InvalidParameterError("air_lls applies to c_tilde (an air spring)")
            spring = LinearSpring(real_parameter("k_tilde", k_tilde))
        else:
            c = real_parameter("c_tilde", c_tilde)
            spring = AirSpringLLS(c) if air_lls else AirSpring(c)
        inertia = None if inertia_tilde is None else real_parameter("inertia_tilde", inertia_tilde)
        g, d = real_parameter("g_tilde", g_tilde), real_parameter("d_tilde", d_tilde)
        if inertia is None and math.isfinite(d) and d > 0.0:
            unit_hopper(spring, g=g, beta=beta, protocol=protocol)  # the other groups first
            raise InvalidParameterError(
                "inertia_tilde is required when d_tilde > 0: give Ĩ = I/(m η0²) (finite and "
                f"> 0); got d_tilde = {show(d)} and no inertia_tilde"
            )
        return unit_hopper(spring, g=g, beta=beta, d=d, inertia=inertia, protocol=protocol)

    def groups(self, v0: float) -> Groups:
        """The nondimensional groups (k̃ or c̃, g̃, β, Ĩ, d̃, γ) at characteristic speed ``v0``.

        See :mod:`slipfast.nondimensional`; ``.hopper()`` on the result builds the unit hopper.
        ``v0`` is a speed, finite and > 0 with m v0² in [1e-300, 1e300] (as for the maps), and
        the groups must come out finite and > 0.
        """
        return groups_of(self, v0)

    @property
    def touchdown_range(self) -> tuple[float, float]:
        """The open interval (β − π/2, β) of touchdown angles δ in which a stance is entered.

        That is the range for d = 0, in either stance model. A pitching body (d > 0) enters a
        stance where the hip moves towards the foot and the centre of mass swings forward about
        it, a range that also depends on v, θ and θ̇ (the error of a scalar map call outside it
        states it); this one is its limit as d → 0.
        """
        return (self.beta - math.pi / 2, self.beta)

    # ---------------------------------------------------------------- gravity-free stance

    @overload
    def sweep_angle(
        self,
        v: ArrayLike,
        delta: ArrayLike,
        *,
        derivative: Literal[False] = False,
        n_threads: int | None = None,
        progress: bool | None = None,
    ) -> FloatOrArray: ...

    @overload
    def sweep_angle(
        self,
        v: ArrayLike,
        delta: ArrayLike,
        *,
        derivative: Literal[True],
        n_threads: int | None = None,
        progress: bool | None = None,
    ) -> tuple[FloatOrArray, FloatOrArray]: ...

    def sweep_angle(
        self,
        v: ArrayLike,
        delta: ArrayLike,
        *,
        derivative: bool = False,
        n_threads: int | None = None,
        progress: bool | None = None,
    ) -> FloatOrArray | tuple[FloatOrArray, FloatOrArray]:
        """The leg's sweep angle Δψ(v, δ) of the gravity-free stance, the quadrature (2.10).

        Accurate to about 1e-14 rad over the whole touchdown range, for every spring law.

        Parameters
        ----------
        v : float or array_like
            Touchdown speed, finite and > 0; a NaN speed gives NaN for that point.
        delta : float or array_like
            Touchdown angle below the horizontal, in the closed range [β − π/2, β]; at both
            ends Δψ is its limit 0; NaN gives NaN. Broadcasts against ``v``. An angle outside
            the range raises, in a scalar call (``v`` and ``delta`` 0-d) as in a batch.
        derivative : bool, default False
            Also return the exact ∂Δψ/∂δ (forward-mode dual numbers through the turning-point
            solve and the quadrature).
        n_threads : int, optional
            Threads to use, 1 to 1024 (default: all cores).
        progress : bool, optional
            Show a progress bar (default: only for very large inputs, when tqdm is installed).

        Returns
        -------
        float or ndarray, or a pair of them
            Δψ, or (Δψ, ∂Δψ/∂δ); scalars for scalar inputs.

        Raises
        ------
        InvalidParameterError
            If a speed is not finite and positive or an angle is outside [β − π/2, β] (the
            message states the range's values), or the inputs broadcast to more than 2^31
            points.

        """
        derivative = flag("derivative", derivative)
        if _is_scalar(v) and _is_scalar(delta):
            thread_count(n_threads)
            progress_flag(progress)
            vs, ds = real_parameter("v", v), real_parameter("delta", delta)
            with self._closed_range(ds):
                x, dx = self._core.sweep_angle_scalar(vs, ds, derivative)
            return (x, dx) if derivative else x
        progress_flag(progress)
        shape, scalar, (vf, df) = broadcast_points(v=v, delta=delta)
        with self._closed_range(df):
            values, derivs = self._core.sweep_angle(
                vf, df, derivative, thread_count(n_threads), progress_callback(progress, vf.size)
            )
        out = _shape(values, shape, scalar)
        if derivs is not None:
            return out, _shape(derivs, shape, scalar)
        return out

    def turning_point(
        self,
        v: ArrayLike,
        delta: ArrayLike,
        *,
        n_threads: int | None = None,
        progress: bool | None = None,
    ) -> FloatOrArray:
        """The midstance leg length ζ_b of the gravity-free stance (the root in (2.10)).

        Solved to the last bit: ``eta0 - zeta_b`` is accurate even near glancing contact.
        Arguments as for :meth:`sweep_angle`.
        """
        if _is_scalar(v) and _is_scalar(delta):
            thread_count(n_threads)
            progress_flag(progress)
            vs, ds = real_parameter("v", v), real_parameter("delta", delta)
            with self._closed_range(ds):
                return self._core.turning_point_scalar(vs, ds)
        progress_flag(progress)
        shape, scalar, (vf, df) = broadcast_points(v=v, delta=delta)
        with self._closed_range(df):
            values = self._core.turning_point(
                vf, df, thread_count(n_threads), progress_callback(progress, vf.size)
            )
        return _shape(values, shape, scalar)

    @contextlib.contextmanager
    def _closed_range(self, delta: float | npt.NDArray[np.float64]) -> Iterator[None]:
        """Restate the core's refusal of an angle outside [β − π/2, β] with the range's values.

        Where an angle is outside the range (NaN is not: it gives NaN) the error names it with
        the range; any other error of the core (a bad speed) stands.
        """
        try:
            yield
        except InvalidParameterError:
            d = np.asarray(delta, dtype=np.float64)
            lo, hi = self.touchdown_range
            outside = ~np.isnan(d) & ~((d >= lo) & (d <= hi))
            if not np.any(outside):
                raise
            bad = float(d[outside].flat[0])
            raise InvalidParameterError(
                f"delta must lie in [β − π/2, β] = [{show(lo)}, {show(hi)}] rad; got {show(bad)}"
            ) from None

    @property
    def pitching(self) -> bool:
        """Whether the body pitches (d > 0): its maps act on (v, δ, θ, θ̇) (section 2.3)."""
        return self.d > 0.0

    def stance_map(
        self,
        v: ArrayLike,
        delta: ArrayLike,
        theta: ArrayLike | None = None,
        omega: ArrayLike | None = None,
        *,
        stance: Stance | None = None,
        derivative: bool = False,
        rtol: float = DEFAULT_RTOL,
        atol: float = DEFAULT_ATOL,
        max_steps: int = DEFAULT_MAX_STEPS,
        method: Method = DEFAULT_METHOD,
        n_threads: int | None = None,
        progress: bool | None = None,
    ) -> StanceResult:
        """The stance map: touchdown (v, δ) to liftoff (v_LO, δ_LO), (2.18) or (2.6).

        Arguments, defaults and errors as for :meth:`return_map`: the integrator of
        ``stance="gravity"`` is by default ``method="dop853"`` (Dormand–Prince 8(5,3)) with
        ``rtol=1e-10``, ``atol=1e-12``, ``max_steps=100000``. A scalar call (every state input
        0-d) whose touchdown enters no stance raises ``InvalidParameterError`` stating the
        touchdown range; a batch marks the point ``Status.TOUCHDOWN_OUT_OF_RANGE``.
        """
        r = self._evaluate(
            "stance",
            (v, delta, theta, omega),
            stance,
            derivative,
            (rtol, atol, max_steps, method),
            n_threads,
            progress,
        )
        return StanceResult(
            r["v_lo"], r["delta_lo"], r["sweep"], r["status"], r.get("dsweep"), r.get("t_stance")
        )

    def return_map(
        self,
        v: ArrayLike,
        delta: ArrayLike,
        theta: ArrayLike | None = None,
        omega: ArrayLike | None = None,
        *,
        stance: Stance | None = None,
        derivative: bool = False,
        rtol: float = DEFAULT_RTOL,
        atol: float = DEFAULT_ATOL,
        max_steps: int = DEFAULT_MAX_STEPS,
        method: Method = DEFAULT_METHOD,
        n_threads: int | None = None,
        progress: bool | None = None,
    ) -> MapResult:
        """The touchdown-to-touchdown return map P.

        A call is *scalar* when every state input (``v``, ``delta``, and ``theta``, ``omega``
        when given) is 0-d: a Python or numpy number or a 0-d array. It returns scalars, and
        raises ``InvalidParameterError`` stating the range when its touchdown enters no stance.
        Any input with a dimension (even of length 1) makes a *batch*, where such a point is
        NaN with ``Status.TOUCHDOWN_OUT_OF_RANGE`` and the rest is computed.

        Parameters
        ----------
        v : float or array_like
            Touchdown speed of the centre of mass, finite and > 0 (NaN gives
            ``Status.NAN_INPUT``).
        delta : float or array_like
            Touchdown angle δ below the horizontal, finite (NaN gives ``Status.NAN_INPUT``). A
            stance is entered for δ in the touchdown range, (β − π/2, β) for d = 0 (see
            :attr:`touchdown_range`); for a pitching hopper the range, where the leg is
            compressed and the body swings forward over the foot, also depends on v, θ and θ̇.
            Broadcasts against ``v``; at most 2^31 points per call (an empty batch gives empty
            results).
        theta, omega : float or array_like, optional
            Pitch angle θ (counter-clockwise) and pitch rate θ̇ at touchdown, for a pitching
            hopper (d > 0) only; default 0. Broadcast against ``v``.
        stance : {"gravity-free", "gravity"}, optional
            The stance model; default "gravity-free" for d = 0 and "gravity" for a pitching
            hopper (the only model there). "gravity-free" is the mixed approximation of section
            2.1, the map (2.20): gravity in the flight and the liftoff speed, not in the sweep.
            "gravity" integrates the stance, (2.6) for d = 0 and (2.4) for d > 0, by an adaptive
            Runge–Kutta method with event location (``method``: by default Dormand–Prince
            8(5,3), "dop853"); the flight (2.5) is closed-form.
        derivative : bool, default False
            Also return exact derivatives: dδ_{n+1}/dδ_n and ∂Δψ/∂δ_n, and for
            ``stance="gravity"`` the whole Jacobian of the map (variational equations with
            saltation terms at liftoff and touchdown).
        rtol, atol : float, default 1e-10, 1e-12
            Integrator tolerances for ``stance="gravity"``. The defaults give the next
            touchdown state to about 1e-10 rad (δ) in the worst case and ~3e-12 typically
            (against SciPy DOP853 at 1e-13); the error scales with the tolerance. ``atol`` is
            in the stance's own units, lengths in η0 and speeds in max(v, √(g η0)), so the
            same tolerances give the same accuracy in any units (see docs/limits.md).
        max_steps : int, default 100000
            Integrator step bound for ``stance="gravity"``, 1 to 10^12: a single point that hits
            it raises ``IntegrationError``; inside a batch it gets ``Status.NO_LIFTOFF``.
        method : {"dop853", "dopri5"}, default "dop853"
            Integrator for ``stance="gravity"``: Dormand–Prince 8(5,3) (fewest evaluations at
            tight tolerances) or Dormand–Prince 5(4).
        n_threads : int, optional
            Threads to use, 1 to 1024 (default: all cores).
        progress : bool, optional
            Show a progress bar (default: only for very large inputs, when tqdm is installed).

        Returns
        -------
        MapResult
            Next touchdown state, liftoff state and status; scalars for scalar inputs, arrays
            of the broadcast shape otherwise. Undefined points are NaN with their status; the
            rest of a batch is unaffected.

        Raises
        ------
        InvalidParameterError
            For a speed that is not finite and positive, an infinite angle, a scalar call's
            angle outside the touchdown range (the message states the range), an unknown
            ``stance``, bad tolerances, the gravity-free stance for d > 0, ``theta`` or
            ``omega`` for d = 0, or inputs that broadcast to more than 2^31 points.
        IntegrationError
            For a single point whose stance hits the integrator's bounds.

        """
        r = self._evaluate(
            "return",
            (v, delta, theta, omega),
            stance,
            derivative,
            (rtol, atol, max_steps, method),
            n_threads,
            progress,
        )
        return MapResult(
            r["v"],
            r["delta"],
            r["status"],
            r["v_lo"],
            r["delta_lo"],
            r["sweep"],
            r.get("ddelta"),
            r.get("dsweep"),
            theta=r.get("theta"),
            omega=r.get("omega"),
            t_stance=r.get("t_stance"),
            t_flight=r.get("t_flight"),
            jacobian=r.get("jacobian"),
            evaluations=r.get("evaluations"),
        )

    def fixed_points(
        self,
        v: float | None = None,
        *,
        energy: float | None = None,
        stance: Stance | None = None,
        grid: int | None = None,
        guess: npt.ArrayLike | None = None,
        scan: int | tuple[int, int] | None = None,
        rtol: float = DEFAULT_RTOL,
        atol: float = DEFAULT_ATOL,
        max_steps: int = DEFAULT_MAX_STEPS,
        method: Method = DEFAULT_METHOD,
        n_threads: int | None = None,
        progress: bool | None = None,
    ) -> FixedPoints | PitchingFixedPoints:
        """Every period-1 gait at speed ``v`` (or at total energy ``energy``).

        For a point mass (d = 0) these are the fixed points δ̄ ∈ (0, β) of δ ↦ P(v, δ). The
        roots of P(δ) − δ are bracketed on a grid clustered towards both ends of (0, β), with
        the extrema of P(δ) − δ located between grid points so that the close pairs near a
        saddle node are not missed, and polished with the exact derivative, which also gives
        each gait's stability multiplier λ = ∂P/∂δ (2.24).

        For a pitching body (d > 0, section 2.3, Figure 5) they are the fixed points of the
        four-dimensional map (v, δ, θ, θ̇), solved on the energy level (where v is a function
        of θ and θ̇) by a damped Newton iteration with the map's exact Jacobian. Infinitely
        many gaits accumulate at grazing touchdowns (δ → 0, with ever faster spin) and at ever
        more turns per stride, so no finite search finds them all. The promise is this: every
        symmetric gait within the declared window is bracketed on an adaptively resolved grid;
        asymmetric gaits come from a multi-start and are not certified. The result says which
        found each gait (``source``), which are the window's symmetric gaits (``certified``),
        and what the window was (``window``: the δ range, the turns per flight, the multiplier
        bound, the grid, and the cells it left unresolved, where a gait may be missed).

        - Symmetric gaits (Figure 5's "symmetric 1:1 motions": θ ∈ {0, π} at the apex and as
          the centre of mass passes over the foot, where also ẏ = 0) are bracketed. A touchdown
          after a symmetric apex is fixed by δ and the pitch s turned since the apex; the two
          residuals at the passage over the foot are scanned over δ from the grid's first to
          its last node in (0, β) and s ∈ [−π, π] (a turn per flight either way) on a ``scan``
          grid whose cells are halved, up to six times, where the residuals curve, oscillate
          (a stiff pitch) or fold (close pairs of gaits, as near a saddle node) within them;
          each cell where both change sign is refined and solved. The multiplier bound is
          10⁵: Figure 5's four cases give the same symmetric gaits from base grids of 24 to 48
          nodes but for gaits with larger multipliers, which vary on scales finer than the
          halvings reach (also with a tighter ``rtol``).
        - Asymmetric gaits are searched from the point-mass gaits at that speed combined with
          ``grid`` pitch rates θ̇ and the pitch angle θ = θ̇ t_flight / 2, a few touchdown
          angles at rest, and ``guess``: a multi-start search, not a bracketing (pass a
          ``guess`` for a gait it misses).

        The search keeps to d |θ̇| < v, where the hip moves with the fall rather than with the
        spin. θ is an angle: a gait may turn the body by whole turns per stride (``turns``).

        Parameters
        ----------
        v : float, optional
            The speed v̄ (the point-mass maps conserve it), finite and > 0 with m v² in
            [1e-300, 1e300] (the maps' rule); for a pitching body, the touchdown speed the gaits
            pass through.
        energy : float, optional
            Instead of ``v``: the total mechanical energy ½ m v² + ½ I θ̇² + m g y_G at touchdown
            (see :meth:`energy`), finite and > 0; for d = 0 its speed obeys the rule for ``v``.
        stance : {"gravity-free", "gravity"}, optional
            The map, as for :meth:`return_map` (default "gravity-free" for d = 0; a pitching
            body has only "gravity").
        grid : int, optional
            d = 0: search grid points (default 512 gravity-free, 128 with gravity), 16 to 10^7.
            d > 0: pitch rates tried per point-mass gait (default 64), 1 to 10^5.
        guess : array_like, optional
            d > 0 only: further starts (δ, θ, θ̇), one per row (at most 2^31 values).
        scan : int or (int, int), optional
            d > 0 only: nodes of the symmetric gaits' base grid in δ and in s (one number for
            both; default 32), each in [4, 4096], before its cells are halved where the
            residuals need it; 0 turns the scan off (then nothing is certified and ``window``
            is None).
        rtol, atol, max_steps, method
            Integrator settings for ``stance="gravity"`` and d > 0, as for :meth:`return_map`;
            the method is by default Dormand–Prince 8(5,3), "dop853".
        n_threads : int, optional
            d > 0: threads the starts are solved on, 1 to 1024 (default: all cores); the result
            does not depend on it.
        progress : bool, optional
            d > 0: progress bars over the scan's rows and the starts (default: only for long
            searches).

        Returns
        -------
        FixedPoints or PitchingFixedPoints
            d = 0: ``delta``, ``multiplier`` and ``stable`` arrays (empty below the saddle
            node). d > 0: the gaits' touchdown states, energies, the four eigenvalues of the
            map's Jacobian (one is 1, from energy conservation) and the three multipliers on
            the energy level that decide ``stable``, each gait's ``source`` ("symmetric scan"
            or "multi-start") and ``certified`` flag, and the scan's ``window``.

        Examples
        --------
        >>> import slipfast
        >>> hopper = slipfast.Hopper(slipfast.LinearSpring(100.0), eta0=1.5, beta=1.25)
        >>> gaits = hopper.fixed_points(5.0)
        >>> len(gaits), bool(gaits.stable[0])
        (2, True)

        Figure 5(b)'s pitching gait, which turns backwards through each flight:

        >>> body = slipfast.Hopper(slipfast.LinearSpring(100.0), eta0=1.5, beta=1.0,
        ...                        d=0.15, inertia=2.25e-4)
        >>> gaits = body.fixed_points(8.26, progress=False)
        >>> i = int(abs(gaits.theta + 0.32).argmin())
        >>> round(float(gaits.omega[i]), 2)
        -3.05

        """
        stance = self._stance(stance)
        thread_count(n_threads)
        progress_flag(progress)
        if self.pitching:
            raw = self._pitch_orbits(
                self._level_speed(v, energy),
                energy,
                1,
                stance,
                grid,
                guess,
                _scan_nodes(scan),
                rtol,
                atol,
                max_steps,
                method,
                n_threads,
                progress,
            )
            return fixed_points_from_core(raw)
        if guess is not None:
            raise InvalidParameterError("guess is for a pitching hopper (d > 0) only")
        if scan is not None:
            raise InvalidParameterError("scan is for a pitching hopper (d > 0) only")
        speed = self._point_mass_speed(v, energy)
        delta, mult = self._core.fixed_points(
            speed,
            stance,
            _search_grid(stance, grid),
            *_integrator(rtol, atol, max_steps, method),
        )
        return FixedPoints(
            speed, np.asarray(delta, dtype=np.float64), np.asarray(mult, dtype=np.float64)
        )

    def energy(self, v: float, theta: float = 0.0, omega: float = 0.0) -> float:
        """The total mechanical energy at a touchdown with speed ``v`` and pitch state (θ, θ̇).

        E = ½ m v² + ½ I θ̇² + m g y_G, with the potential measured from the ground (the
        spring is at rest length at touchdown) and y_G the touchdown height of the centre of
        mass: η0 sin β − d cos θ (inertial protocol) or η0 sin(β − θ) − d cos θ (body
        protocol). Conserved by every map. ``v`` must be finite and ≥ 0, ``theta`` and
        ``omega`` finite, and the energy finite (``InvalidParameterError`` otherwise).

        Examples
        --------
        >>> import slipfast
        >>> hopper = slipfast.Hopper(slipfast.LinearSpring(100.0), m=2.0, eta0=1.0, beta=0.5)
        >>> round(hopper.energy(3.0), 6)  # ½ 2 3² + 2 g sin 0.5
        18.406329

        """
        v = finite_real("v", v, at_least=0.0)
        theta = finite_real("theta", theta)
        omega = finite_real("omega", omega)
        if not self.pitching and (theta != 0.0 or omega != 0.0):
            raise InvalidParameterError(
                "theta and omega are the pitch state of a pitching hopper (d > 0)"
            )
        e = float(self._core.touchdown_energy(v, theta, omega))
        if not math.isfinite(e):
            raise InvalidParameterError(
                f"v, theta, omega must give a finite energy; got v = {show(v)}, theta = "
                f"{show(theta)}, omega = {show(omega)} (energy {show(e)})"
            )
        return e

    def _level_speed(self, v: Any, energy: Any) -> float | None:
        """The speed of a search, checked: ``v``, or for d = 0 the speed at ``energy``.

        None for a pitching hopper searched at an energy: its speed varies from gait to gait.
        """
        if (v is None) == (energy is None):
            raise InvalidParameterError("give exactly one of v and energy")
        if v is not None:
            return speed("v", v, self.m)
        e = real_parameter("energy", energy)
        if not (math.isfinite(e) and e > 0.0):
            raise InvalidParameterError(f"energy must be finite and > 0; got {show(e)}")
        if self.pitching:
            return None
        reached = self._core.touchdown_speed(e, 0.0, 0.0)
        if reached is None:
            floor = self._core.touchdown_energy(0.0, 0.0, 0.0)
            raise InvalidParameterError(
                f"energy must exceed the touchdown's potential energy m g η0 sin β = "
                f"{show(floor)}; got {show(e)}"
            )
        mv2 = self.m * reached * reached
        if not (1e-300 <= mv2 <= 1e300):
            raise InvalidParameterError(
                f"energy must give a touchdown speed with m v^2 in [1e-300, 1e300]; got "
                f"{show(e)} (m v^2 = {show(mv2)})"
            )
        return float(reached)

    def _point_mass_speed(self, v: Any, energy: Any) -> float:
        """The speed of a point-mass search (d = 0), from ``v`` or ``energy``, checked."""
        speed = self._level_speed(v, energy)
        if speed is None:  # only a pitching hopper has no single speed
            raise InvalidParameterError("a pitching hopper's search has no single speed")
        return speed

    def _pitch_orbits(
        self,
        v: float | None,
        energy: Any,
        period: int,
        stance: str,
        grid: Any,
        guess: Any,
        scan: tuple[int, int] | None,
        rtol: Any,
        atol: Any,
        max_steps: Any,
        method: Any,
        n_threads: Any,
        progress: bool | None,
    ) -> tuple[list[Any], Any]:
        """The core's pitching gaits on the level of ``v`` or ``energy`` and the scan's window."""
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
        level, value = ("v", v) if v is not None else ("energy", real_parameter("energy", energy))
        # A start costs ~10 Newton steps, each a stance integration with its sensitivities per
        # stride: 1 to 25 ms for Figure 5's hoppers, the time of ~10⁴ gravity-free maps.
        weight = 1e4 * period

        # A unit of the scan's work is a row of nodes, three half stances each, or a row's share
        # of the cells, about as much again.
        row_weight = 1.5 * (scan[1] if scan else 0)

        def bar(total: int, unit: str) -> Any:
            w = row_weight if unit == "row" else weight
            return progress_callback(progress, total, weight=w, unit=unit)

        gaits, window = self._core.pitch_orbits(
            level,
            float(value),
            period,
            rates,
            guesses,
            scan,
            *_integrator(rtol, atol, max_steps, method),
            threads,
            bar,
        )
        return list(gaits), window

    def basins(
        self,
        v: ArrayLike,
        delta0: ArrayLike,
        *,
        n_max: int = 1000,
        k_max: int = 16,
        tol: float = 1e-9,
        stance: Stance | None = None,
        rtol: float = DEFAULT_RTOL,
        atol: float = DEFAULT_ATOL,
        max_steps: int = DEFAULT_MAX_STEPS,
        method: Method = DEFAULT_METHOD,
        n_threads: int | None = None,
        progress: bool | None = None,
    ) -> Basins:
        """The fate of every start (v̄, δ0): domains of attraction (Figure 13).

        Each start is iterated until it settles on a period-k orbit (k ≤ ``k_max``: |δ_n −
        δ_{n−k}| < ``tol`` for k consecutive strides), leaves the map's domain (its status
        says how), or reaches ``n_max`` strides (undecided: chaotic or slow). Starts run in
        parallel. ``v`` and ``delta0`` broadcast, so ``v[:, None]`` and a row of angles give a
        grid.

        Parameters
        ----------
        v, delta0 : float or array_like
            Speeds and starting touchdown angles (at most 2^31 starts; none give empty arrays).
        n_max, k_max, tol : int, int, float, default 1000, 16, 1e-9
            Stride bound (1 to 2^32 − 1), longest period looked for (1 to 64), settling
            tolerance on δ.
        stance, rtol, atol, max_steps, method, n_threads, progress
            As for :meth:`return_map`: the integrator of ``stance="gravity"`` is by default
            ``method="dop853"`` (Dormand–Prince 8(5,3)) with ``rtol=1e-10``, ``atol=1e-12``,
            ``max_steps=100000``.

        Returns
        -------
        Basins
            ``period``, ``status``, ``strides`` and ``delta`` arrays of the broadcast shape.

        """
        stance = self._stance(stance)
        n_max = size_int("n_max", n_max, 1, MAX_BASIN_STRIDES)
        k_max = size_int("k_max", k_max, 1, MAX_PERIOD)
        progress_flag(progress)
        shape, _scalar, (vf, df) = broadcast_points(v=v, delta0=delta0)
        period, status, strides, delta = self._core.basins(
            vf,
            df,
            n_max,
            k_max,
            real_parameter("tol", tol),
            stance,
            *_integrator(rtol, atol, max_steps, method),
            thread_count(n_threads),
            progress_callback(progress, vf.size, weight=100),
        )
        integrator = _integrator(rtol, atol, max_steps, method)
        attrs = hopper_attrs(self, stance, integrator)
        attrs.update(n_max=int(n_max), k_max=int(k_max), tol=float(tol))
        return Basins(
            period.reshape(shape), status.reshape(shape), strides.reshape(shape),
            delta.reshape(shape),
            inputs={"v": vf.reshape(shape), "delta0": df.reshape(shape)}, attrs=attrs,
        )  # fmt: skip

    def lyapunov(
        self,
        v: ArrayLike,
        *,
        delta0: ArrayLike | None = None,
        n_max: int = 10_000,
        tol: float = 1e-6,
        full: bool = False,
        stance: Stance | None = None,
        rtol: float = DEFAULT_RTOL,
        atol: float = DEFAULT_ATOL,
        max_steps: int = DEFAULT_MAX_STEPS,
        method: Method = DEFAULT_METHOD,
        n_threads: int | None = None,
        progress: bool | None = None,
    ) -> LyapunovResult:
        """Lyapunov exponents of δ ↦ P₂(v̄, δ) by (3.1), with the stopping rule (3.2).

        λ_K = (1/K) Σ ln |dP₂/dδ(δ_i)| along the orbit of ``delta0``, with the exact derivative;
        the sum stops at the first K with |λ_K − λ_{K−1}| < ``tol`` (K < ``n_max``), or runs all
        ``n_max`` iterations with ``full=True`` (the rule can stop early by coincidence, with
        |λ_K − λ_{K−1}| small at a K of a few hundred while the exponent is far from converged,
        so K is returned with every exponent). Orbits are computed in parallel.

        Parameters
        ----------
        v : float or array_like
            Speeds v̄ (finite, > 0).
        delta0 : float or array_like, optional
            Starting touchdown angles (default β/2); broadcast against ``v`` (at most 2^31
            orbits; none give empty arrays).
        n_max, tol : int, float, default 10000, 1e-6
            N̄ (2 to 10^12) and ε of (3.2).
        full : bool, default False
            Run all ``n_max`` iterations.
        stance, rtol, atol, max_steps, method, n_threads, progress
            As for :meth:`return_map`: the integrator of ``stance="gravity"`` is by default
            ``method="dop853"`` (Dormand–Prince 8(5,3)) with ``rtol=1e-10``, ``atol=1e-12``,
            ``max_steps=100000``.

        Returns
        -------
        LyapunovResult
            ``exponent``, ``iterations`` (K) and ``status`` (why an orbit ended early).

        Examples
        --------
        >>> import slipfast
        >>> hopper = slipfast.Hopper(slipfast.AirSpring(0.01839), eta0=0.173, beta=0.961)
        >>> res = hopper.lyapunov([1.60, 1.714], full=True)   # Figure 12
        >>> res.chaotic.tolist()
        [False, True]

        """
        stance = self._stance(stance)
        full = flag("full", full)
        n_max = size_int("n_max", n_max, 2, MAX_ITERATIONS)
        progress_flag(progress)
        d0 = 0.5 * self.beta if delta0 is None else delta0
        shape, scalar, (vf, df) = broadcast_points(v=v, delta0=d0)
        exp, its, st = self._core.lyapunov(
            vf,
            df,
            n_max,
            real_parameter("tol", tol),
            full,
            stance,
            *_integrator(rtol, atol, max_steps, method),
            thread_count(n_threads),
            progress_callback(progress, vf.size, weight=1000),
        )
        attrs = hopper_attrs(self, stance, _integrator(rtol, atol, max_steps, method))
        attrs.update(n_max=int(n_max), tol=float(tol), full=int(full))
        inputs = {"v": vf.reshape(shape), "delta0": df.reshape(shape)}
        if scalar:
            return LyapunovResult(
                float(exp[0]), int(its[0]), Status(int(st[0])), inputs=inputs, attrs=attrs
            )
        return LyapunovResult(
            exp.reshape(shape), its.reshape(shape), st.reshape(shape), inputs=inputs, attrs=attrs
        )

    def orbit_diagram(
        self,
        v: ArrayLike,
        *,
        delta0: ArrayLike | None = None,
        transient: int = 1000,
        keep: int = 200,
        stance: Stance | None = None,
        rtol: float = DEFAULT_RTOL,
        atol: float = DEFAULT_ATOL,
        max_steps: int = DEFAULT_MAX_STEPS,
        method: Method = DEFAULT_METHOD,
        n_threads: int | None = None,
        progress: bool | None = None,
    ) -> OrbitDiagram:
        """The orbit diagram: ``keep`` touchdown angles per speed after ``transient`` strides.

        Period-k attractors show as k points per speed, chaos as a band; an orbit that falls
        into the gap ends with ``Status.STUMBLE`` and NaN points. Speeds run in parallel.

        Parameters
        ----------
        v : array_like
            Speeds v̄ (finite, > 0), one-dimensional (none give an empty diagram).
        delta0 : float or array_like, optional
            Starting touchdown angles (default β/2), broadcast against ``v``.
        transient, keep : int, default 1000, 200
            Strides discarded (0 to 10^12), then kept (1 to 10^8, with
            ``len(v) * keep`` at most 10^8: split longer sweeps into several calls).
        stance, rtol, atol, max_steps, method, n_threads, progress
            As for :meth:`return_map`: the integrator of ``stance="gravity"`` is by default
            ``method="dop853"`` (Dormand–Prince 8(5,3)) with ``rtol=1e-10``, ``atol=1e-12``,
            ``max_steps=100000``.

        Returns
        -------
        OrbitDiagram
            ``v``, ``points`` (n, keep), ``status``; ``scatter()`` gives flat (v, δ) arrays.

        Examples
        --------
        >>> import math, numpy as np, slipfast
        >>> hopper = slipfast.Hopper(slipfast.LinearSpring(10.0), eta0=1.5, beta=math.pi / 4)
        >>> od = hopper.orbit_diagram(np.array([3.80, 3.90]), keep=8, progress=False)  # Fig. 7
        >>> [len(np.unique(row.round(8))) for row in od.points]   # period 1, then period 2
        [1, 2]

        """
        stance = self._stance(stance)
        n_transient = size_int("transient", transient, 0, MAX_ITERATIONS)
        n_keep = size_int("keep", keep, 1, MAX_ORBIT_POINTS)
        progress_flag(progress)
        d0 = 0.5 * self.beta if delta0 is None else delta0
        shape, _scalar, (vf, df) = broadcast_points(v=v, delta0=d0)
        if len(shape) > 1:
            raise InvalidParameterError(f"v must be one-dimensional; got shape {shape}")
        product_at_most("len(v) * keep", (vf.size, n_keep), MAX_ORBIT_POINTS, ": split the speeds")
        points, status = self._core.orbit_diagram(
            vf,
            df,
            n_transient,
            n_keep,
            stance,
            *_integrator(rtol, atol, max_steps, method),
            thread_count(n_threads),
            progress_callback(progress, vf.size, weight=n_transient + n_keep),
        )
        attrs = hopper_attrs(self, stance, _integrator(rtol, atol, max_steps, method))
        attrs.update(transient=n_transient)
        if df.size and np.all(df == df[0]):
            attrs["delta0"] = float(df[0])
        return OrbitDiagram(vf.copy(), points.reshape(vf.size, n_keep), status, attrs)

    def periodic_orbits(
        self,
        v: float | None,
        period: int,
        *,
        energy: float | None = None,
        stance: Stance | None = None,
        grid: int | None = None,
        guess: npt.ArrayLike | None = None,
        rtol: float = DEFAULT_RTOL,
        atol: float = DEFAULT_ATOL,
        max_steps: int = DEFAULT_MAX_STEPS,
        method: Method = DEFAULT_METHOD,
        n_threads: int | None = None,
        progress: bool | None = None,
    ) -> list[Orbit] | list[PitchingOrbit]:
        """Every orbit of least period ``period`` at speed ``v`` (or at ``energy``).

        For a point mass (d = 0) the roots of Pⁿ(δ) = δ are found as by :meth:`fixed_points`
        on a grid ``period`` times finer; orbits of a smaller period (the fixed points among
        them) are dropped, and each orbit is reported once, with its multiplier
        (Pⁿ)′ = ∏ P′(δᵢ), as an :class:`Orbit`.

        For a pitching body (d > 0) the period-n orbits of the map (v, δ, θ, θ̇) are solved on
        the energy level by Newton's method as for :meth:`fixed_points`, started from the
        point-mass orbits of every period dividing n combined with ``grid`` pitch rates:
        these include the pitch resonances, where the centre of mass repeats every stride and
        the pitch every n. Each is a :class:`PitchingOrbit` with its four eigenvalues.

        Parameters
        ----------
        v : float or None
            The speed (d = 0), or the touchdown speed of the orbit's first stride (d > 0);
            None when ``energy`` is given.
        period : int
            The least period n, in [1, 64].
        energy, stance, grid, guess, n_threads, progress
            As for :meth:`fixed_points`; for d = 0 the search grid has ``grid * period`` points,
            at most 10^7.
        rtol, atol, max_steps, method : default 1e-10, 1e-12, 100000, "dop853"
            Integrator settings for ``stance="gravity"``, as for :meth:`return_map`; the
            default method is Dormand–Prince 8(5,3).

        Returns
        -------
        list of Orbit or list of PitchingOrbit

        Examples
        --------
        >>> import math, slipfast
        >>> hopper = slipfast.Hopper(slipfast.LinearSpring(10.0), eta0=1.5, beta=math.pi / 4)
        >>> [o.period for o in hopper.periodic_orbits(3.87, 2)]   # Figure 9's period two
        [2]

        """
        stance = self._stance(stance)
        period = size_int("period", period, 1, MAX_PERIOD)
        thread_count(n_threads)
        progress_flag(progress)
        if self.pitching:
            raw = self._pitch_orbits(
                self._level_speed(v, energy),
                energy,
                period,
                stance,
                grid,
                guess,
                # Period 1 is a fixed-point search: the symmetric gaits are bracketed as there.
                _scan_nodes(None) if period == 1 else None,
                rtol,
                atol,
                max_steps,
                method,
                n_threads,
                progress,
            )
            return orbits_from_core([orbit for orbit, _, _ in raw[0]])
        if guess is not None:
            raise InvalidParameterError("guess is for a pitching hopper (d > 0) only")
        search_grid = _search_grid(stance, grid)
        product_at_most("grid * period", (search_grid, period), MAX_GRID)
        found = self._core.periodic_orbits(
            self._point_mass_speed(v, energy),
            period,
            stance,
            search_grid,
            *_integrator(rtol, atol, max_steps, method),
        )
        return [Orbit(np.asarray(p, dtype=np.float64), float(m)) for p, m in found]

    def natural_speed(self) -> float:
        """The spring's speed scale: η0 √(k/m) (linear) or √(c/m)/η0 (air springs).

        At it k̃ = 1 (the linear spring's change of type) or c̃ = 1. For a custom law it is
        η0 √(V″(η0)/m), the linear spring's scale with the law's stiffness at rest length, or,
        where that stiffness is not positive, √(2 V(η0/2)/m), the speed whose kinetic energy
        compresses the leg to half its length.
        """
        law = self.spring
        if isinstance(law, LinearSpring):
            return _scale(self.eta0, law.k / self.m, law.k, self.m)
        if isinstance(law, AirSpring | AirSpringLLS):
            return _scale(1.0 / self.eta0, law.c / self.m, law.c, self.m, self.eta0)
        stiffness = float(law.d2potential(self.eta0, eta0=self.eta0))
        if stiffness > 0.0 and math.isfinite(stiffness):
            return _scale(self.eta0, stiffness / self.m, stiffness, self.m)
        energy = float(law.potential(0.5 * self.eta0, eta0=self.eta0))
        if energy > 0.0 and math.isfinite(energy):
            return _scale(1.0, 2.0 * energy / self.m, 2.0 * energy, self.m)
        raise InvalidParameterError(
            "this spring law has no speed scale (V''(eta0) <= 0 and V(eta0/2) <= 0): "
            "give v_min and v_max"
        )

    def saddle_node_speed(
        self,
        v_min: float | None = None,
        v_max: float | None = None,
        *,
        stance: Stance | None = None,
        scan: int = 64,
        grid: int | None = None,
        rtol: float = DEFAULT_RTOL,
        atol: float = DEFAULT_ATOL,
        max_steps: int = DEFAULT_MAX_STEPS,
        method: Method = DEFAULT_METHOD,
    ) -> float | None:
        """The saddle-node speed v̄_SN (2.27): the lowest speed at which period-1 gaits exist.

        The speeds [v_min, v_max] (default 0.02 to 20 times :meth:`natural_speed`) are scanned
        on ``scan`` geometric steps for the first with a gait (by :meth:`fixed_points`), then
        bisected to a relative 1e-10.

        Parameters
        ----------
        v_min, v_max : float, optional
            The speeds scanned, finite and > 0 with m v² in [1e-300, 1e300].
        stance : {"gravity-free", "gravity"}, optional
            The map, as for :meth:`return_map`.
        scan : int, default 64
            Geometric steps of the scan, 1 to 10^6.
        grid : int, optional
            The fixed-point search grid, as for :meth:`fixed_points`.
        rtol, atol, max_steps, method : default 1e-10, 1e-12, 100000, "dop853"
            Integrator settings for ``stance="gravity"``, as for :meth:`return_map`; the
            default method is Dormand–Prince 8(5,3).

        Returns
        -------
        float or None
            v̄_SN, or None if gaits exist already at ``v_min`` or nowhere up to ``v_max``.

        Examples
        --------
        >>> import slipfast
        >>> hopper = slipfast.Hopper(slipfast.LinearSpring(50.0), eta0=1.5, beta=0.8)
        >>> round(hopper.saddle_node_speed(), 3)   # Figure 8(a) prints 8.12
        8.139

        """
        return self._speed_search(
            self._core.saddle_node_speed,
            (v_min, v_max, stance, scan, grid),
            (rtol, atol, max_steps, method),
        )

    def gap_onset_speed(
        self,
        v_min: float | None = None,
        v_max: float | None = None,
        *,
        stance: Stance | None = None,
        scan: int = 64,
        grid: int | None = None,
        rtol: float = DEFAULT_RTOL,
        atol: float = DEFAULT_ATOL,
        max_steps: int = DEFAULT_MAX_STEPS,
        method: Method = DEFAULT_METHOD,
    ) -> float | None:
        """The gap's onset v̄_GP: where the map first stumbles inside the touchdown range.

        That is where (2.26) first fails (section 2.1.5). The least stumble margin over δ (the
        discriminant of (2.26) for upward liftoffs below the touchdown height, located on a
        clustered grid and refined by golden section) is bisected to zero in v to a relative 1e-10
        after a geometric scan of [v_min, v_max]. The default v_min is the saddle-node speed: the
        gap is the "second critical speed" of section 2.1.5, and the stumbles of slower hoppers
        (below v̄_SN, where no gait exists; with gravity in stance they cover much of the touchdown
        range) are not it. The default v_max is 20 times :meth:`natural_speed`. Points where the
        liftoff energy is insufficient (``Status.NO_LIFTOFF_ENERGY``: the paper's "gaps" below
        v̄_SN at δ < 0, see docs/paper-notes.md) are not part of the gap.

        Arguments as for :meth:`saddle_node_speed` (the integrator of ``stance="gravity"`` is by
        default ``method="dop853"``, Dormand–Prince 8(5,3)).

        Returns
        -------
        float or None
            v̄_GP, or None if the gap is open at ``v_min`` already or nowhere up to ``v_max``.

        Examples
        --------
        >>> import slipfast
        >>> hopper = slipfast.Hopper(slipfast.AirSpring(0.01839), eta0=0.173, beta=0.961)
        >>> round(hopper.gap_onset_speed(), 4)   # section 3.2.1 prints 1.7162
        1.7155

        """
        if v_min is None:
            v_min = self.saddle_node_speed(
                stance=stance, scan=scan, grid=grid, rtol=rtol, atol=atol,
                max_steps=max_steps, method=method,
            )  # fmt: skip
        return self._speed_search(
            self._core.gap_onset_speed,
            (v_min, v_max, stance, scan, grid),
            (rtol, atol, max_steps, method),
        )

    def branch(
        self,
        delta: float | npt.ArrayLike,
        at: float,
        range: tuple[float, float],
        *,
        parameter: str = "v",
        v: float | None = None,
        stance: Stance | None = None,
        step: float = 0.01,
        max_points: int = 20_000,
        rtol: float = DEFAULT_RTOL,
        atol: float = DEFAULT_ATOL,
        max_steps: int = DEFAULT_MAX_STEPS,
        method: Method = DEFAULT_METHOD,
    ) -> Branch | PitchingBranch:
        """The branch of period-1 gaits through the one near ``delta`` at ``parameter = at``.

        Pseudo-arclength continuation of P(δ; p) = δ in the (δ, p) plane, in both directions
        over ``range``, through folds. Saddle nodes (λ = 1, (2.27)) and period doublings
        (λ = −1) are located on the way by root finding on the exact multiplier, to about 1e-8
        in the parameter (relative to the range); each end says why the branch stops: the
        range's bound, δ̄ leaving (0, β) (the change of type of section 2.1.6 for the linear
        spring's upper branch), or the map becoming undefined. ∂P/∂v̄ is exact; in other
        parameters it is a central difference, which steers the steps but does not limit the
        points' accuracy (each is a root of P(δ) − δ to the corrector's tolerance).

        For a pitching hopper (d > 0) the branch is a curve of gaits (δ, θ, θ̇) of the
        four-dimensional map, continued the same way in the speed, the energy
        (``parameter="energy"``) or a parameter of the hopper at speed ``v``. Located on it are
        the bifurcations of the map on the energy level: saddle nodes (a multiplier through 1),
        period doublings (through −1), and torus bifurcations, where a complex pair of
        multipliers crosses the unit circle and quasi-periodic pitching motions are born
        (section 2.3).

        Parameters
        ----------
        delta : float or array_like
            A touchdown angle near the gait at ``at`` (e.g. from :meth:`fixed_points`); for a
            pitching hopper the gait's (δ, θ, θ̇).
        at : float
            The parameter's value there, inside ``range``.
        range : tuple of float
            The parameter's range (p_min, p_max); a range of speeds obeys the rule for ``v``.
        parameter : str, default "v"
            ``"v"`` (the speed), ``"beta"``, ``"eta0"``, ``"m"``, ``"g"``, or the spring law's
            constant (``"k"``, ``"c"``, a ``CustomSpring``'s parameters); for a pitching
            hopper also ``"energy"``. Any other name is refused before the other arguments are
            checked, with the names this hopper takes.
        v : float, optional
            The speed, required unless ``parameter`` is ``"v"`` or ``"energy"``: finite and > 0
            with m v² in [1e-300, 1e300] (over the whole range of ``"m"``).
        stance : {"gravity-free", "gravity"}, optional
            The map (default "gravity-free").
        step : float, default 0.01
            The largest step along the branch in the plane of δ and the scaled parameter
            (p − p_min)/(p_max − p_min).
        max_points : int, default 20000
            The most points on the branch, 2 to 10^7.
        rtol, atol, max_steps, method : default 1e-10, 1e-12, 100000, "dop853"
            Integrator settings for ``stance="gravity"``, as for :meth:`return_map`; the
            default method is Dormand–Prince 8(5,3).

        Returns
        -------
        Branch or PitchingBranch
            ``p``, ``delta``, ``multiplier``, ``stable``, ``bifurcations`` and ``ends``; for a
            pitching hopper ``p``, ``states``, ``multipliers``, ``stable``, ``bifurcations``
            and ``ends``.

        Examples
        --------
        >>> import slipfast
        >>> hopper = slipfast.Hopper(slipfast.LinearSpring(50.0), eta0=1.5, beta=0.8)
        >>> gaits = hopper.fixed_points(9.0)
        >>> b = hopper.branch(gaits.delta[0], 9.0, (6.0, 14.0))   # Figure 8(a)
        >>> [(x.kind, round(x.p, 3)) for x in b.bifurcations]
        [('saddle-node', 8.139), ('period-doubling', 10.592)]
        >>> b.ends[0].reason, round(b.ends[0].p, 6)   # change of type at v = η0 √(k/m)
        ('touchdown-range', 10.606602)

        """
        self._parameter_name(parameter)
        stance = self._stance(stance)
        lo_hi = value_range("range", range)
        name, v_at = self._continuation_parameter(parameter, v, lo_hi)
        n_points = size_int("max_points", max_points, 2, MAX_CONTINUATION_POINTS)
        if self.pitching:
            if stance != "gravity":
                raise InvalidParameterError(
                    "a pitching hopper (d > 0) has only the integrated stance: use stance='gravity'"
                )
            start = float_array("delta", delta)
            if start.shape != (3,) or not np.all(np.isfinite(start)):
                raise InvalidParameterError(
                    "delta must be a pitching gait's finite (delta, theta, omega) "
                    f"for a pitching hopper; got {show(delta)}"
                )
            pitch_raw = self._core.pitch_branch(
                name,
                v_at,
                lo_hi,
                real_parameter("at", at),
                [float(x) for x in start],
                real_parameter("step", step),
                n_points,
                *_integrator(rtol, atol, max_steps, method),
            )
            return pitching_branch_from_core(name, pitch_raw)
        raw = self._core.branch(
            name,
            v_at,
            lo_hi,
            real_parameter("at", at),
            real_parameter("delta", delta),
            real_parameter("step", step),
            n_points,
            stance,
            _search_grid(stance, None),
            *_integrator(rtol, atol, max_steps, method),
        )
        return branch_from_core(name, raw)

    def bifurcation_diagram(
        self,
        range: tuple[float, float],
        *,
        parameter: str = "v",
        v: float | None = None,
        stance: Stance | None = None,
        seeds: int = 8,
        gap_samples: int = 101,
        step: float = 0.01,
        max_points: int = 20_000,
        grid: int | None = None,
        rtol: float = DEFAULT_RTOL,
        atol: float = DEFAULT_ATOL,
        max_steps: int = DEFAULT_MAX_STEPS,
        method: Method = DEFAULT_METHOD,
        n_threads: int | None = None,
        progress: bool | None = None,
    ) -> BifurcationDiagram:
        """Every branch of period-1 gaits over ``range`` of ``parameter``, and the gap.

        Gaits are searched (:meth:`fixed_points`) at ``seeds`` parameter values, evenly spaced
        (geometrically over a positive range of a decade or more, as a stiffness's) and each
        branch is followed over the whole range as by :meth:`branch`; a gait already
        on a branch seeds nothing, so each branch appears once (a branch that exists at none of
        the seed values is missed: raise ``seeds``). The gap is computed at ``gap_samples``
        values with both ends, and its onsets and closings are located by bisection.

        Parameters
        ----------
        range : tuple of float
            The parameter's range.
        parameter, v, stance, step, max_points
            As for :meth:`branch`.
        seeds : int, default 8
            Parameter values where gaits are searched, 1 to 10^4.
        gap_samples : int, default 101
            Parameter values where the gap is computed: 0 for none, else 2 to 10^5.
        grid : int, optional
            The fixed-point search grid, as for :meth:`fixed_points`.
        rtol, atol, max_steps, method, n_threads, progress
            As for :meth:`return_map`: the integrator of ``stance="gravity"`` is by default
            ``method="dop853"`` (Dormand–Prince 8(5,3)) with ``rtol=1e-10``, ``atol=1e-12``,
            ``max_steps=100000``; the progress bar counts seed searches, branches and gap
            slices.

        Returns
        -------
        BifurcationDiagram
            ``branches``, ``bifurcations``, ``saddle_nodes``, ``period_doublings``, the gap's
            intervals and its onsets and closings.

        Examples
        --------
        >>> import slipfast
        >>> hopper = slipfast.Hopper(slipfast.LinearSpring(50.0), eta0=1.5, beta=0.8)
        >>> d = hopper.bifurcation_diagram((6.0, 14.0), progress=False)   # Figure 8(a)
        >>> len(d.branches), d.saddle_nodes.round(3).tolist()
        (1, [8.139])

        """
        self._parameter_name(parameter)
        stance = self._stance(stance)
        if self.pitching:
            raise InvalidParameterError(
                "bifurcation diagrams of the pitching map (d > 0) are not available; "
                "follow its gaits with branch()"
            )
        lo_hi = value_range("range", range)
        name, v_at = self._continuation_parameter(parameter, v, lo_hi)
        n_seeds = size_int("seeds", seeds, 1, MAX_SEEDS)
        n_gap = _gap_samples(gap_samples)
        total = 2 * n_seeds + n_gap
        raw = self._core.bifurcation_diagram(
            name,
            v_at,
            lo_hi,
            real_parameter("step", step),
            size_int("max_points", max_points, 2, MAX_CONTINUATION_POINTS),
            n_seeds,
            n_gap,
            stance,
            _search_grid(stance, grid),
            *_integrator(rtol, atol, max_steps, method),
            thread_count(n_threads),
            progress_callback(
                progress, total, weight=5_000 if stance == "gravity" else 500, unit="step"
            ),
        )
        attrs = hopper_attrs(self, stance, _integrator(rtol, atol, max_steps, method))
        attrs.update(seeds=n_seeds, gap_samples=n_gap)
        if name != "v":
            attrs["v"] = float(v_at)
        return dataclasses.replace(diagram_from_core(name, lo_hi, raw), attrs=attrs)

    def _parameter_names(self) -> tuple[str, ...]:
        """The names a branch of this hopper's gaits can be followed in (``parameter=``)."""
        law = self.spring
        constants: tuple[str, ...] = ()
        if isinstance(law, LinearSpring):
            constants = ("k",)
        elif isinstance(law, AirSpring | AirSpringLLS):
            constants = ("c",)
        elif isinstance(law, CustomSpring):
            constants = tuple(law.parameters)
        return ("v", *(("energy",) if self.pitching else ()), "beta", "eta0", "m", "g", *constants)

    def _parameter_name(self, parameter: Any) -> str:
        """``parameter``, checked before anything else: a misspelt name is the likeliest slip."""
        name = text("parameter", parameter)
        if name == "energy" and not self.pitching:
            raise InvalidParameterError(
                "parameter='energy' is for a pitching hopper; a point mass's energy is its speed"
            )
        names = self._parameter_names()
        if name not in names:
            raise InvalidParameterError(
                f"parameter must be one of {', '.join(repr(n) for n in names)} for this hopper "
                f"({type(self.spring).__name__}); got {show(name)}"
            )
        return name

    def _continuation_parameter(
        self, parameter: Any, v: Any, lo_hi: tuple[float, float]
    ) -> tuple[str, float]:
        """The parameter's name and the speed of a continuation over ``lo_hi``, checked.

        Speeds obey the maps' rule: the range's ends for ``parameter="v"``, else ``v`` (at both
        ends of a range of masses).
        """
        parameter = text("parameter", parameter)
        if parameter in ("v", "energy") and (parameter == "v" or self.pitching):
            if v is not None:
                raise InvalidParameterError(f"v must not be given when parameter={parameter!r}")
            if parameter == "v":
                speed("range[0]", lo_hi[0], self.m)
                speed("range[1]", lo_hi[1], self.m)
            return parameter, 1.0
        if v is None:
            raise InvalidParameterError(f"v (the speed) is required when parameter={parameter!r}")
        if parameter == "m":
            for m in lo_hi:
                if m > 0.0:  # a range of masses that is not positive is the core's to refuse
                    speed("v", v, m)
            return parameter, real_parameter("v", v)
        return parameter, speed("v", v, self.m)

    def _speed_search(
        self,
        search: Any,
        what: tuple[float | None, float | None, str | None, int, int | None],
        tolerances: tuple[float, float, int, str],
    ) -> float | None:
        v_min, v_max, stance, scan, grid = what
        stance = self._stance(stance)
        n_scan = size_int("scan", scan, 1, MAX_SCAN)
        lo = speed("v_min", 0.02 * self.natural_speed() if v_min is None else v_min, self.m)
        hi = speed("v_max", 20.0 * self.natural_speed() if v_max is None else v_max, self.m)
        result: float | None = search(
            lo,
            hi,
            n_scan,
            stance,
            _search_grid(stance, grid),
            *_integrator(*tolerances),
        )
        return result

    def simulate(
        self,
        v: float,
        delta: float,
        theta: float | None = None,
        omega: float | None = None,
        *,
        strides: int = 1,
        stance: Stance | None = None,
        points: int = 100,
        rtol: float = DEFAULT_RTOL,
        atol: float = DEFAULT_ATOL,
        max_steps: int = DEFAULT_MAX_STEPS,
        method: Method = DEFAULT_METHOD,
    ) -> Trajectory:
        """Simulate the hybrid motion from a touchdown state: dense samples and events.

        Enough to draw the paper's trajectory figures: paths of the centre of mass and the
        hip (Figures 4, 5), pitch angle and rate (Figure 5), stance phase portraits ζ vs ζ̇
        with and without gravity (Figure 2), and the touchdown iterates (Figures 6, 10).

        Parameters
        ----------
        v, delta : float
            Touchdown speed (finite, > 0) and angle below the horizontal (finite), in the
            touchdown range (see :meth:`return_map`): a first touchdown that enters no stance
            raises, while a later one ends the run with ``Status.TOUCHDOWN_OUT_OF_RANGE``.
        theta, omega : float, optional
            Touchdown pitch angle and rate, for a pitching hopper (d > 0); default 0.
        strides : int, default 1
            Strides to simulate (touchdown to touchdown), 1 to 10^6.
        stance : {"gravity-free", "gravity"}, optional
            Stance model, as for :meth:`return_map` (default "gravity-free" for d = 0,
            "gravity" for d > 0). "gravity-free" integrates the integrable stance (g = 0 in
            stance) and lifts off with the mixed approximation's (2.14)–(2.16), so its
            touchdowns are the gravity-free map's iterates.
        points : int, default 100
            Samples per phase (2 to 10^7), evenly spaced in time, ends included;
            ``strides * points`` is at most 10^7 (the run holds twice that many samples).
        rtol, atol, max_steps, method : default 1e-10, 1e-12, 100000, "dop853"
            Integrator settings, as for :meth:`return_map`; the default method is
            Dormand–Prince 8(5,3).

        Returns
        -------
        Trajectory
            Samples, events, touchdown states and a status: a run stops at the first undefined
            step (the status says why) with the samples up to there.

        Raises
        ------
        InvalidParameterError
            For bad inputs, a first touchdown outside the touchdown range (the message states
            the range), ``theta``/``omega`` with d = 0, or the gravity-free stance with d > 0.

        Examples
        --------
        >>> import slipfast
        >>> hopper = slipfast.Hopper(slipfast.LinearSpring(100.0), eta0=1.5, beta=1.0)
        >>> run = hopper.simulate(8.0, 0.3, strides=3, stance="gravity")
        >>> run.status, run.strides
        (<Status.OK: 0>, 3)

        """
        stance = self._stance(stance)
        if (theta is not None or omega is not None) and not self.pitching:
            raise InvalidParameterError(
                "theta and omega are the pitch state of a pitching hopper (d > 0); "
                "this hopper has d = 0"
            )
        strides = size_int("strides", strides, 1, MAX_STRIDES)
        points = size_int("points", points, 2, MAX_PHASE_POINTS)
        product_at_most("strides * points", (strides, points), MAX_RUN_SAMPLES)
        raw = self._core.simulate(
            stance,
            real_parameter("v", v),
            real_parameter("delta", delta),
            0.0 if theta is None else real_parameter("theta", theta),
            0.0 if omega is None else real_parameter("omega", omega),
            strides,
            points,
            *_integrator(rtol, atol, max_steps, method),
        )
        run = trajectory_from_core(raw, self.d, self.units)
        if run.status is Status.TOUCHDOWN_OUT_OF_RANGE and len(run.events) == 0:
            # The first touchdown entered no stance: the arguments, not the run, are at fault.
            raise self._out_of_range(v, delta, theta, omega)
        return run

    def _out_of_range(
        self, v: Any, delta: Any, theta: Any = None, omega: Any = None
    ) -> InvalidParameterError:
        """The error of a scalar call whose touchdown (v, δ, θ, θ̇) enters no stance.

        It states the range of δ that would: (β − π/2, β) for d = 0, and for a pitching body
        the angles at which the hip moves towards the foot and the centre of mass swings
        forward about it, at this v, θ and θ̇ (see :func:`_pitch_touchdown_intervals`).
        """
        got = show(float(delta))
        if not self.pitching:
            lo, hi = self.touchdown_range
            return InvalidParameterError(
                f"delta must lie in (β − π/2, β) = ({show(lo)}, {show(hi)}) rad; got {got}"
            )
        th = 0.0 if theta is None else float(theta)
        om = 0.0 if omega is None else float(omega)
        at = f"at v = {show(float(v))}, theta = {show(th)}, omega = {show(om)}"
        leg = self.beta - th if self.protocol == "body" else self.beta
        if not math.sin(leg) > 0.0:
            return InvalidParameterError(
                f"theta = {show(th)} places the leg at β − θ = {show(leg)} rad from the ground "
                "(the body protocol), pointing up from the hip: no touchdown angle starts a "
                "stance; sin(β − θ) must be > 0"
            )
        pieces = _pitch_touchdown_intervals(self.eta0, self.d, leg, float(v), th, om)
        if not pieces:
            return InvalidParameterError(
                f"no touchdown angle delta starts a stance {at}: the hip moves away from the "
                "foot or the body swings backwards about it; got delta = " + got
            )
        ranges = " or ".join(f"({show(a)}, {show(b)})" for a, b in pieces)
        return InvalidParameterError(
            f"delta must lie in {ranges} rad {at}, where the leg is compressed and the body "
            f"swings forward over the foot; got {got}"
        )

    def _stance(self, stance: str | None) -> Stance:
        """The stance model asked for, or the hopper's default.

        The default is the integrated stance for a pitching hopper (its only model), the
        gravity-free one otherwise.
        """
        if stance is None:
            return "gravity" if self.pitching else "gravity-free"
        _check_stance(stance)
        return cast(Stance, stance)

    def _evaluate(
        self,
        stage: str,
        state: tuple[ArrayLike, ArrayLike, ArrayLike | None, ArrayLike | None],
        stance: str | None,
        derivative: bool,
        tolerances: tuple[float, float, int, str],
        n_threads: int | None,
        progress: bool | None,
    ) -> dict[str, Any]:
        """Run one of the core's maps; scalars for scalar inputs, arrays otherwise.

        A scalar call whose touchdown enters no stance raises (a batch marks the point).
        """
        stance = self._stance(stance)
        threads = thread_count(n_threads)
        derivative = flag("derivative", derivative)
        progress_flag(progress)
        v, delta, theta, omega = state
        if (theta is not None or omega is not None) and not self.pitching:
            raise InvalidParameterError(
                "theta and omega are the pitch state of a pitching hopper (d > 0); "
                "this hopper has d = 0"
            )
        if stance == "gravity":
            out = self._exact(stage, state, derivative, tolerances, threads, progress)
        elif self.pitching:
            raise InvalidParameterError(
                "the gravity-free map of section 2.1 needs d = 0 (the hip at the centre of "
                "mass); use stance='gravity' for a pitching hopper"
            )
        else:
            out = self._gravity_free(stage, v, delta, derivative, threads, progress)
        if out["status"] is Status.TOUCHDOWN_OUT_OF_RANGE:  # a Status, not an array: scalar
            raise self._out_of_range(v, delta, theta, omega)
        return out

    def _gravity_free(
        self,
        stage: str,
        v: ArrayLike,
        delta: ArrayLike,
        derivative: bool,
        threads: int | None,
        progress: bool | None,
    ) -> dict[str, Any]:
        names = ("status", "v", "delta", "v_lo", "delta_lo", "sweep")
        if _is_scalar(v) and _is_scalar(delta):
            values8 = self._core.gravity_free_scalar(
                stage, real_parameter("v", v), real_parameter("delta", delta), derivative
            )
            out: dict[str, Any] = dict(zip((*names, "ddelta", "dsweep"), values8, strict=True))
            out["status"] = Status(int(values8[0]))
            if not derivative:
                out.pop("ddelta", None)
                out.pop("dsweep", None)
            return out
        shape, scalar, (vf, df) = broadcast_points(v=v, delta=delta)
        callback = progress_callback(progress, vf.size)
        raw = self._core.gravity_free(stage, vf, df, derivative, threads, callback)
        out = {name: _shape(arr, shape, scalar) for name, arr in raw.items() if name != "status"}
        out["status"] = _status(raw["status"], shape, scalar)
        return out

    def _exact(
        self,
        stage: str,
        state: tuple[ArrayLike, ArrayLike, ArrayLike | None, ArrayLike | None],
        derivative: bool,
        tolerances: tuple[float, float, int, str],
        threads: int | None,
        progress: bool | None,
    ) -> dict[str, Any]:
        """The exact maps (stance integrated with gravity) for d = 0 and d > 0."""
        rtol_f, atol_f, steps, method = _integrator(*tolerances)
        v, delta, theta, omega = state
        pitching = self.pitching
        dim = 4 if pitching else 2
        if pitching:
            theta = 0.0 if theta is None else theta
            omega = 0.0 if omega is None else omega
        given = [x for x in (theta, omega) if x is not None]
        if _is_scalar(v) and _is_scalar(delta) and all(_is_scalar(x) for x in given):
            th = real_parameter("theta", theta) if _is_scalar(theta) else None
            om = real_parameter("omega", omega) if _is_scalar(omega) else None
            status, nxt, lift, times, evals, jac, dlift = self._core.exact_scalar(
                stage,
                real_parameter("v", v),
                real_parameter("delta", delta),
                th,
                om,
                derivative,
                rtol_f,
                atol_f,
                steps,
                method,
            )
            out: dict[str, Any] = {"status": Status(status)}
            out.update(zip(("v", "delta"), nxt[:2], strict=True))
            if pitching:
                out.update(zip(("theta", "omega"), nxt[2:], strict=True))
            out.update(zip(("v_lo", "delta_lo", "sweep"), lift, strict=True))
            out.update(zip(("t_stance", "t_flight"), times, strict=True))
            out["evaluations"] = evals
            if derivative:
                j = np.asarray(jac, dtype=np.float64).reshape(dim, dim)
                dl = np.asarray(dlift, dtype=np.float64).reshape(3, dim)
                out.update(jacobian=j, ddelta=float(j[1, 1]), dsweep=float(dl[2, 1]))
            return out
        named: dict[str, Any] = {"v": v, "delta": delta}
        if pitching:
            named.update(theta=theta, omega=omega)
        shape, scalar, flat = broadcast_points(**named)
        th_f, om_f = (flat[2], flat[3]) if pitching else (None, None)
        raw = self._core.exact(
            stage,
            flat[0],
            flat[1],
            th_f,
            om_f,
            derivative,
            rtol_f,
            atol_f,
            steps,
            method,
            threads,
            progress_callback(progress, flat[0].size),
        )
        columns = ["v", "delta", "v_lo", "delta_lo", "sweep", "t_stance", "t_flight"]
        if pitching:
            columns += ["theta", "omega"]
        out = {name: _shape(raw[name], shape, scalar) for name in columns}
        out["status"] = _status(raw["status"], shape, scalar)
        evals = raw["evaluations"]
        out["evaluations"] = int(evals[0]) if scalar else evals.reshape(shape)
        if derivative:
            j = raw["jacobian"].reshape((*shape, dim, dim))
            dl = raw["dliftoff"].reshape((*shape, 3, dim))
            out.update(jacobian=j, ddelta=j[..., 1, 1], dsweep=dl[..., 2, 1])
        return out


def _pitch_touchdown_intervals(
    eta0: float, d: float, leg: float, v: float, theta: float, omega: float
) -> list[tuple[float, float]]:
    """The touchdown angles δ in (leg − π, leg + π) at which a pitching body enters a stance.

    The leg is placed at ``leg`` from the ground (β, or β − θ for the body protocol), the hip
    at η0 (−cos leg, sin leg) from the foot and the centre of mass d below the hip along the
    body. A stance starts where the hip moves towards the foot, v cos(leg − δ) > d θ̇
    cos(leg + θ), and the centre of mass swings forward about it, η0 sin(leg − δ) >
    d cos(θ + δ). In u = leg − δ the first is an arc about u = 0 and the second the half
    circle (α, α + π) with tan α = d cos(leg + θ) / (η0 − d sin(leg + θ)); for d = 0 their
    intersection is δ ∈ (β − π/2, β). The core decides each touchdown; this only states the
    range in messages.
    """
    ratio = d * omega * math.cos(leg + theta) / v
    if ratio >= 1.0:
        return []
    half = math.pi if ratio < -1.0 else math.acos(ratio)
    alpha = math.atan2(d * math.cos(leg + theta), eta0 - d * math.sin(leg + theta))
    # The half circle within (−π, π]: one piece, or two where it wraps past π.
    if alpha <= 0.0:
        swings = [(alpha, alpha + math.pi)]
    else:
        swings = [(alpha, math.pi), (-math.pi, alpha - math.pi)]
    pieces = []
    for lo, hi in swings:
        a, b = max(lo, -half), min(hi, half)
        if a < b:
            pieces.append((leg - b, leg - a))
    pieces.sort()
    # Pieces at both ends of the window are one interval across δ = leg ± π.
    if len(pieces) == 2 and pieces[0][0] == leg - math.pi and pieces[1][1] == leg + math.pi:
        pieces = [(pieces[1][0] - 2.0 * math.pi, pieces[0][1])]
    return pieces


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


def _is_scalar(x: object) -> TypeGuard[float]:
    """A plain real number (not a bool), taking the fast path that skips numpy."""
    return isinstance(x, float | int) and not isinstance(x, bool)


def _rebuild_hopper(spring: Spring, kwargs: dict[str, Any]) -> Hopper:
    return Hopper(spring, **kwargs)


def _check_stance(stance: str) -> None:
    option("stance", stance, _STANCES)


def _integrator(rtol: Any, atol: Any, max_steps: Any, method: Any) -> tuple[float, float, int, str]:
    """The integrator settings, checked, in the order the core takes them."""
    return (
        real_parameter("rtol", rtol),
        real_parameter("atol", atol),
        size_int("max_steps", max_steps, 1, MAX_STEPS),
        _check_method(method),
    )


def _search_grid(stance: str, grid: Any) -> int:
    """Grid points of a fixed-point search: the given number (16 to 10^7), or the default.

    The default is 512 for the gravity-free map and 128 for the exact one (each point costs a
    stance integration there).
    """
    if grid is None:
        return 512 if stance == "gravity-free" else 128
    return size_int("grid", grid, 16, MAX_GRID)


def _gap_samples(gap_samples: Any) -> int:
    """A bifurcation diagram's gap samples: 0 (none) or 2 to 10^5."""
    words = f"0 or an integer in [2, {bound_text(MAX_GAP_SAMPLES)}]"
    n = size_int("gap_samples", gap_samples, 0, MAX_GAP_SAMPLES, words)
    if n == 1:
        raise InvalidParameterError(f"gap_samples must be {words}; got 1")
    return n


# The symmetric scan's default base grid (the core halves its cells where it must).
SCAN_NODES = 32


def _scan_nodes(scan: Any) -> tuple[int, int] | None:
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


def _check_method(method: Any) -> str:
    return option("method", method, ("dop853", "dopri5"))


def _shape(values: npt.NDArray[np.float64], shape: tuple[int, ...], scalar: bool) -> FloatOrArray:
    if scalar:
        return float(values[0])
    return values.reshape(shape)


def _status(
    codes: npt.NDArray[np.int8], shape: tuple[int, ...], scalar: bool
) -> Status | npt.NDArray[np.int8]:
    if scalar:
        return Status(int(codes[0]))
    return codes.reshape(shape)


__all__ = ["Hopper"]
