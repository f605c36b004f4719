"""Does the scripted team keep every tool on the twin?  N scripted episodes per warehouse scenario (issue 4).

Usage: python benchmarks/physics_scripted_check.py [--scenario warehouse-a] [--episodes 20] [--seeds 0,1,...]
                                                   [--timestep S]

A change to the twin's physics (step length, contacts, scenes) must not make the
scripted team lose a tool: each episode (``fidelity="physics"``, the scripted
policy, seeds 0..N-1) is checked after every tick for tools that are neither on
the table, in a robot's basket or hand, nor with a human (``tool_locations``
says "elsewhere"), and reports its return, whether it finished, the first
tick and tool that went astray, and the largest distance a tool still in its
supply stack moved from where the reset put it (a stacked tool pushed or
sliding off its spot).  Episodes run one after the other, one thread.
"""

from __future__ import annotations

import argparse
import statistics
import sys
import time
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))

import twin  # noqa: E402
from twin.domains.warehouse import scripted_policy  # noqa: E402


def episode(env, seed: int) -> dict:
    domain = env.domain
    policy = scripted_policy(domain)
    decision = env.reset_decision(seed=seed)
    xpos = domain.arena.data.xpos
    start = {t.name: xpos[t.body][:2].copy() for t in domain.arena.layout.tools}
    bodies = {t.name: t.body for t in domain.arena.layout.tools}
    astray, slide = None, (0.0, None, None)
    while not decision.done:
        decision = env.step_decision(policy.act(decision))
        where = domain.tool_locations()
        lost = [name for name, w in where.items() if w == "elsewhere"]
        if lost and astray is None:
            astray = (decision.t, lost)
        for name, w in where.items():
            if w == "supply":
                moved = float(((xpos[bodies[name]][:2] - start[name]) ** 2).sum() ** 0.5)
                if moved > slide[0]:
                    slide = (moved, decision.t, name)
    return {"seed": seed, "ticks": decision.t, "return": env.engine.episode_return,
            "finished": bool(decision.terminated and domain.succeeded()), "astray": astray, "slide": slide}


def main() -> None:
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--scenario", default="warehouse-a")
    p.add_argument("--episodes", type=int, default=20)
    p.add_argument("--seeds", default="", help="comma-separated seeds instead of 0..episodes-1")
    p.add_argument("--timestep", type=float, default=None, help="s per MuJoCo step (the twin's option)")
    args = p.parse_args()
    options = {"timestep": args.timestep} if args.timestep else {}
    env = twin.make(args.scenario, fidelity="physics", **options)
    seeds = [int(s) for s in args.seeds.split(",")] if args.seeds else list(range(args.episodes))
    print(f"{args.scenario} (version {env.version}), scripted, {len(seeds)} episodes, "
          f"timestep {env.domain.arena.model.opt.timestep} s")
    rows, cpu = [], time.process_time()
    for seed in seeds:
        row = episode(env, seed)
        rows.append(row)
        astray = f"  tool astray at tick {row['astray'][0]}: {', '.join(row['astray'][1])}" if row["astray"] else ""
        moved, tick, name = row["slide"]
        print(f"seed {seed:3d}: {row['ticks']:4d} ticks, return {row['return']:8.2f}, finished {row['finished']}, "
              f"largest slide in a supply stack {100 * moved:.2f} cm ({name}, tick {tick}){astray}", flush=True)
    returns = [r["return"] for r in rows]
    print(f"mean return {statistics.fmean(returns):.2f}, min {min(returns):.2f}; finished "
          f"{sum(r['finished'] for r in rows)}/{len(rows)}; episodes with a tool astray "
          f"{sum(r['astray'] is not None for r in rows)}; largest supply slide "
          f"{100 * max(r['slide'][0] for r in rows):.2f} cm; {time.process_time() - cpu:.1f} s CPU")


if __name__ == "__main__":
    main()
