"""Cost of recording episodes with rerun: overhead per tick and file size per episode.

Usage: python benchmarks/recording_overhead.py [--episodes N] [--twin-episodes M] [--poses-every K ...] [--no-video]

Runs the scripted policy for N episodes per abstract scenario twice — without
and with an attached :class:`~twin.viz.recorder.EpisodeRecorder` — and reports
the extra wall time per tick and the recording's size per episode.  Then the
same for M episodes of the physics twin (``warehouse-a``, ``fidelity="physics"``)
with body poses every K control periods (one row per K), and the cost of a
video (:class:`~twin.viz.video.VideoWriter`, a frame every 4 control periods).
Wall times; other work on the machine inflates them.
"""

from __future__ import annotations

import argparse
import os
import tempfile
import time
from pathlib import Path

import twin
from twin.registry import entry
from twin.rollout import run_episode
from twin.viz.recorder import EpisodeRecorder

SCENARIOS = ["box-pushing", "capture-target", "overcooked-a", "warehouse-a", "warehouse-e"]
TWIN_SCENARIO = "warehouse-a"


def timed(env, episodes: int) -> tuple[float, int]:
    policy = entry(env.scenario_id).module.scripted_policy(env.domain)
    start = time.perf_counter()
    ticks = sum(run_episode(env, policy, seed=k).ticks for k in range(episodes))
    return time.perf_counter() - start, ticks


def timed_with(env, episodes: int, writer, path: Path) -> tuple[float, float]:
    """Wall time of the episodes with ``writer`` attached, and its file's size in kB."""
    writer.attach()
    elapsed, _ = timed(env, episodes)
    writer.close()
    return elapsed, path.stat().st_size / 1000


def twin_rows(episodes: int, poses_every: list[int], video: bool, tmp: Path) -> None:
    from twin.viz.video import VideoWriter

    plain, ticks = timed(twin.make(TWIN_SCENARIO, fidelity="physics"), episodes)
    per_tick = ticks / episodes
    print(f"\n{TWIN_SCENARIO} physics twin, {episodes} scripted episodes of {per_tick:.0f} ticks: "
          f"plain {plain / ticks * 1e3:.1f} ms/tick")
    print("| twin output | recorded ms/tick | overhead ms/tick | overhead % | kB/episode |")
    print("|---|---|---|---|---|")
    rows = []
    for k in poses_every:
        env = twin.make(TWIN_SCENARIO, fidelity="physics")
        path = tmp / f"twin-{k}.rrd"
        rows.append((f"recording, poses every {k} control period(s)", env, EpisodeRecorder(path, env, control_every=k),
                     path))
    if video:
        env = twin.make(TWIN_SCENARIO, fidelity="physics")
        path = tmp / "twin.mp4"
        rows.append(("video 640x360 mp4, a frame every 4 control periods", env, VideoWriter(path, env), path))
    for label, env, writer, path in rows:
        elapsed, size = timed_with(env, episodes, writer, path)
        extra = (elapsed - plain) / ticks
        print(f"| {label} | {elapsed / ticks * 1e3:.1f} | {extra * 1e3:.1f} | {100 * (elapsed - plain) / plain:.0f} % | "
              f"{size / episodes:.0f} |", flush=True)


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--episodes", type=int, default=20)
    parser.add_argument("--twin-episodes", type=int, default=2, help="physics-twin episodes (0: none)")
    parser.add_argument("--poses-every", type=int, nargs="+", default=[1, 4], metavar="K")
    parser.add_argument("--no-video", action="store_true")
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
        if args.twin_episodes:
            twin_rows(args.twin_episodes, args.poses_every, not args.no_video, Path(tmp))
        print(f"\nLoad average at the end: {os.getloadavg()[0]:.2f} (2 cores; other work slows the figures).")


if __name__ == "__main__":
    main()
