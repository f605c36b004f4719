"""Transfer table: learners trained on the abstract scenario, their return there and on the physics twin.

Usage: python benchmarks/transfer.py [--scenarios ID ...] [--learners NAME ...] [--episodes N]
           [--eval-episodes M] [--out DIR] [--preset NAME] [--set KEY=VALUE ...] [-o NAME=VALUE ...] [--tag TAG]
           [--table FILE.md] [--force] [--resume]

For every scenario × learner the run directory ``OUT/<scenario>/<learner>[-TAG]``
is reused when it holds a checkpoint (trained by this script or by ``twin
train --out``; ``--resume`` first continues its training up to the budget);
otherwise the learner trains there on the abstract scenario
(its preset, then ``--episodes``/``--set``; ``-o`` scenario options, e.g.
``calibration=PATH``).  SIGTERM or Ctrl-C during training stops it at a
checkpoint (as ``twin train`` does), the row evaluates that policy, and the
runs after it are not started (the same command with ``--resume`` goes on).  The
greedy policy then plays the same M seeds on the scenario it was trained on and on the twin (``fidelity="physics"``, the
options the twin takes).  The table holds the return (mean ± s.e. over the
episodes; the warehouse's gamma is 1, so it is also the discounted return),
the share of episodes finished before the horizon, the mean episode length in
ticks, and the gap (twin − abstract) / |abstract|.  Rows print as they finish
and the whole table is written to ``--table``.
"""

from __future__ import annotations

import argparse
import json
import os
import statistics
import sys
import time
from dataclasses import dataclass
from pathlib import Path

import numpy as np
import torch

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))

from learners.buffers import Episode  # noqa: E402
from learners.cli import StopRequest  # noqa: E402
from learners.presets import resolve_setup, resumed_setup  # noqa: E402
from learners.runner import episode_seed, load_policy, run_episodes, train  # noqa: E402
from twin.cli import parse_assignment  # noqa: E402

TRANSFER_STREAM = 3   # episode seeds of their own, apart from training (0), evaluation (1) and `twin eval` (2)
HEADER = ("| scenario | learner | training episodes | abstract return | twin return | gap | "
          "finished abstract / twin | ticks abstract / twin | twin eval wall |")


@dataclass
class Fidelity:
    """One fidelity's greedy episodes, summarized."""

    returns: list[float]
    finished: float
    ticks: float

    @classmethod
    def of(cls, episodes: list[Episode]) -> "Fidelity":
        return cls([e.ret for e in episodes], statistics.fmean(e.terminated for e in episodes),
                   statistics.fmean(float(e.tick[-1]) for e in episodes))

    @property
    def mean(self) -> float:
        return statistics.fmean(self.returns)

    def cell(self) -> str:
        se = statistics.stdev(self.returns) / len(self.returns) ** 0.5 if len(self.returns) > 1 else 0.0
        return f"{self.mean:.1f} ± {se:.1f}"


def trained_run(scenario: str, learner: str, run_dir: Path, args: argparse.Namespace) -> tuple[Path, bool]:
    """The run's checkpoint (reused if the directory holds one, continued first with --resume, else trained there
    now) and whether a stop request cut its training short."""
    ckpt = run_dir / "checkpoint.pt"
    if ckpt.exists() and not args.resume:
        print(f"{scenario} {learner}: reusing {ckpt}", flush=True)
        return ckpt, False
    overrides = dict(args.settings)
    if args.episodes is not None:
        overrides["episodes"] = args.episodes
    setup = resolve_setup(learner, scenario, dict(args.option), args.preset, overrides, args.seed)
    resume = ckpt.exists()
    if resume:
        setup = resumed_setup(setup, run_dir)
    print(f"{scenario} {learner}: {'continuing' if resume else 'training'} to {setup.run.episodes} episodes -> {run_dir}",
          flush=True)
    with StopRequest() as stop:
        result = train(setup, run_dir, resume=resume, progress=True, stop_requested=stop.is_set)
    if not result.finished:
        print(f"{scenario} {learner}: stopped after {result.episodes} episodes; evaluating that checkpoint "
              f"(--resume continues it)", flush=True)
    if result.evaluations:
        episode, discounted, _ = result.evaluations[-1]
        print(f"{scenario} {learner}: last training evaluation {discounted:.1f} after {episode} episodes, "
              f"{result.wall_time:.0f} s", flush=True)
    return ckpt, not result.finished


def transfer_row(scenario: str, learner: str, ckpt: Path, args: argparse.Namespace) -> str:
    """Greedy episodes of one checkpoint on its training scenario and on the twin, same seeds."""
    policy = load_policy(ckpt, fidelity="physics", force=args.force)
    config = ckpt.parent / "config.json"  # written by every training run beside its checkpoint
    budget = json.loads(config.read_text())["run"]["episodes"] if config.is_file() else policy.episodes
    if policy.episodes < budget:  # a reused checkpoint of a run stopped early (the row says how far it got)
        print(f"{scenario} {learner}: {ckpt} is an unfinished run ({policy.episodes} of {budget} episodes); "
              f"evaluating it as it is (--resume continues it first)", flush=True)
    seeds = [episode_seed(args.seed, TRANSFER_STREAM, j) for j in range(args.eval_episodes)]
    slots = min(args.envs, len(seeds))
    abstract = Fidelity.of(run_episodes([policy.make_trained_env() for _ in range(slots)], policy.controller,
                                        seeds, "greedy", 0.0, np.random.default_rng(args.seed)))
    start = time.perf_counter()
    physics = Fidelity.of(run_episodes([policy.make_env() for _ in range(slots)], policy.controller,
                                       seeds, "greedy", 0.0, np.random.default_rng(args.seed)))
    wall = time.perf_counter() - start
    gap = f"{100 * (physics.mean - abstract.mean) / abs(abstract.mean):+.1f} %" if abstract.mean else "—"
    options = policy.trained_on.get("options") or {}
    name = learner + "".join(f" {k}={Path(str(v)).name}" for k, v in options.items())
    return (f"| {scenario} | {name} | {policy.episodes} | {abstract.cell()} | {physics.cell()} | {gap} | "
            f"{abstract.finished:.2f} / {physics.finished:.2f} | {abstract.ticks:.0f} / {physics.ticks:.0f} | "
            f"{wall:.0f} s |")


def main() -> None:
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--scenarios", nargs="+", default=["warehouse-a"])
    p.add_argument("--learners", nargs="+", default=["mac_iaicc", "mac_iac", "mac_cac", "parallel_macdec_ddrqn"])
    p.add_argument("--episodes", type=int, help="training budget (default: the preset's)")
    p.add_argument("--eval-episodes", type=int, default=20, help="greedy episodes per fidelity (same seeds)")
    p.add_argument("--envs", type=int, default=4, help="environments stepped in lockstep while evaluating")
    p.add_argument("--seed", type=int, default=0)
    p.add_argument("--out", type=Path, default=Path("runs/transfer"))
    p.add_argument("--preset", help="preset name (default: the one written for the scenario and options; with "
                                    "-o calibration=... none matches, so name it, e.g. --preset warehouse-a)")
    p.add_argument("--tag", help="run directories OUT/<scenario>/<learner>-TAG (e.g. 'calibrated')")
    p.add_argument("--set", dest="settings", type=parse_assignment, action="append", default=[], metavar="KEY=VALUE",
                   help="training setting over the preset, e.g. --set epsilon_decay_episodes=2500")
    p.add_argument("--option", "-o", type=parse_assignment, action="append", default=[], metavar="NAME=VALUE",
                   help="abstract scenario option for training, e.g. -o calibration=benchmarks/data/x.json")
    p.add_argument("--table", type=Path, help="also write the Markdown table here")
    p.add_argument("--force", action="store_true",
                   help="evaluate checkpoints whose scenario version differs (e.g. only its [physics] table changed)")
    p.add_argument("--resume", action="store_true",
                   help="continue a run directory's stopped training (same settings and budget) before evaluating it")
    args = p.parse_args()
    if args.eval_episodes < 2:
        p.error(f"--eval-episodes must be at least 2 for a standard error, got {args.eval_episodes}")
    torch.set_num_threads(1)
    lines = [f"greedy policies, {args.eval_episodes} episodes per fidelity (same seeds), mean ± s.e. of the return",
             "", HEADER, "|" + "---|" * HEADER.count(" | ") + "---|"]
    print("\n".join(lines), flush=True)
    runs = [(scenario, learner) for scenario in args.scenarios for learner in args.learners]
    for k, (scenario, learner) in enumerate(runs):
        run_dir = args.out / scenario / (f"{learner}-{args.tag}" if args.tag else learner)
        ckpt, stopped = trained_run(scenario, learner, run_dir, args)
        row = transfer_row(scenario, learner, ckpt, args)
        print(row, flush=True)
        lines.append(row)
        if args.table:
            args.table.parent.mkdir(parents=True, exist_ok=True)
            args.table.write_text("\n".join(lines) + "\n")
        if stopped:
            if runs[k + 1:]:
                print(f"stopped: {len(runs) - k - 1} run(s) not started ({', '.join(' '.join(r) for r in runs[k + 1:])})",
                      flush=True)
            break
    print(f"\nLoad average at the end: {os.getloadavg()[0]:.2f} (2 cores).")


if __name__ == "__main__":
    main()
