"""Pictures of the paper's figure types, drawn with matplotlib.

Importing this module imports matplotlib (``pip install 'slipfast[plot]'``); ``import slipfast``
alone does not. Every function takes ``ax=None`` (a new figure's axes when None) and returns
the Axes it drew on, so that pictures compose and can be restyled. A new figure has
constrained layout, so that a plain ``savefig`` cuts no label. A legend goes where it hides
none of what the axes show, or else outside them on the right (a new figure widens for it);
it is placed for the limits at the time of the call. The conventions are the paper's: stable
branches solid and unstable dashed, the gap cross-hatched, stance dash-dotted and flight
solid. Axes are labelled in the hopper's units: SI, or for a nondimensional hopper
(``Hopper.from_groups``) lengths in η0, speeds in v0 and times in t0 = η0/v0.

- :mod:`~slipfast.plot.maps`: :func:`sweep_angle` and :func:`stumble_condition` (Figure 3),
  :func:`return_map` (Figures 6, 7, 10, 11);
- :mod:`~slipfast.plot.analysis`: :func:`bifurcation_diagram` (Figures 8, 13),
  :func:`lyapunov` (Figure 12), :func:`orbit_diagram`, :func:`basins` (Figure 13),
  :func:`sheet` (Figures 14, 15);
- :mod:`~slipfast.plot.motion`: :func:`trajectory` (Figures 4, 5, 6, 10), :func:`pitch`
  (Figure 5), :func:`phase_portrait` (Figure 2).
"""

from __future__ import annotations

from slipfast.plot.analysis import basins, bifurcation_diagram, lyapunov, orbit_diagram, sheet
from slipfast.plot.maps import return_map, stumble_condition, sweep_angle
from slipfast.plot.motion import phase_portrait, pitch, trajectory

__all__ = [
    "basins",
    "bifurcation_diagram",
    "lyapunov",
    "orbit_diagram",
    "phase_portrait",
    "pitch",
    "return_map",
    "sheet",
    "stumble_condition",
    "sweep_angle",
    "trajectory",
]
