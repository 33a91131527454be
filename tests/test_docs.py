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
