"""The axes a plot draws on."""

from __future__ import annotations

from typing import Any

from matplotlib.axes import Axes


def axes(ax: Axes | None, **figure: Any) -> Axes:
    """``ax``, or the axes of a new pyplot figure (so that ``plt.show()`` shows it).

    ``figure`` goes to :func:`matplotlib.pyplot.figure` (``figsize=...``).
    """
    if ax is not None:
        return ax
    import matplotlib.pyplot as plt

    return plt.figure(**figure).add_subplot()
