"""The arm's cheaper settling (issue 4): the IK stops once its steps hardly move the hand, and the
gravity feed-forward is worked out at the IK's rate; a reach still ends where it was sent."""

import numpy as np
import pytest

from controllers.manipulation import Manipulator, Reach, top_down
from controllers.protocol import Status
from twin import arena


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
