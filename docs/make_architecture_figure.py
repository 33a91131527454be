"""Draws docs/images/architecture.png: the layers of slipfast and the path of two calls.

Run from the repository root: ``python docs/make_architecture_figure.py``.
"""

from __future__ import annotations

import itertools
from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt
from matplotlib.patches import FancyArrowPatch, FancyBboxPatch

OUT = Path(__file__).parent / "images" / "architecture.png"

# (name, modules, colour), top layer first: each uses only the layers below it.
LAYERS = [
    ("Python", "Hopper façade · results · plot · cli · reproduce", "#dbe9f6"),
    ("bindings", "slipfast-py: convert arrays and options, release the GIL", "#e8e8e8"),
    (
        "analysis",
        "fixed_points · arclength · continuation · pitch_gaits · lyapunov · basins",
        "#fde2c8",
    ),
    (
        "maps",
        "return_map (ReturnMap, Family) · point_mass · pitching · gravity_free · exact",
        "#d9f0d3",
    ),
    ("model", "springs and custom laws · hopper · sweep · hybrid · gravity · pitch", "#e5dcf2"),
    (
        "numerics",
        "Gauss–Kronrod quadrature · Dormand–Prince 5(4), 8(5,3) · roots · small",
        "#f7f2c6",
    ),
    ("base", "Status · Error · Executor (rayon, progress, Ctrl-C)", "#f2d7d5"),
]


def main() -> None:
    """Draw the figure into docs/images."""
    fig, ax = plt.subplots(figsize=(10.5, 6.2))
    ax.set_xlim(0, 10.5)
    ax.set_ylim(0, len(LAYERS) + 0.6)
    ax.axis("off")
    height = 0.78
    centre = {}
    for i, (name, modules, colour) in enumerate(LAYERS):
        y = len(LAYERS) - i - 0.5
        centre[name] = y
        ax.add_patch(
            FancyBboxPatch(
                (0.2, y - height / 2),
                7.4,
                height,
                boxstyle="round,pad=0.02,rounding_size=0.08",
                facecolor=colour,
                edgecolor="#555555",
            )
        )
        ax.text(0.4, y + 0.12, name, fontsize=12, fontweight="bold", va="center")
        ax.text(0.4, y - 0.18, modules, fontsize=8.5, va="center", color="#333333")
    # Two calls, top to bottom: where each goes.
    paths = [
        (
            8.3,
            "return_map",
            ["Python", "bindings", "maps", "model", "numerics", "base"],
            "#1f77b4",
        ),
        (
            9.6,
            "bifurcation_diagram",
            ["Python", "bindings", "analysis", "maps", "model", "numerics", "base"],
            "#d62728",
        ),
    ]
    for x, label, stops, colour in paths:
        ax.text(x, len(LAYERS) + 0.25, label, ha="center", fontsize=8.5, color=colour)
        for a, b in itertools.pairwise(stops):
            ax.add_patch(
                FancyArrowPatch(
                    (x, centre[a] - 0.05),
                    (x, centre[b] + 0.05),
                    arrowstyle="-|>",
                    mutation_scale=12,
                    color=colour,
                    linewidth=1.6,
                )
            )
        for s in stops:
            ax.plot([x], [centre[s]], "o", color=colour, markersize=5)
    ax.set_title("slipfast: layers (each uses only those below) and the path of two calls")
    fig.tight_layout()
    OUT.parent.mkdir(exist_ok=True)
    fig.savefig(OUT, dpi=110)
    print(OUT)


if __name__ == "__main__":
    main()
