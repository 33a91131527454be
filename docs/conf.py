"""Sphinx configuration of slipfast's documentation site.

Build it with ``sphinx-build -W --keep-going -b html docs docs/_build/html`` after
``pip install '.[docs]'``. Sphinx with the PyData theme, numpydoc and MyST-NB is the convention of
the scientific Python libraries slipfast's users already read (NumPy, SciPy, xarray): the
docstrings are numpydoc already, and MyST-NB executes the notebook and the gallery at build
time, so every picture on the site is drawn by the code beside it.
"""

from __future__ import annotations

import os
import re
from typing import Any

import matplotlib

import slipfast

matplotlib.use("Agg")
# Progress bars would print into the executed pages.
os.environ.setdefault("TQDM_DISABLE", "1")

project = "slipfast"
author = "the slipfast developers"
copyright = "2026, the slipfast developers"
release = slipfast.__version__
version = release

extensions = [
    "sphinx.ext.autodoc",
    "sphinx.ext.mathjax",
    "sphinx.ext.viewcode",
    "numpydoc",
    "myst_nb",
]

source_suffix = {".md": "myst-nb", ".ipynb": "myst-nb", ".rst": "restructuredtext"}
exclude_patterns = ["_build", "**.ipynb_checkpoints", "make_*.py"]
# Heading anchors the way GitHub makes them, so links into the paper notes work in the
# repository, on this site and in the report of `slipfast reproduce` alike.
myst_heading_anchors = 3
myst_enable_extensions = ["dollarmath", "colon_fence"]

# Execute every notebook and MyST-NB page on each build; a cell that raises fails the build.
nb_execution_mode = "force"
nb_execution_raise_on_error = True
nb_execution_timeout = 600
nb_merge_streams = True

autodoc_member_order = "bysource"
autodoc_typehints = "signature"
numpydoc_show_class_members = False
numpydoc_class_members_toctree = False

html_theme = "pydata_sphinx_theme"
html_title = f"slipfast {release}"
html_static_path: list[str] = []
html_theme_options = {
    "navigation_with_keys": False,
    "show_toc_level": 2,
}


def _literal_bars(app: object, what: str, name: str, obj: object, options: object,
                  lines: list[str]) -> None:  # fmt: skip
    # Docstrings are written for help() as much as for this site: |λ| < 1 means a modulus,
    # not a reStructuredText substitution.
    # A modulus may wrap onto the next line of the docstring.
    text = _BARS.sub(r"\\|\1\\|", "\n".join(lines))
    lines[:] = text.split("\n")


_BARS = re.compile(r"(?<![\\|`])\|([^|\s`](?:[^|`\n]|\n(?!\s*\n))*?(?<=[^|\s`]))\|(?![_|`])")


def setup(app: Any) -> None:
    """Escape moduli in docstrings before numpydoc and docutils read them."""
    app.connect("autodoc-process-docstring", _literal_bars)
