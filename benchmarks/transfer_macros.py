"""Which macro-actions make a learned policy's transfer gap: its macro-actions on the abstract scenario and the twin.

Usage: python benchmarks/transfer_macros.py CHECKPOINT [CHECKPOINT ...] [--episodes N] [--seed S] [--passes] [--force]

Each checkpoint's greedy policy plays the same N seeds as ``benchmarks/transfer.py``
on the scenario it was trained on and on its physics twin.  Per macro-action
family (``Go-Tool``, ``Pass-to-M``, ``Search-Tool``, ...) the table gives how
often the policy ran it per episode, its mean duration in ticks and its success
rate on each fidelity — the same statistics ``twin calibrate`` records for the
scripted team, but for the macro-actions this policy actually chooses, so a
gap can be traced to the macro-actions whose timing or outcome changed.

``--passes`` also follows every Pass-to-M on the twin (:class:`PassProbe`):
its durations by staging key (slot, tools staged, tools in the receiving
basket) beside the calibration the policy trained on, whether the abstract precondition held (TurtleBot i waiting at its table spot
on the pass's first and last tick, read from the twin's books as the abstract
domain reads its own), the twin's outcome, and for the failures where the
TurtleBot stood (distance of its basket from the hand-over spot, speed) and
the controller's reason — so a failure can be told apart as the policy's (the
abstract pass would have failed too) or the controller's.
"""

from __future__ import annotations

import argparse
import math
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
from twin.calibration import Calibration, MacroStats, family  # noqa: E402
from twin.core import RUNNING, SUCCEEDED  # noqa: E402
from controllers.protocol import Status  # noqa: E402

TRANSFER_STREAM = 3   # the seeds benchmarks/transfer.py evaluates on


class PassProbe:
    """An engine observer that records, per Pass-to-M on the twin, its precondition and outcome."""

    def __init__(self) -> None:
        self.records: list[dict] = []
        self.current: dict | None = None

    def episode_started(self, engine) -> None:
        self.current = None

    def macro_started(self, engine, agent: int) -> None:
        d = engine.domain
        if agent == d.fetch and d.pass_offset <= d.f_act < d.search_offset:
            i = d.f_act - d.pass_offset
            self.current = {"i": i, "staged": len(d.team.staged), "ticks": 0, "basket": sum(d.team.basket_counts(i)),
                            "key": d.staging_key(d.f_act), "log_from": len(d.team.log)}
        elif agent == d.fetch:
            self.current = None

    def _where(self, d, i: int) -> dict:
        team = d.team
        bot = team.bots[i]
        pos, _ = bot.basket_frame()
        v, w = bot.speed()
        go = team.go_tools[i]
        # a Go-Tool that ended on this tick at the spot (released by the pass, or timed out) was waiting on it
        waiting = d._waiting(i) or (d.status[i] != RUNNING and d.tb_act[i] == d.go_tool and go.waiting)
        return {"waiting": waiting, "at_spot": team.at_spot(i),
                "basket_from_spot": math.dist(pos[:2], d.table_spots[i]), "v": v, "w": w,
                "go_tool": team.controllers[i] is go and go.status is Status.RUNNING,
                "docked": go.waiting, "macro": d.action_names[i][d.tb_act[i]]}

    def after_tick(self, engine, reward: float) -> None:
        rec = self.current
        if rec is None:
            return
        d = engine.domain
        rec["ticks"] += 1
        if rec["ticks"] == 1:
            rec["start"] = self._where(d, rec["i"])
        if d.status[d.fetch] != RUNNING or engine.done:
            rec["end"] = self._where(d, rec["i"])
        if "end" in rec:
            rec["ok"] = d.status[d.fetch] == SUCCEEDED
            rec["cut"] = d.status[d.fetch] == RUNNING
            rec["reason"] = d.team.reason(d.fetch)
            rec["log"] = [line for line in d.team.log[rec["log_from"]:] if line.startswith("release refused")][-1:]
            self.records.append(rec)
            self.current = None


def pass_report(records: list[dict], episodes: int, calibration: Calibration | None) -> None:
    """Twin passes by (abstract precondition, twin outcome), by staging key (beside what ``calibration``, the one
    the policy trained on, has for that key), and the failures' circumstances."""
    done = [r for r in records if not r["cut"]]
    print(f"\nPass-to-M on the twin: {len(done)} finished ({len(done) / episodes:.1f} per episode), "
          f"mean {statistics.fmean(r['ticks'] for r in done) if done else 0:.2f} ticks")
    table = Counter((r["start"]["waiting"] and r["end"]["waiting"], r["ok"], r["staged"] > 0) for r in done)
    print("| abstract precondition | twin outcome | tool staged | count | mean ticks |")
    print("|---|---|---|---|---|")
    for (pre, ok, staged), n in sorted(table.items()):
        ticks = statistics.fmean(r["ticks"] for r in done if (r["start"]["waiting"] and r["end"]["waiting"], r["ok"],
                                                              r["staged"] > 0) == (pre, ok, staged))
        print(f"| {'holds' if pre else 'fails'} | {'succeeded' if ok else 'failed'} | {staged} | {n} | {ticks:.2f} |")
    for i in sorted({r["i"] for r in done}):
        ticks = Counter(r["ticks"] for r in done if r["i"] == i and r["ok"] and r["staged"])
        print(f"succeeded passes of a tool to TurtleBot {i}, ticks: {dict(sorted(ticks.items()))}")
    print("\nsucceeded passes by staging key (slot, tools staged, tools in the receiving basket):")
    print("| pass | slot | staged | in basket | count | twin ticks | calibrated mean ticks (its entry's count) |")
    print("|---|---|---|---|---|---|---|")
    by_key = Counter((r["i"], r["key"]) for r in done if r["ok"] and r["key"])
    for (i, key), n in sorted(by_key.items()):
        ticks = Counter(r["ticks"] for r in done if r["ok"] and (r["i"], r["key"]) == (i, key))
        entry = calibration.entry(f"Pass-to-M{i}", *key) if calibration else None
        drawn = f"{entry['duration']['mean']:.2f} ({entry['count']})" if entry else "—"
        print(f"| Pass-to-M{i} | {' | '.join(map(str, key))} | {n} | {dict(sorted(ticks.items()))} | {drawn} |")
    print("\npasses that failed or that the abstract domain would have failed "
          "(start -> end: waiting / at spot / basket-to-spot m / TurtleBot macro):")
    for r in done:
        if r["ok"] and r["start"]["waiting"] and r["end"]["waiting"]:
            continue
        s, e = r["start"], r["end"]
        print(f"  {'succeeded' if r['ok'] else 'failed'}: pass to {r['i']} ({r['ticks']} ticks, staged {r['staged']}, "
              f"basket {r['basket']}): "
              f"{s['waiting']}/{s['at_spot']}/{s['basket_from_spot']:.2f}/{s['macro']}{'(docked)' if s['docked'] else ''}"
              f" -> {e['waiting']}/{e['at_spot']}/{e['basket_from_spot']:.2f}/{e['macro']}"
              f"{'(docked)' if e['docked'] else ''} v={e['v']:.2f}: {re.sub(r'[(].*', '', r['reason'])} {r['log']}")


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
    p.add_argument("--passes", action="store_true", help="follow every Pass-to-M on the twin (precondition, outcome)")
    p.add_argument("--force", action="store_true", help="evaluate checkpoints whose scenario version differs")
    args = p.parse_args()
    torch.set_num_threads(1)
    seeds = [episode_seed(args.seed, TRANSFER_STREAM, j) for j in range(args.episodes)]
    for ckpt in args.checkpoints:
        policy = load_policy(ckpt, fidelity="physics", force=args.force)
        reasons: Counter = Counter()
        abstract, abstract_returns = macro_stats(policy.make_trained_env(), policy.controller, seeds, "abstract",
                                                 Counter())
        twin_env = policy.make_env()
        probe = PassProbe()
        if args.passes:
            twin_env.engine.observers.append(probe)
        physics, physics_returns = macro_stats(twin_env, policy.controller, seeds, "physics", reasons)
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
        if args.passes:
            path = (policy.trained_on.get("options") or {}).get("calibration")
            pass_report(probe.records, args.episodes, Calibration.load(path) if path else None)


if __name__ == "__main__":
    main()
