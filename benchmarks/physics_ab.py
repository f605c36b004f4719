"""A physics option against the arena as it is, step by step on the same states: its cost, and whether it changes anything.

Usage: python benchmarks/physics_ab.py [--ticks N] [--only SUBSTRING] [--reps R] [--evict MB] VARIANT [VARIANT ...]

The busy scripted team of ``physics_speed.py`` runs the arena as built.  Before each of its MuJoCo steps
the state is copied into a scratch copy of the arena's model and into one of each variant's, and both
take that one step, R times each in random order; the least CPU time of each counts (noise only ever
adds).  Reported per variant: variant / arena CPU time over all steps, the arena's µs per step measured
so, and on how many steps the variant's result (qpos, qvel, warm start, sleep state) differs bit for bit.
Steps so timed run on hot caches, faster than inside the control loop, where the controllers' Python
evicts them between ticks; ``--evict MB`` reads that many megabytes before every timed step to time
cold steps instead.  Variants (``VARIANTS``):

* ``same``: the arena's own model again (the measurement's own bias, ~1.00);
* ``no-exclusions``: without :mod:`twin.contact_filter`'s world exclusions (the scene before that filter);
* ``walls-off-arm``: the walls collide with nothing of the arm (unproved for the gripper near the west wall);
* ``shaped-tools``: every tool geom collides with everything, as before the tools' hulls (scenes/objects: the
  hull massless and inert, the shaped geoms and the arm's geoms with the collision bits they had then);
* ``pads-condim-3``: the finger pads' contacts without torsional friction (condim 3 instead of 4);
* ``pyramidal``, ``dense``, ``sparse``, ``no-islands``, ``tolerance-1e-6``: MuJoCo options that change results.
"""

from __future__ import annotations

import argparse
import copy
import random
import sys
import time
from pathlib import Path

import mujoco
import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))
sys.path.insert(0, str(Path(__file__).resolve().parent))

from physics_speed import ARENAS, BusyTeam  # noqa: E402
from twin import arena  # noqa: E402


def _set_bits(model: mujoco.MjModel, geoms: list[int], contype: int, conaffinity: int) -> None:
    """Collision bits of compiled geoms, and their bodies' (the union the broad phase reads) again."""
    for g in geoms:
        model.geom_contype[g], model.geom_conaffinity[g] = contype, conaffinity
    for b in {int(model.geom_bodyid[g]) for g in geoms}:
        own = range(model.body_geomadr[b], model.body_geomadr[b] + model.body_geomnum[b])
        model.body_contype[b] = np.bitwise_or.reduce([model.geom_contype[g] for g in own])
        model.body_conaffinity[b] = np.bitwise_or.reduce([model.geom_conaffinity[g] for g in own])


def _option(**fields):
    def edit(a: arena.Arena) -> mujoco.MjModel:
        m = copy.copy(a.model)
        for k, v in fields.items():
            setattr(m.opt, k, v)
        return m
    return edit


def _walls_off_arm(a: arena.Arena) -> mujoco.MjModel:
    m = copy.copy(a.model)
    _set_bits(m, a.wall_geoms, 8, 1)  # a bit of their own, touching contype-1 geoms only: not the arm's (2)
    return m


def _pads_condim(condim: int):
    def edit(a: arena.Arena) -> mujoco.MjModel:
        m = copy.copy(a.model)
        m.geom_condim[list(a.fetch.pads)] = condim
        return m
    return edit


def _shaped_tools(a: arena.Arena) -> mujoco.MjModel:
    m = copy.copy(a.model)
    geoms = [g for t in a.tools for g in t.geoms if m.geom_contype[g] or m.geom_conaffinity[g]]
    _set_bits(m, [g for g in geoms if m.geom(g).name.endswith("/hull")], 0, 0)
    _set_bits(m, [g for g in geoms if not m.geom(g).name.endswith("/hull")], 5, 3)
    arm = [g for g in range(m.ngeom) if m.body(m.geom_bodyid[g]).name.startswith("fetch/") and m.geom_contype[g]]
    _set_bits(m, arm, 2, 1)
    return m


VARIANTS = {
    "same": lambda a: copy.copy(a.model),
    "no-exclusions": lambda a: arena.build(a.scenario.id, reset=False, skip_unreachable_contacts=False).model,
    "walls-off-arm": _walls_off_arm,
    "shaped-tools": _shaped_tools,
    "pads-condim-3": _pads_condim(3),
    "pyramidal": _option(cone=mujoco.mjtCone.mjCONE_PYRAMIDAL),
    "dense": _option(jacobian=mujoco.mjtJacobian.mjJAC_DENSE),
    "sparse": _option(jacobian=mujoco.mjtJacobian.mjJAC_SPARSE),
    "no-islands": lambda a: _option(disableflags=a.model.opt.disableflags | mujoco.mjtDisableBit.mjDSBL_ISLAND)(a),
    "tolerance-1e-6": _option(tolerance=1e-6),
}


def _same(d1: mujoco.MjData, d2: mujoco.MjData) -> bool:
    return all(np.array_equal(getattr(d1, f), getattr(d2, f)) for f in ("qpos", "qvel", "qacc_warmstart", "tree_asleep"))


def compare(scenario: str, ticks: int, names: list[str], reps: int, evict_mb: float = 0.0) -> list[tuple[str, float, float, int, int]]:
    a = arena.build(scenario)
    busy = BusyTeam(a)
    m, d, sim = a.model, a.data, a.sim
    base = copy.copy(m)
    models = [VARIANTS[n](a) for n in names]
    for n, mv in zip(names, models):
        if (mv.nq, mv.nv, mv.nbody, mv.ngeom) != (m.nq, m.nv, m.nbody, m.ngeom):
            raise SystemExit(f"variant {n}: not the same scene (sizes differ)")
    d_base, d_var = mujoco.MjData(m), [mujoco.MjData(mv) for mv in models]
    t_base, t_var, differ = [0.0] * len(names), [0.0] * len(names), [0] * len(names)
    steps = 0
    rng = random.Random(0)
    clock = time.process_time
    other_work = np.ones(int(evict_mb * 1e6) // 8)

    def timed(model: mujoco.MjModel, scratch: mujoco.MjData) -> float:
        mujoco.mj_copyData(scratch, m, d)
        if other_work.size:
            other_work.sum()  # the caches filled with something else, as the controllers leave them
        t0 = clock()
        mujoco.mj_step(model, scratch)
        return clock() - t0

    def advance(n: int = 1) -> None:
        nonlocal steps
        for _ in range(n * sim.substeps):
            for k, mv in enumerate(models):
                base.eq_data[:] = m.eq_data  # the grasp welds' poses are set on the model at run time
                mv.eq_data[:] = m.eq_data
                best_base = best_var = float("inf")
                for _ in range(reps):
                    if rng.random() < 0.5:
                        best_base = min(best_base, timed(base, d_base))
                        best_var = min(best_var, timed(mv, d_var[k]))
                    else:
                        best_var = min(best_var, timed(mv, d_var[k]))
                        best_base = min(best_base, timed(base, d_base))
                t_base[k] += best_base
                t_var[k] += best_var
                differ[k] += not _same(d_base, d_var[k])
            mujoco.mj_step(m, d)
            steps += 1
        sim.ticks += n

    sim.advance = advance
    for _ in range(ticks):
        busy.tick()
    return [(n, t_var[k] / t_base[k], t_base[k] / steps * 1e6, differ[k], steps) for k, n in enumerate(names)]


def main() -> None:
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("variants", nargs="+", choices=sorted(VARIANTS))
    p.add_argument("--ticks", type=int, default=300, help="control ticks of the busy team per arena")
    p.add_argument("--only", default="")
    p.add_argument("--reps", type=int, default=3, help="timed steps per state and model (the least counts)")
    p.add_argument("--evict", type=float, default=0.0, metavar="MB", help="read MB megabytes before each timed step (cold caches)")
    args = p.parse_args()
    caches = f"cold ({args.evict:g} MB read before each step)" if args.evict else "hot"
    print(f"# physics options on the busy team's states — mujoco {mujoco.__version__}, {args.ticks} control ticks per arena, "
          f"least of {args.reps} per step; CPU time; {caches} caches")
    print("| arena | variant | variant / arena CPU time | arena µs per step | steps with other results |")
    print("|---|---|---|---|---|")
    for s in ARENAS:
        if args.only in s:
            for n, ratio, us, differ, steps in compare(s, args.ticks, args.variants, args.reps, args.evict):
                print(f"| {s} | {n} | {ratio:.3f} | {us:.0f} | {differ} of {steps} |", flush=True)


if __name__ == "__main__":
    main()
