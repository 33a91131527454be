"""The hopper (section 2, Figure 1) and its maps."""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Any, Literal, overload

import numpy.typing as npt

from slipfast import _branches, _gaits, _groups, _lazy, _maps, _motion, _sweeps
from slipfast import _core as _ext

# The defaults and types of the signatures below, importable from here as before the
# methods' bodies moved to the private modules.
from slipfast._maps import ArrayLike as ArrayLike
from slipfast._maps import FloatOrArray as FloatOrArray
from slipfast._options import DEFAULT_ATOL as DEFAULT_ATOL
from slipfast._options import DEFAULT_MAX_STEPS as DEFAULT_MAX_STEPS
from slipfast._options import DEFAULT_METHOD as DEFAULT_METHOD
from slipfast._options import DEFAULT_RTOL as DEFAULT_RTOL
from slipfast._options import Method as Method
from slipfast._options import Stance as Stance
from slipfast._validate import flag, option, pickled_state, real_parameter, show, text
from slipfast.bifurcation import BifurcationDiagram, Branch, OrbitDiagram
from slipfast.exceptions import InvalidParameterError
from slipfast.pitching import PitchingBranch, PitchingFixedPoints, PitchingOrbit
from slipfast.results import Basins, FixedPoints, LyapunovResult, MapResult, Orbit, StanceResult
from slipfast.springs import (
    AirSpring,
    AirSpringLLS,
    CallableSpring,
    CustomSpring,
    LinearSpring,
    Spring,
)
from slipfast.trajectory import Trajectory

UNITS = ("SI", "nondimensional")
"""How a hopper's numbers are read (``Hopper(units=...)``)."""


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
        return Groups(*_groups.values(self, v0))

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
        client: Any = None,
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
        client: Any = None,
    ) -> tuple[FloatOrArray, FloatOrArray]: ...

    def sweep_angle(
        self,
        v: ArrayLike,
        delta: ArrayLike,
        *,
        derivative: bool = False,
        n_threads: int | None = None,
        progress: bool | None = None,
        client: Any = None,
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
        client : dask.distributed.Client or "auto", optional
            Run a batch on a dask cluster, as for :meth:`return_map`.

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
        return _maps.sweep_angle(self, v, delta, derivative, n_threads, progress, client)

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
        return _maps.turning_point(self, v, delta, n_threads, progress)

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
        client: Any = None,
    ) -> StanceResult:
        """The stance map: touchdown (v, δ) to liftoff (v_LO, δ_LO), (2.18) or (2.6).

        Arguments, defaults and errors as for :meth:`return_map`: the integrator of
        ``stance="gravity"`` is by default ``method="dop853"`` (Dormand–Prince 8(5,3)) with
        ``rtol=1e-10``, ``atol=1e-12``, ``max_steps=100000``. A scalar call (every state input
        0-d) whose touchdown enters no stance raises ``InvalidParameterError`` stating the
        touchdown range; a batch marks the point ``Status.TOUCHDOWN_OUT_OF_RANGE``.
        """
        state = (v, delta, theta, omega)
        settings = (rtol, atol, max_steps, method)
        return _maps.stance_map(
            self, state, stance, derivative, settings, n_threads, progress, client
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
        client: Any = None,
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
        client : dask.distributed.Client or "auto", optional
            Run a batch on a dask cluster (see :mod:`slipfast.distributed`): the points are
            split into chunks of at least 0.2 s of work, timed by a pilot run here, computed
            by the workers on one thread each and joined into the same result, bit for bit.
            "auto" uses dask's current client if there is one, else runs here. A scalar call
            runs here. Needs ``pip install 'slipfast[distributed]'``.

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
        state = (v, delta, theta, omega)
        settings = (rtol, atol, max_steps, method)
        return _maps.return_map(
            self, state, stance, derivative, settings, n_threads, progress, client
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
        search = (grid, guess, scan)
        settings = (rtol, atol, max_steps, method)
        return _gaits.fixed_points(self, (v, energy), stance, search, settings, n_threads, progress)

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
        return _gaits.energy(self, v, theta, omega)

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
        client: Any = None,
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
        client : dask.distributed.Client or "auto", optional
            Run on a dask cluster (see :mod:`slipfast.distributed`): the points are split into
            chunks of at least 0.2 s of work, timed by a pilot run here, computed by the
            workers on one thread each and joined into the same result, bit for bit. "auto"
            uses dask's current client if there is one, else runs here. Default: here, on
            ``n_threads`` threads. Needs ``pip install 'slipfast[distributed]'``.

        Returns
        -------
        Basins
            ``period``, ``status``, ``strides`` and ``delta`` arrays of the broadcast shape.

        """
        settling = (n_max, k_max, tol)
        settings = (rtol, atol, max_steps, method)
        return _sweeps.basins(
            self, (v, delta0), settling, stance, settings, n_threads, progress, client
        )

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
        client: Any = None,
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
        client : dask.distributed.Client or "auto", optional
            Run on a dask cluster (see :mod:`slipfast.distributed`): the points are split into
            chunks of at least 0.2 s of work, timed by a pilot run here, computed by the
            workers on one thread each and joined into the same result, bit for bit. "auto"
            uses dask's current client if there is one, else runs here. Default: here, on
            ``n_threads`` threads. Needs ``pip install 'slipfast[distributed]'``.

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
        rule = (n_max, tol, full)
        settings = (rtol, atol, max_steps, method)
        if _lazy.is_lazy(v, delta0):
            return _sweeps.lazy_lyapunov(self, (v, delta0), rule, stance, settings, n_threads)
        return _sweeps.lyapunov(
            self, (v, delta0), rule, stance, settings, n_threads, progress, client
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
        client: Any = None,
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
        client : dask.distributed.Client or "auto", optional
            Run on a dask cluster (see :mod:`slipfast.distributed`): the points are split into
            chunks of at least 0.2 s of work, timed by a pilot run here, computed by the
            workers on one thread each and joined into the same result, bit for bit. "auto"
            uses dask's current client if there is one, else runs here. Default: here, on
            ``n_threads`` threads. Needs ``pip install 'slipfast[distributed]'``.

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
        strides = (transient, keep)
        settings = (rtol, atol, max_steps, method)
        return _sweeps.orbit_diagram(
            self, (v, delta0), strides, stance, settings, n_threads, progress, client
        )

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
        search = (grid, guess)
        settings = (rtol, atol, max_steps, method)
        return _gaits.periodic_orbits(
            self, (v, energy), period, stance, search, settings, n_threads, progress
        )

    def natural_speed(self) -> float:
        """The spring's speed scale: η0 √(k/m) (linear) or √(c/m)/η0 (air springs).

        At it k̃ = 1 (the linear spring's change of type) or c̃ = 1. For a custom law it is
        η0 √(V″(η0)/m), the linear spring's scale with the law's stiffness at rest length, or,
        where that stiffness is not positive, √(2 V(η0/2)/m), the speed whose kinetic energy
        compresses the leg to half its length.
        """
        return _gaits.natural_speed(self)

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
        what = (v_min, v_max, stance, scan, grid)
        return _gaits.critical_speed(self, "saddle-node", what, (rtol, atol, max_steps, method))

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
        what = (v_min, v_max, stance, scan, grid)
        return _gaits.critical_speed(self, "gap-onset", what, (rtol, atol, max_steps, method))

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
        start = (delta, at, range)
        steps = (step, max_points)
        settings = (rtol, atol, max_steps, method)
        return _branches.branch(self, start, parameter, v, stance, steps, settings)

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
        over = (range, parameter, v)
        sampling = (seeds, gap_samples, step, max_points, grid)
        settings = (rtol, atol, max_steps, method)
        return _branches.bifurcation_diagram(
            self, over, stance, sampling, settings, n_threads, progress
        )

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
        touchdown = (v, delta, theta, omega)
        settings = (rtol, atol, max_steps, method)
        return _motion.simulate(self, touchdown, strides, stance, points, settings)


def _rebuild_hopper(spring: Spring, kwargs: dict[str, Any]) -> Hopper:
    return Hopper(spring, **kwargs)


# Groups lives beside the Hopper it builds and is built from: a method of each names the
# other, and in two modules that would make each import the other. Its public home is
# slipfast.nondimensional, which re-exports it and which it names as its module (below).
@dataclass(frozen=True)
class Groups:
    """The nondimensional groups of a hopper at a characteristic speed v0 (section 4).

    Attributes
    ----------
    spring : {"linear", "air", "air_lls"}
        The spring law.
    stiffness : float
        k̃ = k η0²/(m v0²) for the linear spring (4.2); c̃ = c/(m v0² η0²) for the air springs
        (4.5): the spring's energy scale over the touchdown kinetic energy.
    g : float
        g̃ = g η0 / v0², a Froude number.
    beta : float
        Touchdown leg angle β.
    inertia : float or None
        Ĩ = I / (m η0²).
    d : float
        d̃ = d / η0.
    gamma : float
        k̃/g̃ = k η0/(m g) (linear) or c̃/g̃ = c/(m g η0³) (air): fixed for a physical system,
        independent of the speed (infinite when g = 0).
    v0 : float
        The characteristic speed the groups were formed at.
    protocol : str
        The leg-placement protocol (matters for d̃ > 0).

    """

    spring: str
    stiffness: float
    g: float
    beta: float
    inertia: float | None
    d: float
    gamma: float
    v0: float
    protocol: str = "inertial"

    def hopper(self) -> Hopper:
        """The nondimensional (unit) hopper with these groups."""
        return unit_hopper(
            _groups.spring_of(self.spring, self.stiffness),
            g=self.g,
            beta=self.beta,
            d=self.d,
            inertia=self.inertia,
            protocol=self.protocol,
        )

    @property
    def k(self) -> float:
        """k̃ (linear spring only)."""
        if self.spring != "linear":
            raise AttributeError("k_tilde belongs to the linear spring; use .stiffness (c~)")
        return self.stiffness

    @property
    def c(self) -> float:
        """c̃ (air springs only)."""
        if self.spring == "linear":
            raise AttributeError("c_tilde belongs to the air springs; use .stiffness (k~)")
        return self.stiffness


# After the class is made: the dataclass decorator looks its module up while making it. Pickles
# and help() then name the public home, as before Groups moved here.
Groups.__module__ = "slipfast.nondimensional"


def unit_hopper(
    spring: Spring,
    *,
    g: float,
    beta: float,
    d: float = 0.0,
    inertia: float | None = None,
    protocol: str = "inertial",
) -> Hopper:
    """The nondimensional hopper: m = 1, η0 = 1, the spring's constant and g the groups.

    It says so (``units="nondimensional"``), so that pictures label their axes x/η0, t/t0,
    v̄/v0, ... instead of metres and seconds.
    """
    return Hopper(
        spring, m=1.0, eta0=1.0, beta=beta, g=g, d=d, inertia=inertia, protocol=protocol,
        units="nondimensional",
    )  # fmt: skip


__all__ = ["Hopper"]
