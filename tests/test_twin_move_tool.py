"""The scripted human's hand (``Arena.move_tool``, ``restock``): a tool put down falls and settles where it lands.

A tool that has rested still is about to sleep; moved without waking it properly, it slept on the next
step where it was put and hovered there (``restock`` puts tools 0.5 mm above their stack).
"""

import mujoco
import pytest

from twin import arena


@pytest.fixture(scope="module")
def warehouse_a():
    return arena.build("warehouse-a")


def test_a_tool_moved_after_resting_falls_onto_the_table(warehouse_a):
    a = warehouse_a
    m, d = a.model, a.data
    clamp = next(t for t in a.tools if t.type_name == "clamp")
    tree = m.body_treeid[clamp.body]
    mujoco.mj_step(m, d, 3)  # the settled stacks rest: close to their sleep
    assert d.tree_asleep[tree] > -mujoco.mjMINAWAKE
    x, y = a.layout.staging_slots[0]
    a.move_tool(clamp, x, y, a.layout.table_z + 0.002, yaw=0.3)
    mujoco.mj_step(m, d, 20)
    assert d.xpos[clamp.body][2] == pytest.approx(a.layout.table_z, abs=5e-4)


def test_a_restocked_tool_lands_on_its_stack(warehouse_a):
    a = warehouse_a
    m, d = a.model, a.data
    tape = [t for t in a.tools if t.type_name == "tape measure"]
    top = max(tape, key=lambda t: d.xpos[t.body][2])
    height = d.xpos[top.body][2]
    a.move_tool(top, 3.0, 1.0, 0.2)
    mujoco.mj_step(m, d, 200)  # on the floor; the stack sleeps
    a.restock(top)
    mujoco.mj_step(m, d, 20)
    assert d.xpos[top.body][2] == pytest.approx(height, abs=3e-4)
