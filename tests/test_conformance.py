"""PettingZoo conformance of every scenario and variant (SPEC §2)."""

from pettingzoo.test import parallel_api_test, parallel_seed_test

import twin


def test_parallel_api(variant):
    scenario_id, options = variant
    parallel_api_test(twin.make(scenario_id, **options), num_cycles=300)


def test_parallel_seed(variant):
    scenario_id, options = variant
    parallel_seed_test(lambda: twin.make(scenario_id, **options))


def test_spaces_match_the_domain(variant):
    scenario_id, options = variant
    env = twin.make(scenario_id, **options)
    obs, infos = env.reset(seed=0)
    for i, agent in enumerate(env.possible_agents):
        assert obs[agent].shape == (env.domain.obs_sizes[i],)
        assert obs[agent].dtype.name == "float32"
        assert infos[agent]["ready"] is True
        assert infos[agent]["action_mask"].shape == (env.action_space(agent).n,)
    assert env.state().shape == (env.domain.state_size,)
    assert env.state_space.contains(env.state())
