"""Training speed of each learner: episodes per second, with the reference settings (presets).

Runs every learner for a short stretch on Box Pushing 10x10 and Warehouse-A in
one process (one torch thread), with the preset's environments and episodes
per training step, and reports training episodes per second (collection and
learning together; evaluation and checkpointing are left out of the timing)
and what that means for the thesis's 40k-episode protocol.  Wall and CPU time
are both reported: on a shared machine the process's CPU time is the steadier
figure (episodes per CPU-second is what the machine does when it is not shared);
the header states the load average it was measured at.  Q-learners start
training after their first episode here (instead of after the preset's warm-up
of hundreds of episodes), so the measured stretch includes their training cost.

    python benchmarks/learner_speed.py [--episodes 200] [--learners mac_iaicc ...] [--python-envs]
    python benchmarks/learner_speed.py --updates 20 [--learners ...]

``--python-envs`` collects on one Python environment per slot instead of the
compiled vector environment (the runner's ``vector`` setting), for before/after.
``--updates N`` times the learning alone: N calls of the learner's update on
batches (the preset's episodes per training step) of 32 stored episodes of
uniform random play (ε = 1, so 200-tick Warehouse episodes), CPU time per call
and per training episode.
"""

from __future__ import annotations

import argparse
import os
import platform
import tempfile
import time

import numpy as np
import torch

import twin

from learners.base import EnvSpec
from learners.presets import build_configs, matching_preset
from learners.registry import learner_class, learner_names
from learners.runner import TrainSetup, run_episodes, train

SCENARIOS = {"box-pushing-10": ("box-pushing", {"grid": 10}), "warehouse-a": ("warehouse-a", {})}
# where the thesis has no setting for a learner on a scenario, borrow its sibling's
SIBLINGS = {"macdec_ddrqn": "parallel_macdec_ddrqn", "parallel_macdec_ddrqn": "macdec_ddrqn"}


def measure(learner: str, scenario: str, options: dict, episodes: int, vector: bool = True) -> dict:
    chosen = matching_preset(learner, scenario, options)
    if chosen is None and learner in SIBLINGS:
        chosen = matching_preset(SIBLINGS[learner], scenario, options)
    settings = dict(chosen.hyperparameters) if chosen else {}
    if learner == "parallel_macdec_ddrqn":
        settings.update(envs=max(settings.get("envs", 2), 2), episodes_per_train=max(settings.get("episodes_per_train", 2), 2))
    batch = settings.get("episodes_per_train", 8)
    episodes = max(episodes // batch, 1) * batch
    # evaluate only once at the start (1 episode), no checkpoint until the end
    settings.update(episodes=episodes, eval_every=10**9, eval_episodes=1, checkpoint_every=10**9, vector=vector)
    if "start_train_episodes" in learner_class(learner).Config.__dataclass_fields__:
        settings["start_train_episodes"] = 1
    run, config = build_configs(learner, settings)
    setup = TrainSetup(scenario, {**(chosen.scenario_options if chosen else {}), **options}, learner, run, config)
    if vector:  # load the compiled kernel once up front (a one-time cost per process, cached on disk)
        warm = twin.make_vector(scenario, num_envs=1, **setup.scenario_options)
        warm.reset(0)
        warm.step_decision(np.zeros((1, len(warm.agents)), np.int64))
    with tempfile.TemporaryDirectory() as out:
        start, cpu_start = time.perf_counter(), time.process_time()
        result = train(setup, out, progress=False)
        elapsed, cpu = time.perf_counter() - start, time.process_time() - cpu_start
    return {"preset": chosen.full_name if chosen else "defaults", "episodes": result.episodes, "seconds": elapsed,
            "cpu_seconds": cpu, "batch": run.episodes_per_train, "envs": run.slots}


def measure_updates(learner: str, scenario: str, options: dict, updates: int) -> dict:
    chosen = matching_preset(learner, scenario, options)
    if chosen is None and learner in SIBLINGS:
        chosen = matching_preset(SIBLINGS[learner], scenario, options)
    settings = dict(chosen.hyperparameters) if chosen else {}
    if "start_train_episodes" in learner_class(learner).Config.__dataclass_fields__:
        settings["start_train_episodes"] = 1
    run, config = build_configs(learner, settings)
    scenario_options = {**(chosen.scenario_options if chosen else {}), **options}
    torch.manual_seed(0)
    agent = learner_class(learner)(EnvSpec.of(twin.make(scenario, **scenario_options)), config)
    envs = [twin.make(scenario, **scenario_options) for _ in range(4)]
    played = run_episodes(envs, agent.controller, list(range(32)), "explore", 1.0, np.random.default_rng(0))
    batch = min(run.episodes_per_train, len(played))
    batches = [played[k:k + batch] for k in range(0, len(played) - batch + 1, batch)]
    agent.update(batches[0], 1.0)  # first call: one-time costs (numba cache load, first allocations)
    start = time.process_time()
    for k in range(updates):
        agent.update(batches[k % len(batches)], 1.0)
    cpu = time.process_time() - start
    return {"preset": chosen.full_name if chosen else "defaults", "batch": batch, "updates": updates,
            "ms_per_update": cpu / updates * 1e3, "ms_per_episode": cpu / (updates * batch) * 1e3,
            "ticks": float(np.mean([int(e.tick[-1]) for e in played]))}


def main_updates(args) -> None:
    print(f"# learner updates alone (1 thread; load average {os.getloadavg()[0]:.1f} at the start)\n")
    print("| learner | scenario | preset | episodes/update | mean ticks | updates | CPU ms/update | "
          "CPU ms/episode | 40k episodes of updates |")
    print("|---|---|---|---|---|---|---|---|---|")
    for learner in args.learners:
        for name in args.scenarios:
            scenario, options = SCENARIOS[name]
            r = measure_updates(learner, scenario, options, args.updates)
            print(f"| {learner} | {name} | {r['preset']} | {r['batch']} | {r['ticks']:.0f} | {r['updates']} | "
                  f"{r['ms_per_update']:.1f} | {r['ms_per_episode']:.2f} | "
                  f"{40_000 * r['ms_per_episode'] / 60e3:.0f} min |", flush=True)


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--episodes", type=int, default=200)
    parser.add_argument("--learners", nargs="+", default=learner_names())
    parser.add_argument("--scenarios", nargs="+", default=list(SCENARIOS), choices=list(SCENARIOS))
    parser.add_argument("--python-envs", action="store_true", help="one Python environment per slot (no kernel)")
    parser.add_argument("--updates", type=int, default=0, help="time N learner updates alone (no collection)")
    args = parser.parse_args()
    torch.set_num_threads(1)
    torch.optim.Adam([torch.zeros(1, requires_grad=True)])  # pay torch's one-time optimizer import up front
    if args.updates:
        main_updates(args)
        return
    backend = "Python environments" if args.python_envs else "vector environments"
    print(f"# learner speed ({platform.processor() or platform.machine()}, torch {torch.__version__}, 1 thread, "
          f"{backend}; load average {os.getloadavg()[0]:.1f} at the start)\n")
    print("| learner | scenario | preset | envs | episodes/train | episodes | wall s | CPU s | episodes/CPU-s | "
          "40k episodes (CPU) |")
    print("|---|---|---|---|---|---|---|---|---|---|")
    for learner in args.learners:
        for name in args.scenarios:
            scenario, options = SCENARIOS[name]
            r = measure(learner, scenario, options, args.episodes, vector=not args.python_envs)
            rate = r["episodes"] / r["cpu_seconds"]
            print(f"| {learner} | {name} | {r['preset']} | {r['envs']} | {r['batch']} | {r['episodes']} | "
                  f"{r['seconds']:.1f} | {r['cpu_seconds']:.1f} | {rate:.1f} | {40_000 / rate / 60:.0f} min |", flush=True)


if __name__ == "__main__":
    main()
