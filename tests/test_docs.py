"""The examples in the docstrings run and print what they say."""

from __future__ import annotations

import doctest
import re
from pathlib import Path

import pytest

import slipfast
import slipfast.hopper
import slipfast.nondimensional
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


def test_the_api_reference_is_current():
    """docs/api.md is what docs/make_api_reference.py writes from today's docstrings."""
    import importlib.util

    path = README.parent / "docs" / "make_api_reference.py"
    spec = importlib.util.spec_from_file_location("make_api_reference", path)
    assert spec is not None and spec.loader is not None
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    current = (README.parent / "docs" / "api.md").read_text(encoding="utf-8")
    assert module.render() == current, "run: python docs/make_api_reference.py"
