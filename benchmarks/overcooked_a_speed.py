"""Overcooked-A training speed of Mac-IAICC and Mac-IAC, and where an iteration's CPU time goes.

Runs each learner's preset (``mac_iaicc/overcooked-a``, ``mac_iac/overcooked-a``)
for a short stretch in one process (one torch thread, the compiled vector
kernel), first plain for episodes per CPU-second, then again under cProfile
to split a training iteration into acting (the policy networks choosing
macro-actions), stepping the vector kernel, recording the episodes, and the
learner's update.  Evaluation and checkpointing are left out (one evaluation
episode at the start).  The stretch starts at ε = 1, i.e. uniform random
macro-actions: 200-tick episodes that never deliver, the slowest episodes of
a run (a trained team finishes in ≈ 35 ticks).

    python benchmarks/overcooked_a_speed.py [--episodes 400] [--learners mac_iaicc mac_iac] [--top 20]
"""

from __future__ import annotations

import argparse
import cProfile
import os
import pstats
import tempfile
import time

import numpy as np
import torch

import twin

from learners.presets import build_configs, matching_preset
from learners.runner import TrainSetup, train

SCENARIO = "overcooked-a"
# (file suffix, function name) of the parts of an iteration, as cProfile names them
PARTS = {
    "acting (policy networks)": ("learners/actors.py", "act"),
    "vector kernel step": ("learners/sources.py", "step"),
    "episode recording": ("learners/buffers.py", "add"),
    "learner update": ("learners/{learner}.py", "update"),
}


def setup_for(learner: str, episodes: int) -> TrainSetup:
    chosen = matching_preset(learner, SCENARIO, {})
    settings = dict(chosen.hyperparameters)
    batch = settings["episodes_per_train"]
    settings.update(episodes=max(episodes // batch, 1) * batch, eval_every=10**9, eval_episodes=1,
                    checkpoint_every=10**9)
    run, config = build_configs(learner, settings)
    return TrainSetup(SCENARIO, dict(chosen.scenario_options), learner, run, config)


def timed(setup: TrainSetup, profiler: cProfile.Profile | None = None) -> tuple[int, float]:
    with tempfile.TemporaryDirectory() as out:
        cpu = time.process_time()
        if profiler:
            profiler.enable()
        result = train(setup, out, progress=False)
        if profiler:
            profiler.disable()
        return result.episodes, time.process_time() - cpu


def cumulative(stats: pstats.Stats, suffix: str, name: str) -> float:
    return sum(entry[3] for (path, _, func), entry in stats.stats.items()
               if func == name and path.replace(os.sep, "/").endswith(suffix))


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--episodes", type=int, default=400)
    parser.add_argument("--learners", nargs="+", default=["mac_iaicc", "mac_iac"])
    parser.add_argument("--top", type=int, default=0, help="also print each learner's N costliest functions (own CPU time)")
    args = parser.parse_args()
    torch.set_num_threads(1)
    torch.optim.Adam([torch.zeros(1, requires_grad=True)])  # torch's one-time optimizer import, up front
    warm = twin.make_vector(SCENARIO, num_envs=1)  # load the compiled kernel once (cached on disk)
    warm.reset(0)
    warm.step_decision(np.zeros((1, len(warm.agents)), np.int64))
    print(f"# {SCENARIO}: training speed from ε = 1 (1 torch thread, vector kernel; "
          f"load average {os.getloadavg()[0]:.1f} at the start)\n")
    print("| learner | envs | episodes/train | episodes | CPU s | episodes/CPU-s | "
          + " | ".join(f"{part} (% of profiled CPU)" for part in PARTS) + " |")
    print("|---|---|---|---|---|---|" + "---|" * len(PARTS))
    for learner in args.learners:
        setup = setup_for(learner, args.episodes)
        episodes, cpu = timed(setup)
        profiler = cProfile.Profile(time.process_time)  # CPU time, as the plain run
        _, profiled_cpu = timed(setup, profiler)
        stats = pstats.Stats(profiler)
        shares = [100 * cumulative(stats, suffix.format(learner=learner), name) / profiled_cpu
                  for suffix, name in PARTS.values()]
        print(f"| {learner} | {setup.run.slots} | {setup.run.episodes_per_train} | {episodes} | {cpu:.1f} | "
              f"{episodes / cpu:.1f} | " + " | ".join(f"{s:.0f} %" for s in shares) + " |", flush=True)
        if args.top:
            stats.sort_stats("tottime").print_stats(args.top)


if __name__ == "__main__":
    main()
