"""The controllers' per-tick fast paths write what the plain ways write (issue 4: cheaper, bit for bit).

The servo's one write for the joints and the gripper, the kept base pose, the gravity feed-forward's
posture check and the planner's free-cell mask stand in for simpler code run every tick; each is held
here to that simpler code.
"""

import mujoco
import numpy as np
import pinocchio as pin
import pytest

from controllers.manipulation import Gravity
from controllers.navigation import Planner2D
from twin import arena, robots


def _fetch():
    _, data, arm, _ = arena.robot_scene("fetch")
    return data, arm


SLEEP_STATES = {"moving": -(1 + mujoco.mjMINAWAKE), "still": -1, "asleep": None}  # MjData.tree_asleep


@pytest.mark.parametrize("state", list(SLEEP_STATES))
@pytest.mark.parametrize("move_joints, move_grip", [(False, False), (True, False), (False, True), (True, True)])
def test_command_and_grip_writes_and_wakes_as_command_then_grip(state, move_joints, move_grip):
    scenes = [_fetch(), _fetch()]
    for data, arm in scenes:
        value = SLEEP_STATES[state]
        data.tree_asleep[arm.tree] = arm.tree if value is None else value  # asleep: a cycle of its own tree
    data0, arm0 = scenes[0]
    q = arm0.data.ctrl[arm0._ctrl_index].copy()
    tau = np.linspace(-3.0, 3.0, len(q)) if move_joints else np.zeros(len(q))  # zero: the set points stay
    opening = float(data0.ctrl[arm0.gripper_actuators[0]]) + (0.01 if move_grip else 0.0)
    (d_plain, plain), (d_fast, fast) = scenes
    plain.command(q, tau)
    plain.grip(opening)
    fast.command_and_grip(q, tau, opening)
    assert np.array_equal(d_plain.ctrl, d_fast.ctrl)
    assert np.array_equal(d_plain.qvel, d_fast.qvel)  # the same wake-up nudges, one per changed part
    assert np.array_equal(d_plain.tree_asleep, d_fast.tree_asleep)
    changed = move_joints or move_grip
    assert (d_fast.qvel[fast.dadr[0]] > 0) == (state == "asleep" and changed)
    # a still arm whose set point changes gets its full count again (it would sleep with the new set point)
    expected = {"moving": SLEEP_STATES["moving"], "still": SLEEP_STATES["moving"] if changed else -1,
                "asleep": fast.tree}[state]
    assert d_fast.tree_asleep[fast.tree] == expected


def test_base_pose_is_worked_out_again_when_the_base_moves():
    model, data, arm, _ = arena.robot_scene("fetch")

    def recomputed():
        parent = model.body_parentid[arm.base]
        p_rot = data.xmat[parent].reshape(3, 3)
        rel = np.zeros(9)
        mujoco.mju_quat2Mat(rel, model.body_quat[arm.base])
        return data.xpos[parent] + p_rot @ model.body_pos[arm.base], p_rot @ rel.reshape(3, 3)

    first, _ = arm.base_pose()
    for pos, rot in [arm.base_pose(), recomputed()]:
        assert np.array_equal(pos, first)
    parent = model.body_parentid[arm.base]
    data.xpos[parent] += [0.1, -0.2, 0.0]  # the frame it hangs from moved and turned (a mobile manipulator's would)
    mujoco.mju_quat2Mat(data.xmat[parent], np.array([np.cos(0.3), 0.0, 0.0, np.sin(0.3)]))
    model.body_pos[arm.base] += [0.0, 0.0, 0.05]
    pos, rot = arm.base_pose()
    want_pos, want_rot = recomputed()
    assert np.array_equal(pos, want_pos) and np.array_equal(rot, want_rot)
    assert not np.array_equal(pos, first)


def test_gravity_feed_forward_follows_the_posture_beyond_its_threshold():
    _, data, arm, _ = arena.robot_scene("fetch")
    grav = Gravity(arm, robots.get("fetch").mjcf_path)
    at_home = list(grav.feed_forward())
    data.qpos[arm.qadr[2]] += 1.5e-3  # within the 2e-3 a joint may move before the torques are worked out again
    assert grav.feed_forward() == at_home
    data.qpos[arm.qadr[2]] += 1e-3
    want = pin.computeGeneralizedGravity(grav.model, grav.data, grav.q())[grav.arm_index]
    assert grav.feed_forward() == want.tolist()
    assert np.array_equal(grav(), want)


def test_the_planners_free_cells_are_the_inflated_clearance_raster():
    a = arena.build("warehouse-a", reset=False)
    grid = a.layout.map
    planner = Planner2D(grid, a.turtlebots[0].params.radius)
    free = np.frombuffer(planner._free(), dtype=bool).reshape(grid.raster.shape)
    assert np.array_equal(free, grid.raster >= planner.radius + planner.margin)
    rng = np.random.default_rng(0)
    for x, y in rng.uniform([0.0, 0.0], [grid.width, grid.height], (200, 2)):
        i, j = int(y / grid.resolution), int(x / grid.resolution)
        assert bool(free[i, j]) == planner.valid(x, y)


def test_in_basket_is_the_rotated_box_test_near_and_far():
    _, _, bot, _ = arena.robot_scene("turtlebot2", pose=(1.0, 2.0, 0.7))
    pos, rot = bot.basket_frame()
    rng = np.random.default_rng(1)
    points = pos + rng.normal(0.0, [0.15, 0.15, 0.08], (400, 3))
    inside = 0
    for margin, height in [(0.0, 0.15), (0.03, 0.1)]:
        for p in points:
            local = rot.T @ (p - pos)
            plain = (abs(local[0]) <= bot.basket_half[0] - margin and abs(local[1]) <= bot.basket_half[1] - margin
                     and -0.01 <= local[2] <= height)
            assert bot.in_basket(p, margin, height) == plain
            inside += plain
    assert inside > 20  # the box was hit, not only missed


@pytest.mark.parametrize("asleep", [False, True])
def test_stop_writes_what_a_zero_command_writes(asleep):
    scenes = [arena.robot_scene("turtlebot2", pose=(1.0, 2.0, 0.7)) for _ in range(2)]
    for _, data, bot, _ in scenes:
        data.ctrl[bot.actuators] = [1.5, -0.5]  # it was driving
        data.tree_awake[bot.tree] = 0 if asleep else 1
    (_, d_plain, plain, _), (_, d_fast, fast, _) = scenes
    plain.command(0.0, 0.0)
    fast.stop()
    assert np.array_equal(d_plain.ctrl, d_fast.ctrl) and np.array_equal(d_plain.qvel, d_fast.qvel)
    assert np.signbit(d_fast.ctrl[fast.actuators]).sum() == np.signbit(d_plain.ctrl[plain.actuators]).sum()
