"""Draws docs/images/scaling-atlas.png: an atlas over (k̃, β) computed on a LocalCluster.

Run from the repository root after ``pip install '.[distributed,plot,xarray]'``:
``python docs/make_scaling_figure.py``. The unit hopper of section 4 with the linear spring at
g̃ = 0.2 and v = v0: on the left the number of stable period-1 gaits, on the right the
Lyapunov exponent (3.1) of the orbit from δ = β/2 (10⁴ iterations; white where the orbit
left the map's domain).
"""

from __future__ import annotations

from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt
import numpy as np
from matplotlib.colors import TwoSlopeNorm
from matplotlib.patches import Patch

import slipfast
from slipfast.distributed import local_cluster

OUT = Path(__file__).parent / "images" / "scaling-atlas.png"


def main() -> None:
    """Compute the atlas on a LocalCluster and draw its two panels."""
    unit = slipfast.Hopper.from_groups(k_tilde=10.0, g_tilde=0.2, beta=1.0)
    k = np.geomspace(3.0, 300.0, 160)
    beta = np.linspace(0.8, 1.4, 160)
    with local_cluster(quiet=True, dashboard=False) as client:
        ds = slipfast.atlas(unit, beta=beta, k_tilde=k, v=[1.0], n_max=10_000, client=client)
    ds = ds.isel(v=0)
    fig, (left, right) = plt.subplots(1, 2, figsize=(10, 4), layout="constrained")
    stable = ds.stable.sum("gait")
    mesh = left.pcolormesh(k, beta, stable, cmap="Blues", vmin=0, vmax=2, shading="nearest")
    fig.colorbar(mesh, ax=left, ticks=[0, 1, 2], label="stable period-1 gaits")
    gap = (ds.gap_open.values == 1).astype(float)
    left.contourf(k, beta, gap, levels=[0.5, 1.5], colors="none", hatches=["///"])
    left.contour(k, beta, gap, levels=[0.5], colors="k", linewidths=0.8)
    left.legend(handles=[Patch(facecolor="none", edgecolor="k", hatch="///", label="gap open")],
                loc="lower right")  # fmt: skip
    left.set_title("(a) stable period-1 gaits, and where the gap is open", fontsize=10)
    lam = np.ma.masked_invalid(ds.exponent.values)
    # The superstable line (λ → −∞ where the multiplier passes 0) would wash out the rest.
    norm = TwoSlopeNorm(vcenter=0.0, vmin=-1.5, vmax=max(float(lam.max()), 0.5))
    mesh = right.pcolormesh(k, beta, lam, cmap="RdBu_r", norm=norm, shading="nearest")
    fig.colorbar(mesh, ax=right, label="Lyapunov exponent λ (per stride)", extend="min")
    right.set_title("(b) Lyapunov exponent from δ0 = β/2 (white: the orbit ended)", fontsize=10)
    for ax in (left, right):
        ax.set_xscale("log")
        ax.set_xlabel("k̃ = k η0² / (m v0²)")
        ax.set_ylabel("β (rad)")
    fig.suptitle("Atlas of the linear-spring SLIP at g̃ = 0.2, v̄ = v0 (160 × 160 points)")
    fig.savefig(OUT, dpi=110)
    print(f"wrote {OUT}")


if __name__ == "__main__":
    main()
