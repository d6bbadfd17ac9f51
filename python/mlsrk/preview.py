"""Quick picture of a results file: a strip of a few frames side by side, drawn by
mlsrk.render (2D and 3D; fixed camera, bounds and colour range over the strip)."""

from __future__ import annotations

import numpy as np


def preview_png(results_path: str, png_path: str, frames: int = 6, color: str = "material",
                width: int = 360) -> str:
    """Writes `frames` evenly spaced frames of the run as one PNG strip; returns its path."""
    from PIL import Image

    from .output import read_results
    from .render import Renderer

    res = read_results(results_path)
    picks = np.unique(np.linspace(0, res.num_frames - 1, frames).round().astype(int)).tolist()
    r = Renderer(res, color=color, width=width, frames=picks)
    try:
        images = [r.draw(k) for k in picks]
    finally:
        r.close()
    Image.fromarray(np.concatenate(images, axis=1)).save(png_path, optimize=True)
    return png_path
