"""Pass-to-M on the twin follows the abstract precondition (SPEC §3, §4; issue 5), in real physics.

A pass succeeds when TurtleBot i waits at its table spot from the pass's first
tick to its last — also into a basket that already holds tools — and lasts
the nominal ticks; otherwise the tool goes back to its staging slot.
"""

import math

import numpy as np
import pytest

from controllers.protocol import Status
from twin import arena
from twin.domains.warehouse_twin import TOOL_JITTER, TOOL_YAW_JITTER


@pytest.fixture(scope="module")
def arena_a():
    return arena.build("warehouse-a")


def fresh_team(a, seed=0):
    a.reset()
    return a.team(seed=seed)


def run_fetch(team):
    """Tick until the Fetch's macro-action ends; the control ticks it took."""
    n = 0
    while team.status(team.fetch) is Status.RUNNING:
        team.tick()
        n += 1
    return n


def stage(team, j):
    team.start(team.fetch, 1 + team.n_bots + j)
    run_fetch(team)
    assert team.status(team.fetch) is Status.SUCCEEDED, team.reason(team.fetch)
    return team.staged[-1]


def dock(a, team, i):
    """TurtleBot i on its table spot, on Go-Tool, waiting."""
    x, y = a.layout.table_spots[i]
    team.bots[i].set_pose(x, y, 0.4)
    a.sim.forward()
    team.start(i, team.n_humans + 1)
    while not team.waiting(i):
        team.tick()


def assert_back_in_slot(a, team, tool, slot):
    sx, sy = a.layout.staging_slots[slot]
    p = a.data.xpos[tool.body]
    assert math.hypot(p[0] - sx, p[1] - sy) < 0.03 and abs(p[2] - a.layout.table_z) < 0.005
    assert team.staged and team.staged[0][0] is tool


def test_a_pass_into_a_basket_holding_a_tool_succeeds_in_the_nominal_ticks(arena_a):
    a = arena_a
    team = fresh_team(a)
    F = team.fetch
    nominal = team.pass_ticks * team.tick_control
    for j in (2, 1):  # the drill, then the clamp on top of it
        stage(team, j)
        if j == 2:
            dock(a, team, 0)
        else:  # Go-Tool again, from the spot: it waits at once
            team.start(0, team.n_humans + 1)
            while not team.waiting(0):
                team.tick()
        team.start(F, 1)
        ticks = 0
        while team.status(F) is Status.RUNNING:
            assert team.status(0) is Status.RUNNING  # the TurtleBot stays until the pass has ended
            team.tick()
            ticks += 1
        assert team.status(F) is Status.SUCCEEDED, team.reason(F)
        assert ticks == nominal
        assert team.status(0) is Status.SUCCEEDED  # its Go-Tool ended with the pass, on the same control tick
    assert team.basket_counts(0) == [0, 1, 1] and team.staged == []


def test_a_pass_started_before_the_turtlebot_waits_puts_the_tool_back(arena_a):
    a = arena_a
    team = fresh_team(a, seed=1)
    F = team.fetch
    tool, slot = stage(team, 0)
    team.start(F, 1)  # TurtleBot 0 is at its start, not waiting
    for _ in range(team.tick_control + 1):
        team.tick()
    dock(a, team, 0)  # it arrives after the first tick, before the arm carries the tool over
    run_fetch(team)
    assert team.status(F) is Status.FAILED and "put back" in team.reason(F)
    assert team.waiting(0) and team.basket_counts(0) == [0, 0, 0]
    assert_back_in_slot(a, team, tool, slot)


def test_a_turtlebot_leaving_during_the_pass_gets_nothing_and_the_tool_goes_back(arena_a):
    a = arena_a
    team = fresh_team(a, seed=2)
    F = team.fetch
    tool, slot = stage(team, 1)
    dock(a, team, 0)
    team.start(F, 1)
    while not team.manip.watching:  # the arm is carrying the tool over the basket
        team.tick()
    team.start(0, 0)  # Go-W0: the TurtleBot drives off
    while team.status(F) is Status.RUNNING:
        team.tick()
        assert a.data.xpos[tool.body][2] > a.layout.table_z - 0.01 or team.manip.held is tool  # never dropped
    assert team.status(F) is Status.FAILED and "put back" in team.reason(F)
    assert team.basket_counts(0) == [0, 0, 0]
    assert_back_in_slot(a, team, tool, slot)


def test_an_empty_pass_releases_only_a_turtlebot_waiting_throughout(arena_a):
    a = arena_a
    team = fresh_team(a, seed=3)
    F = team.fetch
    dock(a, team, 0)
    team.start(F, 1)  # nothing staged: Pass-to-M0 releases the waiting TurtleBot 0
    assert run_fetch(team) == team.pass_ticks * team.tick_control
    assert team.status(F) is Status.SUCCEEDED and team.status(0) is Status.SUCCEEDED
    team.start(F, 2)  # TurtleBot 1 is at its start
    run_fetch(team)
    assert team.status(F) is Status.FAILED and "not waiting" in team.reason(F)


def test_a_pass_sweeping_from_the_last_slot_to_the_first_knocks_no_stack_over():
    """Both clamps staged on warehouse-b, then a pass of the first: the arm sweeps from slot 1 over the tape
    measures to slot 0.  The grasp yaw follows the sweep (the gripper is symmetric), so the wrist does not turn
    half a circle on the way; with the yaw chosen in the world frame alone the IK, at its wrist's speed limit,
    dipped 10 cm, toppled the tape measures, and every later grasp in slot 0 ended on them."""
    a = arena.build("warehouse-b")
    seed = 719128501  # the tools as the Mac-CAC evaluation episode that showed it placed them
    a.reset(np.random.default_rng(seed), jitter=TOOL_JITTER, yaw_jitter=TOOL_YAW_JITTER)
    team = a.team(seed=seed % 1_000_003)
    F = team.fetch
    stage(team, 1)
    stage(team, 1)
    assert [k for _, k in team.staged] == [0, 1]
    dock(a, team, 1)
    team.start(F, 2)
    run_fetch(team)
    tipped = [t.name for t in a.layout.tools if a.data.xmat[t.body].reshape(3, 3)[2, 2] < 0.97]
    assert tipped == []
    assert team.status(F) is Status.SUCCEEDED, team.reason(F)
