"""The project's notes on the printed paper: their examples print what they say, and the report
links to their sections wherever it is written."""

from __future__ import annotations

import re
from pathlib import Path

import pytest

from slipfast import _paper_notes
from slipfast.reproduce import reproduce

NOTES = Path(__file__).resolve().parents[1] / "docs" / "paper-notes.md"

# The slips of the printed paper the notes must cover, by a phrase of their heading.
TOPICS = [
    "Figure 8(b)",
    "(2.30)",
    "section 3.2.1",
    "upper branch",
    "Figure 9",
    "Chaos for the linear spring",
    "negative touchdown angles",
    "Downward liftoff",
    "Figure 4(d)",
]


def test_the_package_ships_the_notes_of_the_repository():
    assert _paper_notes.text() == NOTES.read_text(encoding="utf-8")


def test_every_slip_has_a_section_with_evidence_and_a_command():
    text = NOTES.read_text(encoding="utf-8")
    headings = _paper_notes.headings(text)
    for topic in TOPICS:
        match = [h for h in headings if topic in h]
        assert len(match) == 1, (topic, headings)
        body = text.split(f"## {match[0]}\n", 1)[1].split("\n## ", 1)[0]
        assert "**Printed.**" in body and "**Computed.**" in body, topic
        assert "```python" in body and re.search(r"Tests?: `pytest tests/\S+\.py", body), topic


def test_the_notes_cite_only_themselves_and_the_paper():
    assert "SPEC" not in NOTES.read_text(encoding="utf-8")


def test_the_notes_examples_print_what_they_say(capsys):
    """Each block runs in one namespace; each number quoted in a comment is in its output."""
    blocks = re.findall(r"```python\n(.*?)```", NOTES.read_text(encoding="utf-8"), re.S)
    assert len(blocks) >= 9
    namespace: dict[str, object] = {}
    for block in blocks:
        exec(compile(block, str(NOTES), "exec"), namespace)
        out = capsys.readouterr().out
        for comment in re.findall(r"#\s*(.+)$", block, re.M):
            for quoted in re.findall(r"-?\d+\.\d{3,}", comment):
                assert quoted in out, (quoted, out)


def test_the_test_commands_of_the_notes_select_tests():
    """Every ``pytest FILE -k NAME`` of the notes names a file here and matches a test in it."""
    text = NOTES.read_text(encoding="utf-8")
    commands = re.findall(r"`pytest (tests/\S+\.py)(?: -k (\S+))?`", text)
    assert len(commands) >= 9
    root = NOTES.parents[1]
    for path, name in commands:
        source = (root / path).read_text(encoding="utf-8")
        tests = re.findall(r"^def (test_\w+)", source, re.M)
        assert tests, path
        assert not name or any(name in t for t in tests), (path, name)


def test_anchors_are_the_ones_github_and_the_docs_site_make():
    assert _paper_notes.anchor("The leg length of Figure 8(b)") == "the-leg-length-of-figure-8b"
    assert _paper_notes.anchor("The order of (2.30)") == "the-order-of-230"
    with pytest.raises(LookupError):
        _paper_notes.link("A section the notes do not have")


@pytest.fixture(scope="module")
def report(tmp_path_factory):
    out = tmp_path_factory.mktemp("report")
    # Figures 4, 7, 8(b), 9 and 12 hold rows of every kind: corrected, and agreeing once the
    # slip is corrected.
    reproduce(out, only=["4", "7", "8b", "9", "12"], quick=True, progress=False)
    return out


def test_the_report_links_each_slip_to_its_section(report):
    md = (report / "report.md").read_text(encoding="utf-8")
    assert "SPEC" not in md
    assert (report / "paper-notes.md").read_text(encoding="utf-8") == _paper_notes.text()
    anchors = {_paper_notes.anchor(h) for h in _paper_notes.headings()}
    links = re.findall(r"\(paper-notes\.md#([\w-]+)\)", md)
    assert len(set(links)) >= 8 and set(links) <= anchors
    for row in md.splitlines():
        if row.startswith("| ") and " | corrected | " in row:
            assert "(paper-notes.md#" in row, row


def test_the_html_report_carries_the_notes_it_links_to(report):
    page = (report / "report.html").read_text(encoding="utf-8")
    assert "SPEC" not in page
    ids = set(re.findall(r' id="([\w-]+)"', page))
    links = set(re.findall(r'href="#([\w-]+)"', page))
    assert len(links) >= 8 and links <= ids
    assert "<pre><code>" in page and "&lt;" not in page.split("<pre>")[0].split("<table>")[0]


def test_figure_9_subtitle_points_to_the_notes_not_elsewhere():
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    from slipfast.reproduce import fig9

    fig = plt.figure()
    fig9(fig, True)
    titles = [ax.get_title() for ax in fig.axes]
    plt.close(fig)
    assert any("paper notes" in t for t in titles) and not any("SPEC" in t for t in titles)
