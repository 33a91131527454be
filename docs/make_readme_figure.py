"""Draw the README's picture: Figure 3's sweep angles and return maps of its hopper (Figure 6's).

Run after installing slipfast and matplotlib::

    python docs/make_readme_figure.py
"""

from __future__ import annotations

import math
from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt
import numpy as np

import slipfast
from slipfast import Status

OUT = Path(__file__).parent / "images" / "gravity-free-map.png"


def main() -> None:
    """Draw both panels and save the PNG."""
    beta = 1.25
    hopper = slipfast.Hopper(slipfast.LinearSpring(100.0), m=1.0, eta0=1.5, beta=beta)
    lo, hi = hopper.touchdown_range
    delta = np.linspace(lo, hi, 4001)
    fig, (ax1, ax2) = plt.subplots(1, 2, figsize=(10, 4.2), constrained_layout=True)
    colors = plt.cm.viridis(np.linspace(0.0, 0.85, 4))
    for v, c in zip([1.75, 3.5, 5.0, 6.0], colors, strict=True):
        ax1.plot(delta, hopper.sweep_angle(v, delta), color=c, label=f"v̄ = {v}")
    ax1.axhline(math.pi - 2 * beta, color="k", ls=":", lw=1, label="π − 2β (fixed points)")
    ax1.axhline(math.pi / 2 - beta, color="k", ls="--", lw=1, label="π/2 − β")
    ax1.set(
        xlabel="touchdown angle δ (rad)",
        ylabel="sweep angle Δψ (rad)",
        title="Sweep angle Δψ (2.10), Figure 3\n(v̄ = 1.75, 3.5, 5, 6: cases a–d)",
    )
    ax1.legend(fontsize=8)

    d = np.linspace(-0.3, 1.2, 3001)
    speeds = [4.2, 4.6, 5.0, 5.6, 6.0]
    for i, (v, c) in enumerate(zip(speeds, plt.cm.plasma(np.linspace(0, 0.85, 5)), strict=True)):
        res = hopper.return_map(v, d)
        ax2.plot(d, res.delta, color=c, label=f"v̄ = {v}")
        stumble = res.status == Status.STUMBLE
        if stumble.any():
            y = -0.34 + 0.05 * i
            ax2.plot(d[stumble], np.full(stumble.sum(), y), color=c, lw=3, solid_capstyle="butt")
    ax2.plot(d, d, color="k", lw=0.8, label=r"$\delta_{n+1} = \delta_n$")
    ax2.set(
        xlabel=r"$\delta_n$ (rad)",
        ylabel=r"$\delta_{n+1}$ (rad)",
        ylim=(-0.38, 1.6),
        title="Return map P₂ (2.20) of Figure 6's hopper\n(bars: the gap, where the hopper stumbles)",
    )
    ax2.legend(fontsize=8, loc="upper left")
    fig.suptitle("slipfast: k = 100, m = 1, η0 = 1.5, β = 1.25, gravity-free stance (section 2.1)")
    OUT.parent.mkdir(parents=True, exist_ok=True)
    fig.savefig(OUT, dpi=110)
    print(f"wrote {OUT}")


if __name__ == "__main__":
    main()
