"""The examples in the docstrings run and print what they say."""

from __future__ import annotations

import doctest
import importlib
import re
from pathlib import Path

import pytest

import slipfast
import slipfast.hopper
import slipfast.nondimensional
import slipfast.plot
import slipfast.trajectory

README = Path(__file__).resolve().parents[1] / "README.md"


@pytest.mark.parametrize("module", [slipfast, slipfast.hopper])
def test_docstring_examples(module):
    result = doctest.testmod(module, optionflags=doctest.ELLIPSIS)
    assert result.attempted > 0
    assert result.failed == 0


def test_command_line_demo_runs(capsys):
    from slipfast.__main__ import main

    assert main(["--points", "4"]) == 0
    out = capsys.readouterr().out
    assert "Hopper(LinearSpring(k=100.0)" in out and "random points" in out


def test_readme_python_blocks_run(capsys, tmp_path, monkeypatch):
    """Every ```python block of the README runs, in order, in one namespace (in a scratch
    directory: the examples save pictures)."""
    monkeypatch.chdir(tmp_path)
    blocks = re.findall(r"```python\n(.*?)```", README.read_text(encoding="utf-8"), re.S)
    assert len(blocks) >= 2
    namespace: dict[str, object] = {}
    for block in blocks:
        exec(compile(block, str(README), "exec"), namespace)
    assert capsys.readouterr().out


TUTORIAL = README.parent / "docs" / "tutorial.md"


def test_tutorial_python_blocks_run(capsys, tmp_path, monkeypatch):
    """The tutorial's blocks run in order in one namespace and save the pictures it shows."""
    text = TUTORIAL.read_text(encoding="utf-8")
    blocks = re.findall(r"```python\n(.*?)```", text, re.S)
    assert len(blocks) >= 8
    monkeypatch.chdir(tmp_path)
    namespace: dict[str, object] = {}
    for block in blocks:
        exec(compile(block, str(TUTORIAL), "exec"), namespace)
    shown = re.findall(r"\]\(images/(tutorial-[\w-]+\.png)\)", text)
    assert shown and all((tmp_path / name).stat().st_size > 5000 for name in shown)
    # The committed pictures are the ones the blocks make (python docs/make_tutorial_figures.py).
    assert all((TUTORIAL.parent / "images" / name).exists() for name in shown)


DOCS = README.parent / "docs"


def _documented() -> set[str]:
    """The objects the API pages of the docs site document, by their public names."""
    names = set()
    for page in (DOCS / "api").glob("*.md"):
        for kind, target in re.findall(
            r"^\.\. (?:py:|auto)(class|function|module|data):: (\S+)",
            page.read_text(encoding="utf-8"),
            re.M,
        ):
            names.add(target)
            if kind == "module":
                module = importlib.import_module(target)
                if re.search(
                    rf"automodule:: {re.escape(target)}\n\s+:members:",
                    page.read_text(encoding="utf-8"),
                ):
                    names.update(f"{target}.{n}" for n in getattr(module, "__all__", []))
    return names


def test_the_api_reference_documents_every_public_name():
    """Each name of ``slipfast.__all__`` and of ``slipfast.plot.__all__`` has its entry on the
    site's API pages (they are generated from the docstrings when the site is built)."""
    documented = _documented()
    missing = [f"slipfast.{n}" for n in slipfast.__all__ if n != "__version__"]
    missing = [n for n in missing if n not in documented]
    for name in slipfast.plot.__all__:
        module = getattr(slipfast.plot, name).__module__
        if f"{module}.{name}" not in documented:
            missing.append(f"{module}.{name}")
    assert not missing, missing


def test_every_page_of_the_site_is_reachable_and_the_build_executes_notebooks():
    """Every Markdown page and notebook under docs/ is in a toctree of the site, and the site
    executes notebooks and raises on any error (the CI build runs with warnings as errors)."""
    reachable = {"index"}
    for page in DOCS.rglob("*.md"):
        folder = page.parent.relative_to(DOCS)
        for block in re.findall(r"```\{toctree\}\n(.*?)```", page.read_text("utf-8"), re.S):
            for entry in block.splitlines():
                if entry.strip() and not entry.startswith(":"):
                    reachable.add(str(folder / entry.strip()).removeprefix("./"))
    pages = {
        str(p.relative_to(DOCS).with_suffix(""))
        for p in [*DOCS.rglob("*.md"), *DOCS.rglob("*.ipynb")]
        if "_build" not in p.parts
    }
    assert pages <= reachable, pages - reachable
    notebooks = list((DOCS / "notebooks").glob("*.ipynb"))
    assert notebooks
    conf = (DOCS / "conf.py").read_text(encoding="utf-8")
    assert 'nb_execution_mode = "force"' in conf and "nb_execution_raise_on_error = True" in conf
    ci = (README.parent / ".ci" / "run").read_text(encoding="utf-8")
    assert re.search(r"sphinx -E -W --keep-going .* docs docs/_build/html", ci)
    assert "sphinx-build -W --keep-going -b html docs docs/_build/html" in README.read_text(
        encoding="utf-8"
    )


def test_the_notebook_walks_to_a_bifurcation_diagram_and_a_lyapunov_sweep():
    import json

    for path in (DOCS / "notebooks").glob("*.ipynb"):
        cells = json.loads(path.read_text(encoding="utf-8"))["cells"]
        code = "\n".join("".join(c["source"]) for c in cells if c["cell_type"] == "code")
        assert "bifurcation_diagram(" in code and ".lyapunov(" in code, path
        # Committed without outputs: the site's build executes it.
        assert all(not c.get("outputs") for c in cells if c["cell_type"] == "code"), path
