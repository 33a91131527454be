"""Pictures of the paper's figure types, drawn with matplotlib.

Importing this module imports matplotlib (``pip install 'slipfast[plot]'``); ``import slipfast``
alone does not. Every function takes ``ax=None`` (a new figure's axes when None) and returns
the Axes it drew on, so that pictures compose and can be restyled. The conventions are the
paper's: stable branches solid and unstable dashed, the gap cross-hatched, stance dash-dotted
and flight solid.
"""

from __future__ import annotations

__all__: list[str] = []
