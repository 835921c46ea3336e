"""Bump detection accuracy on roads with bumps (Lee-thesis Table 8, docs/design.md#road-sensing).

Drives the `bumps` scenario (pave with 3 speed bumps) with the passive damper and classifies
every LiDAR scan with `BumpDetector`: a scan is a true bump scan when a bump's crest lies
inside the preview window, between its second and its second-to-last sample (a crest on the
outermost samples cannot be told from a bump still entering or already leaving, so the
detector does not locate it there; those scans count as bump-free). Accuracy = correctly
classified scans / all scans; a bump is missed when no scan saw it before the front axle reached it.

    python -m tools.bump_detection                 # Table 8 speeds (3, 5, 10 km/h)
    python -m tools.bump_detection --speeds 3 15 40 --episodes 32
"""

from __future__ import annotations

import argparse
from typing import Any

import gymnasium as gym
import numpy as np

import envs  # noqa: F401  (registers the environments)
from envs.core.roads.sensing import BumpDetector

ENV_ID = "chassis/PreviewSuspension-v0"
#: Road driven per episode [m]: room for the scenario's 3 bumps at any speed.
DRIVE = 50.0


def detection_run(
    speed_kmh: float, episodes: int, seed: int, detector: BumpDetector = BumpDetector(), **env_kwargs: Any
) -> dict[str, float]:
    """Scan-level accuracy and missed bumps of `detector` at one speed."""
    duration = min(120.0, DRIVE / (speed_kmh / 3.6))
    env = gym.make_vec(
        ENV_ID,
        num_envs=episodes,
        vectorization_mode="vector_entry_point",
        scenario="bumps",
        speed_kmh=speed_kmh,
        duration=duration,
        **env_kwargs,
    )
    task = env.unwrapped.task
    env.reset(seed=seed)
    command = np.full((episodes, 1), task.previous_action[0, 0])
    centers = 0.5 * (task.bump_start + task.bump_end)  # −inf for absent bumps
    near, far = task.distances[1], task.distances[-2]
    correct = total = 0
    seen_before = np.zeros(centers.shape, dtype=bool)
    last_scan = task.episode.scan_index.copy()
    for _ in range(task.max_steps - 1):
        new = task.episode.scan_index != last_scan
        if new.any() or total == 0:
            rows = np.flatnonzero(new) if total else np.arange(episodes)
            x_scan = task.front_position(rows, (task.episode.scan_index[rows] - 1) * task.scan_period)
            ahead = centers[rows] - x_scan[:, None]
            truth = ((ahead >= near) & (ahead <= far)).any(axis=1)
            found, crest = detector.detect(task.distances, task.scan[rows])
            correct += int(np.sum(found == truth))
            total += rows.size
            hit = found[:, None] & (np.abs(ahead - crest[:, None]) < 0.5) & (ahead > 0)
            seen_before[rows] |= hit
        last_scan = task.episode.scan_index.copy()
        env.step(command)
    passed = np.isfinite(centers) & (centers < task.front_position()[:, None])
    return {
        "speed_kmh": speed_kmh,
        "scans": total,
        "accuracy_pct": 100.0 * correct / total,
        "bumps": int(passed.sum()),
        "missed": int((passed & ~seen_before).sum()),
    }


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--speeds", type=float, nargs="+", default=[3.0, 5.0, 10.0], help="speeds in km/h")
    parser.add_argument("--episodes", type=int, default=16, help="episodes (roads) per speed")
    parser.add_argument("--seed", type=int, default=0, help="first road seed")
    parser.add_argument("--surface", default="pave", help="surface under the bumps")
    args = parser.parse_args()
    print("| speed [km/h] | scans | accuracy [%] | bumps | missed |\n|---|---|---|---|---|")
    for speed in args.speeds:
        r = detection_run(speed, args.episodes, args.seed, surface=args.surface)
        print(f"| {speed:g} | {r['scans']} | {r['accuracy_pct']:.2f} | {r['bumps']} | {r['missed']} |")


if __name__ == "__main__":
    main()
