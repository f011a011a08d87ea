"""Training-curve plots of the RL baselines (matplotlib, Agg backend, PNG files)."""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from pathlib import Path

import numpy as np

__all__ = ["plot_curves", "smoothed_success"]


def smoothed_success(
    curve: Sequence[Mapping[str, float]], grid: np.ndarray, window: int = 50, min_episodes: int = 10
) -> np.ndarray:
    """Success rate of the last ``window`` episodes, read at each timestep of ``grid``.

    Args:
        curve: Rows with ``timestep`` (when the episode ended) and ``success`` (0/1).
        grid: Timesteps to read the rate at.
        window: Episodes in the moving average.
        min_episodes: Episodes that must have ended before a rate is given (with parallel
            envs the first episodes to end are the short ones, i.e. successes).

    Returns:
        ``[len(grid)]``; ``nan`` before ``min(min_episodes, window)`` episodes have ended.
    """
    if not curve:
        return np.full(len(grid), np.nan)
    steps = np.array([row["timestep"] for row in curve], float)
    success = np.array([row["success"] for row in curve], float)
    cumulative = np.concatenate([[0.0], np.cumsum(success)])
    out = np.full(len(grid), np.nan)
    for i, t in enumerate(grid):
        done = int(np.searchsorted(steps, t, side="right"))
        if done >= min(min_episodes, window):
            first = max(done - window, 0)
            out[i] = (cumulative[done] - cumulative[first]) / (done - first)
    return out


def plot_curves(
    curves: Mapping[str, Sequence[Sequence[Mapping[str, float]]]],
    path: Path,
    title: str,
    window: int = 50,
) -> Path:
    """One line per agent (mean over seeds, band: min-max over seeds) of the training success.

    Args:
        curves: Agent name -> one curve per seed (rows of ``curve.csv``).
        path: The PNG to write.
        title: Figure title.
        window: Episodes in the moving average.

    Returns:
        ``path``.
    """
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, ax = plt.subplots(figsize=(6.4, 4.0), dpi=100)
    for agent, runs in curves.items():
        last = max((row["timestep"] for run in runs for row in run), default=0)
        if not last:
            continue
        grid = np.linspace(0, last, 100)
        rates = np.vstack([smoothed_success(run, grid, window) for run in runs])
        valid = ~np.all(np.isnan(rates), axis=0)
        if not valid.any():
            continue
        mean = np.nanmean(rates[:, valid], axis=0)
        low, high = np.nanmin(rates[:, valid], axis=0), np.nanmax(rates[:, valid], axis=0)
        (line,) = ax.plot(grid[valid], mean, label=f"{agent} ({len(runs)} seeds)")
        ax.fill_between(grid[valid], low, high, color=line.get_color(), alpha=0.2)
    ax.set_xlabel("environment steps")
    ax.set_ylabel(f"training success (last {window} episodes)")
    ax.set_ylim(-0.02, 1.02)
    ax.set_title(title)
    ax.grid(alpha=0.3)
    ax.legend(loc="lower right", fontsize="small")
    fig.tight_layout()
    path.parent.mkdir(parents=True, exist_ok=True)
    fig.savefig(path)
    plt.close(fig)
    return path
