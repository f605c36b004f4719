"""The robot registry (SPEC §8, issue 4): robots by name, checked registrations, the second arm."""

import math
import shutil

import mujoco
import numpy as np
import pytest

from controllers.protocol import Status
from twin import arena, robots


def test_registered_robots_and_kinds():
    assert {"turtlebot2", "turtlebot3_waffle_pi"} <= set(robots.names("mobile"))
    assert {"fetch", "panda"} <= set(robots.names("arm"))
    for name in robots.names():
        spec = robots.get(name)
        assert spec.mjcf_path.is_file() and spec.controllers
        for c in spec.controllers:
            assert callable(robots.controller_class(c))
    with pytest.raises(robots.RobotError, match="unknown controller"):
        robots.controller_class("teleport")


def test_an_unknown_robot_name_is_a_clear_error():
    with pytest.raises(robots.UnknownRobotError, match="unknown robot 'turtlebot3'.*did you mean.*turtlebot3_waffle_pi"):
        robots.get("turtlebot3")
    with pytest.raises(robots.UnknownRobotError, match="registered: .*fetch"):
        arena.build("warehouse-a", mobile="roomba")
    with pytest.raises(robots.RobotError, match="'turtlebot2' is a mobile robot, not a arm robot"):
        arena.build("warehouse-a", arm="turtlebot2")


def _copy(tmp_path, name, edit_xml=lambda s: s, edit_toml=lambda s: s):
    src = robots.get(name)
    xml = tmp_path / src.mjcf_path.name
    xml.write_text(edit_xml(src.mjcf_path.read_text()))
    reg = tmp_path / f"{name}.toml"
    reg.write_text(edit_toml(src.path.read_text()))
    return reg


@pytest.mark.parametrize(
    "edit_xml, edit_toml, message",
    [
        (lambda s: s.replace("</worldbody>", "</wrldbody>"), lambda s: s, "does not compile"),
        (lambda s: s.replace('wheel_left_joint', 'wheel_l'), lambda s: s,
         "joint 'wheel_left_joint' .*'wheels.joints'.* is not in"),
        (lambda s: s.replace('<velocity name="wheel_left"', '<motor name="wheel_left"').replace(' kv="0.3" forcerange', ' forcerange'),
         lambda s: s, "actuator 'wheel_left' .* must be a velocity servo"),
        (lambda s: s.replace('<site name="base" pos="0 0 0" size="0.01"/>', '<freejoint/>'), lambda s: s,
         "root body .* must have no joint"),
        (lambda s: s, lambda s: s.replace('max_speed = 0.7', 'max_speed = -1'), "max_speed' must be positive"),
        (lambda s: s, lambda s: s.replace('controllers = ["diff_drive", "navigation"]', 'controllers = ["teleport"]'),
         "'teleport', not a controller"),
        (lambda s: s, lambda s: s.replace('[frames]', '[framez]'), "field 'frames' is missing"),
    ],
)
def test_a_malformed_mobile_robot_is_a_clear_error(tmp_path, edit_xml, edit_toml, message):
    reg = _copy(tmp_path, "turtlebot2", edit_xml, edit_toml)
    with pytest.raises(robots.RobotModelError, match=message):
        robots.load(reg)


@pytest.mark.parametrize(
    "edit_xml, edit_toml, message",
    [
        (lambda s: s.replace(' kp="60" kv="2" forcerange="-7.36 7.36"/>', ' kp="60" kv="2"/>'),
         lambda s: s, "'wrist_roll' .* must have a force range"),
        (lambda s: s.replace('joint="elbow_flex_joint" kp', 'joint="wrist_flex_joint" kp'), lambda s: s,
         "actuator 'elbow_flex' .* does not drive joint 'elbow_flex_joint'"),
        (lambda s: s, lambda s: s.replace('home = [0.0, 0.30,', 'home = [0.0, 0.90,'), "outside the range of 'torso_lift_joint'"),
        (lambda s: s.replace('name="grip"', 'name="tcp"'), lambda s: s, "site 'grip'"),
        (lambda s: s.replace('<geom name="palm" type="box"', '<geom name="palm" conaffinity="1" type="box"'), lambda s: s,
         "collision geom 'palm' .* must have contype bit 2 and conaffinity 0"),
    ],
)
def test_a_malformed_arm_is_a_clear_error(tmp_path, edit_xml, edit_toml, message):
    reg = _copy(tmp_path, "fetch", edit_xml, edit_toml)
    with pytest.raises(robots.RobotModelError, match=message):
        robots.load(reg)


def test_a_new_robot_is_one_mjcf_plus_one_registration(tmp_path):
    reg = _copy(tmp_path, "turtlebot2", edit_toml=lambda s: s.replace('name = "turtlebot2"', 'name = "slow_bot"')
                .replace("max_speed = 0.7", "max_speed = 0.3"))
    spec = robots.register(reg)
    try:
        assert robots.get("slow_bot") is spec and spec.max_speed == 0.3
        a = arena.build("warehouse-a", mobile="slow_bot")
        assert a.mobile_spec.name == "slow_bot" and a.turtlebots[0].params.max_speed == 0.3
        with pytest.raises(robots.RobotModelError, match="already registered"):
            robots.register(reg)
    finally:
        robots.unregister("slow_bot")
    with pytest.raises(robots.UnknownRobotError):
        robots.get("slow_bot")


def test_the_second_arm_picks_every_tool_type_through_the_same_controllers():
    a = arena.build("warehouse-a", arm="panda")
    assert a.arm_spec.name == "panda" and len(a.fetch.joints) == 7
    team = a.team()
    d = a.data
    for j in range(3):
        if j == 2:
            tool, _ = team.staged.pop(0)
            adr = a.model.jnt_qposadr[tool.joint]
            d.qpos[adr: adr + 3] = [0.3, 0.3, 0.05]
            a.sim.forward()
        team.start(team.fetch, 1 + team.n_bots + j)
        while team.status(team.fetch) is Status.RUNNING:
            team.tick()
        assert team.status(team.fetch) is Status.SUCCEEDED, team.reason(team.fetch)
        assert team.staged[-1][0].type == j


def test_pinocchio_matches_mujoco_for_the_second_arm_too():
    from controllers.manipulation import Gravity

    model, data, arm, sim = arena.robot_scene("panda")
    grav = Gravity(arm, robots.get("panda").mjcf_path)
    rng = np.random.default_rng(0)
    base_pos, base_rot = arm.base_pose()
    for _ in range(10):
        data.qpos[arm.qadr] = rng.uniform(arm.ranges[:, 0], arm.ranges[:, 1])
        mujoco.mj_forward(model, data)
        pos, rot = grav.forward_kinematics(frame="grip")
        assert np.abs(base_pos + base_rot @ pos - arm.ee_pose()[0]).max() < 1e-9
        assert np.abs(grav() - data.qfrc_bias[arm.dadr]).max() < 1e-8
    assert math.isclose(robots.get("panda").efforts[0], 87.0)
