"""Pass-to-M onto a growing pile: every tool passed to one TurtleBot that never delivers.

Usage: python benchmarks/basket_pile.py [--scenario ID] [--receiver I] [--episodes N] [--horizon T]

Abstract baskets have no capacity, so a policy may stack many tools in one
TurtleBot's basket; on the twin the pile rises above the basket's walls.  The
Fetch searches the tools in turn and passes each to TurtleBot ``--receiver``,
which waits at its table spot (Go-Tool) throughout; the other TurtleBots wait
in the tool room.  Per pass number k (k − 1 tools passed before): how many
passes the twin counted as succeeded; where the passed tool came to rest
(height of its origin above the basket floor) and whether it lies in the
basket — inside the walls' footprint, at any height; how many tools lie in the
basket so after the pass, and how many the team counts there
(``WarehouseTeam.tools_in``, what observations and deliveries read); and how
often a tool fell out of the basket (fewer lying there than before plus the
one passed).
"""

from __future__ import annotations

import argparse
import statistics
import sys
import time
from collections import defaultdict
from pathlib import Path

import numpy as np
from tqdm import tqdm

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))

import twin  # noqa: E402
from twin.core import RUNNING, SUCCEEDED  # noqa: E402


def lying_in(bot, point) -> bool:
    """A world point inside the basket walls' footprint, above its floor, at any height."""
    pos, rot = bot.basket_frame()
    x, y, z = rot.T @ (np.asarray(point) - pos)
    return bool(abs(x) <= bot.basket_half[0] and abs(y) <= bot.basket_half[1] and z >= -0.01)


def passes(env, receiver: int, seed: int) -> list[dict]:
    """One episode: each pass's outcome, the basket's count after it, and where its tool lies."""
    d = env.domain
    decision = env.reset_decision(seed=seed)
    order = [j for _ in range(d.per_type) for j in range(d.n_types)]
    searched, out, lying = 0, [], 0
    tool = None
    while not decision.done and len(out) < len(order):
        actions = [d.go_tr] * d.n_tbs + [0]
        actions[receiver] = d.go_tool
        if decision.ready[d.fetch]:
            if not d.staged and searched < len(order):
                actions[d.fetch] = d.search_offset + order[searched]
                searched += 1
            elif d.staged and d._waiting(receiver):
                actions[d.fetch] = d.pass_offset + receiver
                tool = d.team.staged[0][0]
        decision = env.step_decision(actions)
        f = d.fetch
        if decision.ready[f] and decision.status[f] != RUNNING and tool is not None:
            bot = d.team.bots[receiver]
            xpos = d.arena.data.xpos
            over = lying_in(bot, xpos[tool.body])
            now = sum(lying_in(bot, xpos[t.body]) for t in d.team.layout.tools if t is not d.team.manip.held)
            out.append({"ok": decision.status[f] == SUCCEEDED, "over": over, "lying": now,
                        "z": float(xpos[tool.body][2] - bot.basket_frame()[0][2]),
                        "counted": len(d.team.tools_in(bot)), "fell": now < lying + over})
            lying, tool = now, None
    return out


def main() -> None:
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--scenario", default="warehouse-c")
    p.add_argument("--receiver", type=int, default=1)
    p.add_argument("--episodes", type=int, default=10)
    p.add_argument("--horizon", type=int, default=250)
    args = p.parse_args()
    env = twin.make(args.scenario, fidelity="physics", horizon=args.horizon)
    if not 0 <= args.receiver < env.domain.n_tbs:
        raise SystemExit(f"--receiver must be a TurtleBot index below {env.domain.n_tbs}, got {args.receiver}")
    start = time.process_time()
    by_pass: dict[int, list[dict]] = defaultdict(list)
    for seed in tqdm(range(args.episodes), desc=f"passes onto a pile, {args.scenario}"):
        for k, record in enumerate(passes(env, args.receiver, seed), 1):
            by_pass[k].append(record)
    print(f"{args.scenario}, every tool to TurtleBot {args.receiver}, {args.episodes} episodes (seeds 0..), "
          f"{time.process_time() - start:.1f} s CPU")
    print("| pass | passes | succeeded | passed tool in the basket | its height above the floor, mean (max) m "
          "| tools in the basket after, mean | the team counts, mean | a tool fell out |")
    print("|---|---|---|---|---|---|---|---|")
    for k, records in sorted(by_pass.items()):
        over = [r["z"] for r in records if r["over"]]
        height = f"{statistics.fmean(over):.3f} ({max(over):.3f})" if over else "—"
        print(f"| {k} | {len(records)} | {sum(r['ok'] for r in records)} | {len(over)} | {height} | "
              f"{np.mean([r['lying'] for r in records]):.1f} | {np.mean([r['counted'] for r in records]):.1f} | "
              f"{sum(r['fell'] for r in records)} |")


if __name__ == "__main__":
    main()
