"""The ``slipfast`` command: one-off computations on a hopper given by options or a file.

::

    slipfast map --v 5 --delta 0.1 0.3 0.5              # return map P₂ of (2.20)
    slipfast fixed-points --v 4 5 6 --format csv        # gaits and multipliers (2.24)
    slipfast lyapunov --v-range 1.515 1.7162 50         # exponents (3.1)–(3.2), Figure 12
    slipfast bifurcation --range 3 14 --format json     # branches, saddle nodes, the gap

The hopper is the paper's Figures 3 and 6 one (k = 100, m = 1, η0 = 1.5, β = 1.25) unless options or
``--hopper FILE`` (TOML or JSON with the keys of the options: ``spring``, ``k`` or ``c``, ``m``,
``eta0``, ``beta``, ``g``, ``d``, ``inertia``, ``protocol``) say otherwise; options override the
file. ``slipfast reproduce [--out DIR] [--only 3,8a,12] [--quick]`` makes every figure of the
paper and a report (see :mod:`slipfast.reproduce`). Exit codes: 0 done, 2 bad options or
parameters (a one-line message names them), 1 a failure to read or write a file, 3 a
reproduced number that disagrees with the paper beyond its tolerance and no documented slip
explains, 130 interrupted (Ctrl-C). A hopper file holds at most 1 MiB; each key must have
its type (numbers, strings, ``checked`` a boolean, ``parameters`` a table of numbers) and
belong to the spring law in use; ``--v-range`` and ``--delta-range`` take at most 10^6 points
and ``map`` makes at most 10^6 rows.
"""

from __future__ import annotations

import argparse
import csv
import io
import json
import math
import sys
import tomllib
from collections.abc import Sequence
from pathlib import Path
from typing import Any, NoReturn

import numpy as np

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


class UsageError(Exception):
    """A bad option, parameter or hopper file: exit code 2."""


class FileFailure(Exception):
    """A file that cannot be read or written: exit code 1."""


class _Parser(argparse.ArgumentParser):
    """argparse with one-line errors: ``slipfast map: argument --v: invalid float value``."""

    def error(self, message: str) -> NoReturn:
        self.exit(EXIT_USAGE, f"{self.prog}: {message}\n")


def _hopper_options(p: argparse.ArgumentParser) -> None:
    g = p.add_argument_group("hopper (default: Figures 3 and 6's)")
    g.add_argument("--hopper", metavar="FILE", help="a TOML or JSON file with the hopper's keys")
    g.add_argument("--spring", choices=sorted(SPRINGS), help="leg-spring law (default linear)")
    g.add_argument("--k", type=float, help="linear stiffness k (default 100)")
    g.add_argument("--c", type=float, help="air-spring constant c")
    g.add_argument(
        "--expression", help="V(eta) of a custom spring, e.g. 'k/2*(eta0-eta)^2 + a*(eta0-eta)^4'"
    )
    g.add_argument(
        "--spring-parameter",
        action="append",
        metavar="NAME=VALUE",
        help="a custom spring's parameter (repeat for each)",
    )
    g.add_argument("--m", type=float, help="mass (default 1)")
    g.add_argument("--eta0", type=float, help="leg rest length η0 (default 1.5)")
    g.add_argument("--beta", type=float, help="touchdown angle β (default 1.25)")
    g.add_argument("--g", type=float, help="gravity (default 9.81)")
    g.add_argument("--d", type=float, help="hip offset d (default 0)")
    g.add_argument("--inertia", type=float, help="pitch inertia I (needed for d > 0)")
    g.add_argument("--protocol", choices=["inertial", "body"], help="leg placement (d > 0)")
    o = p.add_argument_group("output")
    o.add_argument("--stance", choices=["gravity-free", "gravity"], help="stance model")
    o.add_argument(
        "--format", choices=["table", "csv", "json"], default="table", help="(default table)"
    )
    o.add_argument("--output", "-o", metavar="FILE", help="write here instead of stdout")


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
    """Fixed-point rows: v, δ̄, the multiplier(s), stable."""
    rows: list[list[Any]] = []
    for v in _speeds(args):
        found = h.fixed_points(float(v), stance=args.stance, progress=False)
        if isinstance(found, PitchingFixedPoints):
            for i in range(len(found.delta)):
                rows.append(
                    [float(v), float(found.delta[i]), float(found.theta[i]),
                     float(found.omega[i]), float(np.abs(found.multipliers[i]).max()),
                     bool(found.stable[i])]
                )  # fmt: skip
        else:
            for d, mu, st in zip(found.delta, found.multiplier, found.stable, strict=True):
                rows.append([float(v), float(d), float(mu), bool(st)])
    if h.pitching:
        return ["v", "delta", "theta", "omega", "max_abs_multiplier", "stable"], rows
    return ["v", "delta", "multiplier", "stable"], rows


def cmd_lyapunov(h: Hopper, args: argparse.Namespace) -> Table:
    """Lyapunov rows: v, λ, K, status."""
    v = _speeds(args)
    res = h.lyapunov(v, n_max=args.n_max, tol=args.tol, stance=args.stance, progress=False)
    exp = np.atleast_1d(res.exponent)
    its = np.atleast_1d(res.iterations)
    st = np.atleast_1d(res.status)
    rows = [
        [float(a), float(b), int(c), Status(int(s)).name]
        for a, b, c, s in zip(v, exp, its, st, strict=True)
    ]
    return ["v", "exponent", "iterations", "status"], rows


def cmd_bifurcation(h: Hopper, args: argparse.Namespace) -> Table:
    """Bifurcation rows: each located event (saddle node, doubling, gap onset or closing)."""
    lo, hi = args.range
    d = h.bifurcation_diagram((lo, hi), parameter=args.parameter, v=args.v, stance=args.stance,
                              progress=False)  # fmt: skip
    rows: list[list[Any]] = [[b.kind, b.p, b.delta, b.multiplier] for b in d.bifurcations]
    rows += [["gap-onset", float(p), None, None] for p in d.gap_onsets]
    rows += [["gap-closing", float(p), None, None] for p in d.gap_closings]
    for i, br in enumerate(d.branches):
        for end, where in zip(br.ends, ("start", "end"), strict=True):
            rows.append([f"branch-{i}-{where}:{end.reason}", end.p, end.delta, None])
    rows.sort(key=lambda r: float(r[1]))
    return ["event", args.parameter, "delta", "multiplier"], rows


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

    def cell(x: Any) -> str:
        if x is None:
            return "–"
        if isinstance(x, float):
            return f"{x:.10g}"
        return str(x)

    text = [[cell(x) for x in r] for r in rows]
    widths = [max([len(c)] + [len(r[i]) for r in text]) for i, c in enumerate(cols)]
    lines = ["  ".join(c.rjust(w) for c, w in zip(cols, widths, strict=True))]
    lines += ["  ".join(x.rjust(w) for x, w in zip(r, widths, strict=True)) for r in text]
    return "\n".join(lines) + "\n"


def parser() -> argparse.ArgumentParser:
    """The command line."""
    top = _Parser(
        prog="slipfast",
        description="SLIP running model (Ghigliazza et al. 2003): maps, gaits, exponents.",
    )
    sub = top.add_subparsers(dest="command", required=True, metavar="COMMAND")

    def speeds(p: argparse.ArgumentParser, default: list[float] | None) -> None:
        p.add_argument("--v", type=float, nargs="+", default=default, help="speed(s) v̄")
        p.add_argument("--v-range", type=float, nargs=3, metavar=("LO", "HI", "N"))

    p = sub.add_parser("map", help="the return map at speeds and touchdown angles")
    speeds(p, [5.0])
    p.add_argument("--delta", type=float, nargs="+", help="touchdown angles δ")
    p.add_argument("--delta-range", type=float, nargs=3, metavar=("LO", "HI", "N"))
    _hopper_options(p)
    p.set_defaults(run=cmd_map)

    p = sub.add_parser("fixed-points", help="period-1 gaits with their multipliers")
    speeds(p, [5.0])
    _hopper_options(p)
    p.set_defaults(run=cmd_fixed_points)

    p = sub.add_parser("lyapunov", help="Lyapunov exponents (3.1) over speeds")
    speeds(p, None)
    p.add_argument("--n-max", type=int, default=10_000, help="N̄ of (3.2) (default 10000)")
    p.add_argument("--tol", type=float, default=1e-6, help="ε of (3.2) (default 1e-6)")
    _hopper_options(p)
    p.set_defaults(run=cmd_lyapunov)

    p = sub.add_parser("bifurcation", help="saddle nodes, doublings and the gap over a range")
    p.add_argument("--range", type=float, nargs=2, required=True, metavar=("LO", "HI"))
    p.add_argument("--parameter", default="v", help="v (default), beta, k, c, g, m, eta0")
    p.add_argument("--v", type=float, help="the speed, for a --parameter other than v")
    _hopper_options(p)
    p.set_defaults(run=cmd_bifurcation)

    p = sub.add_parser("reproduce", help="every figure of the paper and a report of its numbers")
    p.add_argument("--out", default="slipfast-figures", help="directory (default slipfast-figures)")
    p.add_argument("--only", help="figures to make, e.g. 3,8a,12 (8 is 8a and 8b)")
    p.add_argument("--quick", action="store_true", help="reduced sweep resolution, < 1 minute")
    p.add_argument("--no-progress", action="store_true", help="no progress bar")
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
        cols, rows = args.run(hopper, args)
        text = render(cols, rows, args.format)
        if args.output is not None:
            try:
                Path(args.output).write_text(text)
            except OSError as err:
                raise FileFailure(f"cannot write {args.output}: {err.strerror or err}") from None
        else:
            sys.stdout.write(text)
    except UsageError as err:
        _error(args.command, err)
        return EXIT_USAGE
    except FileFailure as err:
        _error(args.command, err)
        return EXIT_IO
    except ValueError as err:
        # The library's InvalidParameterError names the parameter and its range.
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
