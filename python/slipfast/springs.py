"""Leg-spring laws V(η).

Each law is an immutable value object; the hopper's rest length η0 completes it. Every law stores
no energy at rest length, V(η0) = 0. Besides the paper's three laws, `CustomSpring` takes any
potential written as a formula (compiled in the core, with exact derivatives), and
`CustomSpring.from_callables` any potential given by Python functions (slow: each evaluation calls
Python).
"""

from __future__ import annotations

from collections.abc import Callable, Mapping
from dataclasses import dataclass, field
from types import MappingProxyType
from typing import Any, ClassVar

import numpy as np

from slipfast import _core as _ext
from slipfast._validate import (
    FloatArray,
    float_array,
    pickled_state,
    real_parameter,
    show,
    text,
)


class _Evaluable:
    """V, V′ and V″ of a law at given leg lengths, for its hopper's rest length."""

    _core: Any

    def _evaluate(self, eta: Any, eta0: float, order: int) -> FloatArray | float:
        arr = float_array("eta", eta)
        out = self._core.evaluate(
            np.ascontiguousarray(arr.ravel()), real_parameter("eta0", eta0), order
        )
        shaped: FloatArray = np.asarray(out, dtype=np.float64).reshape(arr.shape)
        return float(shaped) if shaped.ndim == 0 else shaped

    def potential(self, eta: Any, *, eta0: float) -> FloatArray | float:
        """The potential V(η) at each leg length ``eta`` (a float or an array), in J.

        Parameters
        ----------
        eta : float or array_like
            Leg lengths in m.
        eta0 : float
            The rest length the law belongs to (a formula may use it; the law is checked there
            first, as a hopper would).

        Returns
        -------
        float or numpy.ndarray
            V(η), shaped like ``eta``.
        """
        return self._evaluate(eta, eta0, 0)

    def dpotential(self, eta: Any, *, eta0: float) -> FloatArray | float:
        """V′(η), the negative of the leg force along the leg (N); see `potential`."""
        return self._evaluate(eta, eta0, 1)

    def d2potential(self, eta: Any, *, eta0: float) -> FloatArray | float:
        """V″(η), the leg's stiffness at length η (N/m); see `potential`."""
        return self._evaluate(eta, eta0, 2)


class _Law(_Evaluable):
    """Validation, the core object and pickling, shared by the one-parameter laws."""

    _param: ClassVar[str]
    _kind: ClassVar[str]

    def __post_init__(self) -> None:
        value = real_parameter(self._param, getattr(self, self._param))
        object.__setattr__(self, self._param, value)
        object.__setattr__(self, "_core", _BUILD[self._kind](value))

    def __reduce__(self) -> tuple[type, tuple[float]]:
        return (type(self), (getattr(self, self._param),))

    def __setstate__(self, state: Any) -> None:
        # Pickles rebuild through the constructor (``__reduce__``): only a crafted pickle has a
        # state, and it is checked as the constructor's argument.
        fields = pickled_state(type(self), state, (self._param,))
        object.__setattr__(self, self._param, fields[self._param])
        self.__post_init__()


@dataclass(frozen=True)
class LinearSpring(_Law):
    """Hooke's law ``V(η) = k/2 (η − η0)²`` (section 3.1).

    Parameters
    ----------
    k : float
        Stiffness in N/m, finite and > 0.
    """

    k: float
    _core: Any = field(init=False, repr=False, compare=False)
    _param = "k"
    _kind = "linear"


@dataclass(frozen=True)
class AirSpring(_Law):
    """The paper's air spring ``V(η) = c/2 (1/η² − 1/η0²)`` (sections 3.2, 4.2; Appendix A).

    Its force −V′ = c/η³ is not zero at rest length; the stance still ends at η = η0.

    Parameters
    ----------
    c : float
        Strength in N·m³ (V is in J), finite and > 0.
    """

    c: float
    _core: Any = field(init=False, repr=False, compare=False)
    _param = "c"
    _kind = "air"


@dataclass(frozen=True)
class AirSpringLLS(_Law):
    """The air spring of the lateral leg spring model, ``V(η) = c/2 (1/η − 1/η0)²`` (ref. [17]).

    Parameters
    ----------
    c : float
        Strength in N·m³ (V is in J), finite and > 0.
    """

    c: float
    _core: Any = field(init=False, repr=False, compare=False)
    _param = "c"
    _kind = "air_lls"


_BUILD: dict[str, Callable[[float], _ext.Spring]] = {
    "linear": _ext.Spring.linear,
    "air": _ext.Spring.air,
    "air_lls": _ext.Spring.air_lls,
}


class CustomSpring(_Evaluable):
    """A leg-spring potential V(η) written as a formula, compiled in the core.

    The formula is in ``eta`` (η, the leg length), ``eta0`` (η0, the hopper's rest length) and
    the named parameters, for example a stiffening spring::

        CustomSpring("k/2*(eta0 - eta)^2 + a/4*(eta0 - eta)^4", k=50.0, a=400.0)

    It is parsed once and compiled to a straight-line program with the parameters folded in;
    V′ and V″ are exact (automatic differentiation, not finite differences), and the sweep
    quadrature (2.10) gets the divided difference of η² V free of cancellation. The law works
    everywhere a built-in one does: sweep angles, gravity-free and exact maps, pitching,
    Jacobians, continuation in any of its parameters (``parameter="a"``), plots and the CLI.

    The language: numbers (``1.5e-3``), ``+ - * /``, powers ``^`` or ``**`` (right-associative,
    binding tighter than a unary minus: ``-x^2`` is −(x²)), parentheses, ``pi``, the functions
    ``sqrt cbrt exp expm1 log (= ln) log1p sin cos tan sinh cosh tanh atan asinh abs``,
    ``min(a, b)``, ``max(a, b)``, ``pow(a, b)``, and ``if(a < b, x, y)`` (also ``<=``, ``>``,
    ``>=``) for piecewise laws. ``η`` and ``η0`` may stand for ``eta`` and ``eta0``.

    Write compressions as ``eta0 - eta`` (or ``eta - eta0``): the core then reads them from the
    compression it carries, which keeps full relative precision near rest length.

    Parameters
    ----------
    expression : str
        V(η) in J, with lengths in m.
    checked : bool, optional
        Also refuse, when a hopper is built, a law whose force does not push the leg outwards
        (V′ < 0) at every sampled η in (0, η0).
    **parameters : float
        The values of the formula's named parameters (each must appear in it).

    Raises
    ------
    InvalidParameterError
        (a ``ValueError``) for a syntax error (the message points at the character), an
        unknown name, a parameter that is not finite, given twice, reserved or unused, and for
        a formula longer than 10 000 characters or nesting more than 256 operations, calls and
        ``if`` expressions in one another (a sum of n terms nests n − 1), far beyond any real
        law (the message names the limit and the position). Building a hopper raises it too
        where V, V′ or V″ is not finite at one of 312 leg lengths in (0, η0], where V(η0) ≠ 0
        (a spring at rest stores no energy, so touchdown and liftoff conserve kinetic energy),
        and, with ``checked``, where the force pulls.

    Examples
    --------
    >>> import slipfast
    >>> law = slipfast.CustomSpring("k/2*(eta0 - eta)^2 + a/4*(eta0 - eta)^4", k=50.0, a=400.0)
    >>> law
    CustomSpring('k/2*(eta0 - eta)^2 + a/4*(eta0 - eta)^4', k=50.0, a=400.0)
    >>> law.dpotential(1.0, eta0=1.5)  # −k s − a s³ at s = 0.5
    -75.0
    >>> hopper = slipfast.Hopper(law, eta0=1.5, beta=1.25)
    """

    __slots__ = ("_core", "checked", "expression", "parameters")

    expression: str
    parameters: Mapping[str, float]
    checked: bool

    def __init__(self, expression: str, /, *, checked: bool = False, **parameters: float) -> None:
        expression = text("expression", expression)
        for name in parameters:
            text("a parameter's name", name)
        if not isinstance(checked, bool):
            raise TypeError(f"checked must be a bool; got {type(checked).__name__}")
        values = {name: real_parameter(name, value) for name, value in parameters.items()}
        core = _ext.Spring.custom(expression, list(values), list(values.values()), checked)
        set_ = object.__setattr__
        set_(self, "expression", expression)
        set_(self, "parameters", MappingProxyType(values))
        set_(self, "checked", checked)
        set_(self, "_core", core)

    @classmethod
    def from_callables(
        cls,
        V: Callable[[float], float],
        dV: Callable[[float], float],
        d2V: Callable[[float], float] | None = None,
        *,
        checked: bool = False,
    ) -> CallableSpring:
        """A law given by Python functions of η, for what no formula can say.

        Slow: every evaluation calls Python and holds the GIL, so a map costs tens of
        microseconds instead of a fraction of one. Batches run on the calling thread whatever
        ``n_threads`` says (other threads would only queue for the GIL); calls from several
        Python threads at once work. Without ``d2V``, V″ (used by Jacobians and the exact
        maps' step bound) is a central difference of ``dV``, good to about 1e-10 relative.

        Parameters
        ----------
        V, dV : callable
            V(η) in J and V′(η) in N, each taking and returning a float.
        d2V : callable, optional
            V″(η) in N/m.
        checked : bool, optional
            As for `CustomSpring`.

        Returns
        -------
        CallableSpring
            The law. A function that raises (or returns a non-number) during a computation
            makes that computation raise its error once the core returns.
        """
        return CallableSpring(V, dV, d2V, checked=checked)

    def __setattr__(self, name: str, value: Any) -> None:
        raise AttributeError(f"{type(self).__name__} is immutable")

    def __repr__(self) -> str:
        parts = [repr(self.expression)]
        parts += [f"{k}={v!r}" for k, v in self.parameters.items()]
        if self.checked:
            parts.append("checked=True")
        return f"CustomSpring({', '.join(parts)})"

    def __eq__(self, other: object) -> bool:
        if not isinstance(other, CustomSpring):
            return NotImplemented
        return (self.expression, dict(self.parameters), self.checked) == (
            other.expression,
            dict(other.parameters),
            other.checked,
        )

    def __hash__(self) -> int:
        return hash((self.expression, tuple(self.parameters.items()), self.checked))

    def __reduce__(self) -> tuple[Any, ...]:
        return (_rebuild_custom, (self.expression, dict(self.parameters), self.checked))

    def __setstate__(self, state: Any) -> None:
        # Only a crafted pickle has a state: it is checked as the constructor's arguments.
        fields = pickled_state(CustomSpring, state, ("checked", "expression", "parameters"))
        parameters = fields["parameters"]
        if not isinstance(parameters, Mapping) or not all(isinstance(k, str) for k in parameters):
            raise TypeError(f"parameters must map names to numbers; got {show(parameters)}")
        built = CustomSpring(fields["expression"], checked=fields["checked"], **parameters)
        for name in self.__slots__:
            object.__setattr__(self, name, getattr(built, name))


def _rebuild_custom(expression: str, parameters: dict[str, float], checked: bool) -> CustomSpring:
    return CustomSpring(expression, checked=checked, **parameters)


class CallableSpring(_Evaluable):
    """A leg-spring law given by Python functions; made by `CustomSpring.from_callables`.

    Parameters
    ----------
    V, dV : callable
        V(η) in J and V′(η) in N.
    d2V : callable, optional
        V″(η) in N/m (else a central difference of ``dV``).
    checked : bool, optional
        As for `CustomSpring`.
    """

    __slots__ = ("V", "_core", "checked", "d2V", "dV")

    V: Callable[[float], float]
    dV: Callable[[float], float]
    d2V: Callable[[float], float] | None
    checked: bool

    def __init__(
        self,
        V: Callable[[float], float],
        dV: Callable[[float], float],
        d2V: Callable[[float], float] | None = None,
        *,
        checked: bool = False,
    ) -> None:
        for name, f in (("V", V), ("dV", dV), ("d2V", d2V)):
            if f is not None and not callable(f):
                raise TypeError(f"{name} must be callable; got {type(f).__name__}")
        if not isinstance(checked, bool):
            raise TypeError(f"checked must be a bool; got {type(checked).__name__}")
        set_ = object.__setattr__
        set_(self, "V", V)
        set_(self, "dV", dV)
        set_(self, "d2V", d2V)
        set_(self, "checked", checked)
        set_(self, "_core", _ext.Spring.callable(V, dV, d2V, checked))

    def __setattr__(self, name: str, value: Any) -> None:
        raise AttributeError(f"{type(self).__name__} is immutable")

    def __repr__(self) -> str:
        def name(f: Any) -> str:
            return str(getattr(f, "__qualname__", repr(f)))

        d2 = "None" if self.d2V is None else name(self.d2V)
        extra = ", checked=True" if self.checked else ""
        return f"CallableSpring(V={name(self.V)}, dV={name(self.dV)}, d2V={d2}{extra})"

    def __eq__(self, other: object) -> bool:
        if not isinstance(other, CallableSpring):
            return NotImplemented
        return (self.V, self.dV, self.d2V, self.checked) == (
            other.V,
            other.dV,
            other.d2V,
            other.checked,
        )

    def __hash__(self) -> int:
        return hash((self.V, self.dV, self.d2V, self.checked))

    def __reduce__(self) -> tuple[Any, ...]:
        return (_rebuild_callable, (self.V, self.dV, self.d2V, self.checked))

    def __setstate__(self, state: Any) -> None:
        # Only a crafted pickle has a state: it is checked as the constructor's arguments.
        fields = pickled_state(CallableSpring, state, ("V", "checked", "d2V", "dV"))
        built = CallableSpring(fields["V"], fields["dV"], fields["d2V"], checked=fields["checked"])
        for name in self.__slots__:
            object.__setattr__(self, name, getattr(built, name))


def _rebuild_callable(
    V: Callable[[float], float],
    dV: Callable[[float], float],
    d2V: Callable[[float], float] | None,
    checked: bool,
) -> CallableSpring:
    return CallableSpring(V, dV, d2V, checked=checked)


Spring = LinearSpring | AirSpring | AirSpringLLS | CustomSpring | CallableSpring
"""Any spring law."""
