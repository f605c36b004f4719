"""An arm the scene lets sleep while it holds still moves when a set point changes, whenever the change comes (issue 4).

Found on the twin: a Pass-to-M's grasp closed the gripper on the one step before the held-still arm fell asleep;
MuJoCo put it to sleep with the new set point, no later write changed anything, and the fingers never closed
("grasp missed: pads touching False/False", 14 of 216 passes of a learned warehouse-c policy).
"""

import mujoco
import pytest

from twin import arena


def _still_fetch(count: int | None):
    """A Fetch holding its home posture, stepped until its sleep count (``MjData.tree_asleep``) is ``count``
    (``None``: asleep): a still arm counts up from -11 and falls asleep after -2."""
    model, data, arm, _ = arena.robot_scene("fetch")
    model.tree_sleep_policy[arm.tree] = mujoco.mjtSleepPolicy.mjSLEEP_ALLOWED
    hold = data.ctrl[arm._ctrl_index].tolist()
    for _ in range(2000):
        state = data.tree_asleep[arm.tree]
        if (state >= 0) if count is None else (state == count):
            return model, data, arm, hold
        arm.command_and_grip(hold, None, arm.params.gripper_open)
        mujoco.mj_step(model, data)
    raise AssertionError(f"the held-still arm's sleep count never was {'asleep' if count is None else count}")


@pytest.mark.parametrize("count", [None, -2, -5])  # asleep; on its last awake step; still, five steps before
def test_a_gripper_command_closes_the_fingers_of_a_still_arm(count):
    model, data, arm, hold = _still_fetch(count)
    opened = min(arm.gripper_q())
    for _ in range(50):  # 1 s; the same command every step, as the servo writes it
        arm.command_and_grip(hold, None, arm.params.gripper_closed)
        mujoco.mj_step(model, data)
    assert max(arm.gripper_q()) < opened - 0.02, "the fingers did not close"
