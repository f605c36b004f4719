"""Physics twin models (issue 4): robot and object MJCF, composed warehouse arenas, diff drive, pinocchio FK."""

import math

import mujoco
import numpy as np
import pytest

from twin import arena, robots

WAREHOUSES = ["warehouse-single", "warehouse-a", "warehouse-a-fast", "warehouse-b", "warehouse-c", "warehouse-d", "warehouse-e"]


def test_tools_have_their_real_sizes_and_masses():
    facts = {"tape_measure": ((0.075, 0.075, 0.045), 0.35), "clamp": ((0.21, 0.164, 0.036), 0.202),
             "power_drill": ((0.184, 0.188, 0.057), 0.895)}
    for name, (size, mass) in facts.items():
        m = mujoco.MjModel.from_xml_path(str(arena.scenes_dir() / "objects" / f"{name}.xml"))
        d = mujoco.MjData(m)
        mujoco.mj_forward(m, d)
        assert m.body_mass[1] == pytest.approx(mass, abs=1e-6)
        lo, hi = np.full(3, np.inf), np.full(3, -np.inf)
        for g in range(m.ngeom):
            if not m.geom_contype[g]:
                continue
            half = np.abs(d.geom_xmat[g].reshape(3, 3)) @ (
                m.geom_size[g] if m.geom_type[g] == mujoco.mjtGeom.mjGEOM_BOX else np.array([m.geom_size[g][0]] * 2 + [m.geom_size[g][1]]))
            lo, hi = np.minimum(lo, d.geom_xpos[g] - half), np.maximum(hi, d.geom_xpos[g] + half)
        assert np.allclose(hi - lo, size, atol=0.0015), (name, hi - lo)


def test_fetch_model_has_the_urdf_numbers():
    spec = robots.get("fetch")
    m = spec.compile()
    masses = {"shoulder_pan_link": 2.5587, "shoulder_lift_link": 2.6615, "upperarm_roll_link": 2.3311,
              "elbow_flex_link": 2.1299, "forearm_roll_link": 1.6563, "wrist_flex_link": 1.725,
              "wrist_roll_link": 0.1354, "gripper_link": 1.5175, "torso_lift_link": 10.7796, "base_link": 70.1294}
    for body, mass in masses.items():
        assert m.body(body).mass[0] == pytest.approx(mass)
    assert len(spec.arm_joints) == 9  # base yaw, torso lift, 7 arm joints
    efforts = dict(zip(spec.arm_joints, spec.efforts))
    assert efforts["shoulder_lift_joint"] == 131.76 and efforts["wrist_roll_joint"] == 7.36
    assert efforts["torso_lift_joint"] == 450.0
    assert m.joint("elbow_flex_joint").range.tolist() == [-2.251, 2.251]
    assert m.joint("torso_lift_joint").range.tolist() == [0.0, 0.38615]


def test_mobile_bases_read_their_drive_geometry_from_the_mjcf():
    tb2, tb3 = robots.get("turtlebot2"), robots.get("turtlebot3_waffle_pi")
    assert (tb2.wheel_radius, tb2.track, tb2.max_speed) == (0.035, pytest.approx(0.23), 0.7)
    assert (tb3.wheel_radius, tb3.track, tb3.max_speed) == (0.033, pytest.approx(0.287), 0.26)
    assert 0.17 < tb2.radius < 0.2 and tb2.basket_height > 0.3


@pytest.mark.parametrize("scenario_id", WAREHOUSES)
def test_every_warehouse_arena_composes_and_settles(scenario_id):
    a = arena.build(scenario_id)
    m, d = a.model, a.data
    f = a.scenario.fields
    assert len(a.turtlebots) == len(f.section("turtlebots").points("starts"))
    assert len(a.tools) == 3 * f.section("tools").integer("per_type")
    assert len(a.layout.humans) == len(f.sections("workshops"))
    # walls follow the rooms: the tool-room wall has a doorway at the boundary
    names = [m.geom(g).name for g in a.wall_geoms]
    assert "wall_toolroom_north" in names and "wall_toolroom_south" in names
    # after settling nothing moves, every tool lies in its stack on the table, nothing penetrates
    a.sim.advance(10)
    for tool in a.tools:
        x, y, _ = a.layout.supply[tool.type]
        assert np.hypot(*(d.xpos[tool.body][:2] - (x, y))) < 0.01
        assert d.xpos[tool.body][2] >= a.layout.table_z - 0.002
    assert np.abs(d.qvel).max() < 0.05
    assert (d.contact.dist[: d.ncon] > -0.003).all() if d.ncon else True
    for bot, (sx, sy) in zip(a.turtlebots, a.layout.starts):
        x, y, _ = bot.pose()
        assert math.hypot(x - sx, y - sy) < 0.01


@pytest.mark.parametrize("name", ["turtlebot2", "turtlebot3_waffle_pi"])
def test_diff_drive_drives_straight_and_turns_in_place(name):
    from controllers.diff_drive import DiffDriveTracker

    model, data, base, sim = arena.robot_scene(name, (1.0, 1.0, 0.3))
    drive = DiffDriveTracker(sim, base)
    sim.advance(10)
    x0, y0, th0 = base.pose()
    v = base.params.max_speed
    for _ in range(round(2.0 / sim.control_dt)):  # a straight command for 2 s
        drive.drive(v, 0.0)
        sim.advance()
    for _ in range(round(1.0 / sim.control_dt)):
        drive.drive(0.0, 0.0)
        sim.advance()
    x1, y1, th1 = base.pose()
    travelled = math.hypot(x1 - x0, y1 - y0)
    lateral = -(x1 - x0) * math.sin(th0) + (y1 - y0) * math.cos(th0)
    assert travelled > 0.8 * v * 2.0
    assert abs(lateral) < 1e-3 and abs(th1 - th0) < 1e-3
    # turn in place
    w = 1.0
    for _ in range(round(math.pi / 2 / w / sim.control_dt)):
        drive.drive(0.0, w)
        sim.advance()
    for _ in range(round(1.0 / sim.control_dt)):
        drive.drive(0.0, 0.0)
        sim.advance()
    x2, y2, th2 = base.pose()
    assert math.hypot(x2 - x1, y2 - y1) < 0.005
    assert 1.2 < th2 - th1 < 1.8


@pytest.mark.parametrize("name", ["turtlebot2", "turtlebot3_waffle_pi"])
def test_a_stopped_base_comes_to_rest_at_the_scene_timestep(name):
    # a wheel servo driven into its torque limit is integrated explicitly and, at 16 ms steps,
    # chattered around a zero command (the TurtleBot 2 with kv 1.5): the robot never stood still
    from controllers.diff_drive import DiffDriveTracker

    model, data, base, sim = arena.robot_scene(name, (1.0, 1.0, 0.3))
    drive = DiffDriveTracker(sim, base)
    for v, w, seconds in ((base.params.max_speed, 0.0, 1.5), (0.0, base.params.max_yaw_rate, 1.0), (0.0, 0.0, 1.5)):
        for _ in range(round(seconds / sim.control_dt)):
            drive.drive(v, w)
            sim.advance()
    wheels = [model.jnt_dofadr[j] for j in base.wheels]
    limit = model.actuator_forcerange[base.actuators[0]][1]
    for _ in range(10):
        sim.advance()
        assert np.abs(data.qvel[wheels]).max() < 0.05
        assert np.abs(data.actuator_force[base.actuators]).max() < 0.5 * limit


def test_pinocchio_forward_kinematics_of_the_fetch_matches_mujoco():
    from controllers.manipulation import Gravity

    model, data, arm, sim = arena.robot_scene("fetch")
    grav = Gravity(arm, robots.get("fetch").mjcf_path)
    rng = np.random.default_rng(3)
    base_pos, base_rot = arm.base_pose()
    for _ in range(20):
        lo = np.where(np.isfinite(arm.ranges[:, 0]), arm.ranges[:, 0], -math.pi)
        hi = np.where(np.isfinite(arm.ranges[:, 1]), arm.ranges[:, 1], math.pi)
        data.qpos[arm.qadr] = rng.uniform(lo, hi)
        data.qpos[arm.gripper_qadr] = rng.uniform(0, 0.05, size=2)
        mujoco.mj_kinematics(model, data)
        pos, rot = grav.forward_kinematics(frame="grip")
        ee_pos, ee_rot = arm.ee_pose()
        assert np.abs(base_pos + base_rot @ pos - ee_pos).max() < 1e-9
        assert np.abs(base_rot @ rot - ee_rot).max() < 1e-9
        # and the gravity torques are MuJoCo's bias forces at rest
        data.qvel[:] = 0
        mujoco.mj_forward(model, data)
        assert np.abs(grav() - data.qfrc_bias[arm.dadr]).max() < 1e-8
