"""Hostile input to the ``slipfast`` command (issue 14, item 11).

Every user mistake is one line on stderr naming the field, exit code 2 and no traceback; a file
that cannot be read or written is exit code 1. What could crash the interpreter (deep
recursion) or run away runs in a subprocess with a timeout.
"""

from __future__ import annotations

import contextlib
import io
import json
import os
import random
import subprocess
import sys

import pytest
from hypothesis import given
from hypothesis import strategies as st

from slipfast.cli import HOPPER_KEYS, main


def run(capsys, *argv):
    """``main(argv)``: exit code, stdout, stderr (argparse's errors exit through SystemExit)."""
    try:
        code = main(list(argv))
    except SystemExit as exit_:
        code = exit_.code
    out, err = capsys.readouterr()
    return code, out, err


def refused(capsys, *argv, code=2):
    """Run a mistake: the exit code, no output, and one line naming what is wrong."""
    got, out, err = run(capsys, *argv)
    assert got == code, (got, out, err)
    assert out == ""
    lines = err.splitlines()
    assert len(lines) == 1 and lines[0].startswith("slipfast"), err
    assert "Traceback" not in err
    return lines[0]


def process(*argv, timeout=60):
    """The installed command in a fresh interpreter."""
    try:
        done = subprocess.run(
            [sys.executable, "-m", "slipfast.cli", *argv], capture_output=True, text=True,
            timeout=timeout, check=False,
        )  # fmt: skip
    except subprocess.TimeoutExpired:
        pytest.fail(f"slipfast {' '.join(argv)} did not finish within {timeout} s")
    assert "Traceback" not in done.stderr, done.stderr
    return done


def write(tmp_path, name, text):
    path = tmp_path / name
    path.write_bytes(text if isinstance(text, bytes) else text.encode())
    return str(path)


# --------------------------------------------------------------------- the cases


def test_a_400_digit_integer_in_a_hopper_file_names_the_key(tmp_path, capsys):
    f = write(tmp_path, "h.json", '{"k": 1' + "0" * 400 + "}")
    line = refused(capsys, "map", "--hopper", f)
    assert "k in the hopper file" in line and "float range" in line and "1e+400" in line
    toml = write(tmp_path, "h.toml", "m = 1" + "0" * 400 + "\n")
    assert "m in the hopper file" in refused(capsys, "map", "--hopper", toml)


@pytest.mark.parametrize(
    "name, text",
    [
        ("deep.json", "[" * 100_000 + "]" * 100_000),
        ("deep.toml", "k = " + "[" * 100_000 + "]" * 100_000 + "\n"),
        ("deeper.json", '{"a":' * 100_000 + "1" + "}" * 100_000),
    ],
)
def test_deeply_nested_files_are_refused(tmp_path, name, text):
    done = process("map", "--hopper", write(tmp_path, name, text))
    assert done.returncode == 2 and done.stdout == ""
    assert (
        done.stderr.strip()
        == f"slipfast map: the hopper file {tmp_path / name} is nested too deeply"
    )


def test_a_list_for_the_spring_names_the_key(tmp_path, capsys):
    f = write(tmp_path, "h.json", '{"spring": ["linear"]}')
    assert "spring in the hopper file" in refused(capsys, "map", "--hopper", f)


@pytest.mark.parametrize("n", ["inf", "nan", "1e12", "2.5", "1", "-3", "1e400"])
def test_a_bad_point_count_names_the_option(capsys, n):
    line = refused(capsys, "map", "--v-range", "1", "2", n)
    assert "--v-range needs a whole point count N in [2, 10^6]" in line
    line = refused(capsys, "map", "--delta-range", "0.1", "0.2", n)
    assert "--delta-range" in line
    assert "--v-range" in refused(capsys, "lyapunov", "--v-range", "1", "2", n)


def test_checked_must_be_a_boolean(tmp_path, capsys):
    for value in ('"false"', "0", "null", '"true"'):
        f = write(tmp_path, "h.json", '{"spring": "custom", "expression": "k/2*(eta0 - eta)^2", '
                  f'"parameters": {{"k": 50}}, "checked": {value}}}')  # fmt: skip
        line = refused(capsys, "map", "--hopper", f)
        assert "checked in the hopper file" in line and "true or false" in line


def test_a_string_for_a_number_names_the_key(tmp_path, capsys):
    f = write(tmp_path, "h.json", '{"k": "abc"}')
    line = refused(capsys, "map", "--hopper", f)
    assert line.endswith("k in the hopper file " + f + " must be a number; got 'abc'")


def test_an_empty_output_name_is_refused(capsys):
    assert "--output needs a file name" in refused(capsys, "map", "--output", "")
    assert "--hopper needs a file name" in refused(capsys, "map", "--hopper", "")


def test_an_empty_figure_list_is_refused(tmp_path, capsys):
    for only in (",,,", "", "3,,8", "3,"):
        line = refused(capsys, "reproduce", "--only", only, "--out", str(tmp_path / "f"))
        assert "--only takes figure names" in line
    assert not (tmp_path / "f").exists()
    assert "--out needs a directory" in refused(capsys, "reproduce", "--only", "3", "--out", "")


# --------------------------------------------------------------------- every file key


NUMBER_KEYS = ["k", "c", "m", "eta0", "beta", "g", "d", "inertia"]
LAW_OF = {"c": '"spring": "air", ', "k": ""}


@pytest.mark.parametrize("key", NUMBER_KEYS)
@pytest.mark.parametrize("value", ['"abc"', "[1]", '{"a": 1}', "true", "null", '"1.5"'])
def test_every_number_key_of_a_wrong_type_is_named(tmp_path, capsys, key, value):
    if key == "inertia" and value == "null":
        return  # JSON's null is the absent inertia
    f = write(tmp_path, "h.json", f'{{{LAW_OF.get(key, "")}"{key}": {value}}}')
    line = refused(capsys, "map", "--hopper", f)
    assert f"{key} in the hopper file" in line and "must be a number" in line


@pytest.mark.parametrize("key", NUMBER_KEYS)
@pytest.mark.parametrize("value", ["NaN", "Infinity", "-Infinity", "-1", "0", "1e999", "-1e400"])
def test_every_number_key_out_of_range_is_named(tmp_path, capsys, key, value):
    law = LAW_OF.get(key, "")
    extra = ', "d": 0.1' if key == "inertia" else ""
    f = write(tmp_path, "h.json", f'{{{law}"{key}": {value}{extra}}}')
    got, out, err = run(capsys, "map", "--hopper", f)
    if got == 0:  # in range after all: g = 0, d = 0
        assert key in ("g", "d") and value in ("0", "-0")
        return
    assert got == 2 and out == "" and len(err.splitlines()) == 1
    assert f"slipfast map: {key} must be" in err


@pytest.mark.parametrize("text", ["m = nan\n", "m = inf\n", "m = -inf\n", "m = -1\n"])
def test_toml_special_floats_are_named(tmp_path, capsys, text):
    line = refused(capsys, "map", "--hopper", write(tmp_path, "h.toml", text))
    assert line.startswith("slipfast map: m must be finite and > 0")


@pytest.mark.parametrize("key", ["spring", "expression", "protocol"])
@pytest.mark.parametrize("value", ["5", "[1]", "true", "null", '{"a": "b"}'])
def test_every_string_key_of_a_wrong_type_is_named(tmp_path, capsys, key, value):
    f = write(tmp_path, "h.json", f'{{"{key}": {value}}}')
    line = refused(capsys, "map", "--hopper", f)
    assert f"{key} in the hopper file" in line and "must be a string" in line


@pytest.mark.parametrize(
    "parameters, named",
    [('[1]', "parameters in"), ('"k=5"', "parameters in"), ('{"k": "x"}', "parameters.k in"),
     ('{"k": [1]}', "parameters.k in"), ('{"k": 1' + "0" * 400 + "}", "parameters.k in")],
)  # fmt: skip
def test_spring_parameters_of_a_wrong_type_are_named(tmp_path, capsys, parameters, named):
    f = write(tmp_path, "h.json", '{"spring": "custom", "expression": "k/2*(eta0 - eta)^2", '
              f'"parameters": {parameters}}}')  # fmt: skip
    assert named in refused(capsys, "map", "--hopper", f)


@pytest.mark.parametrize(
    "text, named",
    [
        ('{"spring": "linear", "c": 5}', "c in the hopper file"),
        ('{"c": 5}', "c in the hopper file"),
        ('{"spring": "air", "c": 5, "k": 5}', "k in the hopper file"),
        ('{"expression": "eta"}', "expression in the hopper file"),
        ('{"spring": "air", "c": 5, "checked": true}', "checked in the hopper file"),
        ('{"spring": "custom", "expression": "k/2*(eta0 - eta)^2", "k": 5}', "k in the hopper"),
    ],
)
def test_keys_of_another_spring_law_are_refused_not_ignored(tmp_path, capsys, text, named):
    line = refused(capsys, "map", "--hopper", write(tmp_path, "h.json", text))
    assert named in line and "is for the" in line


def test_options_of_another_spring_law_are_refused(capsys):
    assert "--c is for the air or air-lls spring" in refused(capsys, "map", "--c", "5")
    assert "--k is for the linear spring" in refused(capsys, "map", "--spring", "air", "--c", "5",
                                                     "--k", "5")  # fmt: skip
    line = refused(capsys, "map", "--spring-parameter", "a=1")
    assert "--spring-parameter is for the custom spring" in line


def test_a_spring_option_overrides_the_files_law_and_its_keys(tmp_path, capsys):
    f = write(tmp_path, "h.json", '{"spring": "linear", "k": 20, "eta0": 1.5, "beta": 1.0}')
    code, out, _ = run(capsys, "map", "--hopper", f, "--spring", "air", "--c", "5", "--v", "5",
                       "--delta", "0.3")  # fmt: skip
    assert code == 0 and out


@pytest.mark.parametrize(
    "content, message",
    [
        (b"", "not valid TOML or JSON"),
        (b"\x00\xff\xfe garbage \x80", "not valid TOML or JSON"),
        (random.Random(0).randbytes(300), "not valid TOML or JSON"),
        (b"[1, 2]", "must hold a table of hopper keys"),
        (b'"k"', "must hold a table of hopper keys"),
        (b'{"k": 1' + b"0" * 5000 + b"}", "not valid TOML or JSON"),
        (b"x" * (2 << 20), "larger than 1 MiB"),
        (b'{"\\u0000": 1}', "unknown key(s)"),
    ],
)
def test_files_that_are_not_hopper_files_are_one_line(tmp_path, capsys, content, message):
    assert message in refused(capsys, "map", "--hopper", write(tmp_path, "h.json", content))


def test_a_directory_or_a_missing_file_is_an_io_failure(tmp_path, capsys):
    assert "cannot read the hopper file" in refused(capsys, "map", "--hopper", str(tmp_path),
                                                    code=1)  # fmt: skip
    missing = str(tmp_path / "missing.json")
    assert "cannot read the hopper file" in refused(capsys, "map", "--hopper", missing, code=1)
    assert "cannot write" in refused(capsys, "map", "--output", str(tmp_path), code=1)
    blocker = tmp_path / "file"
    blocker.write_text("")
    line = refused(capsys, "reproduce", "--only", "3", "--out", str(blocker), code=1)
    assert "cannot write" in line


@pytest.mark.skipif(os.geteuid() == 0, reason="root reads any file")
def test_an_unreadable_file_is_an_io_failure(tmp_path, capsys):
    f = write(tmp_path, "h.json", "{}")
    os.chmod(f, 0)
    assert "cannot read the hopper file" in refused(capsys, "map", "--hopper", f, code=1)


def test_a_device_that_never_ends_is_refused():
    done = process("map", "--hopper", "/dev/zero", timeout=60)
    assert done.returncode == 2 and "larger than 1 MiB" in done.stderr


# --------------------------------------------------------------------- every option


@pytest.mark.parametrize(
    "argv, named",
    [
        (["map", "--v", "abc"], "argument --v: invalid float value"),
        (["map", "--k"], "argument --k: expected one argument"),
        (["lyapunov", "--v", "4", "--n-max", "1e3"], "argument --n-max: invalid int value"),
        (["map", "--frobnicate"], "unrecognized arguments"),
        (["map", "--spring", "rubber"], "argument --spring: invalid choice"),
        (["map", "--format", "xml"], "argument --format: invalid choice"),
        (["lyapunov", "--v", "4", "--n-max", "0"], "n_max must be an integer in [2, 10^12]"),
        (["lyapunov", "--v", "4", "--n-max", "1" + "0" * 30], "n_max must be an integer"),
        (["lyapunov", "--v", "4", "--tol", "nan"], "tol must be finite"),
        (["fixed-points", "--v", "1e300"], "v must be finite and > 0, with m v^2"),
        (["fixed-points", "--v", "nan"], "v must be finite and > 0"),
        (["map", "--v", "inf"], "v must be finite and > 0"),
        (["map", "--m", "-1"], "m must be finite and > 0"),
        (["map", "--beta", "1e400"], "beta must be in the open interval"),
        (["map", "--spring", "custom", "--expression", "k*(", "--spring-parameter", "k=1"],
         "expression: expected"),
        (["map", "--spring", "custom", "--expression", "k", "--spring-parameter", "k=abc"],
         "--spring-parameter k needs a number"),
        (["map", "--spring", "custom", "--expression", "k", "--spring-parameter", "=1"],
         "--spring-parameter takes NAME=VALUE"),
        (["map", "--v-range", "2", "1", "5"], "--v-range needs lo < hi"),
        (["map", "--v-range", "nan", "1", "5"], "--v-range needs lo < hi"),
        (["map", "--v-range", "1", "2", "1000", "--delta-range", "0.1", "0.2", "10000"],
         "at most 10^6 rows"),
        (["bifurcation", "--range", "4", "inf"], "range must be finite"),
        (["bifurcation", "--range", "1e299", "1e300"], "range[0] must be finite and > 0"),
        (["bifurcation", "--range", "1", "1.2", "--parameter", "beta"],
         "v (the speed) is required"),
        (["bifurcation", "--range", "1", "1.2", "--parameter", "q", "--v", "5"],
         "parameter must be one of"),
        (["reproduce", "--only", "16"], "unknown figure '16'"),
        (["reproduce", "--only", "1" * 400], "unknown figure '111"),
        ([], "the following arguments are required: COMMAND"),
    ],
)  # fmt: skip
def test_every_mistake_is_one_line_with_exit_code_2(capsys, argv, named):
    line = refused(capsys, *argv)
    assert named in line


def test_bifurcation_follows_other_parameters_at_a_given_speed(capsys):
    """``--parameter k`` needs the speed: without ``--v`` every parameter but v failed."""
    code, out, _ = run(capsys, "bifurcation", "--range", "50", "200", "--parameter", "k",
                       "--v", "5", "--format", "json")  # fmt: skip
    assert code == 0
    (sn,) = [r["k"] for r in json.loads(out) if r["event"] == "saddle node"]
    assert sn == pytest.approx(139.554, rel=1e-5)


# --------------------------------------------------------------------- any file


json_values = st.recursive(
    st.one_of(
        st.none(), st.booleans(), st.integers(), st.integers(min_value=10**300),
        st.floats(allow_nan=True, allow_infinity=True), st.text(max_size=4),
    ),
    lambda inner: st.one_of(st.lists(inner, max_size=3), st.dictionaries(st.text(max_size=3),
                                                                          inner, max_size=3)),
    max_leaves=6,
)  # fmt: skip


@given(st.dictionaries(st.sampled_from(sorted(HOPPER_KEYS)), json_values, max_size=4))
def test_any_hopper_file_gives_a_table_or_one_line(tmp_path_factory, data):
    path = tmp_path_factory.mktemp("h") / "h.json"
    path.write_text(json.dumps(data))
    argv = ["map", "--hopper", str(path), "--v", "5", "--delta", "0.3"]
    err = io.StringIO()
    with contextlib.redirect_stderr(err), contextlib.redirect_stdout(io.StringIO()):
        code = main(argv)
    assert code in (0, 2), err.getvalue()
    if code:
        assert len(err.getvalue().splitlines()) == 1, err.getvalue()
