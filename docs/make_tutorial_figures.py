"""Redraw the tutorial's pictures: run its code blocks, in order, in ``docs/images``.

Run after ``pip install '.[plot]'``::

    python docs/make_tutorial_figures.py
"""

from __future__ import annotations

import os
import re
from pathlib import Path

import matplotlib

matplotlib.use("Agg")

DOCS = Path(__file__).parent
TUTORIAL = DOCS / "tutorial.md"


def blocks() -> list[str]:
    """The tutorial's ```python blocks, in order."""
    return re.findall(r"```python\n(.*?)```", TUTORIAL.read_text(encoding="utf-8"), re.S)


def main() -> None:
    """Run every block in one namespace, in the images folder, where they save their PNGs."""
    images = DOCS / "images"
    images.mkdir(exist_ok=True)
    here = Path.cwd()
    os.chdir(images)
    try:
        namespace: dict[str, object] = {}
        for block in blocks():
            exec(compile(block, str(TUTORIAL), "exec"), namespace)
    finally:
        os.chdir(here)
    print(f"wrote the tutorial's pictures to {images}")


if __name__ == "__main__":
    main()
