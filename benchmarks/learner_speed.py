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
    python benchmarks/learner_speed.py --split RUN_DIR --episodes 300 [--profile FILE]

``--python-envs`` collects on one Python environment per slot instead of the
compiled vector environment (the runner's ``vector`` setting), for before/after.
``--updates N`` times the learning alone: N calls of the learner's update on
batches (the preset's episodes per training step) of 32 stored episodes of
uniform random play (ε = 1, so 200-tick Warehouse episodes), CPU time per call
and per training episode.
``--split RUN_DIR`` continues a copy of a saved run (its checkpoint, at whatever
stage it reached; the run directory itself is never written) for ``--episodes``
more with the run's own settings, and splits the process's CPU time into what a
run spends it on (:class:`CpuSplit`: acting, environment, recording, batch
assembly, forwards, backward, evaluation, checkpoints, logging); ``--profile``
also writes a cProfile of the same stretch (which inflates small calls).
"""

from __future__ import annotations

import argparse
import cProfile
import gc
import json
import os
import platform
import shutil
import tempfile
import time
from collections import defaultdict
from pathlib import Path

import numpy as np
import torch

import twin

import learners.runner
from learners import checkpoint
from learners.base import EnvSpec
from learners.presets import build_configs, matching_preset, resolve_setup, resumed_setup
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


class CpuSplit:
    """Exclusive CPU time per category: a wrapped call's time counts for its category, less the wrapped calls
    inside it (so the categories add up to the stretch's total, the rest is "other").

    Inside the evaluation, categories are prefixed ``evaluation:`` (its acting and stepping are not training's).
    Each wrapped call costs ≈ 1 µs of timing, counted in the categories.
    """

    def __init__(self) -> None:
        self.seconds: dict[str, float] = defaultdict(float)
        self.calls: dict[str, int] = defaultdict(int)
        self.stack: list[str] = []
        self.mark = time.process_time()
        self.undo: list = []

    def _charge(self) -> None:
        now = time.process_time()
        self.seconds[self.stack[-1] if self.stack else "other"] += now - self.mark
        self.mark = now

    def wrap(self, owner, attr: str, category) -> None:
        """Time ``owner.attr`` as ``category`` (a name, or a function of nothing giving one at call time)."""
        original = owner.__dict__[attr] if isinstance(owner, type) else getattr(owner, attr)
        split = self

        def timed(*args, **kwargs):
            name = category() if callable(category) else category
            if split.stack and split.stack[-1].startswith("evaluation"):
                name = "evaluation" if name == "evaluation" else f"evaluation: {name}"
            split._charge()
            split.stack.append(name)
            split.calls[name] += 1
            try:
                return original(*args, **kwargs)
            finally:
                split._charge()
                split.stack.pop()

        setattr(owner, attr, timed)
        self.undo.append((owner, attr, original))

    def watch_garbage_collection(self) -> None:
        """Charge the cyclic garbage collector's passes to their own category (they interrupt any call), except
        inside checkpoint writes and loads, whose tens of thousands of tensors set off the passes they count in."""
        def on_collection(phase: str, info: dict) -> None:
            self._charge()
            if phase == "start":
                inside = self.stack[-1] if self.stack else ""
                self.stack.append(inside if inside.startswith(("checkpoint", "resume"))
                                  else f"garbage collection (generation {info['generation']})")
                self.calls[self.stack[-1]] += 1
            else:
                self.stack.pop()

        gc.callbacks.append(on_collection)
        self.undo.append((gc.callbacks, None, on_collection))

    def restore(self) -> None:
        for owner, attr, original in reversed(self.undo):
            if attr is None:
                owner.remove(original)
                continue
            setattr(owner, attr, original)
        self.undo.clear()


def _instrument(split: CpuSplit) -> None:
    """The calls a Q-learner's run spends its time in (Mac-Dec-Q's names; others fall into "other")."""
    import learners.actors as actors
    import learners.buffers as buffers
    import learners.mac_dec_q as mac_dec_q
    import learners.networks as networks
    import learners.sources as sources
    import learners.value_based as value_based

    split.watch_garbage_collection()
    split.wrap(learners.runner, "evaluate", "evaluation")
    split.wrap(learners.runner, "run_episodes", "collection loop")
    split.wrap(learners.runner, "episode_seed", "collection loop")
    for cls in (actors.DecentralizedController, actors.CentralizedController):
        split.wrap(cls, "act", "acting")
        split.wrap(cls, "initial_memory", "acting: weight snapshot")
    split.wrap(sources.VectorSlots, "step", "environment step")
    split.wrap(sources.VectorSlots, "reset", "environment reset")
    split.wrap(sources, "_rows", "environment: arrays to decisions")
    split.wrap(buffers.EpisodeRecorder, "add", "recording")
    split.wrap(buffers.EpisodeRecorder, "finish", "recording")
    split.wrap(buffers.EpisodeRecorder, "__init__", "recording")
    split.wrap(value_based.ValueBasedLearner, "store", "replay writes")
    split.wrap(value_based.ValueBasedLearner, "update", "learner update (other)")
    split.wrap(value_based.ValueBasedLearner, "sample", "batch assembly: sampling")
    split.wrap(mac_dec_q, "cert_rows", "batch assembly: squeezed rows")
    split.wrap(mac_dec_q, "stacked_rows", "batch assembly: stacking")
    split.wrap(mac_dec_q.MacDecQ, "train_step", "training step (other)")
    split.wrap(networks.NetGroup, "__call__",
               lambda: "online forward" if torch.is_grad_enabled() else "target forward")
    split.wrap(mac_dec_q, "double_q_loss", "loss")
    split.wrap(value_based.ValueBasedLearner, "_optimize_each", "backward + optimizer")
    split.wrap(checkpoint, "save", "checkpoint: write")
    split.wrap(checkpoint, "load", "resume (checkpoint load)")
    split.wrap(value_based.ValueBasedLearner, "state_dict", "checkpoint: state to tensors")
    split.wrap(value_based.ValueBasedLearner, "load_state_dict", "resume (checkpoint load)")
    if learners.runner.SummaryWriter is not None:
        split.wrap(learners.runner.SummaryWriter, "add_scalar", "logging (tensorboard)")


def measure_split(run_dir: Path, episodes: int, profile: Path | None) -> tuple[dict, CpuSplit]:
    """Continue a copy of the run in ``run_dir`` for ``episodes`` more; its CPU split and counts."""
    saved = json.loads((run_dir / "config.json").read_text())
    done = int(checkpoint.load(run_dir / "checkpoint.pt")["runner"]["episodes"])
    split = CpuSplit()
    with tempfile.TemporaryDirectory() as tmp:
        out = Path(tmp) / "run"
        shutil.copytree(run_dir, out, ignore=shutil.ignore_patterns("tensorboard"))
        setup = resolve_setup(saved["learner"], saved["scenario"]["id"], saved["scenario"]["options"],
                              saved["preset"], {**saved["overrides"], "episodes": done + episodes}, saved["seed"])
        setup = resumed_setup(setup, out)
        _instrument(split)
        profiler = cProfile.Profile() if profile else None
        try:
            split.mark = start = time.process_time()
            wall = time.perf_counter()
            if profiler:
                profiler.enable()
            result = train(setup, out, resume=True, progress=False)
            if profiler:
                profiler.disable()
                profiler.dump_stats(str(profile))
            split._charge()
            total, wall = time.process_time() - start, time.perf_counter() - wall
        finally:
            split.restore()
    return {"from": done, "episodes": result.episodes - done, "cpu": total, "wall": wall}, split


def main_split(args) -> None:
    run_dir = Path(args.split)
    print(f"# CPU split of {run_dir} continued (1 thread; load average {os.getloadavg()[0]:.1f} at the start)\n")
    r, split = measure_split(run_dir, args.episodes, Path(args.profile) if args.profile else None)
    resume = sum(v for k, v in split.seconds.items() if k.startswith("resume"))
    stretch = r["cpu"] - resume
    print(f"episodes {r['from']} -> {r['from'] + r['episodes']}: {r['cpu']:.1f} CPU s ({r['wall']:.1f} s wall), "
          f"of which resuming {resume:.1f} s; the stretch {stretch:.1f} CPU s = "
          f"{stretch / r['episodes'] * 100:.2f} s per 100 episodes; load average {os.getloadavg()[0]:.1f} at the end\n")
    print(f"| category | calls | CPU s | s per 100 episodes | share |")
    print("|---|---|---|---|---|")
    for name, seconds in sorted(split.seconds.items(), key=lambda kv: -kv[1]):
        if name.startswith("resume"):
            continue
        print(f"| {name} | {split.calls.get(name, '')} | {seconds:.2f} | {seconds / r['episodes'] * 100:.2f} | "
              f"{seconds / stretch:.1%} |")
    saves = split.calls.get("checkpoint: write", 0)
    if saves:
        seconds = sum(v for k, v in split.seconds.items() if k.startswith("checkpoint"))
        print(f"\ncheckpoints: {saves} written, {seconds / saves:.2f} CPU s each "
              f"(a run writes one every checkpoint_every episodes and one at its end)")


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
    parser.add_argument("--split", metavar="RUN_DIR", help="continue a copy of this run for --episodes, split its CPU")
    parser.add_argument("--profile", metavar="FILE", help="with --split: also write a cProfile of the stretch")
    args = parser.parse_args()
    torch.set_num_threads(1)
    torch.optim.Adam([torch.zeros(1, requires_grad=True)])  # pay torch's one-time optimizer import up front
    if args.updates:
        main_updates(args)
        return
    if args.split:
        main_split(args)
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
