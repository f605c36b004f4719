"""Transfer gap of a fixed policy: its return on the abstract scenario, the calibrated abstract one, and the twin.

Usage: python benchmarks/twin_transfer.py [--episodes N] [--scenarios ID ...] [--calibration DIR]

The scripted team policy (the abstract scenario's) plays N episodes (seeds
0..N-1) on each fidelity; with ``--calibration DIR`` also on the abstract
scenario with ``calibration=DIR/<scenario>.json`` (files written by ``twin
calibrate``), which shows how much of the gap the calibrated durations
predict.  Mean ± standard error of the (undiscounted; gamma is 1) return and
the success rate.  Learned policies: ``twin eval CHECKPOINT --fidelity
physics`` prints the same comparison.
"""

from __future__ import annotations

import argparse
import os
import statistics
import sys
from pathlib import Path

from tqdm import tqdm

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))

import twin  # noqa: E402
from twin.domains.warehouse import scripted_policy  # noqa: E402


def returns(env, episodes: int, label: str) -> tuple[list[float], float]:
    out, wins = [], 0
    for seed in tqdm(range(episodes), desc=label, leave=False):
        decision = env.reset_decision(seed=seed)
        policy = scripted_policy(env.domain)
        while not decision.done:
            decision = env.step_decision(policy.act(decision))
        out.append(env.engine.episode_return)
        wins += env.domain.succeeded()
    return out, wins / episodes


def mean_se(values: list[float]) -> str:
    se = statistics.stdev(values) / len(values) ** 0.5 if len(values) > 1 else 0.0
    return f"{statistics.fmean(values):.1f} ± {se:.1f}"


def main() -> None:
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--episodes", type=int, default=20)
    p.add_argument("--scenarios", nargs="+", default=["warehouse-a", "warehouse-b", "warehouse-c"])
    p.add_argument("--calibration", type=Path, metavar="DIR", help="directory of <scenario>.json calibration files")
    args = p.parse_args()
    print(f"# scripted policy, {args.episodes} episodes per fidelity, mean ± s.e. of the return (success rate)")
    print("| scenario | abstract | abstract, calibrated | physics twin | gap twin vs abstract | gap twin vs calibrated |")
    print("|---|---|---|---|---|---|")
    for s in args.scenarios:
        nominal, nominal_ok = returns(twin.make(s), args.episodes, f"{s} abstract")
        cal_file = args.calibration / f"{s}.json" if args.calibration else None
        calibrated = None
        if cal_file is not None and cal_file.is_file():
            calibrated, cal_ok = returns(twin.make(s, calibration=str(cal_file)), args.episodes, f"{s} calibrated")
        physics, physics_ok = returns(twin.make(s, fidelity="physics"), args.episodes, f"{s} physics")
        twin_mean = statistics.fmean(physics)

        def gap(ref: list[float]) -> str:
            base = statistics.fmean(ref)
            return f"{100 * (twin_mean - base) / abs(base):+.1f} %"

        cal_cell = f"{mean_se(calibrated)} ({cal_ok:.2f})" if calibrated else "—"
        print(f"| {s} | {mean_se(nominal)} ({nominal_ok:.2f}) | {cal_cell} | {mean_se(physics)} ({physics_ok:.2f}) | "
              f"{gap(nominal)} | {gap(calibrated) if calibrated else '—'} |", flush=True)
    print(f"\nLoad average at the end: {os.getloadavg()[0]:.2f} (2 cores).")


if __name__ == "__main__":
    main()
