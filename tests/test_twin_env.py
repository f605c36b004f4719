"""The warehouse scenarios at fidelity="physics" (issue 5): the abstract contract on MuJoCo.

Real physics and controllers throughout, short horizons; the one full scripted
episode (warehouse-a, ~70 ticks) takes a few seconds.
"""

import math
from collections import Counter

import pytest
from pettingzoo.test import parallel_api_test, parallel_seed_test

import twin
from twin import registry
from twin.domains.warehouse import scripted_policy

WAREHOUSES = ["warehouse-single", "warehouse-a", "warehouse-a-fast", "warehouse-b", "warehouse-c", "warehouse-d",
              "warehouse-e"]


@pytest.fixture(scope="module")
def twin_a():
    return twin.make("warehouse-a", fidelity="physics")


def test_parallel_api():
    parallel_api_test(twin.make("warehouse-a", fidelity="physics", horizon=8), num_cycles=20)


def test_parallel_seed():
    parallel_seed_test(lambda: twin.make("warehouse-a", fidelity="physics", horizon=6))


@pytest.mark.parametrize("scenario_id", [s for s in WAREHOUSES if s != "warehouse-a"])
def test_every_warehouse_builds_and_steps_with_the_abstract_spaces(scenario_id):
    env = twin.make(scenario_id, fidelity="physics", horizon=2)
    abstract = twin.make(scenario_id)
    assert env.domain.action_names == abstract.domain.action_names
    assert env.domain.obs_sizes == abstract.domain.obs_sizes
    assert env.domain.state_size == abstract.domain.state_size
    assert (env.horizon, env.gamma) == (2, abstract.gamma)
    assert env.version != abstract.version and env.version.startswith("physics-")
    obs, infos = env.reset(seed=1)
    while env.agents:
        obs, rewards, terms, truncs, infos = env.step({a: env.action_space(a).sample() for a in env.agents})
    assert all(truncs.values()) and env.state_space.contains(env.state())
    assert all(o.shape == env.observation_space(a).shape for a, o in obs.items())


def test_infos_carry_the_simulated_time(twin_a):
    obs, infos = twin_a.reset(seed=0)
    assert infos["fetch"]["sim_time"] == 0.0 and infos["fetch"]["physics_fault"] is None
    obs, rewards, terms, truncs, infos = twin_a.step({a: 0 for a in twin_a.agents})
    tick = twin_a.domain.team.tick_control * twin_a.domain.arena.sim.control_dt
    assert math.isclose(tick, twin_a.domain.arena.config.tick_seconds, abs_tol=twin_a.domain.arena.sim.control_dt)
    assert math.isclose(infos["turtlebot_0"]["sim_time"], tick, rel_tol=1e-9)
    assert rewards["fetch"] == -1.0


def test_scripted_policy_completes_warehouse_a_and_conserves_tools(twin_a):
    domain = twin_a.domain
    policy = scripted_policy(domain)
    decision = twin_a.reset_decision(seed=0)
    n_tools = len(domain.arena.layout.tools)
    while not decision.done:
        decision = twin_a.step_decision(policy.act(decision))
        where = domain.tool_locations()
        assert len(where) == n_tools and "elsewhere" not in where.values(), where
    assert decision.terminated and domain.succeeded() and domain.fault is None
    where = domain.tool_locations()
    per_human = Counter(where.values())
    assert per_human == {f"human_{h}": domain.n_types for h in range(domain.n_humans)}
    for h in range(domain.n_humans):  # each human has one tool of every type
        types = sorted(t.type for t in domain.arena.layout.tools if where[t.name] == f"human_{h}")
        assert types == list(range(domain.n_types))
    took = [line for line in domain.log if " took " in line]
    assert len(took) == n_tools
    assert twin_a.engine.episode_return > 0


def test_a_physics_fault_ends_the_episode_with_the_flag(twin_a):
    obs, infos = twin_a.reset(seed=0)
    twin_a.domain.arena.data.qvel[0] = math.nan
    obs, rewards, terms, truncs, infos = twin_a.step({a: 0 for a in twin_a.agents})
    assert all(terms.values()) and not twin_a.agents
    assert all("physics fault" in info["physics_fault"] for info in infos.values())
    assert all(o.shape == twin_a.observation_space(a).shape for a, o in obs.items())
    obs, infos = twin_a.reset(seed=0)  # the next episode runs normally
    assert infos["fetch"]["physics_fault"] is None


def test_fidelity_errors_and_listing():
    with pytest.raises(registry.OptionError, match="unknown fidelity 'lego'"):
        twin.make("warehouse-a", fidelity="lego")
    with pytest.raises(registry.OptionError, match="no 'physics' fidelity"):
        twin.make("box-pushing", fidelity="physics")
    with pytest.raises(registry.OptionError, match="no option 'mobile' at fidelity 'abstract'"):
        twin.make("warehouse-a", mobile="turtlebot2")
    assert registry.entry("warehouse-a").fidelities == ("abstract", "physics")
    assert registry.entry("overcooked-a").fidelities == ("abstract",)


def test_control_listeners_run_every_control_period(twin_a):
    calls = []
    twin_a.domain.control_listeners.append(lambda: calls.append(twin_a.domain.arena.sim.time))
    try:
        twin_a.reset(seed=0)
        twin_a.step({a: 0 for a in twin_a.agents})
    finally:
        twin_a.domain.control_listeners.clear()
    assert len(calls) == twin_a.domain.team.tick_control
    assert calls == sorted(calls) and len(set(calls)) == len(calls)


def test_the_same_seed_repeats_the_episode_in_one_env(twin_a):
    def trajectory(seed):
        twin_a.reset(seed=seed)
        out = []
        for k in range(4):
            obs, rewards, terms, truncs, infos = twin_a.step({"turtlebot_0": 0, "turtlebot_1": 2, "fetch": 4})
            out.append(twin_a.state().tolist())
        return out

    first = trajectory(3)
    trajectory(4)
    assert trajectory(3) == first


def test_a_bad_timestep_option_is_named():
    with pytest.raises(registry.OptionError, match="option 'timestep' must be in"):
        twin.make("warehouse-a", fidelity="physics", timestep=-0.01)
