"""The ``twin`` command line (SPEC §6)."""

from __future__ import annotations

import argparse
import ast
import subprocess
import sys
from importlib.metadata import entry_points
from pathlib import Path
from typing import Any, Sequence

from tqdm import tqdm

from twin import registry
from twin.policies import RandomPolicy
from twin.rollout import run_episode, summarise
from twin.viz.outputs import EpisodeOutputs
from twin.viz.outputs import add_arguments as add_output_arguments


def parse_assignment(text: str) -> tuple[str, Any]:
    """``NAME=VALUE`` with a Python literal value (strings may be bare), for ``-o`` and ``--set``.

    ``true`` / ``false`` are booleans too, as the presets (TOML) write them.
    """
    if "=" not in text:
        raise argparse.ArgumentTypeError(f"expected NAME=VALUE, got {text!r}")
    name, raw = text.split("=", 1)
    if raw.strip() in ("true", "false"):
        return name.strip(), raw.strip() == "true"
    try:
        value = ast.literal_eval(raw)
    except (ValueError, SyntaxError):
        value = raw
    return name.strip(), value


def cmd_list(args: argparse.Namespace) -> int:
    for scenario_id in registry.scenario_ids():
        env = registry.make(scenario_id)
        domain = env.domain
        print(f"{scenario_id}  (version {env.version}, horizon {env.horizon}, gamma {env.gamma})")
        print(f"    {env.engine.domain.__class__.__doc__.strip().splitlines()[0]}")
        options = registry.entry(scenario_id).options
        print(f"    options: {', '.join(f'{k}:{v.__name__}' for k, v in sorted(options.items()))}")
        for i, agent in enumerate(domain.agents):
            print(f"    {agent}: obs {domain.obs_sizes[i]}, actions {len(domain.action_names[i])} "
                  f"[{', '.join(domain.action_names[i])}]")
        print(f"    state {domain.state_size}; fidelities: {', '.join(registry.entry(scenario_id).fidelities)}")
    from twin import robots

    print("robots (physics twin): " + ", ".join(f"{name} ({robots.get(name).kind})" for name in robots.names()))
    for ep in sorted(entry_points(group=LISTING_GROUP), key=lambda e: e.name):
        try:
            lines = ep.load()()
        except Exception as exc:  # a broken plugin must not hide the scenarios
            print(f"twin: warning: listing plugin {ep.name!r} ({ep.value}) failed: {exc}", file=sys.stderr)
            continue
        print("\n".join(lines))
    return 0


def _policy(name: str, env, seed: int):
    if name == "random":
        return RandomPolicy(env.domain, seed)
    module = registry.entry(env.scenario_id).module
    if not hasattr(module, "scripted_policy"):
        raise SystemExit(f"scenario {env.scenario_id!r} has no scripted policy")
    return module.scripted_policy(env.domain)


def cmd_rollout(args: argparse.Namespace) -> int:
    env = registry.make(args.scenario, args.fidelity, **dict(args.option))
    policy = _policy(args.policy, env, args.seed)
    outputs = EpisodeOutputs.from_args(args, env)
    outputs.attach()
    results = []
    for k in tqdm(range(args.episodes), desc=f"{args.scenario} {args.policy}", disable=args.episodes < 20):
        results.append(run_episode(env, policy, seed=args.seed + k))
    for line in outputs.close():
        print(line)
    s = summarise(results)
    print(f"scenario {args.scenario} (version {env.version}) policy {args.policy}, {s.episodes} episodes")
    print(f"mean return            {s.mean_return:.2f}")
    print(f"mean discounted return {s.mean_discounted_return:.2f}  (gamma {env.gamma})")
    print(f"success rate           {s.success_rate:.2f}")
    print(f"mean episode ticks     {s.mean_ticks:.1f}")
    return 0


def cmd_calibrate(args: argparse.Namespace) -> int:
    from twin.calibration import calibrate

    result = calibrate(args.scenario, args.trials, seed=args.seed, policy=args.policy, **dict(args.option))
    out = result.write(args.out or Path("calibration") / f"{args.scenario}.json")
    print(f"calibration of {args.scenario} (version {result.version}), {args.trials} {args.policy} episodes -> {out}")
    print(f"{'macro-action':<22} {'count':>6} {'success':>8} {'mean ticks':>11}  quantiles 10/50/90 %")
    for family, pooled in result.macro_actions.items():
        rows = [(family, pooled)]
        for action, own in pooled.get("per_action", {}).items():
            rows.append(("  " + action, own))
            for slot, in_slot in own.get("per_slot", {}).items():
                for n, with_staged in in_slot.get("per_staged", {}).items():
                    rows.append((f"    slot {slot}, {n} staged", with_staged))
                    rows += [(f"      onto {load} in basket", e) for load, e in with_staged.get("per_load", {}).items()]
        for name, entry in rows:
            q = entry["duration"]["quantiles"]
            print(f"{name:<22} {entry['count']:>6} {entry['success_rate']:>8.2f} "
                  f"{entry['duration']['mean']:>11.2f}  {q['0.1']:g} / {q['0.5']:g} / {q['0.9']:g}")
    print(f"TurtleBot speed {result.speed} m per tick (straight-line, Go-W and Go-TR)")
    return 0


def cmd_view(args: argparse.Namespace) -> int:
    path = Path(args.recording)
    if not path.is_file():
        raise ValueError(f"no recording file {path}")
    try:
        return subprocess.call([sys.executable, "-m", "rerun", str(path)])
    except OSError as exc:
        raise ValueError(f"cannot start the rerun viewer: {exc}") from exc


def build_parser() -> argparse.ArgumentParser:
    parser = argparse.ArgumentParser(prog="twin", description=__doc__)
    sub = parser.add_subparsers(dest="command", required=True)

    p = sub.add_parser("list", help="list scenarios with their agents, spaces, horizon, gamma and version")
    p.set_defaults(func=cmd_list)

    p = sub.add_parser("rollout", help="run a random or scripted policy and report returns")
    p.add_argument("scenario")
    p.add_argument("--policy", choices=["random", "scripted"], default="random")
    p.add_argument("--episodes", type=int, default=10)
    p.add_argument("--seed", type=int, default=0)
    p.add_argument("--option", "-o", type=parse_assignment, action="append", default=[],
                   help="scenario option NAME=VALUE, e.g. -o grid=10 -o primitive=True")
    p.add_argument("--fidelity", default="abstract", choices=list(registry.FIDELITIES))
    add_output_arguments(p)
    p.set_defaults(func=cmd_rollout)

    p = sub.add_parser("calibrate", help="time the physics twin's macro-actions; write a calibration file "
                                         "for the abstract scenario's calibration=PATH option")
    p.add_argument("scenario")
    p.add_argument("--trials", type=int, default=20, help="episodes to play on the twin")
    p.add_argument("--policy", default="scripted",
                   help="scripted, stocked (its Fetch fills both staging slots), piling (stocked, and its "
                        "TurtleBots wait for three tools), random, or a comma-separated mix "
                        "played in turn (default: scripted)")
    p.add_argument("--seed", type=int, default=0)
    p.add_argument("--out", metavar="FILE.json", help="default: calibration/SCENARIO.json")
    p.add_argument("--option", "-o", type=parse_assignment, action="append", default=[],
                   help="twin option NAME=VALUE, e.g. -o mobile=turtlebot3_waffle_pi -o horizon=100")
    p.set_defaults(func=cmd_calibrate)

    p = sub.add_parser("view", help="open a recording in the rerun viewer")
    p.add_argument("recording", metavar="FILE.rrd")
    p.set_defaults(func=cmd_view)
    _register_plugins(sub)
    return parser


PLUGIN_GROUP = "twin.commands"
# entry points naming a function that returns the lines other packages add to ``twin list`` (e.g. learners)
LISTING_GROUP = "twin.listings"


def _register_plugins(sub) -> None:
    """Add the subcommands other packages declare in the ``twin.commands`` entry-point group.

    Each entry point names a function ``register(subparsers)``.  This keeps
    dependencies one-way: e.g. ``learners`` provides ``train`` and ``eval``
    without ``twin`` importing it.  A plugin that fails to load is reported and
    skipped, so the built-in commands keep working.
    """
    for ep in sorted(entry_points(group=PLUGIN_GROUP), key=lambda e: e.name):
        try:
            ep.load()(sub)
        except Exception as exc:  # a broken plugin must not take the whole CLI down
            print(f"twin: warning: command plugin {ep.name!r} ({ep.value}) failed to load: {exc}", file=sys.stderr)


def main(argv: Sequence[str] | None = None) -> int:
    args = build_parser().parse_args(argv)
    try:
        return args.func(args)
    except (registry.UnknownScenarioError, registry.OptionError, ValueError) as exc:
        print(f"twin: error: {exc}", file=sys.stderr)
        return 2


if __name__ == "__main__":
    sys.exit(main())
