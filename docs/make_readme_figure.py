"""Draw the README's picture with slipfast.plot: Figure 8's bifurcation diagrams.

Run after ``pip install '.[plot]'``::

    python docs/make_readme_figure.py
"""

from __future__ import annotations

from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt

import slipfast
from slipfast.plot import bifurcation_diagram

OUT = Path(__file__).parent / "images" / "bifurcation-diagrams.png"


def main() -> None:
    """Both panels of Figure 8, saved as a PNG."""
    fig, (a, b) = plt.subplots(1, 2, figsize=(11, 4.6), layout="constrained")
    linear = slipfast.Hopper(slipfast.LinearSpring(50.0), eta0=1.5, beta=0.8)
    bifurcation_diagram(linear.bifurcation_diagram((6.0, 20.0), progress=False), ax=a, legend=False)
    a.set_title("(a) linear spring, k = 50, β = 0.8", fontsize=10)
    # η0 = 1.25, as in Figures 10 and 11: the caption's 1.5 gives no saddle node at 3.95.
    air = slipfast.Hopper(slipfast.AirSpring(23.0), eta0=1.25, beta=1.25)
    bifurcation_diagram(air.bifurcation_diagram((2.0, 12.0), progress=False), ax=b, legend=False)
    b.set_title("(b) air spring, c = 23, β = 1.25", fontsize=10)
    # Both panels draw the same things: one key below them, hiding neither.
    keys: dict[str, object] = {}
    for ax in (a, b):
        for handle, label in zip(*ax.get_legend_handles_labels(), strict=True):
            keys.setdefault(label, handle)
    fig.legend(list(keys.values()), list(keys), loc="outside lower center", ncols=len(keys))
    fig.suptitle(
        "Figure 8 by slipfast: gaits, their stability, saddle nodes, doublings and the gap"
    )
    OUT.parent.mkdir(parents=True, exist_ok=True)
    fig.savefig(OUT, dpi=100)
    print(f"wrote {OUT}")


if __name__ == "__main__":
    main()
