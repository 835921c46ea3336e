"""Shared helper of the rgb_array renderers (matplotlib, Agg backend: headless)."""

from __future__ import annotations

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402


def figure_frame(fig: plt.Figure) -> np.ndarray:
    """Lay out and rasterise `fig`, close it, return its pixels (H, W, 3) uint8."""
    fig.tight_layout()
    fig.canvas.draw()
    frame = np.asarray(fig.canvas.buffer_rgba())[..., :3].copy()
    plt.close(fig)
    return frame
