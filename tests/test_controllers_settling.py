"""The arm's cheaper settling (issue 4): the IK stops once its steps hardly move the hand, and the
gravity feed-forward is worked out at the IK's rate; a reach still ends where it was sent."""

import math

import numpy as np
import pytest

from controllers.manipulation import ArmIK, Manipulator, Reach, top_down
from controllers.protocol import Status
import twin
from twin import arena, robots
from twin.domains.warehouse import scripted_policy
from twin.rollout import run_episode


@pytest.fixture(scope="module")
def arena_a():
    return arena.build("warehouse-a")


def _manipulator(a):
    a.reset()
    top = a.layout.table_geom
    return Manipulator(a.sim, a.fetch, a.arm_spec.mjcf_path,
                       [(a.data.geom_xpos[top].copy(), a.model.geom_size[top].copy())], reach=1.0)


def _run(a, man, goal, budget=400):
    man.start(goal, budget)
    while man.status is Status.RUNNING:
        man.step()
        a.sim.advance()


def test_settled_says_whether_the_last_step_moved_the_end_effector():
    _, _, arm, _ = arena.robot_scene("fetch")
    ik = ArmIK(arm, robots.get("fetch").mjcf_path)
    ee, _ = ik.ee()
    ik.set_target(ee + np.array([0.1, 0.05, -0.1]), top_down(0.4))
    moves = []
    for _ in range(30):
        before_pos, before_rot = ik.ee()
        ik.step(0.16)
        pos, rot = ik.ee()
        moved = float(np.linalg.norm(pos - before_pos))
        turned = math.acos(min(1.0, (np.trace(before_rot.T @ rot) - 1.0) / 2.0))
        moves.append(moved)
        assert ik.settled(5e-4, 5e-3) == (moved <= 5e-4 and turned <= 5e-3 + 1e-9)
    assert moves[0] > 0.01 and ik.settled(5e-4, 5e-3)  # the first step moved the hand; it settled within 30


def test_a_reach_stops_the_ik_while_settling_and_still_arrives(arena_a):
    a = arena_a
    man = _manipulator(a)
    base, _ = a.fetch.base_pose()
    goal = Reach((base[0] + 0.7, base[1] + 0.2, 0.95), top_down(0.3), tolerance=0.006)
    _run(a, man, goal)
    assert man.status is Status.SUCCEEDED
    assert np.linalg.norm(a.fetch.ee_position() - goal.position) < goal.tolerance
    assert man.ik_steps < man.ticks // man.ik_every  # some IK ticks past the segment's end were not solved


def test_the_servo_works_out_gravity_at_the_ik_rate(arena_a):
    a = arena_a
    man = _manipulator(a)
    ticks_worked_out = []
    feed_forward = man.gravity.feed_forward

    def counted():
        ticks_worked_out.append(man.ticks)
        return feed_forward()

    man.gravity.feed_forward = counted
    base, _ = a.fetch.base_pose()
    _run(a, man, Reach((base[0] + 0.6, base[1] - 0.3, 1.05), top_down(-0.5), tolerance=0.03))
    assert man.status is Status.SUCCEEDED
    steps = list(range(1, man.ticks + 1, man.ik_every))  # the first tick, then the one after each IK step
    assert ticks_worked_out in (steps, steps + [man.ticks])  # (+ the hold on ending, when it falls due then)


def test_a_sweep_that_outruns_the_slow_joints_gets_time_to_arrive():
    """warehouse-e, seed 29: the Fetch passes to a TurtleBot behind its base, a sweep past the shoulder's
    limit that the base yaw (0.6 rad/s) and a wrist turn lag.  Before, every such pass ended "the IK cannot
    reach" at the end of its settling time while the IK was still closing in, and the episode never finished."""
    env = twin.make("warehouse-e", fidelity="physics")
    result = run_episode(env, scripted_policy(env.domain), seed=29)
    team = env.domain.team
    assert result.success, team.manip.log[-3:]
    assert not [line for line in team.log + team.manip.log if "cannot reach" in line or "did not get to" in line]
