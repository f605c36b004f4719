"""Where the raw physics of each arena goes: MuJoCo's stage timers, contacts, solver iterations, narrow-phase pairs.

Usage: python benchmarks/physics_breakdown.py [--ticks N] [--only SUBSTRING] [--mobile NAME] [--arm NAME] [--pairs K]

Runs the busy scripted team of ``physics_speed.py`` (every robot running a controller) for N control
ticks per arena and reports, per MuJoCo step:

* the share of ``mj_step`` in each pipeline stage (``data.timer``; MuJoCo times its stages only while a
  time callback is installed, ``mujoco.set_mjcb_time``: libgomp's ``omp_get_wtime`` through ctypes, which
  MuJoCo calls natively, ~1 µs a step; without libgomp a Python clock, ~10 µs a step of ~50–100);
* contacts, constraint rows, islands, awake trees and degrees of freedom, and the solver's iterations
  (summed over islands; the largest on any step) against ``opt.iterations`` / ``ls_iterations`` / ``tolerance``;
* geom pairs that reached a narrow-phase collision function (MuJoCo's contact filter callback runs for
  exactly those, after the broad phase, the bounding-volume trees and the bounding spheres; it is given
  MuJoCo's own bitmask rule here, so nothing changes) and how many of them produced a contact, with the
  K most frequent pairs.  The pairs are counted in a second run of the same (deterministic) episode:
  the Python callback would slow the timed one;
* with ``--sources``: where the contacts come from, per step, by the kinds of the two geoms (a tool, a
  basket, the table, a finger pad, a wheel, the floor, ...), with the constraint rows they add (each
  contact's ``dim``) — counted in that second run too.
"""

from __future__ import annotations

import argparse
import collections
import ctypes
import ctypes.util
import sys
import time
from pathlib import Path

import mujoco

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))
sys.path.insert(0, str(Path(__file__).resolve().parent))

from physics_speed import ARENAS, BusyTeam  # noqa: E402
from twin import arena  # noqa: E402

STAGES = ["POS_KINEMATICS", "POS_INERTIA", "COL_BROAD", "COL_NARROW", "POS_MAKE", "POS_PROJECT", "VELOCITY",
          "ACTUATION", "CONSTRAINT", "ADVANCE"]


def _clock():
    """A clock MuJoCo can call without Python: libgomp's ``omp_get_wtime`` (seconds), else Python's."""
    path = ctypes.util.find_library("gomp")
    if path:
        f = ctypes.CDLL(path).omp_get_wtime
        f.restype = ctypes.c_double
        return f
    return time.perf_counter


def _run(scenario: str, ticks: int, mobile: str | None, arm: str | None, step) -> arena.Arena:
    """The busy team for ``ticks`` control ticks after 10 of warm-up, each MuJoCo step taken by ``step(model, data)``."""
    a = arena.build(scenario, mobile=mobile, arm=arm)
    busy = BusyTeam(a)
    m, d, sim = a.model, a.data, a.sim
    for _ in range(10):
        busy.tick()
    for i in range(len(d.timer)):  # the warm-up's timings left out
        d.timer[i].duration, d.timer[i].number = 0.0, 0

    def advance(n: int = 1) -> None:
        for _ in range(n * sim.substeps):
            step(m, d)
        sim.ticks += n

    sim.advance = advance
    for _ in range(ticks):
        busy.tick()
    return a


def geom_kind(m: mujoco.MjModel, g: int) -> str:
    """What a geom is, for grouping contacts: ``floor``, ``wall``, ``table``, ``tool``, ``basket``, ``finger pad``, ..."""
    name = m.geom(g).name
    body = m.body(m.geom_bodyid[g]).name
    if m.geom_bodyid[g] == 0:
        return "floor" if name == "floor" else "wall"
    prefix = (name or body).split("/")[0]
    if prefix.startswith("tool_"):
        return "tool"
    if prefix.startswith("turtlebot_"):
        for kind in ("basket", "wheel", "caster"):
            if kind in name:
                return kind
        return "mobile base"
    if prefix == "fetch":
        return "finger pad" if "pad" in name else "arm"
    return prefix.rstrip("_0123456789")


def breakdown(scenario: str, ticks: int, mobile: str | None, arm: str | None) -> dict:
    totals: collections.Counter = collections.Counter()
    most = {"iterations": 0}

    def counted_step(m: mujoco.MjModel, d: mujoco.MjData) -> None:
        mujoco.mj_step(m, d)
        islands = max(1, d.nisland)
        totals.update(steps=1, contacts=d.ncon, rows=d.nefc, islands=d.nisland,
                      iterations=int(d.solver_niter[:islands].sum()), trees_awake=d.ntree_awake, dofs_awake=d.nv_awake)
        most["iterations"] = max(most["iterations"], int(d.solver_niter[:islands].max()))

    mujoco.set_mjcb_time(_clock())
    try:
        a = _run(scenario, ticks, mobile, arm, counted_step)
    finally:
        mujoco.set_mjcb_time(None)
    m, d = a.model, a.data
    step = d.timer[mujoco.mjtTimer.mjTIMER_STEP].duration
    shares = {s: d.timer[getattr(mujoco.mjtTimer, "mjTIMER_" + s)].duration / step for s in STAGES}
    steps_timed = d.timer[mujoco.mjtTimer.mjTIMER_STEP].number

    contype, conaffinity = m.geom_contype.tolist(), m.geom_conaffinity.tolist()
    tested: collections.Counter = collections.Counter()
    touching: collections.Counter = collections.Counter()
    kinds = [geom_kind(a.model, g) for g in range(a.model.ngeom)]
    sources: collections.Counter = collections.Counter()  # (kind, kind) -> contacts over the measured steps
    source_rows: collections.Counter = collections.Counter()
    stepping = [False]  # count the pairs of the measured steps only (not of the warm-up or a tool's move)

    def contact_filter(_m, _d, g1: int, g2: int) -> int:
        drop = not (contype[g1] & conaffinity[g2]) and not (contype[g2] & conaffinity[g1])  # MuJoCo's own rule
        if not drop and stepping[0]:
            tested[min(g1, g2), max(g1, g2)] += 1
        return int(drop)

    def filtered_step(m2: mujoco.MjModel, d2: mujoco.MjData) -> None:
        stepping[0] = True
        mujoco.mj_step(m2, d2)
        stepping[0] = False
        n = d2.ncon
        g1s, g2s = d2.contact.geom1[:n].tolist(), d2.contact.geom2[:n].tolist()
        touching.update({(min(g1, g2), max(g1, g2)) for g1, g2 in zip(g1s, g2s)})
        for g1, g2, dim in zip(g1s, g2s, d2.contact.dim[:n].tolist()):
            key = tuple(sorted((kinds[g1], kinds[g2])))
            sources[key] += 1
            source_rows[key] += dim

    mujoco.set_mjcb_contactfilter(contact_filter)
    try:
        _run(scenario, ticks, mobile, arm, filtered_step)
    finally:
        mujoco.set_mjcb_contactfilter(None)

    def name(g: int) -> str:
        return m.geom(g).name or f"{m.body(m.geom_bodyid[g]).name}[geom {g}]"

    pairs = [(name(g1), name(g2), n, touching[g1, g2]) for (g1, g2), n in tested.most_common()]
    return {"model": m, "step_us": step / steps_timed * 1e6, "shares": shares, "totals": totals,
            "most_iterations": most["iterations"], "pairs": pairs, "idle_pairs": [p for p in pairs if not p[3]],
            "sources": [(k, n / totals["steps"], source_rows[k] / totals["steps"]) for k, n in sources.most_common()]}


def main() -> None:
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--ticks", type=int, default=300, help="control ticks per arena")
    p.add_argument("--only", default="")
    p.add_argument("--mobile", default=None)
    p.add_argument("--arm", default=None)
    p.add_argument("--pairs", type=int, default=0, metavar="K", help="list the K geom pairs most often tested")
    p.add_argument("--sources", action="store_true", help="list contacts per step by the kinds of geoms touching")
    args = p.parse_args()
    print(f"# raw physics breakdown — mujoco {mujoco.__version__}, busy team, {args.ticks} control ticks per arena")
    print("| arena | nv / ngeom / nbody | µs per step (timers on) | " + " | ".join(s.lower() for s in STAGES)
          + " | contacts | rows | islands | awake trees / dofs | iterations (max) | pairs tested / step | pairs tested, of them never touching |")
    print("|---" * (len(STAGES) + 10) + "|")
    lists, m = [], None
    for s in ARENAS:
        if args.only not in s:
            continue
        r = breakdown(s, args.ticks, args.mobile, args.arm)
        m, t = r["model"], r["totals"]
        n = t["steps"]
        tested = sum(x[2] for x in r["pairs"])
        print(f"| {s} | {m.nv} / {m.ngeom} / {m.nbody} | {r['step_us']:.0f} | "
              + " | ".join(f"{100 * r['shares'][x]:.0f} %" for x in STAGES)
              + f" | {t['contacts'] / n:.1f} | {t['rows'] / n:.1f} | {t['islands'] / n:.2f} | {t['trees_awake'] / n:.1f} / "
              f"{t['dofs_awake'] / n:.1f} | {t['iterations'] / n:.2f} ({r['most_iterations']}) | {tested / n:.1f} | "
              f"{len(r['pairs'])}, {len(r['idle_pairs'])} |", flush=True)
        if args.pairs or args.sources:
            lists.append((s, r))
    if m is not None:
        print(f"\nSolver limits: opt.iterations {m.opt.iterations}, ls_iterations {m.opt.ls_iterations}, tolerance {m.opt.tolerance:g}.")
    for s, r in lists:
        if args.sources:
            print(f"\n## {s}: contacts per step by source (contacts, constraint rows)")
            for (k1, k2), n, rows in r["sources"]:
                print(f"- {k1} / {k2}: {n:.2f}, {rows:.1f}")
        if not args.pairs:
            continue
        print(f"\n## {s}: geom pairs most often tested (steps tested, steps touching)")
        for g1, g2, n, k in r["pairs"][: args.pairs]:
            print(f"- {g1} / {g2}: {n}, {k}")
        for g1, g2, n, k in r["idle_pairs"]:
            print(f"- never touching: {g1} / {g2}: {n}")


if __name__ == "__main__":
    main()
