"""The macro-action core: decision points, Mac-CERTs / Mac-JERTs quantities, seeding, bad actions."""

import math

import numpy as np
import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

import twin
from twin.core import ActionError

from conftest import VARIANT_IDS, VARIANTS


def chosen(domain, choices, k):
    """The joint action of decision point k, drawn from the hypothesis list."""
    n = len(domain.agents)
    return [choices[(k * n + i) % len(choices)] % len(domain.action_names[i]) for i in range(n)]


def tick_level_episode(env, choices, seed):
    """Run with PettingZoo ``step``; return per-tick rewards, ready flags and infos."""
    obs, infos = env.reset(seed=seed)
    ready = [infos[a]["ready"] for a in env.possible_agents]
    rewards, readies, tick_infos, states = [], [], [], []
    k = 0
    action = None
    while env.agents:
        if any(ready):
            action = chosen(env.domain, choices, k)
            k += 1
            states.append(env.state())
        obs, rew, term, trunc, infos = env.step(dict(zip(env.possible_agents, action)))
        rewards.append(next(iter(rew.values())))
        ready = [infos[a]["ready"] for a in env.possible_agents]
        readies.append(ready)
        tick_infos.append(infos)
    return rewards, readies, tick_infos, states


def decision_level_episode(env, choices, seed):
    decision = env.reset_decision(seed)
    decisions = []
    k = 0
    while not decision.done:
        states = decision.state
        decision = env.step_decision(chosen(env.domain, choices, k))
        decisions.append((states, decision))
        k += 1
    return decisions


@pytest.mark.parametrize("variant", VARIANTS, ids=VARIANT_IDS)
@settings(max_examples=8, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(choices=st.lists(st.integers(0, 1000), min_size=1, max_size=40), seed=st.integers(0, 2**16))
def test_decision_points_equal_tick_level_sums(variant, choices, seed):
    scenario_id, options = variant
    env = twin.make(scenario_id, **options)
    gamma = env.gamma
    rewards, readies, infos, tick_states = tick_level_episode(env, choices, seed)
    decisions = decision_level_episode(twin.make(scenario_id, **options), choices, seed)

    assert len(rewards) <= env.horizon
    assert len(decisions) == len(tick_states)
    t0 = 0
    macro_start = [0] * len(env.possible_agents)
    for (state, d), tick_state in zip(decisions, tick_states):
        np.testing.assert_array_equal(state, tick_state)
        span = rewards[t0:d.t]
        assert d.joint_duration == len(span) == d.t - t0
        assert math.isclose(d.joint_reward, sum(r * gamma**k for k, r in enumerate(span)), abs_tol=1e-9)
        assert math.isclose(d.reward, sum(span), abs_tol=1e-9)
        assert list(d.ready) == readies[d.t - 1]
        for i, agent in enumerate(env.possible_agents):
            own = rewards[macro_start[i]:d.t]
            assert d.agent_duration[i] == len(own)
            assert math.isclose(d.agent_reward[i], sum(r * gamma**k for k, r in enumerate(own)), abs_tol=1e-9)
            assert math.isclose(infos[d.t - 1][agent]["macro_reward"], d.agent_reward[i], abs_tol=1e-9)
            if d.ready[i]:
                macro_start[i] = d.t
        t0 = d.t
    last = decisions[-1][1]
    assert last.done and last.t == len(rewards)
    assert last.truncated == (not last.terminated and last.t == env.horizon)


@pytest.mark.parametrize("variant", VARIANTS, ids=VARIANT_IDS)
def test_same_seed_same_trajectory(variant):
    scenario_id, options = variant
    choices = list(range(7, 300, 13))
    runs = [decision_level_episode(twin.make(scenario_id, **options), choices, seed=123) for _ in range(2)]
    assert len(runs[0]) == len(runs[1])
    for (s0, d0), (s1, d1) in zip(*runs):
        np.testing.assert_array_equal(s0, s1)
        np.testing.assert_array_equal(d0.state, d1.state)
        for o0, o1 in zip(d0.obs, d1.obs):
            np.testing.assert_array_equal(o0, o1)
        assert d0.reward == d1.reward


def test_busy_agents_keep_their_macro_and_observation():
    env = twin.make("box-pushing", grid=10)
    d = env.reset_decision(0)
    d = env.step_decision([2, 7])  # agent 0 walks to BB0, agent 1 stays one tick
    assert list(d.ready) == [False, True]
    frozen = d.obs[0].copy()
    d = env.step_decision([0, 7])  # agent 0's new action is ignored while it is busy
    assert d.macro[0] == 2
    np.testing.assert_array_equal(d.obs[0], frozen)
    _, _, _, _, infos = env.step({"agent_0": 5, "agent_1": 7})
    assert infos["agent_0"]["macro"] == 2
    assert list(infos["agent_0"]["action_mask"]) == [0, 0, 1, 0, 0, 0, 0, 0]


def test_bad_actions_are_named():
    env = twin.make("box-pushing")
    env.reset(seed=0)
    with pytest.raises(ActionError, match="agent 'agent_1' is ready and needs an action in 0..7, got 8"):
        env.step({"agent_0": 0, "agent_1": 8})
    with pytest.raises(ActionError, match="agent 'agent_1' is ready and needs an action"):
        env.step({"agent_0": 0})
    with pytest.raises(ActionError, match="unknown agents"):
        env.step({"agent_0": 0, "agent_1": 0, "robot": 1})
    with pytest.raises(ActionError, match="expected 2 actions"):
        env.step_decision([0])
    with pytest.raises(ActionError, match="got 'push'"):
        env.step_decision([0, "push"])


def test_step_after_the_end_is_refused():
    env = twin.make("box-pushing", horizon=3)
    d = env.reset_decision(0)
    while not d.done:
        d = env.step_decision([7, 7])
    assert d.truncated and not d.terminated and d.t == 3
    with pytest.raises(RuntimeError, match="reset"):
        env.step_decision([7, 7])


def test_centralized_gymnasium_view():
    from gymnasium.utils.env_checker import check_env

    from twin.gym_env import make_centralized

    env = make_centralized("box-pushing", grid=6)
    check_env(env, skip_render_check=True)
    obs, info = env.reset(seed=0)
    assert obs.shape == (10,)
    obs, reward, terminated, truncated, info = env.step(np.array([2, 3]))
    assert info["duration"] == 4 and not terminated
