"""Physics twin speed: simulated seconds per wall second per warehouse arena, every robot busy.

Usage: python benchmarks/physics_speed.py [--seconds S] [--only SUBSTRING] [--mobile NAME] [--arm NAME] [--repeat N] [--profile N]

Every robot runs a controller all the time (a scripted team: the Fetch searches tools and passes
them to TurtleBots waiting at the table; each TurtleBot cycles Go-Tool, Go-W(i), Go-TR, and the
human takes the tool, which goes back to its stack).  One thread.  Reported per arena:

* ``x real``: simulated seconds per wall second and per CPU second (target >= 100, issue 4);
* ``physics``: the share of CPU time spent in ``mj_step`` (the raw physics of the same scene);
* ``controllers``: IK, planning, tracking, macro-action logic (target <= 30 %), starting the macro-actions
  included (a start plans the TurtleBot's path with OMPL, or sets up the Fetch's pick) — the share of the
  starts is printed beside it; the scripted team's own decisions are timed apart;
* the raw physics alone in x real time, and the controllers' cost per control tick.

Shares and costs are CPU time (``time.process_time``): on a shared machine wall time also counts
the other jobs' turns.  ``--repeat N`` measures every arena N times (in N rounds over the arenas, so a
noisy minute does not fall on one arena only) and prints the median of each figure, with the best run's
x real beside it: the same code runs the same episodes every time, so the spread is the machine's, and
the best run is what the code does undisturbed (as ``timeit`` advises).  The target is read on the
median: what a run on this machine typically gives.  ``--profile N`` instead prints, per arena, where the controllers' time goes:
the IK, the rest of the arm, tracking, planning and the basket wake checks timed around their entry
points, then the N controller functions (``controllers/``, mink, daqp) with the most CPU time of their
own under cProfile (which inflates many small Python calls against a few native ones: read it for ranks).
"""

from __future__ import annotations

import argparse
import cProfile
import io
import math
import os
import platform
import pstats
import statistics
import sys
import time
from pathlib import Path

import mujoco
from tqdm import tqdm

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))

from controllers.protocol import Status  # noqa: E402
from twin import arena  # noqa: E402

ARENAS = ["warehouse-single", "warehouse-a", "warehouse-a-fast", "warehouse-b", "warehouse-c", "warehouse-d", "warehouse-e"]


class BusyTeam:
    """A scripted team that keeps every robot busy."""

    def __init__(self, a: arena.Arena, seed: int = 0) -> None:
        self.a = a
        self.team = a.team(seed=seed)
        self.next_type = 0
        self.delivered = 0
        self.policy_time = 0.0  # CPU s of the scripted team's own decisions (not controllers)
        self.start_time = 0.0  # CPU s of the macro-actions' starts it asks for (controllers: planning, pick set-up)

    def _start(self, agent: int, action: int) -> None:
        t0 = time.process_time()
        self.team.start(agent, action)
        self.start_time += time.process_time() - t0

    def decide(self) -> None:
        t = self.team
        go_tool, go_tr = t.n_humans + 1, t.n_humans
        for i in range(t.n_bots):
            if t.status(i) is Status.RUNNING:
                continue
            last = t.actions[i]
            if last == go_tool:
                action = i % t.n_humans if t.tools_in(t.bots[i]) else go_tool
            elif 0 <= last < t.n_humans:
                for tool in t.tools_in(t.bots[i]):  # the human takes the tools; they go back to their stack
                    self.a.restock(tool)
                    self.delivered += 1
                action = go_tr
            else:
                action = go_tool
            self._start(i, action)
        f = t.fetch
        if t.status(f) is not Status.RUNNING:
            waiting = [i for i in range(t.n_bots) if t.go_tools[i].status is Status.RUNNING and t.go_tools[i].waiting]
            if t.staged and waiting:
                self._start(f, 1 + waiting[0])
            elif len(t.staged) < len(self.a.layout.staging_slots):
                j = self.next_type
                self.next_type = (self.next_type + 1) % t.n_types
                self._start(f, 1 + t.n_bots + j)
            else:
                self._start(f, 0)

    def tick(self) -> None:
        t0, started = time.process_time(), self.start_time
        self.decide()
        self.policy_time += time.process_time() - t0 - (self.start_time - started)
        self.team.tick()


def measure(scenario: str, seconds: float, mobile: str | None, arm: str | None, **overrides) -> dict:
    a = arena.build(scenario, mobile=mobile, arm=arm, **overrides)
    busy = BusyTeam(a)
    sim = a.sim
    m, d = a.model, a.data
    physics = 0.0
    step = mujoco.mj_step
    n_sub = sim.substeps

    def advance(ticks: int = 1) -> None:
        nonlocal physics
        t0 = time.process_time()
        for _ in range(ticks):
            step(m, d, n_sub)
        physics += time.process_time() - t0
        sim.ticks += ticks

    sim.advance = advance
    ticks = max(1, round(seconds / sim.control_dt))
    for _ in range(10):  # warm-up
        busy.tick()
    physics = 0.0
    busy.policy_time = busy.start_time = 0.0
    t0 = time.perf_counter()
    c0 = time.process_time()
    for _ in range(ticks):
        busy.tick()
    wall = time.perf_counter() - t0
    cpu = time.process_time() - c0
    simulated = ticks * sim.control_dt
    team = busy.team
    return {
        "scenario": scenario,
        "x_real": simulated / wall,
        "x_real_cpu": simulated / cpu,
        "physics_share": physics / cpu,
        "policy_share": busy.policy_time / cpu,
        "controller_share": (cpu - physics - busy.policy_time) / cpu,
        "start_share": busy.start_time / cpu,
        "raw_x_real": simulated / physics,
        "controller_us_per_tick": (cpu - physics - busy.policy_time) / ticks * 1e6,
        "ik_steps": team.manip.ik_steps,
        "plans": sum(n.planner.plans for n in team.navs),
        "delivered": busy.delivered,
        "staged_ever": len([x for x in team.log if x.startswith("staged")]),
        "passed": len([x for x in team.log if x.startswith("passed")]),
    }


def timed_parts(scenario: str, seconds: float, mobile: str | None, arm: str | None, **overrides) -> dict[str, float]:
    """CPU s per controller part over the busy team's ticks, timed around the parts' entry points.

    The timers cost about a microsecond per call: far less than cProfile's per-call overhead, which
    inflates many small Python calls against a few native ones."""
    from controllers.diff_drive import DiffDriveTracker
    from controllers.manipulation import ArmIK, Manipulator
    from controllers.navigation import Planner2D
    from controllers.warehouse import WarehouseTeam

    spent: dict[str, float] = {}
    entries = {"IK": (ArmIK, "step"), "arm": (Manipulator, "_step"), "tracking": (DiffDriveTracker, "_step"),
               "planning": (Planner2D, "plan"), "basket wake": (WarehouseTeam, "_wake_carried_tools"),
               "team tick": (WarehouseTeam, "tick"), "team start": (WarehouseTeam, "start")}
    originals = {name: getattr(cls, fn) for name, (cls, fn) in entries.items()}

    def timer(name, f):
        def timed(*args, **kw):
            t0 = time.process_time()
            try:
                return f(*args, **kw)
            finally:
                spent[name] = spent.get(name, 0.0) + time.process_time() - t0
        return timed

    a = arena.build(scenario, mobile=mobile, arm=arm, **overrides)
    busy = BusyTeam(a)
    for _ in range(10):  # warm-up
        busy.tick()
    physics = 0.0
    m, d, n_sub, sim = a.model, a.data, a.sim.substeps, a.sim

    def advance(ticks: int = 1) -> None:
        nonlocal physics
        t0 = time.process_time()
        for _ in range(ticks):
            mujoco.mj_step(m, d, n_sub)
        physics += time.process_time() - t0
        sim.ticks += ticks

    sim.advance = advance
    for name, (cls, fn) in entries.items():
        setattr(cls, fn, timer(name, originals[name]))
    try:
        for _ in range(max(1, round(seconds / sim.control_dt))):
            busy.tick()
    finally:
        for name, (cls, fn) in entries.items():
            setattr(cls, fn, originals[name])
    controllers = spent["team tick"] + spent.get("team start", 0.0) - physics  # the starts plan (outside the ticks)
    parts = {"IK": spent.get("IK", 0.0), "arm without the IK": spent.get("arm", 0.0) - spent.get("IK", 0.0),
             "tracking": spent.get("tracking", 0.0), "planning": spent.get("planning", 0.0),
             "basket wake": spent.get("basket wake", 0.0)}
    parts["other"] = controllers - sum(parts.values())
    return {"physics": physics, "controllers": controllers, **parts}


def profile(scenario: str, seconds: float, mobile: str | None, arm: str | None, top: int, **overrides) -> str:
    """Where the controllers' CPU time goes: timed parts, then cProfile's costliest controller functions."""
    parts = timed_parts(scenario, seconds, mobile, arm, **overrides)
    c = parts["controllers"]
    shares = ", ".join(f"{k} {100 * v / c:.0f} %" for k, v in parts.items() if k not in ("physics", "controllers"))
    out = io.StringIO()
    out.write(f"## {scenario}: mj_step {parts['physics']:.2f} CPU s, controllers {c:.2f} CPU s "
              f"({100 * c / (c + parts['physics']):.0f} % of the two): {shares}\n")
    a = arena.build(scenario, mobile=mobile, arm=arm, **overrides)
    busy = BusyTeam(a)
    for _ in range(10):  # warm-up
        busy.tick()
    prof = cProfile.Profile(time.process_time)
    prof.enable()
    for _ in range(max(1, round(seconds / a.sim.control_dt))):
        busy.tick()
    prof.disable()
    pstats.Stats(prof, stream=out).sort_stats("tottime").print_stats(r"controllers|mink|daqp", top)
    return out.getvalue()


def row(runs: list[dict]) -> str:
    """One table row: each figure the median over ``runs``; with several runs the best x real beside it."""
    med = {k: statistics.median(r[k] for r in runs) for k in runs[0] if k != "scenario"}

    def best(key: str) -> str:
        return f" [{max(r[key] for r in runs):.0f}]" if len(runs) > 1 else ""

    flag = "" if med["x_real_cpu"] >= 100 and med["controller_share"] <= 0.3 else " (below target)"
    return (f"| {runs[0]['scenario']} | {med['x_real']:.0f}{best('x_real')} | {med['x_real_cpu']:.0f}{best('x_real_cpu')}{flag} | "
            f"{100 * med['physics_share']:.0f} % | {100 * med['controller_share']:.0f} % "
            f"(of it {100 * med['start_share']:.0f} % starting macro-actions; +{100 * med['policy_share']:.0f} % scripted policy) | "
            f"{med['raw_x_real']:.0f}{best('raw_x_real')} | "
            f"{med['controller_us_per_tick']:.0f} | {med['passed']:.0f} | {med['delivered']:.0f} |")


def _span(values: list[float]) -> str:
    lo, hi = min(values), max(values)
    return f"{lo:.2f}" if hi - lo < 0.005 else f"{lo:.2f}–{hi:.2f}"


def main() -> None:
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--seconds", type=float, default=60.0, help="simulated seconds per arena")
    p.add_argument("--only", default="")
    p.add_argument("--mobile", default=None)
    p.add_argument("--arm", default=None)
    p.add_argument("--timestep", type=float, default=None, help="override [physics] timestep")
    p.add_argument("--control-period", type=float, default=None, help="override [physics] control_period")
    p.add_argument("--repeat", type=int, default=1, metavar="N",
                   help="measure each arena N times; print medians, the best x real in brackets")
    p.add_argument("--profile", type=int, default=0, metavar="N", help="print the N costliest controller functions")
    args = p.parse_args()
    if args.repeat < 1:
        p.error(f"--repeat must be at least 1 (got {args.repeat})")
    overrides = {k: v for k, v in (("timestep", args.timestep), ("control_period", args.control_period)) if v}
    if args.profile:
        for s in ARENAS:
            if args.only in s:
                print(profile(s, args.seconds, args.mobile, args.arm, args.profile, **overrides), flush=True)
        return
    repeat = f", median of {args.repeat} runs (best run in brackets)" if args.repeat > 1 else ""
    print(f"# physics twin speed — {platform.processor() or platform.machine()}, python {platform.python_version()}, "
          f"mujoco {mujoco.__version__}, {args.seconds:.0f} s simulated per arena, one thread{repeat}")
    print("| arena | x real time (wall) | x real (CPU time) | physics share (CPU) | controllers share (CPU) | "
          "raw physics x real (CPU) | controllers CPU µs/tick | passes | deliveries |")
    print("|---|---|---|---|---|---|---|---|---|")
    arenas = [s for s in ARENAS if args.only in s]
    runs: dict[str, list[dict]] = {s: [] for s in arenas}
    loads = []
    with tqdm(total=len(arenas) * args.repeat, desc="arena runs", leave=False, disable=args.repeat == 1) as bar:
        for _ in range(args.repeat):
            for s in arenas:
                runs[s].append(measure(s, args.seconds, args.mobile, args.arm, **overrides))
                loads.append(os.getloadavg()[0])
                bar.update()
                if args.repeat == 1:
                    print(row(runs[s]), flush=True)
    if args.repeat > 1:
        for s in arenas:
            print(row(runs[s]), flush=True)
    print(f"\nTargets (issue 4): >= 100x real time; controllers <= 30 % of the time.  "
          f"Load average while measuring: {_span(loads)} (2 cores; other work slows the figures).")


if __name__ == "__main__":
    main()
