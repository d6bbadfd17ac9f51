"""Quick pictures of a results file: particles as discs coloured by material or speed,
with fixed bounds over all frames."""

from __future__ import annotations

import numpy as np


def preview_png(results_path: str, png_path: str, frames: int = 6, color: str = "material") -> str:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    from .output import read_results

    res = read_results(results_path)
    picks = np.unique(np.linspace(0, res.num_frames - 1, frames).round().astype(int))
    lo = np.full(res.dim, np.inf)
    hi = np.full(res.dim, -np.inf)
    for k in picks:
        x = res.frame(k)["positions"]
        lo, hi = np.minimum(lo, x.min(0)), np.maximum(hi, x.max(0))
    spacing = float(res.attributes.get("spacing", 0.01))
    fig, axes = plt.subplots(1, len(picks), figsize=(3.2 * len(picks), 2.6), squeeze=False)
    for ax, k in zip(axes[0], picks):
        f = res.frame(k)
        x = f["positions"]
        if color == "speed" and "velocity" in f:
            c, cmap = np.linalg.norm(f["velocity"], axis=1), "viridis"
        else:
            c, cmap = f.get("material", np.zeros(len(x))), "coolwarm"
        # Marker area in points² so that discs are about one spacing wide.
        ax.set_xlim(lo[0] - spacing, hi[0] + spacing)
        ax.set_ylim(lo[-1] - spacing, hi[-1] + spacing)
        ax.set_aspect("equal")
        fig.canvas.draw()
        px = ax.transData.transform([[0, 0], [spacing, 0]])
        size = max(0.5, (px[1, 0] - px[0, 0]) * 72 / fig.dpi) ** 2
        ax.scatter(x[:, 0], x[:, -1], c=c, s=size, cmap=cmap, linewidths=0)
        ax.set_title(f"t = {res.times[k]:.2f} s", fontsize=9)
        ax.tick_params(labelsize=7)
    fig.tight_layout()
    fig.savefig(png_path, dpi=120)
    plt.close(fig)
    return png_path
