"""What a new user reads: statuses by name, each status explained, the integrator's default."""

from __future__ import annotations

import inspect
import math
import pydoc
import re

import numpy as np
import pytest

import slipfast
from slipfast import Status

# Figure 3(d)'s hopper at v = 6: its touchdown range holds steps that are defined, stumble
# into the gap and reverse.
FIG3 = slipfast.Hopper(slipfast.LinearSpring(100.0), eta0=1.5, beta=1.25)
MIXED = np.array([0.46, 0.62, 1.24, -0.32, 0.0])
FIG7 = slipfast.Hopper(slipfast.LinearSpring(10.0), eta0=1.5, beta=math.pi / 4)


def names_of(codes):
    return [Status(int(c)).name for c in np.ravel(codes)]


# ----------------------------------------------------------------- status_names and repr


def test_a_batch_names_its_statuses():
    res = FIG3.return_map(6.0, MIXED)
    assert set(names_of(res.status)) >= {"OK", "STUMBLE", "REVERSAL"}  # the example is mixed
    names = res.status_names
    assert isinstance(names, np.ndarray) and names.dtype.kind == "U"
    assert names.shape == res.status.shape
    assert names.tolist() == names_of(res.status)
    grid = FIG3.return_map(np.array([[5.0], [6.0]]), MIXED)
    assert grid.status_names.shape == (2, 5)
    assert grid.status_names.ravel().tolist() == names_of(grid.status)


def test_a_scalar_result_names_its_status_with_a_str():
    assert FIG3.return_map(6.0, 0.46).status_names == "STUMBLE"
    assert FIG3.return_map(6.0, 0.62).status_names == "OK"
    assert FIG3.stance_map(6.0, 0.3).status_names == "OK"


def test_every_batch_result_with_a_status_names_it():
    results = {
        "StanceResult": FIG3.stance_map(6.0, MIXED),
        "MapResult": FIG3.return_map(6.0, MIXED),
        "LyapunovResult": FIG7.lyapunov(np.array([3.8, 3.9, 7.0]), n_max=50, progress=False),
        "Basins": FIG7.basins(3.8, np.array([0.1, 0.5, 1.2]), n_max=50, progress=False),
        "OrbitDiagram": FIG7.orbit_diagram(
            np.array([3.8, 3.9, 3.99]), transient=10, keep=3, progress=False
        ),
    }
    for name, res in results.items():
        assert type(res).__name__ == name
        assert res.status_names.tolist() == names_of(res.status), name
        assert f"status=[{', '.join(names_of(res.status))}]" in repr(res), name
    # Basins keep arrays for a single start: 0-d names, shown as the name.
    one = FIG7.basins(3.8, 0.3, n_max=50, progress=False)
    assert one.status.shape == one.status_names.shape == ()
    assert one.status_names[()] == "OK" and "status=OK," in repr(one)


def test_the_repr_names_the_statuses_instead_of_printing_codes():
    text = repr(FIG3.return_map(6.0, MIXED))
    assert f"status=[{', '.join(names_of(FIG3.return_map(6.0, MIXED).status))}]" in text
    assert "int8" not in text
    # Optional results that were not asked for are left out.
    assert "jacobian" not in text and "ddelta" not in text


def test_a_huge_batch_repr_counts_each_status_and_stays_short():
    lo, hi = FIG3.touchdown_range
    delta = np.linspace(lo, hi, 200_001)[1:-1]
    res = FIG3.return_map(6.0, delta)
    counts = {s.name: int(np.count_nonzero(res.status == s)) for s in Status}
    counts = {k: n for k, n in counts.items() if n}
    assert len(counts) >= 3
    text = repr(res)
    listed = ", ".join(f"{n:,} {name}" for name, n in counts.items())
    assert f"status=<shape (199999,): {listed}>" in text
    assert sum(counts.values()) == res.status.size
    assert len(text) < 1500


def test_the_count_form_follows_numpys_print_threshold():
    res = FIG3.return_map(6.0, MIXED)
    with np.printoptions(threshold=3):
        text = repr(res)
    assert re.search(r"status=<shape \(5,\): \d OK, \d REVERSAL, \d STUMBLE>", text), text


def test_a_hand_made_result_with_an_unknown_code_still_has_a_repr():
    res = slipfast.MapResult(
        v=np.ones(2), delta=np.ones(2), status=np.array([0, 42], dtype=np.int8),
        v_lo=np.ones(2), delta_lo=np.ones(2), sweep=np.ones(2),
    )  # fmt: skip
    assert res.status_names.tolist() == ["OK", "42"]
    assert "status=[OK, 42]" in repr(res)


# ------------------------------------------------------------------- the statuses explained


def _flat(text):
    return " ".join(text.replace("|", " ").split())


def test_every_status_says_what_happened():
    class_doc = inspect.getdoc(Status)
    shown = _flat(pydoc.render_doc(Status, renderer=pydoc.plaintext))
    for member in Status:
        doc = member.__doc__
        assert doc and doc.strip() and doc != Status.__doc__, member
        assert "SPEC" not in doc and "§" not in doc, member
        assert f"{member.name} = {member.value} {doc}" in _flat(class_doc), member
        assert doc in shown, member  # help(slipfast.Status) shows it
    assert "(2.14)" in Status.NO_LIFTOFF_ENERGY.__doc__
    assert "paper-notes" in Status.NO_LIFTOFF_ENERGY.__doc__
    assert "(2.26)" in Status.STUMBLE.__doc__ and "ground" in Status.STUMBLE.__doc__
    assert "backwards" in Status.REVERSAL.__doc__


def test_sphinx_autodoc_shows_each_members_description(tmp_path):
    sphinx_build = pytest.importorskip("sphinx.cmd.build")
    src, out = tmp_path / "src", tmp_path / "out"
    src.mkdir()
    (src / "conf.py").write_text('extensions = ["sphinx.ext.autodoc"]\n', encoding="utf-8")
    (src / "index.rst").write_text(
        "Status\n======\n\n.. autoclass:: slipfast.Status\n   :members:\n", encoding="utf-8"
    )
    assert sphinx_build.build_main(["-q", "-b", "text", str(src), str(out)]) == 0
    text = (out / "index.txt").read_text(encoding="utf-8")
    # Each member is a documented entry: "NAME = code" followed by its own description.
    for member in Status:
        entry = rf"^ +{member.name} = {member.value}\n\n(.*?)(?:\n\n|\Z)"
        entries = re.findall(entry, text, re.M | re.S)
        # The text builder writes ``literals`` in double quotes.
        assert entries and _flat(entries[-1]) == member.__doc__.replace("``", '"'), member


# ------------------------------------------------------------ the integrator's default method


def _methods_with_a_method_argument():
    out = []
    for name, member in vars(slipfast.Hopper).items():
        if callable(member) and not name.startswith("_"):
            if "method" in inspect.signature(member).parameters:
                out.append(name)
    return out


def test_every_method_says_dop853_is_the_default():
    names = _methods_with_a_method_argument()
    assert {"return_map", "stance_map", "simulate", "basins", "branch"} <= set(names)
    for name in names:
        member = getattr(slipfast.Hopper, name)
        assert inspect.signature(member).parameters["method"].default == "dop853", name
        doc = " ".join(inspect.getdoc(member).split())
        said = re.search(r"default[^.;]{0,80}\"dop853\"|\"dop853\"[^.;]{0,40}default", doc)
        assert said and "Dormand–Prince 8(5,3)" in doc, name


def test_help_of_the_return_map_names_dop853_as_the_default_integrator():
    doc = " ".join(pydoc.render_doc(slipfast.Hopper.return_map, renderer=pydoc.plaintext).split())
    assert 'by default Dormand–Prince 8(5,3), "dop853"' in doc
    # 5(4) is the alternative only, not what "gravity" integrates with.
    assert "Dormand–Prince 5(4) with event location" not in doc
