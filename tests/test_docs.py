"""The examples in the docstrings run and print what they say."""

from __future__ import annotations

import doctest

import pytest

import slipfast
import slipfast.hopper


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
