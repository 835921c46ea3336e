"""Scoreboard plots (thesis Fig. 65–70 style): speeds, slip ratio and torque over time."""

from __future__ import annotations

from pathlib import Path
from typing import Any

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

AXLE_NAMES = ("front", "rear")


def _axle_labels(n_axles: int) -> tuple[str, ...]:
    return AXLE_NAMES if n_axles == 2 else ("driven",)


def plot_controller(score: Any, episode: int, path: Path) -> None:
    """Vehicle and wheel speed, slip ratio, motor torque of one episode."""
    traces = score.result.traces
    time = traces["time"][:, episode]
    labels = _axle_labels(traces["wheel_speed"].shape[2])
    fig, axes = plt.subplots(3, 1, figsize=(7.5, 7.0), sharex=True)
    axes[0].plot(time, traces["speed"][:, episode], "k", label="vehicle V")
    for j, label in enumerate(labels):
        axes[0].plot(time, traces["wheel_speed"][:, episode, j], label=f"wheel r·ω ({label})")
        axes[1].plot(time, traces["slip"][:, episode, j], label=label)
        axes[2].plot(time, traces["motor_torque"][:, episode, j], label=label)
    axes[0].set_ylabel("speed [m/s]")
    axes[1].set_ylabel("slip ratio λ [-]")
    axes[2].set_ylabel("motor torque [N m]")
    axes[2].set_xlabel("time [s]")
    for ax in axes:
        ax.grid(alpha=0.3)
        ax.legend(fontsize=8, loc="best")
    fig.suptitle(f"{score.controller} — episode {episode}")
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)


def plot_comparison(board: Any, episode: int, path: Path) -> None:
    """Vehicle speed and front-axle slip of every controller on the same episode."""
    fig, axes = plt.subplots(2, 1, figsize=(7.5, 5.5), sharex=True)
    for score in board.scores:
        traces = score.result.traces
        axes[0].plot(traces["time"][:, episode], traces["speed"][:, episode], label=score.controller)
        axes[1].plot(traces["time"][:, episode], traces["slip"][:, episode, 0], label=score.controller)
    axes[0].set_ylabel("vehicle speed [m/s]")
    axes[1].set_ylabel("slip ratio, first driven axle")
    axes[1].set_xlabel("time [s]")
    for ax in axes:
        ax.grid(alpha=0.3)
        ax.legend(fontsize=8)
    fig.suptitle(f"{board.env_id} — episode {episode} (seed {board.seed + episode})")
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)


def plot_summary(board: Any, path: Path) -> None:
    """Mean of the first metric per controller, with the physical limit as a line."""
    metric = board.metric_names[0]
    names = [s.controller for s in board.scores]
    means = [np.nanmean(s.result.metrics[metric]) for s in board.scores]
    stds = [np.nanstd(s.result.metrics[metric]) for s in board.scores]
    fig, ax = plt.subplots(figsize=(7.0, 3.8))
    ax.bar(names, means, yerr=stds, capsize=4, color="tab:blue", alpha=0.8)
    oracle = "oracle_" + metric
    if board.scores and oracle in board.scores[0].result.metrics:
        ax.axhline(np.nanmean(board.scores[0].result.metrics[oracle]), color="k", ls="--", label="physical limit")
        ax.legend()
    ax.set_ylabel(metric)
    ax.grid(axis="y", alpha=0.3)
    ax.set_title(f"{board.env_id}: {metric}, mean ± std over {board.episodes} episodes")
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)


def plot_scoreboard(board: Any, folder: Path, episode: int = 0) -> None:
    if not board.scores or not board.scores[0].result.traces:
        return
    plot_summary(board, folder / "summary.png")
    plot_comparison(board, episode, folder / f"compare_episode{episode}.png")
    for score in board.scores:
        plot_controller(score, episode, folder / f"{score.controller}_episode{episode}.png")
