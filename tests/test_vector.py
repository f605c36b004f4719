"""The compiled vector environments are the Python domains, step for step.

B kernel environments and B independent Python environments, seeded alike,
get the same random actions (busy agents' entries are often garbage, which
both must ignore) over several auto-reset episodes; every decision point must
agree exactly.  The first run compiles the kernels (numba, cached afterwards).
"""

import random

import numpy as np
import pytest
from numba import njit

import twin
from twin import kernels, registry
from twin.core import ActionError
from twin.kernels import python_random as pyrandom
from twin.kernels.rounding import python_round
from twin.registry import OptionError, UnknownScenarioError

from conftest import VARIANTS

SUPPORTED_DOMAINS = ("box-pushing", "capture-target", "overcooked", "warehouse")
CASES = [(s, o) for s, o in VARIANTS if s.startswith(SUPPORTED_DOMAINS)] + [
    ("box-pushing", {"grid": 8, "rewards": "corl", "primitive": True}),
    ("box-pushing", {"grid": 6, "horizon": 15}),
    ("warehouse-a", {"horizon": 37}),
]
CASE_IDS = [f"{s}{''.join(f'-{k}={v}' for k, v in o.items())}" for s, o in CASES]
NUM_ENVS = 5
EPISODES = 2


def assert_same(decision, batch, b, engine, where):
    """Python decision point == row b of the vector decision point, exactly."""
    for i, obs in enumerate(decision.obs):
        np.testing.assert_array_equal(batch.obs[i][b], obs, err_msg=f"{where}: obs of agent {i}")
    np.testing.assert_array_equal(batch.state[b], decision.state, err_msg=f"{where}: state")
    got = {
        "ready": tuple(batch.ready[b].tolist()),
        "macro": tuple(batch.macro[b].tolist()),
        "status": tuple(batch.status[b].tolist()),
        "agent_reward": tuple(batch.agent_reward[b].tolist()),
        "agent_duration": tuple(batch.agent_duration[b].tolist()),
        "joint_reward": float(batch.joint_reward[b]),
        "joint_duration": int(batch.joint_duration[b]),
        "reward": float(batch.reward[b]),
        "terminated": bool(batch.terminated[b]),
        "truncated": bool(batch.truncated[b]),
        "t": int(batch.t[b]),
        "episode_return": float(batch.episode_return[b]),
        "episode_discounted_return": float(batch.episode_discounted_return[b]),
    }
    want = {
        key: getattr(decision, key) for key in got if not key.startswith("episode")
    } | {"episode_return": engine.episode_return, "episode_discounted_return": engine.episode_discounted_return}
    assert got == want, where


@pytest.mark.parametrize("case", CASES, ids=CASE_IDS)
def test_vector_steps_exactly_like_python_envs(case):
    scenario_id, options = case
    vec = twin.make_vector(scenario_id, num_envs=NUM_ENVS, auto_reset=True, **options)
    envs = [twin.make(scenario_id, **options) for _ in range(NUM_ENVS)]
    rng = np.random.default_rng(CASES.index(case))
    batch = vec.reset(seeds=list(range(NUM_ENVS)))
    decisions = [env.reset_decision(b) for b, env in enumerate(envs)]
    for b, env in enumerate(envs):
        assert_same(decisions[b], batch, b, env.engine, f"env {b} reset")
    episodes = np.zeros(NUM_ENVS, int)
    k = 0
    while episodes.min() < EPISODES:
        actions = rng.integers(0, vec.action_counts, size=(NUM_ENVS, len(vec.agents)))
        garbage = ~batch.ready & (rng.random(actions.shape) < 0.5)
        actions[garbage] = 999  # busy agents' entries are ignored, whatever they hold
        batch = vec.step_decision(actions)
        k += 1
        for b, env in enumerate(envs):
            if decisions[b].done:
                episodes[b] += 1
                decisions[b] = env.reset_decision()  # continues the seeded random stream, as auto-reset does
            else:
                decisions[b] = env.step_decision(actions[b].tolist())
            assert_same(decisions[b], batch, b, env.engine, f"env {b} step {k}")


@pytest.mark.parametrize(
    "case",
    [
        ("box-pushing", {}), ("box-pushing", {"grid": 8, "primitive": True}), ("warehouse-a", {}), ("warehouse-e", {}),
        ("overcooked-a", {}), ("overcooked-b", {}), ("overcooked-b", {"primitive": True}),
    ],
    ids=[
        "box-pushing", "box-pushing-grid=8-primitive", "warehouse-a", "warehouse-e", "overcooked-a", "overcooked-b",
        "overcooked-b-primitive",
    ],
)
def test_scripted_team_episode_is_the_same(case):
    """The scripted policies reach what random play rarely does: joint pushes, passes, deliveries, salads."""
    scenario_id, options = case
    env = twin.make(scenario_id, **options)
    policy = registry.entry(scenario_id).module.scripted_policy(env.domain)
    vec = twin.make_vector(scenario_id, num_envs=1, **options)
    decision, batch = env.reset_decision(0), vec.reset(seeds=0)
    while not decision.done:
        actions = policy.act(decision)
        decision, batch = env.step_decision(actions), vec.step_decision(np.array([actions]))
        assert_same(decision, batch, 0, env.engine, f"t={decision.t}")
    assert env.domain.succeeded() and batch.terminated[0]


def test_finished_envs_idle_without_auto_reset():
    vec = twin.make_vector("box-pushing", num_envs=3, horizon=4)
    vec.reset()
    stay = np.full((3, 2), 7)
    for _ in range(4):
        batch = vec.step_decision(stay)
    assert batch.truncated.all() and (batch.t == 4).all()
    after = vec.step_decision(stay)
    assert (after.t == 4).all() and after.truncated.all()
    assert (after.reward == 0).all() and (after.joint_reward == 0).all() and (after.joint_duration == 0).all()
    np.testing.assert_array_equal(after.episode_return, batch.episode_return)
    restarted = vec.reset(mask=np.array([True, False, False]))
    assert restarted.t.tolist() == [0, 4, 4] and restarted.ready.all()


def test_python_round_is_pythons_round():
    rng = np.random.default_rng(0)
    values = [0.285, 2.675, 0.125, 0.135, 1.005, 0.0, 3.0] + [float(v) for v in rng.uniform(0, 10, 2000)]
    values += [float(np.nextafter(k / 200, up)) for k in range(400) for up in (-1.0, 10.0)]
    assert [python_round(v, 2) for v in values] == [round(v, 2) for v in values]


@njit
def python_random_draws(key, key_length, count):
    mt, pos = np.zeros((1, pyrandom.N), np.uint32), np.zeros(1, np.int64)
    pyrandom.seed(mt, pos, 0, key, key_length)
    out = np.empty((count, 3))
    for k in range(count):
        out[k, 0] = pyrandom.random(mt, pos, 0)
        out[k, 1] = pyrandom.randbelow(mt, pos, 0, 5)
        out[k, 2] = pyrandom.randbelow(mt, pos, 0, 1_000_003)
    return out


@pytest.mark.parametrize("seed", [0, 1, 2**32 + 5, -7, 2**64 - 1])
def test_kernel_random_is_pythons_random(seed):
    words = pyrandom.seed_words(seed)
    got = python_random_draws(np.array(words + [0], np.uint32), len(words), 700)  # past one 624-word twist
    rng = random.Random(seed)
    want = [(rng.random(), rng.randrange(5), rng.randrange(1_000_003)) for _ in range(700)]
    assert got.tolist() == [list(map(float, row)) for row in want]


def test_seeds_choose_the_random_streams():
    vec = twin.make_vector("capture-target", num_envs=3)
    first = vec.reset(seeds=7)
    again = vec.reset(seeds=[7, 8, 9])
    np.testing.assert_array_equal(first.state, again.state)
    env = twin.make("capture-target")
    np.testing.assert_array_equal(env.reset_decision(8).state, again.state[1])
    unseeded = twin.make_vector("capture-target", num_envs=64).reset()
    assert len({row.tobytes() for row in unseeded.state}) > 1


def test_bad_input_names_the_problem(monkeypatch):
    vec = twin.make_vector("warehouse-a", num_envs=2)
    vec.reset()
    with pytest.raises(ActionError, match=r"shape \(2, 3\)"):
        vec.step_decision(np.zeros((2, 2), int))
    with pytest.raises(ActionError, match="integers"):
        vec.step_decision(np.zeros((2, 3)))
    actions = np.zeros((2, 3), int)
    actions[1, 2] = 9
    with pytest.raises(ActionError, match=r"env 1: agent 'fetch' is ready and needs an action in 0\.\.5, got 9"):
        vec.step_decision(actions)
    with pytest.raises(ValueError, match="mask must be 2 booleans"):
        vec.reset(mask=[1, 0, 1])
    with pytest.raises(ValueError, match="seeds must be one int or 2 ints"):
        vec.reset(seeds=[1, 2, 3])
    with pytest.raises(ValueError, match=r"seeds must be ints with \|seed\| < 2\*\*64, got 1.5 for env 1"):
        vec.reset(seeds=[1, 1.5])
    monkeypatch.delitem(kernels.SUPPORTED, "overcooked")  # as for a new domain without a kernel yet
    with pytest.raises(OptionError, match="'overcooked-a' \\(domain 'overcooked'\\) has no vector kernel; domains with one"):
        twin.make_vector("overcooked-a", num_envs=2)
    with pytest.raises(UnknownScenarioError, match="did you mean"):
        twin.make_vector("warehouse-z", num_envs=2)
    with pytest.raises(OptionError, match="no option 'grid'"):
        twin.make_vector("warehouse-a", num_envs=2, grid=6)
    with pytest.raises(ValueError, match="num_envs must be a positive int"):
        twin.make_vector("box-pushing", num_envs=0)
