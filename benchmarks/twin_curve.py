"""Learning curve of one learner trained on the physics twin next to the same learner trained on the abstract scenario.

Usage: python benchmarks/twin_curve.py TWIN_RUN ABSTRACT_RUN [--out PNG] [--every N]

Both arguments are ``twin train`` run directories (``log.csv`` and
``config.json``) of the same learner, preset, hyper-parameters and seed, one
at ``--fidelity physics`` and one abstract; anything else is refused, since
the curves would then not compare the fidelities.  The figure has two panels
of the greedy evaluation return: against training episodes, over the episodes
the twin run reached, and against wall time, over both whole runs (log scale:
the twin is orders of magnitude slower per episode), written to ``--out``
(default ``benchmarks/figures/twin-<scenario>-<learner>.png``).  It prints a
Markdown table of both runs' greedy and training returns at the episode counts
both evaluated, every ``--every`` episodes, for RESULTS.md.
"""

from __future__ import annotations

import argparse
import sys
from dataclasses import dataclass
from pathlib import Path

import matplotlib

matplotlib.use("Agg")

import matplotlib.pyplot as plt  # noqa: E402  (the backend must be chosen first)

sys.path.insert(0, str(Path(__file__).resolve().parent))
from run_log import evaluation_rows  # noqa: E402

# Settings that make two runs the same training problem; evaluation and bookkeeping settings may differ.
SAME_RUN_SETTINGS = ("episodes_per_train", "envs", "epsilon_start", "epsilon_end", "epsilon_decay_episodes",
                     "eval_mode", "collection")


@dataclass
class Curve:
    """A run's evaluations: training episodes, greedy mean discounted return, mean training return over the
    episodes since the previous evaluation (NaN at 0), wall seconds since the start."""

    config: dict
    episodes: list[int]
    returns: list[float]
    train_returns: list[float]
    wall_time: list[float]

    @property
    def fidelity(self) -> str:
        return self.config["scenario"]["fidelity"]

    def row(self, episode: int) -> tuple[float, float, float]:
        """Greedy return, training return and wall time at an evaluated episode count."""
        i = self.episodes.index(episode)
        return self.returns[i], self.train_returns[i], self.wall_time[i]


def load_curve(run: Path) -> Curve:
    """The evaluations in ``run/log.csv`` (rows without an evaluation are training-only rows)."""
    config, rows = evaluation_rows(run, "eval_return")
    episodes = [int(row["episode"]) for row in rows]
    returns = [float(row["eval_return"]) for row in rows]
    train_returns = [float(row["train_return"]) for row in rows]
    wall = [float(row["wall_time"]) for row in rows]
    return Curve(config, episodes, returns, train_returns, wall)


def check_comparable(twin: Curve, abstract: Curve) -> None:
    """Refuse two runs that differ in anything but fidelity (and evaluation or bookkeeping settings)."""
    if twin.fidelity != "physics" or abstract.fidelity != "abstract":
        raise ValueError(f"expected a physics run then an abstract run, got {twin.fidelity} and {abstract.fidelity}")
    facts = {
        "learner": lambda c: c["learner"],
        "preset": lambda c: c["preset"],
        "seed": lambda c: c["seed"],
        "scenario": lambda c: c["scenario"]["id"],
        "scenario options": lambda c: c["scenario"]["options"],
        "hyper-parameters": lambda c: c["hyperparameters"],
        **{name: (lambda c, name=name: c["run"][name]) for name in SAME_RUN_SETTINGS},
    }
    for fact, get in facts.items():
        if get(twin.config) != get(abstract.config):
            raise ValueError(f"the runs differ in {fact}: {get(twin.config)!r} (twin) against "
                             f"{get(abstract.config)!r} (abstract)")


def label(curve: Curve) -> str:
    where = "physics twin" if curve.fidelity == "physics" else "abstract"
    return f"{where} ({curve.config['run']['eval_episodes']} test episodes per point)"


def plot(twin: Curve, abstract: Curve, path: Path) -> Path:
    """Two panels: return against training episodes and against wall time."""
    fig, (by_episode, by_time) = plt.subplots(1, 2, figsize=(11, 4.2), dpi=110)
    for curve in (abstract, twin):
        by_episode.plot(curve.episodes, curve.returns, marker=".", markersize=3, label=label(curve))
        by_time.plot([max(t, 1.0) / 60 for t in curve.wall_time], curve.returns, label=label(curve))
    by_episode.set_xlim(0, twin.episodes[-1] * 1.05 or 1)
    by_episode.set_xlabel("training episodes (up to the twin run's last evaluation)")
    by_time.set_xlabel("wall time (minutes, log scale)")
    by_time.set_xscale("log")
    for ax in (by_episode, by_time):
        ax.set_ylabel("mean discounted return (greedy test episodes)")
        ax.grid(alpha=0.3)
        ax.legend(fontsize="small")
    c = twin.config
    fig.suptitle(f"{c['learner']} on {c['scenario']['id']} (preset {c['preset']}, seed {c['seed']}): "
                 f"trained on the physics twin vs on the abstract scenario")
    fig.tight_layout()
    path.parent.mkdir(parents=True, exist_ok=True)
    fig.savefig(path)
    plt.close(fig)
    return path


def matching_table(twin: Curve, abstract: Curve, every: int) -> str:
    """Markdown rows of both runs' greedy and training returns and wall times at the episodes both evaluated."""
    common = sorted(set(twin.episodes) & set(abstract.episodes))
    shown = [e for e in common if e % every == 0]
    if common and common[-1] not in shown:
        shown.append(common[-1])
    lines = ["| episodes | abstract: greedy return | training return | wall (s) "
             "| twin: greedy return | training return | wall (s) |",
             "|---|---|---|---|---|---|---|"]
    for e in shown:
        cells = [f"{greedy:.1f} | {train:.1f} | {wall:.0f}" for greedy, train, wall in (abstract.row(e), twin.row(e))]
        lines.append(f"| {e} | {cells[0]} | {cells[1]} |")
    return "\n".join(lines)


def main(argv: list[str] | None = None) -> int:
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("twin_run", type=Path, help="run directory trained with --fidelity physics")
    p.add_argument("abstract_run", type=Path, help="run directory trained on the abstract scenario")
    p.add_argument("--out", type=Path, help="PNG path (default benchmarks/figures/twin-<scenario>-<learner>.png)")
    p.add_argument("--every", type=int, default=500, help="table row spacing in episodes (default 500)")
    args = p.parse_args(argv)
    try:
        twin, abstract = load_curve(args.twin_run), load_curve(args.abstract_run)
        check_comparable(twin, abstract)
    except ValueError as exc:
        print(f"twin_curve: {exc}", file=sys.stderr)
        return 2
    out = args.out or (Path(__file__).resolve().parent / "figures"
                       / f"twin-{twin.config['scenario']['id']}-{twin.config['learner']}.png")
    print(f"figure {plot(twin, abstract, out)}")
    print(f"twin: {twin.episodes[-1]} episodes in {twin.wall_time[-1]:.0f} s wall; "
          f"abstract: {abstract.episodes[-1]} episodes in {abstract.wall_time[-1]:.0f} s wall")
    print(matching_table(twin, abstract, args.every))
    return 0


if __name__ == "__main__":
    sys.exit(main())
