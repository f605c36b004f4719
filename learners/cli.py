"""``twin train`` and ``twin eval``, registered through the ``twin.commands`` entry points.

The heavy imports (torch) happen inside the commands, so that registering
them keeps ``twin list`` and the other built-in commands quick.
"""

from __future__ import annotations

import argparse
import signal
import sys
from pathlib import Path

from learners.registry import learner_class, learner_names
from twin import registry
from twin.cli import parse_assignment
from twin.viz.outputs import EpisodeOutputs, EvaluationRecordings
from twin.viz.outputs import add_arguments as add_output_arguments

CLI_EVAL_STREAM = 2


def _fail(exc: Exception) -> int:
    print(f"twin: error: {exc}", file=sys.stderr)
    return 2


def register_train(sub) -> None:
    p = sub.add_parser("train", help="train a learner on a scenario (progress bar, CSV log, checkpoints)",
                       description="Train a learner.  Settings come from the learner's defaults, then the preset "
                                   "(by default the one written for this scenario, if any), then --set, "
                                   "then --episodes/--envs.")
    p.add_argument("scenario")
    p.add_argument("--learner", required=True, help=f"one of {', '.join(learner_names())}")
    p.add_argument("--preset", help="preset name, e.g. warehouse-a or mac_iaicc/warehouse-a")
    p.add_argument("--seed", type=int, default=0)
    p.add_argument("--episodes", type=int, help="training episodes (overrides the preset)")
    p.add_argument("--envs", type=int, help="environments collecting in parallel (overrides the preset)")
    p.add_argument("--out", type=Path, help="run directory (default runs/SCENARIO/LEARNER/seedS)")
    p.add_argument("--resume", action="store_true", help="continue the run in --out from its last checkpoint")
    p.add_argument("--set", dest="settings", type=parse_assignment, action="append", default=[], metavar="KEY=VALUE",
                   help="override a setting, e.g. --set actor_lr=0.0003")
    p.add_argument("--option", "-o", type=parse_assignment, action="append", default=[], metavar="NAME=VALUE",
                   help="scenario option, e.g. -o grid=10")
    p.add_argument("--fidelity", default="abstract", choices=list(registry.FIDELITIES))
    p.add_argument("--no-progress", action="store_true", help="no progress bar")
    p.add_argument("--record", type=Path, metavar="DIR|FILE.rrd",
                   help="record periodic evaluations: one FILE.rrd, or DIR/eval-<episodes>.rrd per evaluation")
    p.add_argument("--record-every-eval", type=int, default=1, metavar="K", help="record every K-th evaluation")
    p.add_argument("--poses-every", type=int, default=1, metavar="K",
                   help="physics twin: body poses every K control periods in the recording (default 1)")
    p.set_defaults(func=cmd_train)


def setup_from_args(args: argparse.Namespace):
    from learners.presets import resolve_setup

    overrides = dict(args.settings)
    if args.episodes is not None:
        overrides["episodes"] = args.episodes
    if args.envs is not None:
        overrides["envs"] = args.envs
    return resolve_setup(args.learner, args.scenario, dict(args.option), args.preset, overrides, args.seed,
                         args.fidelity)


class StopRequest:
    """SIGTERM or a first Ctrl-C asks a training run to stop at its next checkpoint-safe point; a second Ctrl-C aborts."""

    def __enter__(self) -> "StopRequest":
        self._set = False
        self._previous = {sig: signal.signal(sig, self._request) for sig in (signal.SIGTERM, signal.SIGINT)}
        return self

    def __exit__(self, *exc) -> None:
        for sig, handler in self._previous.items():
            signal.signal(sig, handler)

    def _request(self, signum, frame) -> None:
        if self._set and signum == signal.SIGINT:
            raise KeyboardInterrupt
        self._set = True
        print("\ntwin train: stopping after the current training iteration and writing a checkpoint "
              "(Ctrl-C again aborts without one)", file=sys.stderr)

    def is_set(self) -> bool:
        return self._set


def cmd_train(args: argparse.Namespace) -> int:
    import torch

    from learners.presets import PresetError, resumed_setup
    from learners.runner import train

    torch.set_num_threads(1)   # the networks are small: one thread is fastest and leaves the other cores alone
    try:
        setup = setup_from_args(args)
    except (PresetError, ValueError, registry.UnknownScenarioError) as exc:
        return _fail(exc)
    out = args.out or Path("runs") / args.scenario / args.learner / f"seed{args.seed}"
    if not args.resume and (out / "checkpoint.pt").exists():
        return _fail(ValueError(f"{out} already holds a run; pass --resume to continue it or choose another --out"))
    if args.resume:
        setup = resumed_setup(setup, out)
    print(f"training {setup.learner} on {setup.scenario} {setup.scenario_options or ''} "
          f"(preset {setup.preset or 'none: defaults'}), seed {setup.seed}, {setup.run.episodes} episodes -> {out}")
    try:
        recordings = EvaluationRecordings(args.record, args.record_every_eval, args.poses_every) if args.record else None
    except ValueError as exc:
        return _fail(exc)
    with StopRequest() as stop:
        result = train(setup, out, resume=args.resume, progress=not args.no_progress, recordings=recordings,
                       stop_requested=stop.is_set)
    if not result.finished:
        print(f"stopped after {result.episodes} episodes; checkpoint {out / 'checkpoint.pt'} "
              f"(the same command with --resume continues)", file=sys.stderr)
        return 130
    if recordings is not None:
        print(f"recorded evaluations: {', '.join(str(p) for p in dict.fromkeys(recordings.paths)) or 'none'}")
    if result.evaluations:
        episode, discounted, undiscounted = result.evaluations[-1]
        print(f"final evaluation after {episode} episodes: mean discounted return {discounted:.2f}, "
              f"mean return {undiscounted:.2f} ({setup.run.eval_episodes} {setup.run.eval_mode} episodes); "
              f"wall time {result.wall_time:.1f} s")
    print(f"log {out / 'log.csv'}, checkpoint {out / 'checkpoint.pt'}")
    return 0


def register_eval(sub) -> None:
    p = sub.add_parser("eval", help="evaluate a checkpoint's policy, greedy and sampled")
    p.add_argument("checkpoint", type=Path)
    p.add_argument("--episodes", type=int, default=100)
    p.add_argument("--seed", type=int, default=0)
    p.add_argument("--envs", type=int, default=8, help="environments run in parallel")
    p.add_argument("--scenario", help="evaluate on another scenario (default: the one it was trained on)")
    p.add_argument("--option", "-o", type=parse_assignment, action="append", default=None, metavar="NAME=VALUE",
                   help="scenario options (default: the training run's)")
    p.add_argument("--fidelity", choices=list(registry.FIDELITIES), help="default: the training run's")
    p.add_argument("--force", action="store_true",
                   help="evaluate even if the scenario id, version or options differ from training")
    add_output_arguments(p)  # --record, --video: the greedy episodes that the first environment runs
    p.set_defaults(func=cmd_eval)


def cmd_eval(args: argparse.Namespace) -> int:
    import numpy as np

    from learners.runner import episode_seed, evaluate, load_policy

    if args.episodes < 1:
        return _fail(ValueError(f"--episodes must be at least 1, got {args.episodes}"))
    try:
        policy = load_policy(args.checkpoint, args.scenario, dict(args.option) if args.option is not None else None,
                             args.fidelity, args.force)
    except (ValueError, registry.UnknownScenarioError) as exc:
        return _fail(exc)
    envs = [policy.make_env() for _ in range(max(1, min(args.envs, args.episodes)))]
    env = envs[0]
    try:
        outputs = EpisodeOutputs.from_args(args, env)
    except ValueError as exc:
        return _fail(exc)
    seeds = [episode_seed(args.seed, CLI_EVAL_STREAM, j) for j in range(args.episodes)]
    trained = policy.trained_on
    print(f"{args.checkpoint}: {policy.learner} after {policy.episodes} training episodes on "
          f"{trained['id']} {trained['options'] or ''} (version {trained['version']})")
    print(f"evaluating on {env.scenario_id} {dict(env.options)} (version {env.version}), "
          f"{args.episodes} episodes, gamma {env.gamma}")
    if env.fidelity != trained.get("fidelity", "abstract"):
        return _transfer(args, policy, envs, seeds, outputs)
    print(f"{'policy':<8} {'mean return':>12} {'mean discounted return':>24}")
    outputs.attach()
    for mode, label in (("greedy", "greedy"), ("sample", "sampled")):
        result = evaluate(envs, policy.controller, seeds, mode, np.random.default_rng(args.seed))
        if mode == "greedy":
            written = outputs.close()
        print(f"{label:<8} {result.ret:>12.2f} {result.discounted_return:>24.2f}")
    for line in written:
        print(line)
    return 0


def register_bench(sub) -> None:
    from learners.suite import suite_names

    p = sub.add_parser("bench", help="run a benchmark suite (scenarios x learners x seeds), resumable; "
                                     "results table and learning curves",
                       description="Run every scenario x learner x seed of a suite, each in "
                                   "OUT/<scenario>/<learner>/seed<k>/.  Finished runs are skipped, unfinished ones "
                                   "resume from their checkpoint.  Writes OUT/results.csv, OUT/results.md and "
                                   "OUT/curves/<scenario>.png.")
    p.add_argument("suite", help=f"a shipped suite ({', '.join(suite_names())}) or the path of a suite .toml file")
    p.add_argument("--seeds", type=int, help="seeds per scenario and learner (default: the suite's)")
    p.add_argument("--jobs", type=int, default=1, help="runs trained in parallel processes (default 1)")
    p.add_argument("--out", type=Path, help="bench directory (default runs/bench/SUITE)")
    p.add_argument("--episodes", type=int, help="training episodes of every run (overrides presets and suite)")
    p.add_argument("--no-progress", action="store_true", help="no progress bars")
    p.set_defaults(func=cmd_bench)


def _interrupt(signum, frame) -> None:
    raise KeyboardInterrupt


def cmd_bench(args: argparse.Namespace) -> int:
    import time

    from learners.bench import BenchError, run_bench
    from learners.suite import SuiteError, load_suite

    start = time.perf_counter()
    out = args.out
    previous = signal.signal(signal.SIGTERM, _interrupt)  # a terminated bench also stops its worker processes
    try:
        suite = load_suite(args.suite)
        out = out or Path("runs") / "bench" / suite.name
        result = run_bench(suite, out, args.seeds, args.jobs, args.episodes, progress=not args.no_progress)
    except (SuiteError, BenchError) as exc:
        return _fail(exc)
    except KeyboardInterrupt:
        print(f"\ntwin bench: interrupted; finished runs are kept in {out} (the same command continues)",
              file=sys.stderr)
        return 130
    finally:
        signal.signal(signal.SIGTERM, previous)
    print(result.markdown)
    print(f"\n{result.runs} runs: {result.trained} trained, {result.skipped} already finished, "
          f"{len(result.failures)} failed; {time.perf_counter() - start:.0f} s")
    print(f"results {out / 'results.md'}, {out / 'results.csv'}; curves {out / 'curves'}")
    for run, error in result.failures:
        print(f"failed: {run.scenario}/{run.learner}/seed{run.seed}: {error}", file=sys.stderr)
    return 1 if result.failures else 0


def listing() -> list[str]:
    """The learners' section of ``twin list`` (no torch import: names only)."""
    from learners.suite import suite_names

    return [f"learners: {', '.join(learner_names())}",
            f"benchmark suites (twin bench): {', '.join(suite_names())}"]


def _mean_se(values: list[float]) -> tuple[float, float]:
    import statistics

    se = statistics.stdev(values) / len(values) ** 0.5 if len(values) > 1 else 0.0
    return statistics.fmean(values), se


def _transfer(args: argparse.Namespace, policy, envs: list, seeds: list[int], outputs) -> int:
    """The policy on its training fidelity and on the evaluation fidelity, same seeds: the transfer gap."""
    import numpy as np

    from learners.runner import run_episodes

    trained_fidelity = policy.trained_on.get("fidelity", "abstract")
    reference = [policy.make_trained_env() for _ in envs]
    fidelity = envs[0].fidelity
    print(f"{'policy':<8} {'fidelity':<9} {'mean return ± s.e.':>22} {'mean discounted return ± s.e.':>32}")
    outputs.attach()
    written: list[str] = []
    for mode, label in (("greedy", "greedy"), ("sample", "sampled")):
        means = {}
        for name, group in ((trained_fidelity, reference), (fidelity, envs)):
            episodes = run_episodes(group, policy.controller, seeds, mode, 0.0, np.random.default_rng(args.seed))
            if mode == "greedy" and group is envs:
                written = outputs.close()
            ret, ret_se = _mean_se([e.ret for e in episodes])
            disc, disc_se = _mean_se([e.discounted_return for e in episodes])
            means[name] = disc
            print(f"{label:<8} {name:<9} {f'{ret:.2f} ± {ret_se:.2f}':>22} {f'{disc:.2f} ± {disc_se:.2f}':>32}")
        gap = means[fidelity] - means[trained_fidelity]
        share = f" ({100 * gap / abs(means[trained_fidelity]):+.1f} %)" if means[trained_fidelity] else ""
        print(f"{label:<8} transfer gap ({fidelity} - {trained_fidelity}, discounted): {gap:+.2f}{share}")
    for line in written:
        print(line)
    return 0
