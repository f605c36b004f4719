"""Cost of recording episodes with rerun: overhead per tick and file size per episode.

Usage: python benchmarks/recording_overhead.py [--episodes N]

Runs the scripted policy for N episodes per scenario twice — without and with
an attached :class:`~twin.viz.recorder.EpisodeRecorder` — and reports the
extra wall time per tick and the recording's size per episode.
"""

from __future__ import annotations

import argparse
import tempfile
import time
from pathlib import Path

import twin
from twin.registry import entry
from twin.rollout import run_episode
from twin.viz.recorder import EpisodeRecorder

SCENARIOS = ["box-pushing", "capture-target", "overcooked-a", "warehouse-a", "warehouse-e"]


def timed(env, episodes: int) -> tuple[float, int]:
    policy = entry(env.scenario_id).module.scripted_policy(env.domain)
    start = time.perf_counter()
    ticks = sum(run_episode(env, policy, seed=k).ticks for k in range(episodes))
    return time.perf_counter() - start, ticks


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--episodes", type=int, default=20)
    args = parser.parse_args()
    print("| scenario | ticks/episode | plain µs/tick | recorded µs/tick | overhead µs/tick | kB/episode |")
    print("|---|---|---|---|---|---|")
    with tempfile.TemporaryDirectory() as tmp:
        for scenario_id in SCENARIOS:
            plain, ticks = timed(twin.make(scenario_id), args.episodes)
            env = twin.make(scenario_id)
            path = Path(tmp) / f"{scenario_id}.rrd"
            recorder = EpisodeRecorder(path, env)
            recorder.attach()
            recorded, _ = timed(env, args.episodes)
            recorder.close()
            size = path.stat().st_size / 1000 / args.episodes
            print(f"| {scenario_id} | {ticks / args.episodes:.0f} | {plain / ticks * 1e6:.1f} | "
                  f"{recorded / ticks * 1e6:.1f} | {(recorded - plain) / ticks * 1e6:.1f} | {size:.1f} |", flush=True)


if __name__ == "__main__":
    main()
