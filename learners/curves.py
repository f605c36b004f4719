"""Learning-curve figures like the thesis's: evaluation return against training episodes, per learner the
mean over seeds with a band of ± one standard error, the random policy as a dashed line."""

from __future__ import annotations

import math
from pathlib import Path

import matplotlib

matplotlib.use("Agg")

import matplotlib.pyplot as plt  # noqa: E402  (the backend must be chosen first)
import numpy as np  # noqa: E402


def mean_and_se(seeds: list[tuple[list[int], list[float]]]) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Episodes evaluated in every seed, and the mean and standard error of the returns there."""
    common = sorted(set.intersection(*(set(episodes) for episodes, _ in seeds)))
    table = np.array([[dict(zip(episodes, returns))[e] for e in common] for episodes, returns in seeds])
    se = table.std(axis=0, ddof=1) / math.sqrt(len(seeds)) if len(seeds) > 1 else np.zeros(len(common))
    return np.array(common), table.mean(axis=0), se


def plot_learning_curves(path: Path, title: str, curves: dict[str, list[tuple[list[int], list[float]]]],
                         random_return: float | None = None) -> Path:
    """Write one PNG: a line and ± s.e. band per learner (its seeds' (episodes, returns) histories)."""
    fig, ax = plt.subplots(figsize=(6.4, 4.2), dpi=110)
    for learner, seeds in curves.items():
        episodes, mean, se = mean_and_se(seeds)
        (line,) = ax.plot(episodes, mean, label=f"{learner} ({len(seeds)} seed{'s' if len(seeds) > 1 else ''})")
        ax.fill_between(episodes, mean - se, mean + se, color=line.get_color(), alpha=0.25, linewidth=0)
    if random_return is not None:
        ax.axhline(random_return, color="grey", linestyle="--", linewidth=1, label="random policy")
    ax.set_title(title)
    ax.set_xlabel("training episodes")
    ax.set_ylabel("mean discounted return (test episodes)")
    ax.grid(alpha=0.3)
    ax.legend(fontsize="small")
    fig.tight_layout()
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    fig.savefig(path)
    plt.close(fig)
    return path
