"""A checkpoint scored the reference's way beside ours: how much the evaluation protocol alone moves a figure.

Usage: python benchmarks/reference_evaluation.py CHECKPOINT [--envs 4] [--episodes 10] [--repeats 50] [--seed 0]

MacroMARL's evaluation (``algs/pg_based/mac_iaicc_V.py`` ``learn`` →
``EnvsRunner.run(n_epis=eval_num_epi, test_mode=True)``) samples the policy
without ε on its ``n_env`` lockstep environments, restarts each one as its
episode ends, and averages the last ``eval_num_epi`` episodes to finish by the
tick the ``eval_num_epi``-th one does — the first-finished rule of its training
batches, so short episodes are over-represented.  Ours runs ``eval_episodes``
fixed seeds each to its end, greedy or sampled.  Each repeat draws new episode
seeds; the printed figures are means over repeats of the 10-episode mean, with
the standard error, and the mean episode length in ticks.
"""

from __future__ import annotations

import argparse
import statistics
import sys
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parent.parent))
from learners.collection import run_first_finished  # noqa: E402
from learners.runner import load_policy, run_episodes  # noqa: E402
from learners.sources import PythonSlots  # noqa: E402


def _summary(name: str, batches: list[list]) -> str:
    means = [statistics.mean(e.ret for e in batch) for batch in batches]
    ticks = statistics.mean(int(e.tick[-1]) for batch in batches for e in batch)
    se = statistics.stdev(means) / len(means) ** 0.5 if len(means) > 1 else float("nan")
    return f"| {name} | {statistics.mean(means):.2f} ± {se:.2f} | {ticks:.1f} |"


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("checkpoint")
    parser.add_argument("--envs", type=int, default=4, help="the reference's --n_env (lockstep environments)")
    parser.add_argument("--episodes", type=int, default=10, help="the reference's --eval_num_epi")
    parser.add_argument("--repeats", type=int, default=50)
    parser.add_argument("--seed", type=int, default=0)
    args = parser.parse_args()

    policy = load_policy(args.checkpoint)
    slots = PythonSlots([policy.make_env() for _ in range(args.envs)])
    rng = np.random.default_rng(args.seed)
    seeds = iter(range(10**9))
    protocols = {"reference: sampled, first to finish on the lockstep envs": [],
                 "ours: sampled, every episode to its end": [],
                 "ours: greedy, every episode to its end": []}
    for _ in range(args.repeats):
        first, _started = run_first_finished(slots, policy.controller, args.episodes, lambda k: next(seeds),
                                             "sample", 0.0, rng)
        protocols["reference: sampled, first to finish on the lockstep envs"].append(first)
        fixed = [next(seeds) for _ in range(args.episodes)]
        for mode, name in (("sample", "ours: sampled, every episode to its end"),
                           ("greedy", "ours: greedy, every episode to its end")):
            protocols[name].append(run_episodes(slots, policy.controller, fixed, mode, 0.0, rng))
    print(f"{args.checkpoint} ({policy.episodes} training episodes): {args.repeats} repeats of "
          f"{args.episodes} episodes, {args.envs} environments")
    print("| evaluation | mean undiscounted return ± s.e. | mean episode length (ticks) |")
    print("|---|---|---|")
    for name, batches in protocols.items():
        print(_summary(name, batches))
    return 0


if __name__ == "__main__":
    sys.exit(main())
