"""Write ``docs/api.md``, the API reference, from the numpydoc docstrings.

Run after installing slipfast::

    python docs/make_api_reference.py

The test suite checks that the committed file is what this script writes.
"""

from __future__ import annotations

import inspect
import os
from pathlib import Path
from types import ModuleType
from typing import Any

OUT = Path(__file__).parent / "api.md"


def _signature(obj: Any) -> str:
    try:
        return str(inspect.signature(obj))
    except (TypeError, ValueError):
        return "(...)"


def _doc(obj: Any) -> str:
    doc = inspect.getdoc(obj) or "(undocumented)"
    return f"```text\n{doc}\n```\n"


def _members(cls: type) -> list[tuple[str, Any]]:
    out = []
    for name, member in vars(cls).items():
        if name.startswith("_") and name != "__init__":
            continue
        if isinstance(member, property) or inspect.isfunction(member):
            out.append((name, member))
        elif isinstance(member, (classmethod, staticmethod)):
            out.append((name, member.__func__))
    return out


def _entry(qual: str, obj: Any) -> list[str]:
    if inspect.isclass(obj):
        lines = [f"### class `{qual}{_signature(obj)}`", "", _doc(obj)]
        for name, member in _members(obj):
            if name == "__init__":
                continue
            if isinstance(member, property):
                lines += [f"#### `{qual}.{name}` (property)", "", _doc(member)]
            else:
                lines += [f"#### `{qual}.{name}{_signature(member)}`", "", _doc(member)]
        return lines
    if callable(obj):
        return [f"### `{qual}{_signature(obj)}`", "", _doc(obj)]
    return []


def _module(title: str, module: ModuleType, names: list[str]) -> list[str]:
    lines = [f"## {title}", "", _doc(module)]
    for name in names:
        lines += _entry(f"{module.__name__}.{name}", getattr(module, name))
    return lines


def render() -> str:
    """The reference as Markdown."""
    import slipfast
    import slipfast.cli
    import slipfast.labelled
    import slipfast.plot
    import slipfast.reproduce

    public = [n for n in slipfast.__all__ if not n.startswith("_")]
    lines = [
        "# API reference",
        "",
        "Generated from the docstrings by `python docs/make_api_reference.py`; the tutorial is "
        "[tutorial.md](tutorial.md).",
        "",
    ]
    lines += _module("slipfast", slipfast, public)
    lines += _module("slipfast.plot", slipfast.plot, list(slipfast.plot.__all__))
    lines += _module("slipfast.reproduce", slipfast.reproduce, ["reproduce", "Comparison"])
    lines += _module("slipfast.labelled", slipfast.labelled, [])
    # argparse wraps to the terminal's width: a fixed one, so that the file is reproducible.
    width = os.environ.get("COLUMNS")
    os.environ["COLUMNS"] = "100"
    try:
        help_text = slipfast.cli.parser().format_help()
    finally:
        if width is None:
            del os.environ["COLUMNS"]
        else:
            os.environ["COLUMNS"] = width
    lines += ["## The `slipfast` command", "", _doc(slipfast.cli), f"```text\n{help_text}```", ""]
    return "\n".join(lines)


def main() -> None:
    """Write the reference."""
    OUT.write_text(render(), encoding="utf-8")
    print(f"wrote {OUT}")


if __name__ == "__main__":
    main()
