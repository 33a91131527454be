r"""The ``slipfast`` command: one-off computations on a hopper given by options or a file.

::

    slipfast map --v 5 --delta 0.1 0.3 0.5              # return map P₂ of (2.20)
    slipfast fixed-points --v 4 5 6 --format csv        # gaits and their multipliers (2.24)
    slipfast lyapunov --spring air --c 0.01839 --eta0 0.173 --beta 0.961 \
        --v-range 1.515 1.7162 50                       # exponents (3.1)–(3.2), Figure 12
    slipfast bifurcation --range 3 14 --format json     # branches, saddle nodes, the gap
    slipfast --version

The hopper is the paper's Figures 3 and 6 one (k = 100, m = 1, η0 = 1.5, β = 1.25) unless options or
``--hopper FILE`` (TOML or JSON with the keys of the options: ``spring``, ``k`` or ``c``, ``m``,
``eta0``, ``beta``, ``g``, ``d``, ``inertia``, ``protocol``) say otherwise; options override the
file. ``slipfast reproduce [--out DIR] [--only 3,8a,12] [--quick]`` makes every figure of the
paper and a report (see :mod:`slipfast.reproduce`).

Units: the hopper is dimensional, in SI units: lengths (η0, d) in m, the mass in kg, k in N/m,
the air springs' c in N·m³ (V = c/2 (1/η² − 1/η0²) is in J), g in m/s², the inertia in kg·m²,
angles (β, δ, Δψ, θ) in radians, θ̇ in rad/s, and speeds v̄ (touchdown speeds, (2.20)) in m/s.
The nondimensional system of section 4 is the unit hopper ``--m 1 --eta0 1 --k k̃ --g g̃``
(``--c c̃`` for an air spring), whose speeds are in units of the characteristic speed v0 (see
:mod:`slipfast.nondimensional`). Multipliers, ``ddelta`` (dδ_next/dδ) and Lyapunov exponents
(per stride) have no unit.

Defaults said aloud: ``map`` and ``fixed-points`` without ``--v`` or ``--v-range`` use v̄ = 5 m/s
(Figure 6(c)) and ``map`` without ``--delta`` or ``--delta-range`` 10 touchdown angles evenly
inside (β − π/2, β); each such choice is one line on stderr (``slipfast map: no --v or
--v-range given: ...``), after the results, so that stdout stays a table, CSV or JSON.

Rows: ``fixed-points`` prints every speed asked for, a speed without a gait as one row with
``gaits`` 0 and the other columns empty (``–`` in a table, an empty field in CSV, ``null`` in
JSON). ``bifurcation`` rows are events in words, ordered by the parameter: ``saddle node``,
``period doubling``, ``gap opens``, ``gap closes``, and ``branch N starts …`` or ``branch N
ends …`` with why: ``at the edge of the speed range`` (or of the parameter's), ``where its
touchdown angle δ reaches β`` (or ``0``), ``where the map becomes undefined (stumble)``,
``where the speed leaves its valid range``, ``where the gait solver stops converging`` or ``at
the most points a branch may have``. The ``branch`` column numbers the branch an event is on
(from 1, in the order the branches were found and followed; empty for the gap's events).

Numbers: CSV and JSON carry every digit (Python's shortest round-trip form; JSON writes an
undefined exponent as ``NaN``). In a table each column has one format: angles (rad), θ̇
(rad/s), multipliers, ``ddelta`` and exponents 6 decimals; speeds and the bifurcation parameter
7 significant digits for the column's largest entry, every entry with as many decimals. A
column whose largest entry reaches 10^7 (or, for significant digits, stays below 10^-3) is in
scientific notation instead. Counts and iterations are whole numbers, an undefined number is
``nan``, an empty cell ``–``.

Exit codes: 0 done (also for ``--help`` and ``--version``), 2 bad options or parameters (a
one-line message names them), 1 a failure to read or write a file, 3 a reproduced number that
disagrees with the paper beyond its tolerance and no documented slip explains, 130
interrupted (Ctrl-C). A hopper file holds at most 1 MiB; each key must have its type
(numbers, strings, ``checked`` a boolean, ``parameters`` a table of numbers) and belong to the
spring law in use; ``--v-range`` and ``--delta-range`` take at most 10^6 points and ``map``
makes at most 10^6 rows.
"""

from __future__ import annotations

import argparse
import contextlib
import csv
import io
import json
import math
import sys
import tomllib
from collections.abc import Iterator, Sequence
from pathlib import Path
from typing import Any, NoReturn, cast

import numpy as np

from slipfast._core import __version__
from slipfast._validate import show
from slipfast.hopper import Hopper
from slipfast.pitching import PitchingFixedPoints
from slipfast.springs import AirSpring, AirSpringLLS, CustomSpring, LinearSpring, Spring
from slipfast.status import Status

# Figures 3 and 6's hopper: the defaults of every option.
DEFAULTS: dict[str, Any] = {
    "spring": "linear",
    "k": 100.0,
    "m": 1.0,
    "eta0": 1.5,
    "beta": 1.25,
    "g": 9.81,
    "d": 0.0,
    "inertia": None,
    "protocol": "inertial",
}
SPRINGS = {"linear": "k", "air": "c", "air-lls": "c", "custom": "expression"}
HOPPER_KEYS = frozenset(DEFAULTS) | {"c", "expression", "parameters", "checked"}
NUMBER_KEYS = ("k", "c", "m", "eta0", "beta", "g", "d", "inertia")
# The keys that belong to one kind of spring law, and the laws they belong to.
LAW_KEYS = {
    "k": ("linear",),
    "c": ("air", "air-lls"),
    "expression": ("custom",),
    "parameters": ("custom",),
    "checked": ("custom",),
}
MAX_FILE_BYTES = 1 << 20
"""The largest hopper file read (1 MiB): a hopper is a dozen keys."""
MAX_POINTS = 10**6
"""The most points of ``--v-range``/``--delta-range`` and the most rows of ``map``."""

EXIT_OK, EXIT_IO, EXIT_USAGE, EXIT_DISAGREE = 0, 1, 2, 3
EXIT_INTERRUPT = 130
DEFAULT_SPEED = 5.0
"""The speed of ``map`` and ``fixed-points`` without ``--v``: Figure 6(c)'s, in m/s."""


class UsageError(Exception):
    """A bad option, parameter or hopper file: exit code 2."""


class FileFailure(Exception):
    """A file that cannot be read or written: exit code 1."""


class _Parser(argparse.ArgumentParser):
    """argparse with one-line errors: ``slipfast map: argument --v: invalid float value``."""

    def error(self, message: str) -> NoReturn:
        self.exit(EXIT_USAGE, f"{self.prog}: {message}\n")


def _hopper_options(p: argparse.ArgumentParser) -> None:
    g = p.add_argument_group("hopper (default: Figures 3 and 6's; SI units)")
    g.add_argument(
        "--hopper",
        metavar="FILE",
        help="a TOML or JSON file with the hopper's keys, in the options' units; options "
        "override it (default: none)",
    )
    g.add_argument(
        "--spring",
        choices=sorted(SPRINGS),
        help="leg-spring law: linear k/2 (η − η0)², air c/2 (1/η² − 1/η0²), air-lls "
        "c/2 (1/η − 1/η0)², custom --expression (default linear)",
    )
    g.add_argument("--k", type=float, help="linear stiffness k in N/m (default 100)")
    g.add_argument(
        "--c",
        type=float,
        help="air-spring constant c in N·m³ (no default: the air springs need it)",
    )
    g.add_argument(
        "--expression",
        help="V(eta) of a custom spring in J, lengths in m, e.g. "
        "'k/2*(eta0-eta)^2 + a*(eta0-eta)^4' (no default: the custom spring needs it)",
    )
    g.add_argument(
        "--spring-parameter",
        action="append",
        metavar="NAME=VALUE",
        help="a custom spring's parameter, in the units its formula gives it (k in N/m above, "
        "a in N/m³); repeat for each (default: none)",
    )
    g.add_argument("--m", type=float, help="mass m in kg (default 1)")
    g.add_argument("--eta0", type=float, help="leg rest length η0 in m (default 1.5)")
    g.add_argument(
        "--beta",
        type=float,
        help="touchdown leg angle β from the ground in rad, in (0, π/2) (default 1.25)",
    )
    g.add_argument("--g", type=float, help="gravitational acceleration g in m/s² (default 9.81)")
    g.add_argument(
        "--d",
        type=float,
        help="hip offset d from the centre of mass in m; d > 0 pitches (default 0)",
    )
    g.add_argument(
        "--inertia",
        type=float,
        help="pitch moment of inertia I in kg·m², needed for d > 0 (default: none)",
    )
    g.add_argument(
        "--protocol",
        choices=["inertial", "body"],
        help="leg placement for d > 0: hip at η0 sin β (inertial) or η0 sin(β − θ) (body) "
        "at touchdown (default inertial)",
    )
    o = p.add_argument_group("output")
    o.add_argument(
        "--stance",
        choices=["gravity-free", "gravity"],
        help="stance model: gravity-free (section 2.1) or gravity (integrated) (default "
        "gravity-free; gravity, its only model, for d > 0)",
    )
    o.add_argument(
        "--format",
        choices=["table", "csv", "json"],
        default="table",
        help="table: aligned, one rounded format per column; csv, json: every digit "
        "(default %(default)s)",
    )
    o.add_argument(
        "--output", "-o", metavar="FILE", help="write here instead of stdout (default: stdout)"
    )


def _read_file(path: str) -> dict[str, Any]:
    """The hopper file's keys, each of the right type (the ranges are the library's)."""
    if not path:
        raise UsageError("--hopper needs a file name; got ''")
    file = Path(path)
    try:
        with file.open("rb") as f:
            text = f.read(MAX_FILE_BYTES + 1)
    except OSError as err:
        raise FileFailure(f"cannot read the hopper file {path}: {err.strerror or err}") from None
    if len(text) > MAX_FILE_BYTES:
        raise UsageError(f"the hopper file {path} is larger than 1 MiB: not a hopper file")
    try:
        if file.suffix.lower() == ".toml":
            data = tomllib.loads(text.decode())
        else:
            data = json.loads(text)
    except RecursionError:
        raise UsageError(f"the hopper file {path} is nested too deeply") from None
    except ValueError as err:  # JSON's and TOML's errors, and UnicodeDecodeError
        raise UsageError(f"the hopper file {path} is not valid TOML or JSON: {err}") from None
    if not isinstance(data, dict):
        raise UsageError(f"the hopper file {path} must hold a table of hopper keys")
    unknown = set(data) - HOPPER_KEYS
    if unknown:
        raise UsageError(
            f"unknown key(s) in {path}: {', '.join(repr(k) for k in sorted(unknown))}; "
            f"known: {', '.join(sorted(HOPPER_KEYS))}"
        )
    where = f"in the hopper file {path}"
    for key, value in data.items():
        if key in NUMBER_KEYS:
            if not (key == "inertia" and value is None):
                data[key] = _number(f"{key} {where}", value)
        elif key == "checked":
            if not isinstance(value, bool):
                raise UsageError(f"checked {where} must be true or false; got {_value(value)}")
        elif key == "parameters":
            if not isinstance(value, dict):
                raise UsageError(f"parameters {where} must be a table of name = number")
            data[key] = {n: _number(f"{_parameter(n)} {where}", x) for n, x in value.items()}
        elif not isinstance(value, str):  # spring, expression, protocol
            raise UsageError(f"{key} {where} must be a string; got {_value(value)}")
    return data


def _parameter(name: str) -> str:
    """A custom spring's parameter as named in messages: ``parameters.k`` (or quoted)."""
    return f"parameters.{name}" if name.isidentifier() else f"parameters[{name!r}]"


def _value(value: Any) -> str:
    """A file's value for a message, spelt as in JSON where Python's spelling differs."""
    if value is None or isinstance(value, bool):
        return json.dumps(value)
    return show(value)


def _number(what: str, value: Any) -> float:
    """A number of the hopper file as a float (ints too), or a usage error naming it."""
    if isinstance(value, bool) or not isinstance(value, int | float):
        raise UsageError(f"{what} must be a number; got {_value(value)}")
    try:
        return float(value)
    except OverflowError:
        raise UsageError(
            f"{what} must be a number within float range; got {_value(value)}"
        ) from None


def _law_keys(law: str, given: dict[str, str]) -> None:
    """Refuse keys of another kind of spring law (``given``: key -> where it was given)."""
    for key, where in given.items():
        laws = LAW_KEYS.get(key)
        if laws is not None and law not in laws:
            owners = " or ".join(laws)
            raise UsageError(f"{where} is for the {owners} spring; this hopper's spring is {law}")


def hopper_from(args: argparse.Namespace) -> Hopper:
    """The hopper of the options and ``--hopper`` file, over Figure 3's defaults."""
    values = dict(DEFAULTS)
    from_file: dict[str, Any] = {}
    if args.hopper is not None:
        from_file = _read_file(args.hopper)
        values.update(from_file)
    options: dict[str, str] = {}
    for key in HOPPER_KEYS:
        given = getattr(args, key, None)
        if given is not None:
            values[key] = given
            options[key] = f"--{key}"
    if getattr(args, "spring_parameter", None):
        options["parameters"] = "--spring-parameter"
    law = values["spring"]
    if law not in SPRINGS:
        raise UsageError(f"spring must be one of {', '.join(sorted(SPRINGS))}; got {law!r}")
    _law_keys(law, options)
    if "spring" not in options:  # a --spring option overrides the file's law and its keys
        _law_keys(law, {k: f"{k} in the hopper file {args.hopper}" for k in from_file})
    constant = SPRINGS[law]
    if constant == "c" and values.get("c") is None:
        raise UsageError(f"the {law} spring needs its constant: --c (or c in the hopper file)")
    if law == "custom" and not values.get("expression"):
        raise UsageError(
            "the custom spring needs its formula: --expression (or expression in the hopper file)"
        )
    try:
        spring: Spring
        if law == "custom":
            spring = CustomSpring(
                values["expression"],
                checked=values.get("checked", False),
                **_parameters(values.get("parameters"), getattr(args, "spring_parameter", None)),
            )
        elif law == "linear":
            spring = LinearSpring(float(values["k"]))
        elif law == "air":
            spring = AirSpring(float(values["c"]))
        else:
            spring = AirSpringLLS(float(values["c"]))
        return Hopper(
            spring,
            m=values["m"],
            eta0=values["eta0"],
            beta=values["beta"],
            g=values["g"],
            d=values["d"],
            inertia=values["inertia"],
            protocol=values["protocol"],
        )
    except (TypeError, ValueError) as err:
        raise UsageError(str(err)) from None


def _parameters(table: Any, options: list[str] | None) -> dict[str, float]:
    """A custom spring's parameters: the file's ``parameters`` table, then the options'."""
    if table is None:
        table = {}
    if not isinstance(table, dict):
        raise UsageError("parameters in the hopper file must be a table of name = value")
    out = dict(table)
    for item in options or []:
        name, sep, value = item.partition("=")
        if not sep or not name.strip():
            raise UsageError(f"--spring-parameter takes NAME=VALUE; got {item!r}")
        try:
            out[name.strip()] = float(value)
        except ValueError:
            raise UsageError(
                f"--spring-parameter {name.strip()} needs a number; got {value!r}"
            ) from None
    return out


def _range(name: str, lo: float, hi: float, n: float) -> np.ndarray:
    if not (math.isfinite(lo) and math.isfinite(hi) and lo < hi):
        raise UsageError(f"{name} needs lo < hi, both finite; got {lo:.6g}, {hi:.6g}")
    if not (math.isfinite(n) and n == int(n) and 2 <= n <= MAX_POINTS):
        raise UsageError(f"{name} needs a whole point count N in [2, 10^6]; got {n:.6g}")
    return np.linspace(lo, hi, int(n))


def _speeds(args: argparse.Namespace) -> np.ndarray:
    if args.v_range is not None:
        return _range("--v-range", *args.v_range)
    if args.v is None:
        args.notes.append(
            f"no --v or --v-range given: speed v = {DEFAULT_SPEED:g} m/s (Figure 6(c)'s)"
        )
        return np.array([DEFAULT_SPEED])
    return np.asarray(args.v, dtype=np.float64)


Table = tuple[list[str], list[list[Any]]]


def cmd_map(h: Hopper, args: argparse.Namespace) -> Table:
    """Return map rows: v, δ, δ_next, Δψ, dδ_next/dδ, status."""
    v = _speeds(args)
    if args.delta_range is not None:
        delta = _range("--delta-range", *args.delta_range)
    elif args.delta is not None:
        delta = np.asarray(args.delta, dtype=np.float64)
    else:
        lo, hi = h.touchdown_range
        delta = np.linspace(lo, hi, 12)[1:-1]
        args.notes.append(
            f"no --delta or --delta-range given: {delta.size} touchdown angles evenly inside "
            f"(β − π/2, β) = ({lo:.6f}, {hi:.6f}) rad"
        )
    if v.size * delta.size > MAX_POINTS:
        raise UsageError(
            f"map makes a row per speed and angle: at most 10^6 rows; got {v.size} speeds "
            f"times {delta.size} angles"
        )
    vv, dd = (a.ravel() for a in np.meshgrid(v, delta, indexing="ij"))
    res = h.return_map(vv, dd, stance=args.stance, derivative=h.d == 0.0)
    sweep = getattr(res, "sweep", None)
    cols = ["v", "delta", "delta_next", "sweep", "ddelta", "status"]
    rows = [
        [float(a), float(b), float(c), _opt(sweep, i), _opt(res.ddelta, i), Status(int(s)).name]
        for i, (a, b, c, s) in enumerate(
            zip(vv, dd, np.asarray(res.delta), np.atleast_1d(res.status), strict=True)
        )
    ]
    return cols, rows


def _opt(a: Any, i: int) -> float | None:
    if a is None:
        return None
    return float(np.asarray(a).ravel()[i])


def cmd_fixed_points(h: Hopper, args: argparse.Namespace) -> Table:
    """Fixed-point rows: v, the gaits' count, δ̄, the multiplier(s), stable.

    A speed without a gait is one row with count 0 and the gait's columns None. A pitching
    hopper's gaits say which search found them (``found_by``): "symmetric scan" (within its
    declared window every symmetric gait is bracketed) or "multi-start" (not certified).
    """
    rows: list[list[Any]] = []
    width = 6 if h.pitching else 3  # the gait's columns after v and the count
    for v in _speeds(args):
        found = h.fixed_points(float(v), stance=args.stance, progress=False)
        n = len(found.delta)
        if n == 0:
            rows.append([float(v), 0] + [None] * width)
        elif isinstance(found, PitchingFixedPoints):
            for i in range(n):
                rows.append(
                    [float(v), n, float(found.delta[i]), float(found.theta[i]),
                     float(found.omega[i]), float(np.abs(found.multipliers[i]).max()),
                     bool(found.stable[i]), str(found.source[i])]
                )  # fmt: skip
        else:
            for d, mu, st in zip(found.delta, found.multiplier, found.stable, strict=True):
                rows.append([float(v), n, float(d), float(mu), bool(st)])
    if h.pitching:
        columns = ["v", "gaits", "delta", "theta", "omega", "max_abs_multiplier", "stable"]
        return [*columns, "found_by"], rows
    return ["v", "gaits", "delta", "multiplier", "stable"], rows


def cmd_lyapunov(h: Hopper, args: argparse.Namespace) -> Table:
    """Lyapunov rows: v, λ, K, status."""
    v = _speeds(args)
    bar = _progress(args) if args.client else False
    res = h.lyapunov(v, n_max=args.n_max, tol=args.tol, stance=args.stance, progress=bar,
                     client=args.client)  # fmt: skip
    exp = np.atleast_1d(res.exponent)
    its = np.atleast_1d(res.iterations)
    st = np.atleast_1d(res.status)
    rows = [
        [float(a), float(b), int(c), Status(int(s)).name]
        for a, b, c, s in zip(v, exp, its, st, strict=True)
    ]
    return ["v", "exponent", "iterations", "status"], rows


# What a bifurcation parameter is called in words, where the hopper's own law owns it.
PARAMETER_WORDS = {"v": "speed", "beta": "leg angle β", "g": "gravity g", "m": "mass m",
                   "eta0": "rest length η0"}  # fmt: skip
SPRING_CONSTANT_WORDS = {"linear": ("k", "stiffness k"), "air": ("c", "spring constant c"),
                         "air-lls": ("c", "spring constant c")}  # fmt: skip


def _parameter_words(h: Hopper, parameter: str) -> str:
    """The parameter as a user reads it: ``speed``, ``stiffness``, or its own name."""
    spring = h.spring
    law = (
        "linear" if isinstance(spring, LinearSpring)
        else "air" if isinstance(spring, AirSpring)
        else "air-lls" if isinstance(spring, AirSpringLLS)
        else ""
    )  # fmt: skip
    key, words = SPRING_CONSTANT_WORDS.get(law, ("", ""))
    if parameter == key:
        return words
    return PARAMETER_WORDS.get(parameter, parameter)


def _end_words(h: Hopper, parameter: str, end: Any) -> str:
    """Why a branch ends, in words: ``at the edge of the speed range``."""
    name = _parameter_words(h, parameter)
    reason = str(end.reason)
    if reason == "bound":
        return f"at the edge of the {name} range"
    if reason == "touchdown-range":
        # The branch leaves (0, β) through the side its last gait is nearer to.
        return "where its touchdown angle δ reaches " + ("β" if end.delta > h.beta / 2 else "0")
    if reason == "undefined":
        status = Status(int(end.status))
        why = "NaN input" if status == Status.NAN_INPUT else status.name.lower().replace("_", " ")
        return f"where the map becomes undefined ({why})"
    if reason == "invalid-parameter":
        return f"where the {name} leaves its valid range"
    if reason == "no-convergence":
        return "where the gait solver stops converging"
    if reason == "max-points":
        return "at the most points a branch may have"
    return "where " + reason.replace("-", " ")


EVENT_WORDS = {"saddle-node": "saddle node", "period-doubling": "period doubling"}


def cmd_bifurcation(h: Hopper, args: argparse.Namespace) -> Table:
    """Bifurcation rows, ordered by the parameter: event in words, p, δ̄, λ, branch (from 1)."""
    lo, hi = args.range
    d = h.bifurcation_diagram((lo, hi), parameter=args.parameter, v=args.v, stance=args.stance,
                              progress=False)  # fmt: skip
    rows: list[list[Any]] = []
    for i, br in enumerate(d.branches, start=1):
        for b in br.bifurcations:
            kind = EVENT_WORDS.get(b.kind, b.kind.replace("-", " "))
            rows.append([kind, float(b.p), float(b.delta), float(b.multiplier), i])
    rows += [["gap opens", float(p), None, None, None] for p in d.gap_onsets]
    rows += [["gap closes", float(p), None, None, None] for p in d.gap_closings]
    for i, br in enumerate(d.branches, start=1):
        for end, what in zip(br.ends, ("starts", "ends"), strict=True):
            event = f"branch {i} {what} {_end_words(h, args.parameter, end)}"
            rows.append([event, float(end.p), float(end.delta), None, i])
    rows.sort(key=lambda r: float(r[1]))
    return ["event", args.parameter, "delta", "multiplier", "branch"], rows


# A table's number formats (CSV and JSON keep every digit). Angles, θ̇, multipliers and
# exponents matter by their distance from a value (0, ±1), so they get a fixed number of
# decimals; speeds and the bifurcation parameter (any column not named here) matter
# relative to their size, so they get significant digits.
DECIMALS = dict.fromkeys(
    ("delta", "delta_next", "sweep", "theta", "omega", "ddelta", "multiplier",
     "max_abs_multiplier", "exponent"),
    6,
)  # fmt: skip
DIGITS = 7


def column_format(values: Sequence[Any], name: str) -> str:
    """The one format spec of a table column's floats.

    ``DECIMALS[name]`` decimals, or else ``DIGITS`` significant digits for the column's largest
    magnitude; scientific notation (with as many digits) where the largest reaches 10^7, or,
    for significant digits, stays below 10^-3, where fixed point would print runs of zeros.
    """
    top = max((abs(x) for x in values if isinstance(x, float) and math.isfinite(x)), default=0.0)
    decimals = DECIMALS.get(name)
    if decimals is not None:
        return f".{decimals}e" if top >= 1e7 else f".{decimals}f"
    if top >= 1e7 or 0.0 < top < 1e-3:
        return f".{DIGITS - 1}e"
    magnitude = math.floor(math.log10(top)) if top > 0.0 else 0
    return f".{max(DIGITS - 1 - magnitude, 0)}f"


def render(cols: list[str], rows: list[list[Any]], fmt: str) -> str:
    """The rows as an aligned table, CSV or JSON (a list of records)."""
    if fmt == "json":
        return json.dumps([dict(zip(cols, r, strict=True)) for r in rows], indent=1) + "\n"
    if fmt == "csv":
        buf = io.StringIO()
        w = csv.writer(buf, lineterminator="\n")
        w.writerow(cols)
        w.writerows(["" if x is None else x for x in r] for r in rows)
        return buf.getvalue()
    columns = []
    for j, name in enumerate(cols):
        values = [r[j] for r in rows]
        spec = column_format(values, name)
        cells = [
            "–" if x is None else format(x, spec) if isinstance(x, float) else str(x)
            for x in values
        ]
        width = max([len(name)] + [len(c) for c in cells])
        # Words read from the left, numbers line up on the right.
        text = any(isinstance(x, str) for x in values)
        columns.append([c.ljust(width) if text else c.rjust(width) for c in [name, *cells]])
    lines = ["  ".join(line).rstrip() for line in zip(*columns, strict=True)]
    return "\n".join(lines) + "\n"


def _examples(*lines: str) -> str:
    """An epilog of example command lines, one a line (kept by RawDescriptionHelpFormatter)."""
    return "examples:\n" + "\n".join(f"  {line}" for line in lines)


def _rule_options(p: argparse.ArgumentParser, per: str) -> None:
    """The Lyapunov exponent's rule (3.2): --n-max and --tol."""
    p.add_argument(
        "--n-max",
        type=int,
        default=10_000,
        help=f"N̄ of (3.2): the most strides per {per} (default %(default)s)",
    )
    p.add_argument(
        "--tol",
        type=float,
        default=1e-6,
        help="ε of (3.2): stop when the exponent changes by less, per stride (default %(default)s)",
    )


def _cluster_options(p: argparse.ArgumentParser) -> None:
    c = p.add_argument_group("cluster (default: this machine's cores, no dask)")
    where = c.add_mutually_exclusive_group()
    where.add_argument(
        "--workers",
        type=int,
        metavar="N",
        help="run on a dask LocalCluster of N worker processes (default: none)",
    )
    where.add_argument(
        "--scheduler",
        metavar="ADDRESS",
        help="run on the dask scheduler at ADDRESS, e.g. tcp://HOST:8786 (default: none)",
    )
    c.add_argument(
        "--no-progress",
        action="store_true",
        help="no progress bar over the chunks (default: a bar when tqdm is installed)",
    )


@contextlib.contextmanager
def _client(args: argparse.Namespace) -> Iterator[Any]:
    """The dask client of --workers or --scheduler (closed after), or None."""
    workers, address = getattr(args, "workers", None), getattr(args, "scheduler", None)
    if workers is None and address is None:
        yield None
        return
    from slipfast.distributed import local_cluster

    if workers is not None:
        if workers < 1:
            raise UsageError(f"--workers must be at least 1; got {workers}")
        client = local_cluster(workers, quiet=False)
    else:
        import distributed

        try:
            client = distributed.Client(address, timeout=30)  # type: ignore[no-untyped-call]
        except (OSError, TimeoutError, ValueError) as err:
            raise UsageError(f"cannot reach the scheduler at {address}: {err}") from None
        print(f"slipfast: dask dashboard: {client.dashboard_link}", file=sys.stderr)
    with client:
        yield client


def _progress(args: argparse.Namespace) -> bool | None:
    """No bar with --no-progress, else a bar when it helps (on stderr)."""
    return False if getattr(args, "no_progress", False) else None


def cmd_atlas(h: Hopper, args: argparse.Namespace) -> Table:
    """Atlas rows, one per grid point: the axes, gaits, stable gaits, gap, exponent, status."""
    axes: dict[str, np.ndarray] = {}
    for name, *numbers in args.axis:
        if name in axes or name == "v":
            raise UsageError(f"--axis {name}: each axis once, and the speed by --v or --v-range")
        try:
            lo, hi, n = (float(x) for x in numbers)
        except ValueError:
            raise UsageError(
                f"--axis {name} needs numbers LO HI N; got {' '.join(numbers)}"
            ) from None
        values = _range(f"--axis {name}", lo, hi, n)
        if name in (args.log or []):
            if lo <= 0.0:
                raise UsageError(f"--log {name} needs LO > 0; got {lo:.6g}")
            values = np.geomspace(lo, hi, values.size)
        axes[name] = values
    unknown = set(args.log or []) - set(axes)
    if unknown:
        raise UsageError(f"--log {sorted(unknown)[0]} names no --axis")
    axes["v"] = _speeds(args)
    from slipfast.atlases import atlas as slipfast_atlas

    ds = cast(Any, slipfast_atlas)(
        h, stance=args.stance, n_max=args.n_max, tol=args.tol, client=args.client,
        progress=_progress(args), store=args.store, **axes,
    )  # fmt: skip
    flat = ds.stack(point=list(axes)).transpose("point", "gait")
    cols = [*axes, "gaits", "stable_gaits", "gap_open", "exponent", "status"]
    rows = []
    for i in range(flat.sizes["point"]):
        cell = flat.isel(point=i)
        gap = int(cell.gap_open)
        rows.append([
            *(float(cell[n]) for n in axes), int(cell.gaits), int(cell.stable.sum()),
            None if gap < 0 else bool(gap), float(cell.exponent), Status(int(cell.status)).name,
        ])  # fmt: skip
    return cols, rows


def parser() -> argparse.ArgumentParser:
    """The command line."""
    raw = argparse.RawDescriptionHelpFormatter
    top = _Parser(
        prog="slipfast",
        description="SLIP running model (Ghigliazza et al. 2003): maps, gaits, exponents.",
        epilog=_examples(
            "slipfast map --v 5 --delta 0.1 0.3 0.5",
            "slipfast fixed-points --v 4 5 6 --format csv",
            "slipfast bifurcation --range 3 14",
            "slipfast reproduce --only 3 --quick",
            "slipfast COMMAND --help     # its options, their units and defaults",
        ),
        formatter_class=raw,
    )
    top.add_argument(
        "--version", action="version", version=f"%(prog)s {__version__}",
        help="print the version and exit",
    )  # fmt: skip
    sub = top.add_subparsers(dest="command", required=True, metavar="COMMAND")

    def speeds(p: argparse.ArgumentParser, default: str) -> None:
        p.add_argument(
            "--v", type=float, nargs="+", help=f"touchdown speed(s) v̄ in m/s ({default})"
        )
        p.add_argument(
            "--v-range",
            type=float,
            nargs=3,
            metavar=("LO", "HI", "N"),
            help="N speeds evenly from LO to HI m/s, instead of --v (default: none)",
        )

    p = sub.add_parser(
        "map",
        help="the return map at speeds and touchdown angles",
        formatter_class=raw,
        description="The return map P₂ of (2.20) at every speed and touchdown angle.\n\n"
        "columns: v (m/s), delta and delta_next (the touchdown angle δ and the next, rad),\n"
        "sweep (Δψ of (2.10), rad), ddelta (dδ_next/dδ, none for d > 0), status.",
        epilog=_examples(
            "slipfast map                     # v = 5 m/s, 10 angles (both said on stderr)",
            "slipfast map --v 5 --delta 0.1 0.3 0.5",
            "slipfast map --v-range 4 6 3 --delta-range 0 0.6 7 --format csv -o map.csv",
            "slipfast map --spring air --c 23 --v 3.5 --delta 0.2   # Figure 10(b)'s hopper",
        ),
    )
    speeds(p, "default 5, Figure 6(c)'s")
    p.add_argument(
        "--delta",
        type=float,
        nargs="+",
        help="touchdown angle(s) δ, the velocity's direction from the horizontal, in rad, in "
        "(β − π/2, β) (default: 10 evenly inside it)",
    )
    p.add_argument(
        "--delta-range",
        type=float,
        nargs=3,
        metavar=("LO", "HI", "N"),
        help="N angles evenly from LO to HI rad, instead of --delta (default: none)",
    )
    _hopper_options(p)
    p.set_defaults(run=cmd_map)

    p = sub.add_parser(
        "fixed-points",
        help="period-1 gaits with their multipliers",
        formatter_class=raw,
        description="The period-1 gaits at every speed: the fixed points δ̄ of (2.20), where\n"
        "Δψ(v̄, δ̄) = π − 2β.\n\n"
        "columns: v (m/s), gaits (how many at v: 0 leaves the others empty), delta (δ̄, rad),\n"
        "multiplier (λ₂ of (2.24)), stable (|λ| < 1); for d > 0 theta (rad), omega (rad/s)\n"
        "and max_abs_multiplier of the pitching map instead of multiplier, and found_by:\n"
        "'symmetric scan' (certified: within the scan's window no symmetric gait is missed)\n"
        "or 'multi-start' (not certified).",
        epilog=_examples(
            "slipfast fixed-points --v 4 5 6          # no gait at 4 m/s: below the saddle node",
            "slipfast fixed-points --v-range 4.3 6 5 --format json",
            "slipfast fixed-points --beta 1 --d 0.015 --inertia 0.0225 --v 7.93   # Figure 5(a)",
        ),
    )
    speeds(p, "default 5, Figure 6(c)'s")
    _hopper_options(p)
    p.set_defaults(run=cmd_fixed_points)

    p = sub.add_parser(
        "lyapunov",
        help="Lyapunov exponents (3.1) over speeds",
        formatter_class=raw,
        description="Lyapunov exponents (3.1) of δ ↦ P₂(v̄, δ) with the stopping rule (3.2).\n\n"
        "columns: v (m/s), exponent (per stride; nan where the orbit left the map's domain),\n"
        "iterations (K of (3.2)), status (why an orbit ended early).",
        epilog=_examples(
            "slipfast lyapunov --spring air --c 0.01839 --eta0 0.173 --beta 0.961 \\",
            "    --v-range 1.515 1.7162 50           # Figure 12",
            "slipfast lyapunov --v 4.5 5 --n-max 2000 --tol 1e-8",
        ),
    )
    speeds(p, "no default: give --v or --v-range")
    _rule_options(p, "speed")
    _hopper_options(p)
    _cluster_options(p)
    p.set_defaults(run=cmd_lyapunov)

    p = sub.add_parser(
        "atlas",
        help="gaits, gap and exponent over a grid of parameters",
        formatter_class=raw,
        description="At every point of a grid over the hopper's parameters and the speed: the\n"
        "period-1 gaits, which are stable, whether the gap is open, and the Lyapunov\n"
        "exponent (3.1) of the orbit from δ = β/2.\n\n"
        "columns: the grid's axes, gaits (how many), stable_gaits, gap_open (true, false, or\n"
        "empty where undecided), exponent, status (of the orbit).",
        epilog=_examples(
            "slipfast atlas --axis beta 0.9 1.3 5 --v-range 4 6 5",
            "slipfast atlas --axis k 50 500 20 --log k --v 5 --workers 2 --format csv",
            "slipfast atlas --axis beta 0.9 1.3 50 --v-range 4 6 50 --store atlas.zarr \\",
            "    --scheduler tcp://HOST:8786          # resumable: run it again to go on",
        ),
    )
    p.add_argument(
        "--axis",
        nargs=4,
        action="append",
        required=True,
        metavar=("NAME", "LO", "HI", "N"),
        help="a grid axis: N values of the parameter NAME (beta, eta0, m, g, k, c, or a custom "
        "spring's parameter) from LO to HI, in its unit as for the hopper options; repeat "
        "for each axis (required)",
    )
    p.add_argument(
        "--log",
        action="append",
        metavar="NAME",
        help="space the axis NAME geometrically (default: evenly)",
    )
    speeds(p, "default 5, Figure 6(c)'s")
    _rule_options(p, "point")
    p.add_argument(
        "--store",
        metavar="DIR",
        help="a Zarr store the atlas writes as it goes and resumes from (default: none)",
    )
    _hopper_options(p)
    _cluster_options(p)
    p.set_defaults(run=cmd_atlas)

    p = sub.add_parser(
        "bifurcation",
        help="saddle nodes, doublings and the gap over a range",
        formatter_class=raw,
        description="Every branch of period-1 gaits over a range of a parameter, its saddle\n"
        "nodes and period doublings, and where the gap opens and closes (section 3).\n\n"
        "columns: event (in words), the parameter (its unit), delta (δ̄, rad), multiplier\n"
        "(λ₂, ±1 at a bifurcation), branch (the branch it is on, from 1).",
        epilog=_examples(
            "slipfast bifurcation --range 3 14                      # Figures 3 and 6's hopper",
            "slipfast bifurcation --k 50 --beta 0.8 --range 6 14    # Figure 8(a)",
            "slipfast bifurcation --parameter k --v 5 --range 50 200 --format json",
        ),
    )
    p.add_argument(
        "--range",
        type=float,
        nargs=2,
        required=True,
        metavar=("LO", "HI"),
        help="the parameter's range in its unit: v m/s, beta rad, k N/m, c N·m³, g m/s², "
        "m kg, eta0 m (required)",
    )
    p.add_argument(
        "--parameter",
        default="v",
        help="the parameter: v, beta, k, c, g, m, eta0, or a custom spring's parameter "
        "(default %(default)s)",
    )
    p.add_argument(
        "--v",
        type=float,
        help="the speed in m/s, for a --parameter other than v (default: none; needed then)",
    )
    _hopper_options(p)
    p.set_defaults(run=cmd_bifurcation)

    p = sub.add_parser(
        "reproduce",
        help="every figure of the paper and a report of its numbers",
        formatter_class=raw,
        description="Every figure of the paper and report.md, report.html comparing its\n"
        "numbers with ours; exit code 3 if one disagrees beyond its tolerance.",
        epilog=_examples(
            "slipfast reproduce                       # every figure, full resolution",
            "slipfast reproduce --only 3,8a,12 --quick --out figs",
        ),
    )
    p.add_argument(
        "--out",
        metavar="DIR",
        default="slipfast-figures",
        help="directory for the figures and the report (default %(default)s)",
    )
    p.add_argument(
        "--only",
        metavar="FIGURES",
        help="figures to make, e.g. 3,8a,12 (8 is 8a and 8b) (default: all)",
    )
    p.add_argument(
        "--quick",
        action="store_true",
        help="reduced sweep resolution, < 1 minute (default: full resolution)",
    )
    p.add_argument(
        "--no-progress",
        action="store_true",
        help="no progress bar (default: a bar when tqdm is installed)",
    )
    p.set_defaults(run=None)
    return top


def cmd_reproduce(args: argparse.Namespace) -> int:
    """Make the figures and the report; print the comparison table."""
    from slipfast.reproduce import reproduce, selected

    only = None if args.only is None else [x.strip() for x in args.only.split(",")]
    if only is not None and not all(only):
        raise UsageError(
            f"--only takes figure names separated by commas, e.g. 3,8a,12; got {args.only!r}"
        )
    if not args.out:
        raise UsageError("--out needs a directory; got ''")
    try:
        selected(only)
    except ValueError as err:
        raise UsageError(str(err)) from None
    try:
        made = reproduce(args.out, only=only, quick=args.quick,
                         progress=False if args.no_progress else None)  # fmt: skip
    except OSError as err:
        raise FileFailure(f"cannot write to {args.out}: {err.strerror or err}") from None
    rows = [(c, m.key) for m in made for c in m.comparisons]
    bad = [c for c, _ in rows if not (c.agrees or c.corrected)]
    print(f"{len(made)} figures and report.md, report.html in {args.out}")
    for c, _ in rows:
        mark = "ok " if c.agrees else "fix" if c.corrected else "NO "
        where = f"Figure {c.figure}" if c.figure[0].isdigit() else c.figure
        print(f"  {mark} {where}: {c.quantity}: paper {c.paper}, slipfast {c.ours}")
    return EXIT_OK if not bad else EXIT_DISAGREE


def main(argv: Sequence[str] | None = None) -> int:
    """Run the command; returns its exit code."""
    top = parser()
    args = top.parse_args(argv)
    args.notes = []  # defaults said aloud on stderr once the results are out
    if getattr(args, "v", None) is None and getattr(args, "v_range", None) is None:
        if args.command == "lyapunov":
            top.exit(EXIT_USAGE, "slipfast lyapunov: give --v or --v-range\n")
    try:
        if args.command == "reproduce":
            return cmd_reproduce(args)
        if args.output is not None:
            if not args.output:
                raise UsageError("--output needs a file name; got ''")
            if Path(args.output).is_dir():
                raise FileFailure(f"cannot write {args.output}: Is a directory")
        hopper = hopper_from(args)
        with _client(args) as args.client:
            cols, rows = args.run(hopper, args)
        text = render(cols, rows, args.format)
        if args.output is not None:
            try:
                Path(args.output).write_text(text)
            except OSError as err:
                raise FileFailure(f"cannot write {args.output}: {err.strerror or err}") from None
        else:
            sys.stdout.write(text)
        for note in args.notes:
            print(f"slipfast {args.command}: {note}", file=sys.stderr)
    except UsageError as err:
        _error(args.command, err)
        return EXIT_USAGE
    except FileFailure as err:
        _error(args.command, err)
        return EXIT_IO
    except (ValueError, ImportError) as err:
        # The library's InvalidParameterError names the parameter and its range; an
        # ImportError names the extra that brings what is missing.
        _error(args.command, err)
        return EXIT_USAGE
    return EXIT_OK


def _error(command: str, err: Exception) -> None:
    """One line on stderr: the message's first line (a formula's caret display is dropped)."""
    first = str(err).strip().splitlines()[0] if str(err).strip() else type(err).__name__
    print(f"slipfast {command}: {first.rstrip(':')}", file=sys.stderr)


def main_exit() -> None:
    """The installed ``slipfast`` command: :func:`main`'s code as the process's exit status.

    Ctrl-C stops it with one line and the shell's code for an interrupt, 130 (128 + SIGINT).
    """
    try:
        code = main()
    except KeyboardInterrupt:
        print("slipfast: interrupted", file=sys.stderr)
        code = EXIT_INTERRUPT
    sys.exit(code)


if __name__ == "__main__":
    main_exit()
