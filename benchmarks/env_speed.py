"""Random-policy environment speed: ticks/s and decisions/s per scenario, one process.

Usage: python benchmarks/env_speed.py [--seconds S] [--only SUBSTRING] [--pettingzoo]

Decision-level stepping (what learners use) is measured by default; with
``--pettingzoo`` the tick-level ``ParallelEnv.step`` dict API is measured too.
Targets (SPEC §9 reference figures × 3 for Box Pushing and Warehouse, × 10 for
Overcooked and Capture Target) are printed next to each figure.
"""

from __future__ import annotations

import argparse
import platform
import random
import time

import twin
from twin.policies import RandomPolicy

# (scenario, options, reference ticks/s, required speed-up)
CASES = [
    ("box-pushing", {"grid": 6}, 55_000, 3),
    ("box-pushing", {"grid": 10}, 55_000, 3),
    ("box-pushing", {"grid": 30}, 55_000, 3),
    ("box-pushing", {"grid": 10, "primitive": True}, 127_000, 3),
    ("capture-target", {}, 8_000, 10),
    ("capture-target", {"primitive": True}, None, None),
    ("overcooked-a", {}, 9_000, 10),
    ("overcooked-b", {}, 9_000, 10),
    ("overcooked-a", {"primitive": True}, None, None),
    ("warehouse-single", {}, 72_000, 3),
    ("warehouse-a", {}, 72_000, 3),
    ("warehouse-b", {}, 72_000, 3),
    ("warehouse-c", {}, 72_000, 3),
    ("warehouse-d", {}, 52_000, 3),
    ("warehouse-e", {}, 52_000, 3),
]


def decision_speed(env, seconds: float) -> tuple[float, float]:
    policy = RandomPolicy(env.domain, seed=0)
    ticks = decisions = 0
    episode = 0
    start = time.perf_counter()
    while time.perf_counter() - start < seconds:
        d = env.reset_decision(episode)
        episode += 1
        while not d.done:
            d = env.step_decision(policy.act(d))
            decisions += 1
        ticks += d.t
    elapsed = time.perf_counter() - start
    return ticks / elapsed, decisions / elapsed


def pettingzoo_speed(env, seconds: float) -> float:
    rng = random.Random(0)
    n_actions = {a: env.action_space(a).n for a in env.possible_agents}
    ticks = 0
    episode = 0
    start = time.perf_counter()
    while time.perf_counter() - start < seconds:
        env.reset(seed=episode)
        episode += 1
        while env.agents:
            env.step({a: rng.randrange(n_actions[a]) for a in env.possible_agents})
            ticks += 1
    return ticks / (time.perf_counter() - start)


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--seconds", type=float, default=3.0, help="wall time per scenario")
    parser.add_argument("--only", default="", help="run only scenarios whose id contains this")
    parser.add_argument("--pettingzoo", action="store_true", help="also time the tick-level dict API")
    args = parser.parse_args()
    print(f"# env_speed on {platform.processor() or platform.machine()}, python {platform.python_version()}, "
          f"{args.seconds:.0f} s per row, one process\n")
    header = "| scenario | options | ticks/s | decisions/s | target ticks/s | met |"
    if args.pettingzoo:
        header += " ParallelEnv.step ticks/s |"
    print(header)
    print("|" + "---|" * (header.count("|") - 1))
    for scenario_id, options, reference, factor in CASES:
        if args.only not in scenario_id:
            continue
        env = twin.make(scenario_id, **options)
        ticks, decisions = decision_speed(env, args.seconds)
        target = reference * factor if reference else None
        met = "—" if target is None else ("yes" if ticks >= target else "no")
        opts = ", ".join(f"{k}={v}" for k, v in options.items()) or "—"
        row = f"| {scenario_id} | {opts} | {ticks:,.0f} | {decisions:,.0f} | {target and f'{target:,}' or '—'} | {met} |"
        if args.pettingzoo:
            row += f" {pettingzoo_speed(env, args.seconds):,.0f} |"
        print(row, flush=True)


if __name__ == "__main__":
    main()
