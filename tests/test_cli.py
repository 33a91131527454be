"""The ``slipfast`` command: one-off computations, output formats and error paths."""

from __future__ import annotations

import argparse
import csv
import io
import json
import math
import re
import shlex
import subprocess
import sys
import typing
from importlib import metadata

import numpy as np
import pytest

import slipfast
from slipfast import cli
from slipfast.bifurcation import BranchEnd, EndReason
from slipfast.cli import main, parser

FIG3 = slipfast.Hopper(slipfast.LinearSpring(100.0), eta0=1.5, beta=1.25)


def run(capsys, *argv):
    code = main(list(argv))
    out, err = capsys.readouterr()
    return code, out, err


def test_map_table_is_the_return_map(capsys):
    code, out, _ = run(capsys, "map", "--v", "5", "--delta", "0.1", "0.3", "--format", "json")
    assert code == 0
    rows = json.loads(out)
    ref = FIG3.return_map(5.0, np.array([0.1, 0.3]), derivative=True)
    np.testing.assert_array_equal([r["delta_next"] for r in rows], ref.delta)
    np.testing.assert_array_equal([r["ddelta"] for r in rows], ref.ddelta)
    assert [r["status"] for r in rows] == ["OK", "OK"]


def test_fixed_points_csv_over_speeds(capsys):
    code, out, _ = run(capsys, "fixed-points", "--v", "4", "5", "--format", "csv")
    assert code == 0
    rows = list(csv.DictReader(io.StringIO(out)))
    at5 = [r for r in rows if float(r["v"]) == 5.0]
    fp = FIG3.fixed_points(5.0)
    np.testing.assert_allclose([float(r["delta"]) for r in at5], fp.delta, rtol=1e-15)
    assert [r["stable"] for r in at5] == [str(bool(s)) for s in fp.stable]
    assert {r["gaits"] for r in at5} == {str(fp.delta.size)}
    # v̄ = 4 is below Figure 3's hopper's saddle node: one row saying it has no gait.
    assert [r for r in rows if float(r["v"]) == 4.0] == [
        {"v": "4.0", "gaits": "0", "delta": "", "multiplier": "", "stable": ""}
    ]


def test_hopper_file_and_options(tmp_path, capsys):
    # A hopper from a TOML file, with one option overriding it.
    f = tmp_path / "hopper.toml"
    f.write_text('spring = "linear"\nk = 20.0\neta0 = 1.5\nbeta = 1.0\n')
    code, out, _ = run(capsys, "fixed-points", "--hopper", str(f), "--beta", "1.1", "--v", "6",
                       "--format", "json")  # fmt: skip
    assert code == 0
    h = slipfast.Hopper(slipfast.LinearSpring(20.0), eta0=1.5, beta=1.1)
    np.testing.assert_array_equal([r["delta"] for r in json.loads(out)], h.fixed_points(6.0).delta)
    j = tmp_path / "air.json"
    j.write_text(json.dumps({"spring": "air", "c": 50.0, "eta0": 1.5, "beta": 1.0}))
    code, out, _ = run(capsys, "map", "--hopper", str(j), "--v", "5", "--delta", "0.2",
                       "--format", "json")  # fmt: skip
    assert code == 0
    ref = slipfast.Hopper(slipfast.AirSpring(50.0), eta0=1.5, beta=1.0).return_map(5.0, 0.2)
    assert json.loads(out)[0]["delta_next"] == ref.delta


def test_lyapunov_rows(capsys):
    v = [4.0, 4.5]
    code, out, _ = run(capsys, "lyapunov", "--v", *map(str, v), "--n-max", "500", "--format",
                       "json")  # fmt: skip
    assert code == 0
    ref = FIG3.lyapunov(np.array(v), n_max=500, progress=False)
    got = json.loads(out)
    np.testing.assert_array_equal([r["exponent"] for r in got], ref.exponent)
    np.testing.assert_array_equal([r["iterations"] for r in got], ref.iterations)


def test_bifurcation_events_include_the_saddle_node(capsys, tmp_path):
    out_file = tmp_path / "events.json"
    code, out, _ = run(capsys, "bifurcation", "--range", "3", "14", "--format", "json",
                       "--output", str(out_file))  # fmt: skip
    assert code == 0 and out == ""
    events = json.loads(out_file.read_text())
    sn = [e["v"] for e in events if e["event"] == "saddle node"]
    assert sn == pytest.approx([FIG3.saddle_node_speed()], rel=1e-8)
    assert any(e["event"] == "gap opens" for e in events)


def test_the_table_is_aligned_text(capsys):
    code, out, _ = run(capsys, "fixed-points", "--v", "5")
    lines = out.splitlines()
    assert code == 0 and lines[0].split() == ["v", "gaits", "delta", "multiplier", "stable"]
    assert len({len(line) for line in lines}) == 1


@pytest.mark.parametrize(
    "argv, code, message",
    [
        (["map", "--beta", "3"], 2, "beta must be in the open interval"),
        (["map", "--v", "-1"], 2, "v must be"),
        (["map", "--spring", "air"], 2, "needs its constant: --c"),
        (["map", "--hopper", "/nonexistent/h.toml"], 1, "cannot read the hopper file"),
        (["map", "--output", "/nonexistent/dir/out.txt"], 1, "cannot write"),
        (["lyapunov"], 2, "give --v or --v-range"),
        (["lyapunov", "--v-range", "2", "1", "5"], 2, "lo < hi"),
    ],
)
def test_errors_name_the_problem_and_exit_with_a_usable_code(capsys, argv, code, message):
    if argv == ["lyapunov"]:
        with pytest.raises(SystemExit) as exit_:
            main(argv)
        assert exit_.value.code == code
        assert message in capsys.readouterr().err
        return
    got, out, err = run(capsys, *argv)
    assert got == code and out == "" and message in err


def test_bad_hopper_files(tmp_path, capsys):
    bad = tmp_path / "bad.toml"
    bad.write_text("k = [")
    assert run(capsys, "map", "--hopper", str(bad))[:1] == (2,)
    unknown = tmp_path / "unknown.json"
    unknown.write_text(json.dumps({"stiffness": 3}))
    code, _, err = run(capsys, "map", "--hopper", str(unknown))
    assert code == 2 and "unknown key(s)" in err and "stiffness" in err


def test_unknown_subcommands_and_options_are_usage_errors(capsys):
    for argv in (["frobnicate"], ["map", "--spring", "rubber"], []):
        with pytest.raises(SystemExit) as exit_:
            main(argv)
        assert exit_.value.code == 2


def test_the_command_is_installed():
    (ep,) = [e for e in metadata.entry_points(group="console_scripts") if e.name == "slipfast"]
    assert ep.value == "slipfast.cli:main_exit"
    done = subprocess.run(
        [sys.executable, "-m", "slipfast.cli", "map", "--v", "5", "--delta", "0.3", "--format",
         "csv"],
        capture_output=True, text=True, check=False,
    )  # fmt: skip
    assert done.returncode == 0
    assert float(done.stdout.splitlines()[1].split(",")[2]) == FIG3.return_map(5.0, 0.3).delta


# --------------------------------------------------------------------- a new user's questions


def test_version_prints_the_version(capsys):
    with pytest.raises(SystemExit) as exit_:
        main(["--version"])
    assert exit_.value.code == 0
    assert capsys.readouterr().out == f"slipfast {slipfast.__version__}\n"


SUBCOMMANDS = ["map", "fixed-points", "lyapunov", "bifurcation", "reproduce"]


def subparser(name):
    (action,) = [a for a in parser()._actions if isinstance(a, argparse._SubParsersAction)]
    return action.choices[name]


def shown_help(p, monkeypatch):
    """Each option's help as ``--help`` shows it (unwrapped), by every name of the option."""
    monkeypatch.setenv("COLUMNS", "1000")
    lines = p.format_help().splitlines()
    shown = {}
    for i, line in enumerate(lines):
        if not line.startswith("  -"):
            continue
        invocation, _, text = line.strip().partition("  ")
        if not text and i + 1 < len(lines):  # a long invocation puts the help on the next line
            text = lines[i + 1]
        for name in re.findall(r"(?<!\w)--?[\w-]+", invocation):
            shown[name] = text.strip()
    return shown


def options(p):
    return [a for a in p._actions if a.option_strings and a.dest != "help"]


@pytest.mark.parametrize("name", SUBCOMMANDS)
def test_every_option_says_what_it_is_and_its_default(name, monkeypatch):
    p = subparser(name)
    shown = shown_help(p, monkeypatch)
    for action in options(p):
        text = shown[action.option_strings[0]]
        assert len(text) > 10, (action.option_strings, text)
        assert "default" in text or "(required)" in text, (action.option_strings, text)
        assert "%(" not in text


# Whole units: "m" is not the m of "m/s", nor "m/s" the start of "m/s²".
UNITS = {
    "--v": ["m/s"], "--v-range": ["m/s"], "--delta": ["rad"], "--delta-range": ["rad"],
    "--k": ["N/m"], "--c": ["N·m³"], "--m": ["kg"], "--eta0": ["m"], "--beta": ["rad"],
    "--g": ["m/s²"], "--d": ["m"], "--inertia": ["kg·m²"], "--expression": ["J", "m"],
    "--range": ["m/s", "rad", "N/m", "N·m³", "m/s²", "kg", "m"],
}  # fmt: skip


def names_unit(text, unit):
    return re.search(rf"(?<![\w/·]){re.escape(unit)}(?![\w/·²³])", text) is not None


@pytest.mark.parametrize("name", SUBCOMMANDS)
def test_options_with_a_unit_name_it(name, monkeypatch):
    p = subparser(name)
    shown = shown_help(p, monkeypatch)
    given = [o for a in options(p) for o in a.option_strings if o in UNITS]
    assert given or name == "reproduce"
    for option in given:
        for unit in UNITS[option]:
            assert names_unit(shown[option], unit), (name, option, unit, shown[option])
    # The hopper is dimensional: its speeds are m/s, not the nondimensional v̄ of section 4.
    if "--v" in shown:
        assert not re.search(r"nondimensional|dimensionless", shown["--v"])


def test_the_defaults_the_help_states_are_the_defaults(monkeypatch):
    shown = shown_help(subparser("map"), monkeypatch)
    for key in ("k", "m", "eta0", "beta", "g", "d"):
        assert f"(default {cli.DEFAULTS[key]:g})" in shown[f"--{key}"]
    assert f"(default {cli.DEFAULTS['spring']})" in shown["--spring"]
    assert f"(default {cli.DEFAULTS['protocol']})" in shown["--protocol"]
    assert f"(default {cli.DEFAULT_SPEED:g}," in shown["--v"]
    assert "(default 10000)" in shown_help(subparser("lyapunov"), monkeypatch)["--n-max"]


def examples(help_text):
    """The command lines of a help's examples section (a trailing backslash continues one)."""
    section = help_text.split("\nexamples:\n", 1)[1]
    joined = re.sub(r"\\\n\s*", " ", section)
    return [shlex.split(line, comments=True) for line in joined.splitlines() if line.strip()]


@pytest.mark.parametrize("name", SUBCOMMANDS)
def test_every_subcommand_shows_examples_that_run(name, tmp_path, monkeypatch, capsys):
    monkeypatch.setenv("COLUMNS", "80")
    text = subparser(name).format_help()
    assert "\nexamples:\n" in text
    lines = examples(text)
    assert len(lines) >= 2
    monkeypatch.chdir(tmp_path)  # an example may write a file
    for argv in lines:
        assert argv[:2] == ["slipfast", name], argv
        assert parser().parse_args(argv[1:]).command == name
        if name != "reproduce":  # reproduce's examples take minutes: they only parse
            assert main(argv[1:]) == 0, (argv, capsys.readouterr().err)
    # The examples keep their lines (argparse would refill them into one paragraph): each
    # starts one, or continues the one before that ends in a backslash.
    section = text.split("\nexamples:\n", 1)[1].splitlines()
    for before, line in zip(["", *section], section, strict=False):
        assert line.startswith("  slipfast ") or before.endswith("\\"), section


def test_the_top_level_help_has_examples_and_the_version(capsys):
    with pytest.raises(SystemExit) as exit_:
        main(["--help"])
    out = capsys.readouterr().out
    assert exit_.value.code == 0 and "--version" in out
    assert all(argv[0] == "slipfast" for argv in examples(out))


def test_python_m_slipfast_names_its_units(capsys):
    from slipfast.__main__ import main as demo

    with pytest.raises(SystemExit):
        demo(["--help"])
    out = " ".join(capsys.readouterr().out.split())
    for option, unit in [("--k", "N/m"), ("--m", "kg"), ("--eta0", "m"), ("--beta", "rad"),
                         ("--v", "m/s")]:  # fmt: skip
        shown = out.split(f"{option} {option[2:].upper()} ", 1)[1]
        assert names_unit(shown[: shown.index(")")], unit), (option, shown)


def test_map_without_a_speed_says_which_it_used(capsys):
    code, out, err = run(capsys, "map", "--format", "json")
    rows = json.loads(out)  # stdout stays JSON: the notes are on stderr
    assert code == 0 and {r["v"] for r in rows} == {5.0}
    lo, hi = FIG3.touchdown_range
    assert [r["delta"] for r in rows] == np.linspace(lo, hi, 12)[1:-1].tolist()
    assert err.splitlines() == [
        "slipfast map: no --v or --v-range given: speed v = 5 m/s (Figure 6(c)'s)",
        "slipfast map: no --delta or --delta-range given: 10 touchdown angles evenly inside "
        f"(β − π/2, β) = ({lo:.6f}, {hi:.6f}) rad",
    ]
    code, out, err = run(capsys, "map", "--delta", "0.3", "--format", "csv")
    assert code == 0 and list(csv.reader(io.StringIO(out)))[1][:2] == ["5.0", "0.3"]
    assert err == "slipfast map: no --v or --v-range given: speed v = 5 m/s (Figure 6(c)'s)\n"
    assert run(capsys, "map", "--v", "5", "--delta", "0.3")[2] == ""
    assert run(capsys, "map", "--v-range", "4", "5", "2", "--delta", "0.3")[2] == ""
    code, _, err = run(capsys, "fixed-points")
    assert code == 0 and "speed v = 5 m/s" in err


def test_a_speed_without_a_gait_is_a_row_in_every_format(capsys):
    fp = FIG3.fixed_points(5.0)
    code, out, _ = run(capsys, "fixed-points", "--v", "4", "5", "--format", "json")
    got = json.loads(out)
    assert code == 0 and got[0] == {"v": 4.0, "gaits": 0, "delta": None, "multiplier": None,
                                    "stable": None}  # fmt: skip
    assert [r["delta"] for r in got[1:]] == fp.delta.tolist()
    assert {r["gaits"] for r in got[1:]} == {2}
    code, out, _ = run(capsys, "fixed-points", "--v", "4", "5")
    table = [line.split() for line in out.splitlines()]
    assert table[1] == ["4.000000", "0", "–", "–", "–"]
    assert [r[:2] for r in table[2:]] == [["5.000000", "2"]] * 2
    # A pitching hopper (Figure 5(a)'s) at a speed without gaits: the same row, wider.
    code, out, _ = run(capsys, "fixed-points", "--beta", "1", "--d", "0.015", "--inertia",
                       "0.0225", "--v", "1", "--format", "csv")  # fmt: skip
    assert code == 0 and out.splitlines() == [
        "v,gaits,delta,theta,omega,max_abs_multiplier,stable,found_by",
        "1.0,0,,,,,,",
    ]


def test_pitching_gaits_say_which_search_found_them(capsys):
    # Figure 5(a): its gait is symmetric, bracketed by the scan; the rest come as they come.
    code, out, _ = run(capsys, "fixed-points", "--beta", "1", "--d", "0.015", "--inertia",
                       "0.0225", "--v", "7.93", "--format", "json")  # fmt: skip
    rows = json.loads(out)
    assert code == 0 and {r["found_by"] for r in rows} <= {"symmetric scan", "multi-start"}
    h = FIG3.replace(beta=1.0, d=0.015, inertia=0.0225)
    gaits = h.fixed_points(7.93, progress=False)
    assert [r["found_by"] for r in rows] == list(gaits.source)
    i = int(np.abs(gaits.states[:, 1:] - [0.147, -0.010, -0.087]).max(axis=1).argmin())
    assert rows[i]["found_by"] == "symmetric scan"


READABLE = re.compile(
    r"saddle node|period doubling|gap opens|gap closes|branch [1-9]\d* (starts|ends) "
    r"(at the edge of the (speed|stiffness k|leg angle β) range"
    r"|where its touchdown angle δ reaches (β|0))"
)


@pytest.mark.parametrize("fmt", ["json", "csv", "table"])
def test_bifurcation_rows_are_in_words(capsys, fmt):
    def events(*argv):
        code, out, _ = run(capsys, "bifurcation", *argv, "--format", fmt)
        assert code == 0
        if fmt == "json":
            return [(r["event"], r.get("branch")) for r in json.loads(out)]
        if fmt == "csv":
            return [(r["event"], int(r["branch"]) if r.get("branch") else None)
                    for r in csv.DictReader(io.StringIO(out))]  # fmt: skip
        rows = [re.split(r"\s{2,}", line.strip()) for line in out.splitlines()[1:]]
        return [(r[0], None if r[-1] == "–" else int(r[-1])) for r in rows]

    at_the_edge = "at the edge of the speed range"
    assert events("--range", "3", "14") == [
        ("saddle node", 1), ("gap opens", None), ("period doubling", 1),
        (f"branch 1 starts {at_the_edge}", 1), (f"branch 1 ends {at_the_edge}", 1),
    ]  # fmt: skip
    # Past v̄ ≈ 15 the upper gait reaches δ = β (the change of type of section 2.1.6).
    wide = events("--range", "1", "20")
    assert ("branch 1 starts where its touchdown angle δ reaches β", 1) in wide
    stiff = events("--range", "50", "200", "--parameter", "k", "--v", "5")
    assert ("gap closes", None) in stiff
    assert ("branch 1 ends at the edge of the stiffness k range", 1) in stiff
    beta = events("--range", "0.5", "1.4", "--parameter", "beta", "--v", "5")
    for event, _ in wide + stiff + beta:
        assert READABLE.fullmatch(event), event


@pytest.mark.parametrize(
    "reason, status",
    [(r, slipfast.Status.OK) for r in typing.get_args(EndReason)]
    + [("undefined", s) for s in slipfast.Status if s != slipfast.Status.OK],
)
def test_every_way_a_branch_ends_reads_as_words(reason, status):
    end = BranchEnd(reason, status, 5.0, 0.1)
    words = cli._end_words(FIG3, "v", end)
    assert words.startswith(("at ", "where ")) and not re.search(r"[:_]|\w-\w|[A-Z]{2}", words)
    assert reason != "undefined" or status.name.lower().replace("_", " ") in words.lower()


def table_columns(out):
    """A table's columns by header: its cells, split at runs of two or more spaces."""
    lines = out.splitlines()
    rows = [re.split(r"\s{2,}", line.strip()) for line in lines]
    assert len({len(r) for r in rows}) == 1, out
    return {name: [r[j] for r in rows[1:]] for j, name in enumerate(rows[0])}


def shape(cell):
    """A number's format: (decimals, scientific), or None for a cell that is not a number."""
    m = re.fullmatch(r"-?\d+(?:\.(\d+))?(e[+-]\d+)?", cell)
    return None if m is None else (len(m.group(1) or ""), m.group(2) is not None)


FIG12 = ["--spring", "air", "--c", "0.01839", "--eta0", "0.173", "--beta", "0.961"]
# Angles (rad), θ̇ (rad/s), multipliers and exponents: to 1e-6, whatever their size.
SIX_DECIMALS = {"delta", "delta_next", "sweep", "theta", "omega", "ddelta", "multiplier",
                "max_abs_multiplier", "exponent"}  # fmt: skip


@pytest.mark.parametrize(
    "argv",
    [
        ["map"],
        ["map", "--v", "5", "10", "--delta", "0.001", "0.3", "1"],
        ["fixed-points", "--v", "4", "5", "6"],
        ["fixed-points", "--beta", "1", "--d", "0.015", "--inertia", "0.0225", "--v", "7.93"],
        ["lyapunov", *FIG12, "--v-range", "1.515", "1.7162", "11", "--n-max", "2000"],
        ["bifurcation", "--range", "1", "20"],
        ["bifurcation", "--range", "50", "200", "--parameter", "k", "--v", "5"],
    ],
)
def test_every_table_column_has_one_number_format(capsys, argv):
    code, out, _ = run(capsys, *argv)
    assert code == 0
    code, full, _ = run(capsys, *argv, "--format", "json")
    records = json.loads(full)
    for name, cells in table_columns(out).items():
        shapes = {shape(c) for c in cells if c not in ("–", "nan")}
        if None in shapes:  # words: status, event, stable
            assert not any(re.fullmatch(r"-?[\d.e+-]+", c) for c in cells), (name, cells)
            continue
        assert len(shapes) == 1, (argv, name, cells)
        ((decimals, scientific),) = shapes
        # The printed numbers are the full-precision ones, rounded to the column's format.
        for cell, record in zip(cells, records, strict=True):
            x = record[name]
            if x is None or (isinstance(x, float) and math.isnan(x)):
                assert cell in ("–", "nan")
            elif isinstance(x, int):
                assert decimals == 0 and int(cell) == x
            elif scientific:
                assert float(cell) == pytest.approx(x, rel=0.5 * 10.0**-decimals)
            else:
                assert abs(float(cell) - x) <= 0.5 * 10.0**-decimals * (1 + 1e-9)
        if name in SIX_DECIMALS and not scientific:
            assert decimals == 6
        if name in ("v", "k"):
            top = max(abs(float(c)) for c in cells)  # speeds: 7 significant digits
            assert decimals == 7 - 1 - math.floor(math.log10(top))


def test_huge_and_tiny_columns_are_scientific_throughout():
    out = cli.render(["v", "multiplier"], [[5e-4, 1e8], [2e-6, -0.5]], "table")
    assert table_columns(out) == {"v": ["5.000000e-04", "2.000000e-06"],
                                  "multiplier": ["1.000000e+08", "-5.000000e-01"]}  # fmt: skip
