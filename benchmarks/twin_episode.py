"""Wall time per physics-twin episode, per warehouse scenario (issue 5).

Usage: python benchmarks/twin_episode.py [--episodes N] [--only SUBSTRING] [--policy scripted|random]
                                         [--mobile NAME] [--arm NAME] [--profile FILE]

Each scenario's ``fidelity="physics"`` env is built once (not timed) and runs N
episodes of the scripted team policy (or uniform random macro-actions, which
play the whole horizon) on seeds 0..N-1, one thread.  Reported: episode ticks,
wall and CPU seconds per episode and per 200 ticks, simulated seconds per
wall second, return and success next to the abstract scenario's.  Target:
a 200-tick warehouse-a episode in <= 2 s on one core.  ``--profile`` writes
cProfile statistics of the whole run.
"""

from __future__ import annotations

import argparse
import cProfile
import os
import statistics
import sys
import time
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))

import twin  # noqa: E402
from twin.domains.warehouse import scripted_policy  # noqa: E402
from twin.policies import RandomPolicy  # noqa: E402

SCENARIOS = ["warehouse-single", "warehouse-a", "warehouse-a-fast", "warehouse-b", "warehouse-c", "warehouse-d",
             "warehouse-e"]


def run(env, policy, seed: int) -> tuple[int, float, bool]:
    decision = env.reset_decision(seed=seed)
    policy.reset()
    while not decision.done:
        decision = env.step_decision(policy.act(decision))
    return decision.t, env.engine.episode_return, env.domain.succeeded()


def measure(scenario: str, episodes: int, policy_name: str, mobile: str | None, arm: str | None) -> dict:
    options = {k: v for k, v in (("mobile", mobile), ("arm", arm)) if v}
    env = twin.make(scenario, fidelity="physics", **options)
    abstract = twin.make(scenario)

    def policy_for(e, seed):
        return scripted_policy(e.domain) if policy_name == "scripted" else RandomPolicy(e.domain, seed)

    ticks, walls, cpus, returns, wins, faults = [], [], [], [], 0, 0
    for seed in range(episodes):
        policy = policy_for(env, seed)
        t0, c0 = time.perf_counter(), time.process_time()
        t, ret, ok = run(env, policy, seed)
        walls.append(time.perf_counter() - t0)
        cpus.append(time.process_time() - c0)
        ticks.append(t)
        returns.append(ret)
        wins += ok
        faults += env.domain.fault is not None
    abstract_returns = [run(abstract, policy_for(abstract, seed), seed)[1] for seed in range(episodes)]
    total_ticks = sum(ticks)
    tick_seconds = env.domain.team.tick_control * env.domain.arena.sim.control_dt
    return {
        "scenario": scenario,
        "ticks": statistics.mean(ticks),
        "wall": statistics.mean(walls),
        "cpu": statistics.mean(cpus),
        "wall_200": 200 * sum(walls) / total_ticks,
        "cpu_200": 200 * sum(cpus) / total_ticks,
        "x_real": total_ticks * tick_seconds / sum(walls),
        "return": statistics.mean(returns),
        "abstract_return": statistics.mean(abstract_returns),
        "success": wins / episodes,
        "faults": faults,
    }


def main() -> None:
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--episodes", type=int, default=3)
    p.add_argument("--only", default="")
    p.add_argument("--policy", choices=["scripted", "random"], default="scripted")
    p.add_argument("--mobile", default=None)
    p.add_argument("--arm", default=None)
    p.add_argument("--profile", metavar="FILE", help="write cProfile statistics here")
    args = p.parse_args()
    profiler = cProfile.Profile() if args.profile else None
    print(f"# twin episodes, {args.policy} policy, {args.episodes} episodes per scenario, one thread")
    print("| scenario | ticks | wall s / episode | CPU s / episode | wall s / 200 ticks | CPU s / 200 ticks | "
          "x real (wall) | return (twin) | return (abstract) | success | faults |")
    print("|---|---|---|---|---|---|---|---|---|---|---|")
    for s in SCENARIOS:
        if args.only not in s:
            continue
        if profiler:
            profiler.enable()
        r = measure(s, args.episodes, args.policy, args.mobile, args.arm)
        if profiler:
            profiler.disable()
        print(f"| {s} | {r['ticks']:.0f} | {r['wall']:.2f} | {r['cpu']:.2f} | {r['wall_200']:.2f} | {r['cpu_200']:.2f} | "
              f"{r['x_real']:.0f} | {r['return']:.1f} | {r['abstract_return']:.1f} | {r['success']:.2f} | {r['faults']} |",
              flush=True)
    print(f"\nTarget (issue 5): a 200-tick warehouse-a episode in <= 2 s on one core.  "
          f"Load average at the end: {os.getloadavg()[0]:.2f} (2 cores; other work slows the wall-time figures).")
    if profiler:
        profiler.dump_stats(args.profile)
        print(f"profile written to {args.profile}")


if __name__ == "__main__":
    main()
