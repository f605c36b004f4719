"""The arm's IK step solves the QP mink.solve_ik would build, bit for bit, kept parts and all.

ArmIK assembles that QP itself (its constant rows kept between steps, mink's checks that only
log skipped); these tests hold it to mink's own solve, far from the table top and touching it
(the collision rows active).
"""

import mink
import numpy as np
import pytest

from controllers.manipulation import ArmIK, top_down
from twin import arena, robots


def mink_velocity(ik: ArmIK, dt: float, collision: bool) -> np.ndarray:
    limits = ik.limits + ([ik.collision_limit] if collision else [])
    return mink.solve_ik(ik.config, [ik.frame_task, ik.posture], dt, "daqp", damping=1e-3, limits=limits)


@pytest.fixture(scope="module")
def ik():
    _, _, arm, _ = arena.robot_scene("fetch")
    ee, _ = arm.ee_pose()
    top = (np.array([ee[0], ee[1], 0.70]), np.array([0.3, 0.4, 0.02]))  # a table top under the end effector
    return ArmIK(arm, robots.get("fetch").mjcf_path, [top])


def test_random_postures_and_targets_give_minks_velocity(ik):
    rng = np.random.default_rng(0)
    home = ik.q_home.copy()
    ee, _ = ik.ee()
    lo, hi = ik.model.jnt_range[:, 0], ik.model.jnt_range[:, 1]
    for _ in range(20):
        q = home.copy()
        q[ik.qadr] += rng.normal(0.0, 0.3, len(ik.qadr))
        ik.config.update(np.clip(q, lo, hi))
        ik.set_target(ee + rng.normal(0.0, 0.2, 3), top_down(rng.uniform(-np.pi, np.pi)))
        for collision in (False, True):
            assert np.array_equal(ik._solve(0.16, collision), mink_velocity(ik, 0.16, collision))


def test_pressing_into_the_table_gives_minks_velocity_with_active_collision_rows(ik):
    ik.reset(np.array(robots.get("fetch").home))
    ee, _ = ik.ee()
    ik.set_target(np.array([ee[0], ee[1], 0.60]), top_down(0.0))  # below the table top: the links meet it
    active = 0
    for _ in range(40):
        v = ik._solve(0.16, True)
        assert np.array_equal(v, mink_velocity(ik, 0.16, True))
        active += int(np.isfinite(ik.collision_limit.compute_qp_inequalities(ik.config, 0.16).h).any())
        ik.config.integrate_inplace(v, 0.16)
    assert active > 0  # the arm's links came within the detection distance of the table top


def test_set_target_is_minks_target(ik):
    rot, pos = top_down(0.7), np.array([0.5, 0.1, 1.0])
    ik.set_target(pos, rot)
    ours = ik.frame_task.transform_target_to_world.wxyz_xyz.copy()
    ik.frame_task.set_target(mink.SE3.from_rotation_and_translation(mink.SO3.from_matrix(rot), pos))
    assert np.array_equal(ours, ik.frame_task.transform_target_to_world.wxyz_xyz)


def test_holds_target_until_the_target_is_set_again(ik):
    """The manipulator sets a segment's end target once while it settles: the IK tells whether it is still set."""
    rot, pos = top_down(0.2), np.array([0.5, 0.0, 1.0])
    ik.set_target(pos, rot)
    count = ik.targets_set
    ik.step(0.16)
    assert ik.holds_target(count)
    ik.set_target(pos, rot)  # the same pose again is another setting
    assert not ik.holds_target(count) and ik.holds_target(ik.targets_set)
    ik.frame_task.set_target(mink.SE3.from_rotation_and_translation(mink.SO3.from_matrix(rot), pos))  # not ours
    assert not ik.holds_target(ik.targets_set)
