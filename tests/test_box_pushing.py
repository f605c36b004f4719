"""Box Pushing rules, from the thesis text and the reference layout (SPEC §3, §9)."""

import numpy as np
import pytest

import twin
from twin.core import FAILED, SUCCEEDED
from twin.domains.box_pushing import BB, PUSH, STAY, scripted_policy
from twin.rollout import run_episode

MOVE_SB0, MOVE_SB1, MOVE_BB0, MOVE_BB1 = range(4)
TURN_LEFT, TURN_RIGHT = 5, 6

OPTIMAL = {
    "neurips": {4: 281.97, 6: 270.61, 8: 259.69, 10: 244.13, 12: 229.47, 14: 215.69, 20: 179.00, 30: 130.89},
    "corl": {4: 85.37, 6: 76.85, 8: 69.16, 10: 59.01, 12: 50.31, 14: 42.85, 20: 26.27, 30: 11.10},
}


@pytest.mark.parametrize("rewards", ["neurips", "corl"])
@pytest.mark.parametrize("grid", [4, 6, 8, 10, 12, 14, 20, 30])
@pytest.mark.parametrize("primitive", [False, True])
def test_scripted_policy_is_optimal(rewards, grid, primitive):
    env = twin.make("box-pushing", grid=grid, rewards=rewards, primitive=primitive)
    result = run_episode(env, scripted_policy(env.domain), seed=0)
    assert result.success
    assert round(result.discounted_return, 2) == OPTIMAL[rewards][grid]


def walk(env, actions):
    d = env.reset_decision(0)
    for a in actions:
        d = env.step_decision(a)
    return d




def test_big_box_moves_only_under_two_simultaneous_pushes():
    env = twin.make("box-pushing", grid=8)
    d = env.reset_decision(0)
    d = env.step_decision([MOVE_BB0, MOVE_BB1])
    assert all(d.ready) and env.domain.at_big_box_waypoints()
    box = list(env.domain.boxes[BB])
    d = env.step_decision([PUSH, STAY])  # pushing alone: penalty, no motion
    assert env.domain.boxes[BB] == box
    assert d.status[0] == FAILED
    assert d.reward == pytest.approx(-0.1 - 10.0)
    d = env.step_decision([PUSH, PUSH])  # one joint macro-action carries the box home
    assert d.terminated and env.domain.succeeded()
    assert env.domain.boxes[BB][1] == 7 and d.joint_duration == 7 - box[1]
    assert d.reward == pytest.approx(-0.1 * d.joint_duration + 300.0)


def test_big_box_does_not_move_when_pushes_start_at_different_ticks():
    env = twin.make("box-pushing", grid=8)
    env.reset_decision(0)
    env.step_decision([MOVE_BB0, MOVE_BB1])
    box = list(env.domain.boxes[BB])
    d = env.step_decision([STAY, PUSH])
    assert env.domain.boxes[BB] == box and d.status[1] == FAILED


def test_small_box_ends_the_episode_with_its_reward():
    env = twin.make("box-pushing", grid=6)
    d = env.reset_decision(0)
    while not d.ready[0] or not (env.domain.pos[0] == [0, 2] and env.domain.ori[0] == 0):
        d = env.step_decision([MOVE_SB0, STAY])
    rewards = []
    d = env.step_decision([PUSH, STAY])
    rewards.append(d.reward)
    while not d.done:
        d = env.step_decision([PUSH, STAY])
        rewards.append(d.reward)
    assert d.terminated and not env.domain.succeeded()
    assert rewards[-1] == pytest.approx(-0.1 + 20.0)
    assert env.domain.boxes[0][1] == 5


def test_pushing_into_the_wall_costs_the_penalty():
    env = twin.make("box-pushing", grid=6)
    d = env.reset_decision(0)
    d = walk(env, [[TURN_RIGHT, STAY]])  # agent 0 at the left edge, now facing S
    d = env.step_decision([PUSH, STAY])  # walks one cell south, to the bottom edge
    assert d.status[0] == SUCCEEDED and env.domain.pos[0] == [0, 0]
    d = env.step_decision([PUSH, STAY])
    assert d.status[0] == FAILED and d.reward == pytest.approx(-0.1 - 10.0)


def test_primitive_forward_into_the_wall_costs_the_penalty():
    env = twin.make("box-pushing", grid=6, primitive=True)
    env.reset_decision(0)
    env.step_decision([2, 3])  # agent 0 turns right (E -> S)
    d = env.step_decision([0, 3])  # (0,1) -> (0,0)
    assert d.reward == pytest.approx(-0.1)
    d = env.step_decision([0, 3])
    assert d.reward == pytest.approx(-0.1 - 10.0) and env.domain.pos[0] == [0, 0]


def test_macro_and_primitive_versions_share_dynamics():
    macro = twin.make("box-pushing", grid=6)
    prim = twin.make("box-pushing", grid=6, primitive=True)
    macro.reset_decision(0)
    prim.reset_decision(0)
    macro.step_decision([TURN_LEFT, TURN_RIGHT])
    prim.step_decision([1, 2])
    np.testing.assert_array_equal(macro.state(), prim.state())
    # a Push of agent 0 (now facing N at the left edge) equals forward moves until the box is home
    d = macro.step_decision([PUSH, STAY])
    ticks = d.joint_duration
    for _ in range(ticks):
        prim.step_decision([0, 3])
    while not d.done:
        d = macro.step_decision([PUSH, STAY])
        prim.step_decision([0, 3])
    np.testing.assert_array_equal(macro.state(), prim.state())


def test_observation_is_the_cell_in_front():
    env = twin.make("box-pushing", grid=6)
    d = env.reset_decision(0)
    np.testing.assert_array_equal(d.obs[0], [0, 0, 1, 0, 0])  # empty
    d = walk(env, [[MOVE_BB0, MOVE_BB1]])
    np.testing.assert_array_equal(d.obs[0], [0, 1, 0, 0, 0])  # the big box
    d = env.step_decision([TURN_RIGHT, STAY])
    np.testing.assert_array_equal(d.obs[0], [0, 0, 0, 0, 1])  # the teammate
    env.reset_decision(0)
    d = env.step_decision([TURN_LEFT, STAY])
    d = env.step_decision([TURN_LEFT, STAY])
    np.testing.assert_array_equal(d.obs[0], [0, 0, 0, 1, 0])  # the west wall


def test_state_layout():
    env = twin.make("box-pushing", grid=10)
    env.reset(seed=0)
    s = env.state()
    assert s.shape == (18,)
    np.testing.assert_allclose(s[:6], [0.15, 0.15, 0, 1, 0, 0])
    np.testing.assert_allclose(s[6:12], [0.85, 0.15, 0, 0, 0, 1])
    np.testing.assert_allclose(s[12:], [0.15, 0.55, 0.85, 0.55, 0.5, 0.55])


def test_bad_grid_is_refused():
    with pytest.raises(ValueError, match="even number >= 4"):
        twin.make("box-pushing", grid=7)
    with pytest.raises(ValueError, match="rewards"):
        twin.make("box-pushing", rewards="icra")
