"""``slipfast reproduce``: every figure, and a report whose numbers agree with the paper."""

from __future__ import annotations

import re

import matplotlib.image
import pytest

from slipfast.cli import main
from slipfast.reproduce import FIGURES, selected


@pytest.fixture(scope="module")
def quick_run(tmp_path_factory):
    out = tmp_path_factory.mktemp("figures")
    code = main(["reproduce", "--quick", "--out", str(out), "--no-progress"])
    return code, out


def test_quick_run_makes_every_figure_and_both_reports(quick_run):
    code, out = quick_run
    assert code == 0
    for key in FIGURES:
        image = matplotlib.image.imread(out / f"figure-{key}.png")
        assert image.ndim == 3 and min(image.shape[:2]) > 200
    page = (out / "report.html").read_text(encoding="utf-8")
    # Self-contained: every figure inline, nothing fetched.
    assert page.count("data:image/png;base64,") == len(FIGURES)
    assert not re.search(r"src=['\"](?!data:)", page)
    assert (out / "report.md").exists()


def test_the_reports_numbers_agree_with_the_paper_or_a_documented_slip(quick_run):
    _, out = quick_run
    rows = [
        line.split(" | ")
        for line in (out / "report.md").read_text(encoding="utf-8").splitlines()
        if line.startswith("| ") and not line.startswith("| figure")
    ]
    assert len(rows) >= 20
    # Eight cells per row: a "|" inside a cell (|μ|) is escaped.
    assert all(len(r) == 8 for r in rows), [r for r in rows if len(r) != 8]
    verdicts = {r[6] for r in rows}
    assert verdicts <= {"yes", "corrected"}, verdicts
    by_quantity = {r[1]: r for r in rows}
    # Figure 8 and section 3.2.1, each within its stated tolerance (item 8 of the issue).
    for quantity, paper, tol in [
        ("saddle-node speed v̄_SN", None, 0.5),
        ("gap onset v̄_GP, gravity-free", "1.7162", 0.2),
        ("first λ > 0, gravity-free", "1.713", 0.2),
        ("gap onset v̄_GP, gravity in stance", "1.697", 0.2),
        ("first λ > 0, gravity in stance", "1.6932", 0.2),
    ]:
        row = by_quantity[quantity]
        assert paper is None or row[2] == paper
        assert float(row[4].rstrip(" %")) <= tol
    corrected = [r for r in rows if r[6].startswith("corrected")]
    assert {r[1] for r in corrected} == {
        "order of Δψ → π − 2β + 2δ as v̄ → ∞",
        "attracting period-2 gait at v̄ = 3.95",
        "chaos for the linear spring",
        "the larger fixed point disappears at",
        "gaps at δ < 0 below v̄_SN (v̄ = 0.8)",
        "every stumble at v̄ = 8 violates (2.26)",
    }
    assert all("(paper-notes.md#" in r[7] for r in corrected)


def test_only_selects_figures_and_8_means_both_panels(tmp_path):
    assert selected(["3", "8", "fig12"]) == ["3", "8a", "8b", "12"]
    code = main(["reproduce", "--quick", "--only", "3,8b", "--out", str(tmp_path),
                 "--no-progress"])  # fmt: skip
    assert code == 0
    assert sorted(p.name for p in tmp_path.glob("*.png")) == ["figure-3.png", "figure-8b.png"]


def test_unknown_figures_and_unwritable_directories(tmp_path, capsys):
    assert main(["reproduce", "--only", "3,16", "--out", str(tmp_path)]) == 2
    assert "unknown figure '16'" in capsys.readouterr().err
    blocker = tmp_path / "a-file"
    blocker.write_text("")
    assert main(["reproduce", "--only", "3", "--out", str(blocker / "sub")]) == 1
    assert "cannot write" in capsys.readouterr().err
