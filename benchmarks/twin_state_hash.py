"""Whether a change to the controllers keeps what the robots do: a hash of the physics state per arena.

Usage: python benchmarks/twin_state_hash.py [--ticks N] [--only SUBSTRING]

Runs the busy scripted team of ``physics_speed.py`` (every robot running a controller) for N control
ticks on every arena, and on warehouse-a with the Panda arm and the TurtleBot3 Waffle Pi, then prints
a SHA-256 of qpos, qvel and ctrl and of the team's event log.  Speed-ups of the controllers must leave
every line unchanged: run it in the tree before a change (e.g. ``git archive HEAD | tar -x -C DIR``, then
``python DIR/benchmarks/twin_state_hash.py``) and after, and compare.
"""

from __future__ import annotations

import argparse
import hashlib
import sys
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))
sys.path.insert(0, str(Path(__file__).resolve().parent))

from physics_speed import ARENAS, BusyTeam  # noqa: E402
from twin import arena  # noqa: E402

RUNS = [(s, None, None) for s in ARENAS] + [("warehouse-a", "turtlebot3_waffle_pi", "panda")]


def state_hash(scenario: str, ticks: int, mobile: str | None = None, arm: str | None = None) -> tuple[str, str]:
    """(hash of qpos, qvel and ctrl, hash of the team's log) after ``ticks`` control ticks of the busy team."""
    a = arena.build(scenario, mobile=mobile, arm=arm)
    busy = BusyTeam(a)
    for _ in range(ticks):
        busy.tick()
    d = a.data
    state = hashlib.sha256(d.qpos.tobytes() + d.qvel.tobytes() + d.ctrl.tobytes()).hexdigest()[:16]
    log = hashlib.sha256("\n".join(busy.team.log + busy.team.manip.log).encode()).hexdigest()[:16]
    return state, log


def main() -> None:
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--ticks", type=int, default=750, help="control ticks per arena")
    p.add_argument("--only", default="")
    args = p.parse_args()
    for scenario, mobile, arm in RUNS:
        if args.only not in scenario:
            continue
        state, log = state_hash(scenario, args.ticks, mobile, arm)
        print(f"{scenario} mobile={mobile or 'default'} arm={arm or 'default'} ticks={args.ticks} state={state} log={log}",
              flush=True)


if __name__ == "__main__":
    main()
