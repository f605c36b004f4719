"""The world's walls excluded against arm links that cannot reach them (issue 4: cheaper physics, bit for bit).

The reach bound must hold in every joint configuration, the arena must exclude exactly the links it
proves out of reach, and a busy team must run the same trajectory with and without the exclusions,
the excluded pairs never touching on the way.
"""

import importlib.util
from pathlib import Path

import mujoco
import numpy as np
import pytest

from twin import arena, robots
from twin.contact_filter import reach

ROOT = Path(__file__).resolve().parents[1]


def _busy_team_class():
    spec = importlib.util.spec_from_file_location("physics_speed", ROOT / "benchmarks" / "physics_speed.py")
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module.BusyTeam


@pytest.mark.parametrize("name", ["fetch", "panda"])
def test_reach_bounds_every_sampled_configuration(name):
    model = robots.get(name).compile()
    data = mujoco.MjData(model)
    bounds = reach(model)
    rng = np.random.default_rng(0)
    seen = dict.fromkeys(bounds, 0.0)
    for _ in range(400):
        for j in range(model.njnt):
            a = model.jnt_qposadr[j]
            lo, hi = model.jnt_range[j] if model.jnt_limited[j] else (-np.pi, np.pi)
            data.qpos[a] = rng.choice([lo, hi, rng.uniform(lo, hi)])  # the limits too: reach is largest there
        mujoco.mj_kinematics(model, data)
        for g in range(model.ngeom):
            body = model.body(model.geom_bodyid[g]).name
            if body in bounds and (model.geom_contype[g] or model.geom_conaffinity[g]):
                far = float(np.hypot(*data.geom_xpos[g][:2])) + float(model.geom_rbound[g])
                seen[body] = max(seen[body], far)
    for body, bound in bounds.items():
        assert seen[body] <= bound + 1e-9, (body, seen[body], bound)
        assert seen[body] >= 0.75 * bound, (body, seen[body], bound)  # the samples reach out near it: the check has teeth


def _excluded(model) -> set[str]:
    world = []
    for sig in model.exclude_signature:
        b1, b2 = int(sig) >> 16, int(sig) & 0xFFFF
        assert b1 == 0
        world.append(model.body(b2).name)
    return set(world)


def test_the_arena_excludes_the_arm_links_out_of_the_walls_reach():
    a = arena.build("warehouse-a", reset=False)
    excluded = _excluded(a.model)
    assert {"fetch/base_link", "fetch/shoulder_lift_link", "fetch/elbow_flex_link", "fetch/wrist_roll_link"} <= excluded
    # the gripper may come within its bound of the west wall (1.15 m from the base axis): it keeps its contacts
    assert not excluded & {"fetch/gripper_link", "fetch/r_gripper_finger_link", "fetch/l_gripper_finger_link"}
    assert not any(name.startswith(("turtlebot", "tool")) for name in excluded)
    plain = arena.build("warehouse-a", reset=False, skip_unreachable_contacts=False)
    assert plain.model.nexclude == 0


def test_a_busy_team_runs_the_same_with_the_exclusions_and_never_touches_them():
    busy_team = _busy_team_class()
    filtered = arena.build("warehouse-a")
    plain = arena.build("warehouse-a", skip_unreachable_contacts=False)
    excluded = {filtered.model.body(int(s) & 0xFFFF).id for s in filtered.model.exclude_signature}
    m, d = plain.model, plain.data
    touched = []

    def advance(ticks: int = 1) -> None:
        for _ in range(ticks * plain.sim.substeps):
            mujoco.mj_step(m, d)
            for i in range(d.ncon):
                g1, g2 = d.contact.geom1[i], d.contact.geom2[i]
                bodies = {int(m.geom_bodyid[g1]), int(m.geom_bodyid[g2])}
                if 0 in bodies and bodies & excluded:
                    touched.append((m.geom(g1).name, m.geom(g2).name))
        plain.sim.ticks += ticks

    plain.sim.advance = advance
    teams = [busy_team(filtered), busy_team(plain)]
    for _ in range(300):
        for team in teams:
            team.tick()
    assert not touched
    assert teams[0].team.log == teams[1].team.log
    assert teams[0].team.log  # something happened: a tool was staged or passed
    for field in ("qpos", "qvel", "ctrl"):
        assert np.array_equal(getattr(filtered.data, field), getattr(d, field)), field
