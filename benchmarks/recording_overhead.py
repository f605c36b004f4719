"""Cost of recording episodes with rerun: overhead per tick and file size per episode.

Usage: python benchmarks/recording_overhead.py [--episodes N] [--twin-episodes M] [--poses-every K ...] [--no-video]

Runs the scripted policy for N episodes per abstract scenario twice — without
and with an attached :class:`~twin.viz.recorder.EpisodeRecorder` — and reports
the extra wall time per tick and the recording's size per episode.  Then the
same for M episodes of the physics twin (``warehouse-a``, ``fidelity="physics"``)
with body poses every K control periods (one row per K), and the cost of a
video (:class:`~twin.viz.video.VideoWriter`, a frame every 4 control periods),
in CPU time (the twin's episodes are long enough that other work on the
machine makes wall-time differences meaningless); abstract rows are wall time.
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


def cpu_seconds() -> float:
    """CPU time of this process (all threads: rerun's writer, Mesa's) and of its finished children (ffmpeg)."""
    t = os.times()
    return t.user + t.system + t.children_user + t.children_system


def twin_costs(env, episodes: int, writer=None) -> tuple[float, float, int]:
    """Wall and CPU seconds of the episodes (after one warm-up episode), with ``writer`` attached and closed."""
    run_episode(env, entry(env.scenario_id).module.scripted_policy(env.domain), seed=episodes + 1)
    if writer is not None:
        writer.attach()
    wall, cpu = time.perf_counter(), cpu_seconds()
    _, ticks = timed(env, episodes)
    if writer is not None:
        writer.close()
    return time.perf_counter() - wall, cpu_seconds() - cpu, ticks


def twin_rows(episodes: int, poses_every: list[int], video: bool, tmp: Path) -> None:
    from twin.viz.video import VideoWriter

    _, plain, ticks = twin_costs(twin.make(TWIN_SCENARIO, fidelity="physics"), episodes)
    print(f"\n{TWIN_SCENARIO} physics twin, {episodes} scripted episodes of {ticks / episodes:.0f} ticks "
          f"(CPU time; wall time in the last column)")
    print("| twin output | CPU ms/tick | CPU overhead ms/tick | overhead % | wall ms/tick | kB/episode |")
    print("|---|---|---|---|---|---|")
    print(f"| none | {plain / ticks * 1e3:.1f} | | | | |")
    outputs = [(f"recording, poses every {k} control period(s)", f"twin-{k}.rrd",
                lambda env, path, k=k: EpisodeRecorder(path, env, control_every=k)) for k in poses_every]
    if video:
        outputs.append(("video 640x360 mp4, a frame every 4 control periods", "twin.mp4",
                        lambda env, path: VideoWriter(path, env)))
    for label, name, make_writer in outputs:
        env = twin.make(TWIN_SCENARIO, fidelity="physics")
        path = tmp / name
        wall, cpu, _ = twin_costs(env, episodes, make_writer(env, path))
        print(f"| {label} | {cpu / ticks * 1e3:.1f} | {(cpu - plain) / ticks * 1e3:.1f} | "
              f"{100 * (cpu - plain) / plain:.0f} % | {wall / ticks * 1e3:.1f} | "
              f"{path.stat().st_size / 1000 / episodes:.0f} |", flush=True)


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
