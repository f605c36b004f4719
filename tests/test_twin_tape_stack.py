"""Stacked tools rest on a full contact patch from the first step (issue 4: warehouse-e at 20 ms steps).

Two causes made a 4-high supply stack lose a tool at 20 ms (benchmarks/RESULTS.md, "sixth pass"):

* MuJoCo's box-box test takes the separating axis of least depth; for two stacked, near-aligned, slightly
  tilted tape-measure cases that was the cross product of two perpendicular bottom edges, whose manifold
  held one point: the upper case sank 2 cm into the lower one.  The pose below is the one traced (seed 13).
  The cases now stack on their copies as convex meshes, which get the face's four corners.
* ``Arena.reset`` put each tool 1 mm above the one under it: the stack fell as one column until its bottom
  tool landed, and each tool above hit the one under it harder, tilting clamps by 15 degrees.
"""

import mujoco
import numpy as np

import twin
from twin import arena

# world poses of the two cases (geom frames: centre, rotation matrix) one step before the upper one sank
LOWER = ([1.6518013, 2.7655541, 0.7417761],
         [0.8315282, -0.5554731, -0.0032373, 0.5554761, 0.8315325, 1.68e-05, 0.0026826, -0.0018122, 0.9999948])
UPPER = ([1.6271351, 2.775726, 0.7857885],
         [0.8427634, -0.5382613, -0.0049654, 0.5382442, 0.8427774, -0.0044146, 0.0065609, 0.0010479, 0.9999779])
CASE_CENTRE = 0.0225  # m above the tape measure's origin


def _body_quat(mat) -> np.ndarray:
    q = np.zeros(4)
    mujoco.mju_mat2Quat(q, np.asarray(mat, dtype=float))
    return q / np.linalg.norm(q)


def _two_tape_measures():
    spec = mujoco.MjSpec()
    tape = arena.scenes_dir() / "objects" / "tape_measure.xml"
    for name, (pos, mat) in (("lower", LOWER), ("upper", UPPER)):
        frame = spec.worldbody.add_frame()
        frame.pos = np.asarray(pos) - np.asarray(mat).reshape(3, 3) @ [0.0, 0.0, CASE_CENTRE]
        frame.quat = _body_quat(mat)
        body = frame.attach_body(mujoco.MjSpec.from_file(str(tape)).body("tape_measure"), name + "/", "")
        body.add_freejoint()
    m = spec.compile()
    d = mujoco.MjData(m)
    mujoco.mj_forward(m, d)
    return m, d


def test_stacked_tape_measures_touch_with_the_four_corners_of_their_meshes():
    m, d = _two_tape_measures()
    pairs = [(m.geom(int(c.geom1)).name, m.geom(int(c.geom2)).name) for c in d.contact[: d.ncon]]
    assert len(pairs) == 4 and all({a, b} == {"lower/stack", "upper/stack"} for a, b in pairs)
    box_box = mujoco.MjModel.from_xml_string(f"""<mujoco><worldbody>
        <body pos="{' '.join(map(str, LOWER[0]))}" quat="{' '.join(map(str, _body_quat(LOWER[1])))}">
          <geom type="box" size="0.0375 0.0375 0.0225"/></body>
        <body pos="{' '.join(map(str, UPPER[0]))}" quat="{' '.join(map(str, _body_quat(UPPER[1])))}"><freejoint/>
          <geom type="box" size="0.0375 0.0375 0.0225"/></body></worldbody></mujoco>""")
    bd = mujoco.MjData(box_box)
    mujoco.mj_forward(box_box, bd)
    assert bd.ncon == 1  # the primitive test on the same two boxes: why the cases do not stack on themselves


def test_four_high_stacks_settle_flat_at_20ms_steps():
    env = twin.make("warehouse-e", fidelity="physics", timestep=0.02)
    env.reset_decision(seed=6)  # benchmarks/physics_scripted_check.py's seed 6: a clamp stood 15 degrees tilted
    a = env.domain.arena
    d = a.data
    for tool in a.tools:
        below = [t for t in a.tools if t.type == tool.type and d.xpos[t.body][2] < d.xpos[tool.body][2] - 0.01]
        level = a.layout.table_z + sum(t.height for t in below)
        assert abs(d.xpos[tool.body][2] - level) < 0.0015 * (len(below) + 1), tool.name  # ~1 mm resting depth a contact
        assert d.xmat[tool.body].reshape(3, 3)[2, 2] > np.cos(np.radians(2.0)), tool.name  # tilted < 2 degrees
