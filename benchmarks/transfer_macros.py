"""Which macro-actions make a learned policy's transfer gap: its macro-actions on the abstract scenario and the twin.

Usage: python benchmarks/transfer_macros.py CHECKPOINT [CHECKPOINT ...] [--episodes N] [--seed S]

Each checkpoint's greedy policy plays the same N seeds as ``benchmarks/transfer.py``
on the scenario it was trained on and on its physics twin.  Per macro-action
family (``Go-Tool``, ``Pass-to-M``, ``Search-Tool``, ...) the table gives how
often the policy ran it per episode, its mean duration in ticks and its success
rate on each fidelity — the same statistics ``twin calibrate`` records for the
scripted team, but for the macro-actions this policy actually chooses, so a
gap can be traced to the macro-actions whose timing or outcome changed.
"""

from __future__ import annotations

import argparse
import re
import statistics
import sys
from collections import Counter
from pathlib import Path

import numpy as np
import torch
from tqdm import tqdm

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))

from learners.runner import episode_seed, load_policy  # noqa: E402
from twin.calibration import MacroStats, family  # noqa: E402
from twin.core import RUNNING, SUCCEEDED  # noqa: E402

TRANSFER_STREAM = 3   # the seeds benchmarks/transfer.py evaluates on


def macro_stats(env, controller, seeds: list[int], label: str,
                reasons: Counter) -> tuple[dict[str, MacroStats], list[float]]:
    """Greedy episodes, one per seed: every finished macro-action by family, and the episodes' returns.

    On the twin, each failure's controller reason (numbers blanked, so alike ones group) is counted in ``reasons``.
    """
    stats: dict[str, MacroStats] = {}
    returns = []
    on_twin = env.fidelity == "physics"
    memory = controller.initial_memory(1)
    rng = np.random.default_rng(0)
    for seed in tqdm(seeds, desc=label, leave=False):
        decision = env.reset_decision(seed)
        controller.reset(memory, 0)
        while not decision.done:
            actions = controller.act(memory, [0], [decision], "greedy", 0.0, rng)[0]
            decision = env.step_decision(actions.tolist())
            for i, ready in enumerate(decision.ready):
                if ready and decision.status[i] != RUNNING:
                    name = family(env.domain.action_names[i][decision.macro[i]])
                    entry = stats.setdefault(name, MacroStats())
                    entry.durations.append(decision.agent_duration[i])
                    entry.successes += decision.status[i] == SUCCEEDED
                    if decision.status[i] != SUCCEEDED and on_twin:   # the team is rebuilt on every reset
                        reasons[(name, re.sub(r"-?\d+(\.\d+)?", "#", env.domain.team.reason(i)))] += 1
        returns.append(env.engine.episode_return)
    return stats, returns


def cells(entry: MacroStats | None, episodes: int) -> str:
    if entry is None:
        return "— | — | —"
    return f"{entry.count / episodes:.1f} | {statistics.fmean(entry.durations):.1f} | {entry.success_rate:.2f}"


def main() -> None:
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("checkpoints", nargs="+", type=Path)
    p.add_argument("--episodes", type=int, default=20)
    p.add_argument("--seed", type=int, default=0)
    args = p.parse_args()
    torch.set_num_threads(1)
    seeds = [episode_seed(args.seed, TRANSFER_STREAM, j) for j in range(args.episodes)]
    for ckpt in args.checkpoints:
        policy = load_policy(ckpt, fidelity="physics")
        reasons: Counter = Counter()
        abstract, abstract_returns = macro_stats(policy.make_trained_env(), policy.controller, seeds, "abstract",
                                                 Counter())
        physics, physics_returns = macro_stats(policy.make_env(), policy.controller, seeds, "physics", reasons)
        print(f"\n{ckpt}: {policy.learner}, {policy.episodes} training episodes on {policy.trained_on['id']} "
              f"{policy.trained_on.get('options') or ''}; {args.episodes} greedy episodes, return "
              f"{statistics.fmean(abstract_returns):.1f} abstract, {statistics.fmean(physics_returns):.1f} twin")
        print("| macro-action | per episode, abstract | mean ticks, abstract | success, abstract "
              "| per episode, twin | mean ticks, twin | success, twin |")
        print("|---|---|---|---|---|---|---|")
        for name in sorted(set(abstract) | set(physics)):
            print(f"| {name} | {cells(abstract.get(name), args.episodes)} | {cells(physics.get(name), args.episodes)} |",
                  flush=True)
        print("\ntwin failures per episode, by controller reason:")
        for (name, reason), count in reasons.most_common(8):
            print(f"  {count / args.episodes:6.1f}  {name}: {reason or '(no reason given)'}")


if __name__ == "__main__":
    main()
