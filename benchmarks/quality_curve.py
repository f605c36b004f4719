"""A quality run's learning curve against a published return: milestones for RESULTS.md and a PNG.

Usage: python benchmarks/quality_curve.py RUN --target R [--reference R [--reference-label TEXT]] [--every N] [--out PNG]

RUN is a ``twin train`` run directory (``log.csv``, ``config.json``), finished
or still running.  SPEC §9's quality target is a fraction of a published
policy's *undiscounted* return, so the curve is the greedy evaluation's
undiscounted mean (10 episodes every 100).  Prints a Markdown table of the
first evaluation at or after every ``--every`` episodes (return, share of
``--target``, wall time), then the best evaluation, the last one, and how many
evaluations reached 95 % of the target; the figure (default
``benchmarks/figures/quality-<scenario>-<learner>-seed<S>.png``) shows the
curve with the target and, if given, a reference return (e.g. the scripted
team's) as horizontal lines.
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

QUALITY_SHARE = 0.95  # SPEC §9: "reaches ≥ 95 % of the published policy's return"


@dataclass
class Evaluations:
    """A run's greedy evaluations: training episodes, undiscounted mean return, wall seconds."""

    config: dict
    episodes: list[int]
    returns: list[float]
    wall_time: list[float]

    def first_at_or_after(self, episode: int) -> int | None:
        """Index of the first evaluation at or after ``episode`` training episodes, if the run got there."""
        return next((i for i, e in enumerate(self.episodes) if e >= episode), None)


def load_evaluations(run: Path) -> Evaluations:
    """The evaluation rows of ``run/log.csv`` (rows without one are training-only rows)."""
    config, rows = evaluation_rows(run, "eval_return_undiscounted")
    episodes = [int(row["episode"]) for row in rows]
    returns = [float(row["eval_return_undiscounted"]) for row in rows]
    wall = [float(row["wall_time"]) for row in rows]
    return Evaluations(config, episodes, returns, wall)


def milestone_table(ev: Evaluations, target: float, every: int) -> str:
    """Markdown rows: episodes, greedy return, share of the target, wall time, at each milestone reached."""
    lines = ["| episodes | greedy return | of target | wall time (s) |", "|---|---|---|---|"]
    for milestone in range(every, ev.episodes[-1] + 1, every):
        i = ev.first_at_or_after(milestone)
        if i is not None:
            lines.append(f"| {ev.episodes[i]:,} | {ev.returns[i]:.1f} | {ev.returns[i] / target:.1%} "
                         f"| {ev.wall_time[i]:.0f} |")
    return "\n".join(lines)


def summary(ev: Evaluations, target: float) -> str:
    """Best, last and the number of evaluations at or above the quality share of the target."""
    best = max(range(len(ev.returns)), key=ev.returns.__getitem__)
    reached = sum(r >= QUALITY_SHARE * target for r in ev.returns)
    return (f"best {ev.returns[best]:.1f} ({ev.returns[best] / target:.1%}) at {ev.episodes[best]:,} episodes; "
            f"last {ev.returns[-1]:.1f} ({ev.returns[-1] / target:.1%}) at {ev.episodes[-1]:,}; "
            f"{reached} of {len(ev.returns)} evaluations ≥ {QUALITY_SHARE:.0%} of {target:g}")


def plot(ev: Evaluations, target: float, reference: float | None, reference_label: str, out: Path) -> None:
    """The greedy curve with the target (and the reference) as horizontal lines."""
    fig, ax = plt.subplots(figsize=(7, 4))
    ax.plot(ev.episodes, ev.returns, lw=0.8, label="greedy evaluation (10 episodes)")
    ax.axhline(target, color="k", ls="--", lw=0.8, label=f"published {target:g}")
    ax.axhline(QUALITY_SHARE * target, color="gray", ls=":", lw=0.8, label=f"{QUALITY_SHARE:.0%} of published")
    if reference is not None:
        ax.axhline(reference, color="tab:green", ls="-.", lw=0.8, label=f"{reference_label} {reference:g}")
    scenario, learner = ev.config["scenario"]["id"], ev.config["learner"]
    ax.set(xlabel="training episodes", ylabel="undiscounted return",
           title=f"{learner} on {scenario}, seed {ev.config['seed']}")
    ax.legend(loc="lower right", fontsize=8)
    fig.tight_layout()
    out.parent.mkdir(parents=True, exist_ok=True)
    fig.savefig(out, dpi=110)
    plt.close(fig)


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("run", type=Path)
    parser.add_argument("--target", type=float, required=True, help="published undiscounted return")
    parser.add_argument("--reference", type=float, help="another return to draw, e.g. the scripted team's")
    parser.add_argument("--reference-label", default="reference", help="legend text of --reference")
    parser.add_argument("--every", type=int, default=10_000, help="milestone spacing in episodes")
    parser.add_argument("--out", type=Path)
    args = parser.parse_args(argv)
    if args.target <= 0 or args.every <= 0:
        parser.error("--target and --every must be positive")
    try:
        ev = load_evaluations(args.run)
    except ValueError as exc:
        print(f"error: {exc}", file=sys.stderr)
        return 2
    out = args.out or Path("benchmarks/figures") / (
        f"quality-{ev.config['scenario']['id']}-{ev.config['learner']}-seed{ev.config['seed']}.png")
    print(milestone_table(ev, args.target, args.every))
    print()
    print(summary(ev, args.target))
    plot(ev, args.target, args.reference, args.reference_label, out)
    print(f"figure {out}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
