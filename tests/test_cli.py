"""The ``slipfast`` command: one-off computations, output formats and error paths."""

from __future__ import annotations

import csv
import io
import json
import math
import subprocess
import sys
from importlib import metadata

import numpy as np
import pytest

import slipfast
from slipfast.cli import main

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
    # v̄ = 4 is below Figure 3's hopper's saddle node: no gaits.
    assert not [r for r in rows if float(r["v"]) == 4.0]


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
    sn = [e["v"] for e in events if e["event"] == "saddle-node"]
    assert sn == pytest.approx([FIG3.saddle_node_speed()], rel=1e-8)
    assert any(e["event"] == "gap-onset" for e in events)


def test_the_table_is_aligned_text(capsys):
    code, out, _ = run(capsys, "fixed-points", "--v", "5")
    lines = out.splitlines()
    assert code == 0 and lines[0].split() == ["v", "delta", "multiplier", "stable"]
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
        [sys.executable, "-m", "slipfast.cli", "map", "--v", "5", "--delta", "0.3"],
        capture_output=True, text=True, check=False,
    )  # fmt: skip
    assert done.returncode == 0 and math.isclose(
        float(done.stdout.splitlines()[1].split()[2]), FIG3.return_map(5.0, 0.3).delta,
        rel_tol=1e-9,
    )  # fmt: skip
