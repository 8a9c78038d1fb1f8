"""matplotlib set up so that a figure's PNG bytes are the same on every machine.

The Agg backend with matplotlib's built-in default style (no matplotlibrc of
the user or of the current folder takes part), its bundled DejaVu Sans, a
fixed resolution, and our own encoder (:mod:`derive.reports.png`) instead of
Pillow and the system's zlib.  matplotlib's version is pinned in
pyproject.toml because its rasteriser decides the pixels.
"""

from __future__ import annotations

import numpy as np

from derive.reports.png import encode

DPI = 100

RC = {"font.family": ["DejaVu Sans"],  # bundled with matplotlib: no system font can take its place
      "font.size": 9, "axes.grid": True, "grid.alpha": 0.3, "figure.dpi": DPI, "savefig.dpi": DPI,
      "path.simplify": False}


def pinned_pyplot():
    """pyplot on Agg with matplotlib's built-in defaults and RC."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    plt.style.use("default")  # the built-in style: no matplotlibrc of this machine or folder takes part
    plt.rcParams.update(RC)
    return plt


def figure_png(fig) -> bytes:
    """The figure rendered by Agg, encoded by derive.reports.png (bytes independent of Pillow and zlib)."""
    fig.canvas.draw()
    pixels = np.asarray(fig.canvas.buffer_rgba()).copy()
    fig.clf()
    return encode(pixels)


