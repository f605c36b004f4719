"""Tools touch the arm and each other with their shape and the world with one box (issue 4: fewer contacts).

A tool's hull must be the bounding box of its shaped geoms and add no mass; the collision bits must let
the shaped geoms touch the arm and other tools' shapes only, and the hull the world only (so tools nest
in a basket as their shapes allow; the tape measure's case touches the arm and the world, its copy as a mesh
the other tools); a clamp lying on the table rests on its hull, 4 contact points at
the table's height (its three shaped boxes made 12).
"""

import mujoco
import numpy as np
import pytest

from twin import arena

TOOLS_WITH_HULLS = ["clamp", "power_drill"]


def _extent(m, d, geoms):
    lo, hi = np.full(3, np.inf), np.full(3, -np.inf)
    for g in geoms:
        if m.geom_type[g] == mujoco.mjtGeom.mjGEOM_BOX:
            size = m.geom_size[g]
        else:  # a cylinder: radius, radius, half length
            size = np.array([m.geom_size[g][0]] * 2 + [m.geom_size[g][1]])
        half = np.abs(d.geom_xmat[g].reshape(3, 3)) @ size
        lo, hi = np.minimum(lo, d.geom_xpos[g] - half), np.maximum(hi, d.geom_xpos[g] + half)
    return lo, hi


@pytest.mark.parametrize("name", TOOLS_WITH_HULLS)
def test_the_hull_is_the_massless_bounding_box_of_the_shape(name):
    path = arena.scenes_dir() / "objects" / f"{name}.xml"
    m = mujoco.MjModel.from_xml_path(str(path))
    d = mujoco.MjData(m)
    mujoco.mj_forward(m, d)
    hull = m.geom("hull").id
    shape = [g for g in range(m.ngeom) if g != hull and m.geom_conaffinity[g]]
    assert len(shape) >= 3
    lo, hi = _extent(m, d, shape)
    hull_lo, hull_hi = _extent(m, d, [hull])
    assert np.allclose(hull_lo, lo, atol=1e-9) and np.allclose(hull_hi, hi, atol=1e-9)
    without = mujoco.MjSpec.from_file(str(path))
    without.delete(without.geom("hull"))
    assert m.body_mass[1] == pytest.approx(without.compile().body_mass[1], abs=1e-12)


def _collide(m, g1, g2) -> bool:
    return bool(m.geom_contype[g1] & m.geom_conaffinity[g2] or m.geom_contype[g2] & m.geom_conaffinity[g1])


def test_shapes_touch_the_arm_and_other_shapes_and_hulls_only_the_world():
    a = arena.build("warehouse-a", reset=False)
    m = a.model
    arm = {g for g in range(m.ngeom) if m.body(m.geom_bodyid[g]).name.startswith("fetch/") and m.geom_contype[g]}
    assert set(a.fetch.pads) <= arm
    tool_geoms = {g for t in a.tools for g in t.geoms if m.geom_contype[g] or m.geom_conaffinity[g]}
    others = [g for g in range(m.ngeom) if g not in tool_geoms and (m.geom_contype[g] or m.geom_conaffinity[g])]
    world = {m.geom(n).id for n in ("floor", "table/top", "turtlebot_0/basket_floor", "turtlebot_0/basket_wall_px", "wall_west")}
    hulls = {g for g in tool_geoms if m.geom(g).name.endswith("/hull")}
    cases = {g for g in tool_geoms if m.geom(g).name.endswith("/case")}  # the tape measure's box: the arm's and the world's
    shapes = tool_geoms - hulls - cases  # the tape measure's shape is its case as a mesh ("/stack")
    for tool in a.tools:
        own = set(tool.geoms)
        for g in own & tool_geoms:
            touches = {h for h in others if _collide(m, h, g)}
            tools = {h for h in tool_geoms - own if _collide(m, h, g)}
            name = m.geom(g).name
            if g in hulls:
                assert not touches & arm and world <= touches and not tools, name
            elif g in cases:
                assert arm | world <= touches and not tools, name
            elif tool.type_name == "tape measure":
                assert not touches and tools == shapes - own, name
            else:
                assert touches == arm and tools == shapes - own, name


def test_a_clamp_on_the_table_rests_on_its_hull_with_four_contacts():
    a = arena.build("warehouse-a")
    m, d = a.model, a.data
    clamp = next(t for t in a.tools if t.type_name == "clamp")
    x, y = a.layout.staging_slots[0]
    a.move_tool(clamp, x, y, a.layout.table_z + 0.002, yaw=0.3)
    d.qvel[m.jnt_dofadr[clamp.joint] + 2] = -0.01  # awake and falling (a tool moved off the stack may still sleep)
    mujoco.mj_step(m, d, 10)  # 0.16 s: landed, not yet asleep (sleeping bodies keep no contacts)
    geoms = set(clamp.geoms)
    mine = [(int(g1), int(g2)) for g1, g2 in zip(d.contact.geom1[: d.ncon], d.contact.geom2[: d.ncon]) if {g1, g2} & geoms]
    hull, top = m.geom(f"{clamp.name}/hull").id, m.geom("table/top").id
    assert len(mine) == 4 and all({g1, g2} == {hull, top} for g1, g2 in mine)
    assert d.xpos[clamp.body][2] == pytest.approx(a.layout.table_z, abs=1e-3)
    assert d.xmat[clamp.body].reshape(3, 3)[2, 2] > 0.9999  # flat
