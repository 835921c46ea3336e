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


class HumanWindow:
    """A pygame window showing RGB frames, for render_mode="human" (pygame-ce comes with
    highway-env; imported only when a window is opened)."""

    def __init__(self, title: str, size: tuple[int, int]):
        import pygame

        self.pygame = pygame
        pygame.init()
        self.screen = pygame.display.set_mode(size)
        pygame.display.set_caption(title)

    def show(self, frame: np.ndarray) -> None:
        self.pygame.event.pump()
        self.screen.blit(self.pygame.surfarray.make_surface(frame.transpose(1, 0, 2)), (0, 0))
        self.pygame.display.flip()

    def close(self) -> None:
        self.pygame.display.quit()
