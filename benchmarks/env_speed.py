"""Random-policy environment speed: ticks/s and decisions/s per scenario, one process.

Usage: python benchmarks/env_speed.py [--seconds S] [--only SUBSTRING] [--pettingzoo] [--vector B]

Decision-level stepping (what learners use) is measured by default, on one
Python environment and, for the scenarios with a compiled kernel, on a
``twin.make_vector`` batch of B environments (default 1024, auto-reset, the
random actions drawn in numpy per batch; ``--vector 0`` skips it).  With
``--pettingzoo`` the tick-level ``ParallelEnv.step`` dict API is measured too.
Targets (SPEC §9 reference figures × 3 for Box Pushing and Warehouse, × 10 for
Overcooked and Capture Target) are printed next to each figure.
"""

from __future__ import annotations

import argparse
import os
import platform
import random
import time

import numpy as np

import twin
from twin.kernels import SUPPORTED
from twin.policies import RandomPolicy
from twin.registry import entry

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


def vector_speed(scenario_id: str, options: dict, num_envs: int, seconds: float) -> tuple[float, float]:
    """Ticks/s and decisions/s of a batch stepped with uniform random actions (kernels compiled first)."""
    vec = twin.make_vector(scenario_id, num_envs=num_envs, auto_reset=True, **options)
    rng = np.random.default_rng(0)
    shape = (num_envs, len(vec.agents))
    vec.reset()
    vec.step_decision(rng.integers(0, vec.action_counts, size=shape))
    ticks = decisions = 0
    start = time.perf_counter()
    while time.perf_counter() - start < seconds:
        batch = vec.step_decision(rng.integers(0, vec.action_counts, size=shape))
        ticks += int(batch.joint_duration.sum())
        decisions += int(np.count_nonzero(batch.joint_duration))  # envs reset on this call advanced no tick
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
    parser.add_argument("--vector", type=int, default=1024, metavar="B",
                        help="also time twin.make_vector with B environments (0: skip)")
    args = parser.parse_args()
    print(f"# env_speed on {platform.processor() or platform.machine()}, python {platform.python_version()}, "
          f"{args.seconds:.0f} s per row, one process, load average {os.getloadavg()[0]:.1f} at the start\n")
    header = "| scenario | options | ticks/s | decisions/s | target ticks/s | met |"
    if args.vector:
        header += f" vector B={args.vector} ticks/s | vector decisions/s | vector met |"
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
        if args.vector:
            if entry(scenario_id).scenario.domain in SUPPORTED:
                v_ticks, v_decisions = vector_speed(scenario_id, options, args.vector, args.seconds)
                v_met = "—" if target is None else ("yes" if v_ticks >= target else "no")
                row += f" {v_ticks:,.0f} | {v_decisions:,.0f} | {v_met} |"
            else:
                row += " — | — | — |"
        if args.pettingzoo:
            row += f" {pettingzoo_speed(env, args.seconds):,.0f} |"
        print(row, flush=True)


if __name__ == "__main__":
    main()
