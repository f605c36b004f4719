"""Warehouse Tool Delivery rules, from the thesis and the reference semantics (SPEC §3)."""

import shutil

import numpy as np
import pytest

import twin
from twin.core import FAILED, SUCCEEDED, TIMED_OUT
from twin.domains import warehouse
from twin.registry import OptionError
from twin.rollout import run_episode
from twin.scenario import ScenarioFileError, load_scenario, scenario_dir

VARIANTS = ["warehouse-single", "warehouse-a", "warehouse-a-fast", "warehouse-b", "warehouse-c", "warehouse-d",
            "warehouse-e"]

# Warehouse A: agents turtlebot_0, turtlebot_1, fetch.
GO_W0, GO_W1, GO_TR, GO_TOOL = range(4)
WAIT, PASS0, PASS1, SEARCH0, SEARCH1, SEARCH2 = range(6)


def start(scenario="warehouse-a"):
    env = twin.make(scenario)
    env.reset_decision(0)
    return env, env.engine, env.domain


def ticks(engine, actions, n):
    """Run n ticks, (re)starting the given macro-action for every agent that is ready."""
    return [engine.tick(actions) for _ in range(n)]


def until_ready(engine, actions, agent, limit=100):
    """Tick until ``agent`` is ready; return the rewards."""
    out = []
    for _ in range(limit):
        out.append(engine.tick(actions))
        if engine.ready[agent]:
            return out
    raise AssertionError(f"agent {agent} never became ready")


def give_tool(engine, tool=0, scenario_tb=0, tb_actions=(GO_TOOL, GO_TOOL)):
    """Search ``tool`` (6 ticks) and pass it to TurtleBot ``scenario_tb`` (4 ticks)."""
    acts = list(tb_actions) + [SEARCH0 + tool]
    ticks(engine, acts, 6)
    acts[-1] = PASS0 + scenario_tb
    ticks(engine, acts, 4)


# -- sizes, names, reset --------------------------------------------------------------


SIZES = {
    "warehouse-single": (13, 5, 2, 3, 24),
    "warehouse-a": (18, 5, 2, 4, 29),
    "warehouse-a-fast": (18, 5, 2, 4, 29),
    "warehouse-b": (18, 5, 2, 4, 29),
    "warehouse-c": (23, 5, 2, 5, 34),
    "warehouse-d": (23, 6, 3, 5, 39),
    "warehouse-e": (28, 6, 3, 6, 44),
}


@pytest.mark.parametrize("scenario", VARIANTS)
def test_sizes_agents_and_action_indices(scenario):
    tb_obs, fetch_obs, n_tbs, n_tb_actions, state = SIZES[scenario]
    env = twin.make(scenario)
    d = env.domain
    assert d.agents == tuple(f"turtlebot_{i}" for i in range(n_tbs)) + ("fetch",)
    assert d.obs_sizes == (tb_obs,) * n_tbs + (fetch_obs,)
    assert d.state_size == state
    n_ws = n_tb_actions - 2
    assert d.action_names[0] == tuple(f"Go-W{i}" for i in range(n_ws)) + ("Go-TR", "Go-Tool")
    assert d.action_names[-1] == ("Wait-M", *(f"Pass-to-M{i}" for i in range(n_tbs)),
                                  "Search-Tool0", "Search-Tool1", "Search-Tool2")
    assert env.gamma == 1.0


@pytest.mark.parametrize("scenario", VARIANTS)
def test_reset_observation_says_never_reached_a_waypoint(scenario):
    env = twin.make(scenario)
    dec = env.reset_decision(0)
    d = env.domain
    n_loc = d.n_humans + 3
    for obs in dec.obs[:-1]:
        expected = np.zeros_like(obs)
        expected[n_loc - 1] = 1.0
        assert obs.dtype == np.float32 and np.array_equal(obs, expected)
    assert not dec.obs[-1].any()
    assert all(dec.ready)


def test_horizons_and_rewards_come_from_the_files():
    expect = {"warehouse-single": (150, 0.0, 0.6), "warehouse-a": (200, -20.0, 0.8), "warehouse-b": (200, -20.0, 0.8),
              "warehouse-c": (250, -20.0, 0.8), "warehouse-d": (250, -20.0, 0.8), "warehouse-e": (300, -20.0, 0.8)}
    for scenario, (horizon, late, speed) in expect.items():
        d = twin.make(scenario).domain
        assert (d.horizon, d.rewards["late_delivery_penalty"], d.speed) == (horizon, late, speed)
        assert d.rewards["failed_pass"] == -10.0 and d.rewards["step"] == -1.0 and d.rewards["delivery"] == 100.0
    assert twin.make("warehouse-a").domain.subtask_ticks == [[27, 20, 20, 20]] * 2
    assert twin.make("warehouse-b").domain.subtask_ticks == [[18, 15, 15, 15], [48, 18, 15, 15]]
    assert twin.make("warehouse-d").domain.subtask_ticks == [[38] * 4, [38] * 4, [27] * 4]
    # C is the reference's OSD-T-v0: two TurtleBots (OSD-T-v1, three, is D's layout), three tools of each type
    c = twin.make("warehouse-c").domain
    assert (c.subtask_ticks, c.n_tbs, c.per_type) == ([[40] * 4] * 3, 2, 3)
    assert c.table_spots == [(1.2, 3.7), (1.2, 1.3)] and c.workshops == [(6.0, 3.0), (8.0, 3.0), (8.0, 2.0)]


# -- durations --------------------------------------------------------------------------


def test_search_takes_6_ticks_and_pass_4_and_releases_the_waiting_turtlebot():
    env, engine, d = start()
    acts = [GO_TOOL, GO_TOOL, SEARCH0]
    ticks(engine, acts, 3)
    assert (d.tb_x[0], d.tb_y[0]) == (1.2, 3.7) and d.tb_waited[0] == 0  # arrival tick is not a waiting tick
    ticks(engine, acts, 1)
    assert d.tb_waited[0] == 1
    ticks(engine, acts, 1)
    assert not engine.ready[2]
    ticks(engine, acts, 1)  # tick 6
    assert engine.ready[2] and d.status[2] == SUCCEEDED and d.staged == [0]
    acts[2] = PASS0
    rewards = ticks(engine, acts, 3)
    assert not engine.ready[0] and not engine.ready[2]
    rewards += ticks(engine, acts, 1)  # tick 10
    assert engine.ready[0] and engine.ready[2]
    assert d.status[0] == SUCCEEDED and d.status[2] == SUCCEEDED
    assert d.basket[0] == [1, 0, 0] and d.staged == []
    assert rewards == [-1.0] * 4


def test_wait_takes_one_tick():
    env, engine, d = start()
    engine.tick([GO_TOOL, GO_TOOL, WAIT])
    assert engine.ready[2] and d.status[2] == SUCCEEDED


def test_go_tool_times_out_after_10_waiting_ticks_also_when_reissued():
    env, engine, d = start()
    acts = [GO_TR, GO_TOOL, WAIT]
    until_ready(engine, acts, 1)
    assert engine.t == 13 and d.status[1] == TIMED_OUT  # arrives on tick 3, waits ticks 4..13
    until_ready(engine, acts, 1)
    assert engine.t == 23 and d.status[1] == TIMED_OUT  # re-issued at the spot: 10 ticks again


@pytest.mark.parametrize("scenario,trips", [
    ("warehouse-a", {(0, GO_W0): 4, (0, GO_W1): 5, (0, GO_TR): 2, (1, GO_W0): 5, (1, GO_TR): 2}),
    ("warehouse-single", {(0, 0): 6, (1, 0): 6, (0, 1): 4, (1, 1): 2}),
    # the 9-m map from the starts (3, 3.5) / (3, 1.5): W0 (6, 3), W1 (8, 3), W2 (8, 2), TR (3, 2.5)
    ("warehouse-c", {(0, 0): 4, (0, 1): 7, (0, 2): 7, (1, 0): 5, (1, 2): 7, (0, 3): 2}),
])
def test_motion_takes_the_reference_number_of_ticks(scenario, trips):
    for (tb, action), expected in trips.items():
        env, engine, d = start(scenario)
        acts = [d.go_tr] * d.n_tbs + [WAIT]
        acts[tb] = action
        until_ready(engine, acts, tb)
        assert engine.t == expected and d.tb_wp[tb] == action
        engine.tick(acts)  # already there: one tick
        assert engine.ready[tb] and engine.t == expected + 1


# -- passes and staging -----------------------------------------------------------------


def test_pass_without_a_waiting_turtlebot_costs_10_and_keeps_the_tool_staged():
    env, engine, d = start()
    acts = [GO_TR, GO_TR, SEARCH0]
    ticks(engine, acts, 6)
    acts[2] = PASS0
    rewards = ticks(engine, acts, 4)
    assert rewards == [-1.0, -1.0, -1.0, -11.0]
    assert engine.ready[2] and d.status[2] == FAILED
    assert d.staged == [0] and d.basket == [[0, 0, 0], [0, 0, 0]]


def test_with_a_basket_capacity_a_pass_into_a_full_basket_fails_and_keeps_the_tool_staged():
    env = twin.make("warehouse-a", basket_capacity=2)
    env.reset_decision(0)
    engine, d = env.engine, env.domain
    give_tool(engine, tool=0)
    give_tool(engine, tool=1)
    assert d.basket[0] == [1, 1, 0] and d.status[2] == SUCCEEDED
    acts = [GO_TOOL, GO_TOOL, SEARCH2]
    ticks(engine, acts, 6)
    acts[2] = PASS0
    rewards = ticks(engine, acts, 4)
    assert rewards[-1] == -11.0 and d.status[2] == FAILED  # the failed pass's -10, as without a waiting TurtleBot
    assert d.staged == [2] and d.basket[0] == [1, 1, 0]
    acts[2] = PASS1  # TurtleBot 1's basket has room
    ticks(engine, acts, 4)
    assert d.status[2] == SUCCEEDED and d.basket[1] == [0, 0, 1]
    with pytest.raises(OptionError, match="basket_capacity"):
        twin.make_vector("warehouse-a", num_envs=1, basket_capacity=2)


def test_pass_fails_when_the_turtlebot_is_still_arriving():
    env, engine, d = start()
    ticks(engine, [GO_TR, GO_TR, SEARCH0], 6)  # both TurtleBots at the wait spot
    acts = [GO_TOOL, GO_TR, PASS0]  # TB0 needs 3 ticks to its spot: not waiting when the pass starts
    rewards = ticks(engine, acts, 4)
    assert rewards[-1] == -11.0 and d.status[2] == FAILED and d.staged == [0]


def test_pass_fails_when_the_turtlebot_left_before_it_ended():
    env, engine, d = start()
    acts = [GO_TOOL, GO_TR, SEARCH0]
    ticks(engine, acts, 6)  # TB0 waited ticks 4..6
    ticks(engine, [GO_TOOL, GO_TR, WAIT], 5)  # waited 7..11; its time-out comes on tick 13
    acts = [GO_TOOL, GO_TR, PASS0]
    ticks(engine, acts, 2)  # pass starts on tick 12 while TB0 is waiting
    assert engine.ready[0] and d.status[0] == TIMED_OUT
    rewards = ticks(engine, [GO_W0, GO_TR, PASS0], 2)  # TB0 drives off; the pass ends on tick 15
    assert rewards[-1] == -11.0 and d.status[2] == FAILED and d.staged == [0] and d.basket[0] == [0, 0, 0]


def test_pass_succeeds_when_the_go_tool_times_out_on_its_last_tick():
    env, engine, d = start()
    ticks(engine, [GO_TOOL, GO_TR, SEARCH0], 6)
    ticks(engine, [GO_TOOL, GO_TR, WAIT], 3)  # ticks 7..9
    rewards = ticks(engine, [GO_TOOL, GO_TR, PASS0], 4)  # ticks 10..13; TB0 times out on tick 13
    assert rewards == [-1.0] * 4
    assert d.status[2] == SUCCEEDED and d.basket[0] == [1, 0, 0] and d.staged == []


def test_pass_with_empty_staging_releases_the_turtlebot_without_penalty():
    env, engine, d = start()
    ticks(engine, [GO_TOOL, GO_TOOL, WAIT], 4)
    rewards = ticks(engine, [GO_TOOL, GO_TOOL, PASS0], 4)
    assert rewards == [-1.0] * 4
    assert engine.ready[0] and d.status[0] == SUCCEEDED and d.status[2] == SUCCEEDED
    assert d.basket[0] == [0, 0, 0]


def test_staging_holds_two_tools_and_a_third_search_idles():
    env, engine, d = start()
    ticks(engine, [GO_TR, GO_TR, SEARCH1], 6)
    ticks(engine, [GO_TR, GO_TR, SEARCH0], 6)
    assert d.staged == [1, 0]
    rewards = ticks(engine, [GO_TR, GO_TR, SEARCH2], 6)
    assert engine.ready[2] and d.status[2] == FAILED and rewards == [-1.0] * 6
    assert d.staged == [1, 0] and d.found == [1, 1, 0]


def test_supply_of_each_type_is_limited():
    env, engine, d = start("warehouse-single")  # one tool of each type
    acts = [1, 1, SEARCH0]  # TurtleBots wait at the wait spot (Go-TR is 1 here)
    ticks(engine, acts, 6)
    ticks(engine, acts, 6)
    assert d.staged == [0] and d.status[2] == FAILED


def test_passes_are_first_in_first_out():
    env, engine, d = start()
    ticks(engine, [GO_TOOL, GO_TOOL, SEARCH1], 6)
    ticks(engine, [GO_TOOL, GO_TOOL, SEARCH2], 6)
    ticks(engine, [GO_TOOL, GO_TOOL, PASS1], 4)
    assert d.basket[1] == [0, 1, 0] and d.staged == [2]
    ticks(engine, [GO_TOOL, GO_TOOL, PASS0], 4)
    assert d.basket[0] == [0, 0, 1] and d.staged == []


def test_fetch_sees_turtlebots_moved_in_the_same_tick():
    """A TurtleBot re-issuing Go-Tool at its spot counts as waiting when a pass starts that tick."""
    env, engine, d = start()
    give_tool(engine, 0)  # TB0 released on tick 10, tool 1 staged next
    ticks(engine, [GO_TOOL, GO_TOOL, SEARCH1], 6)
    until_ready(engine, [GO_TOOL, GO_TOOL, WAIT], 0)  # TB0's Go-Tool times out
    rewards = ticks(engine, [GO_TOOL, GO_TOOL, PASS0], 4)  # re-issue and pass start on the same tick
    assert rewards == [-1.0] * 4 and d.basket[0] == [1, 1, 0]


# -- deliveries -------------------------------------------------------------------------


def test_delivery_on_arrival_earns_100_and_lets_the_human_go_on():
    env, engine, d = start()
    give_tool(engine, 0)  # tick 10
    rewards = until_ready(engine, [GO_W0, GO_TR, WAIT], 0)
    assert engine.t == 17 and rewards[-1] == 99.0 and sum(rewards) == 93.0
    assert d.basket[0] == [0, 0, 0] and d.h_obtained[0] and d.h_step[0] == 0
    ticks(engine, [GO_W0, GO_TR, WAIT], 10)  # human 0's first sub-task ends on tick 27
    assert d.h_step[0] == 1 and d.h_left[0] == 20 and not d.h_obtained[0]


@pytest.mark.parametrize("arrival,scenario,expected", [
    (27, "warehouse-a", 100.0),  # the human's 27 ticks are not over yet when it arrives
    (28, "warehouse-a", 80.0),  # the human already waits: late
])
def test_late_delivery(arrival, scenario, expected):
    env, engine, d = start(scenario)
    give_tool(engine, 0)
    ticks(engine, [GO_TR, GO_TR, WAIT], arrival - 4 - engine.t)  # TR -> W0 takes 4 ticks
    assert (d.tb_x[0], d.tb_y[0]) == (3.0, 2.5)
    rewards = until_ready(engine, [GO_W0, GO_TR, WAIT], 0)
    assert engine.t == arrival and rewards[-1] == expected - 1.0
    assert d.h_step[0] == 1  # the human advances at the end of its sub-task's last tick, or at once when late


def test_no_late_penalty_in_the_single_room():
    env, engine, d = start("warehouse-single")
    ticks(engine, [2, 2, SEARCH0], 6)
    ticks(engine, [2, 2, PASS0], 4)
    assert d.basket[0] == [1, 0, 0]
    ticks(engine, [1, 1, WAIT], 20)  # the human's 18 ticks run out meanwhile
    rewards = until_ready(engine, [0, 1, WAIT], 0)
    assert d.h_left[0] < 0 or d.h_step[0] == 1
    assert rewards[-1] == 99.0 and d.h_step[0] == 1


def test_wrong_tool_stays_in_the_basket():
    env, engine, d = start()
    give_tool(engine, 1)
    rewards = until_ready(engine, [GO_W0, GO_TR, WAIT], 0)
    assert rewards[-1] == -1.0 and d.basket[0] == [0, 1, 0] and not d.h_obtained[0]
    # with the needed tool and another one, only the needed one is handed over
    env, engine, d = start()
    give_tool(engine, 0)
    ticks(engine, [GO_TOOL, GO_TR, SEARCH1], 6)
    ticks(engine, [GO_TOOL, GO_TR, PASS0], 4)
    assert d.basket[0] == [1, 1, 0]
    rewards = until_ready(engine, [GO_W0, GO_TR, WAIT], 0)
    assert engine.t == 27 and rewards[-1] == 99.0 and d.basket[0] == [0, 1, 0]
    assert d.h_step[0] == 1 and not d.h_obtained[0]  # sub-task 0 ended on tick 27: it needs tool 1 now
    rewards = ticks(engine, [GO_W0, GO_TR, WAIT], 1)  # a one-tick re-issue at the workshop delivers it
    assert rewards == [99.0] and d.basket[0] == [0, 0, 0] and d.h_obtained[0]
    assert d.h_obtained[1] is False


# -- observations -------------------------------------------------------------------------


def test_turtlebot_and_fetch_observation_encodings():
    env, engine, d = start()
    ticks(engine, [GO_TOOL, GO_TOOL, SEARCH0], 6)
    ticks(engine, [GO_TOOL, GO_TOOL, SEARCH1], 6)
    ticks(engine, [GO_TOOL, GO_TOOL, WAIT], 1)  # TB1 times out on tick 13, at its table spot
    assert engine.ready[1]
    obs = engine.obs
    # TB1: location Table (index 3), no human bits, basket empty, ready bits [0, 1] = two tools staged
    assert np.array_equal(obs[1], np.array([0, 0, 0, 1, 0] + [0] * 8 + [0, 0, 0] + [0, 1], np.float32))
    # Fetch (refreshed on tick 12): staged counts, TurtleBots beside the table
    assert np.array_equal(obs[2], np.array([1, 1, 0, 1, 1], np.float32))
    rewards = ticks(engine, [GO_TOOL, GO_TOOL, PASS0], 4)
    assert rewards == [-1.0] * 4
    assert np.array_equal(engine.obs[0], np.array([0, 0, 0, 1, 0] + [0] * 8 + [1, 0, 0] + [1, 0], np.float32))
    until_ready(engine, [GO_W1, GO_TOOL, WAIT], 0)  # TB0 delivers tool 0 to human 1
    # at W1: location 1, human 1's sub-task 0 bit, basket empty, ready bits hidden although a tool is staged
    assert d.staged == [1]
    assert np.array_equal(engine.obs[0], np.array([0, 1, 0, 0, 0] + [0, 0, 0, 0, 1, 0, 0, 0] + [0, 0, 0] + [0, 0],
                                                  np.float32))
    until_ready(engine, [GO_TR, GO_TOOL, WAIT], 0)
    assert np.array_equal(engine.obs[0][:5], [0, 0, 1, 0, 0]) and np.array_equal(engine.obs[0][-2:], [1, 0])


def test_human_bits_show_the_current_sub_task():
    env, engine, d = start()
    give_tool(engine, 0)
    until_ready(engine, [GO_W0, GO_TR, WAIT], 0)
    ticks(engine, [GO_W0, GO_TR, WAIT], 10)  # human 0 is in sub-task 1 from tick 28
    assert engine.ready[0]
    assert np.array_equal(engine.obs[0][5:13], [0, 1, 0, 0, 0, 0, 0, 0])


def test_observations_freeze_while_busy():
    env, engine, d = start()
    before = engine.obs[0].copy()
    ticks(engine, [GO_W0, GO_TR, WAIT], 2)
    assert not engine.ready[0] and np.array_equal(engine.obs[0], before)


def test_state_layout():
    env, engine, d = start("warehouse-c")
    s = d.state()
    assert s.shape == (34,)
    assert np.allclose(s[:6], [3 / 9, 3.5 / 5, 3 / 9, 1.5 / 5, 0.9 / 9, 2.5 / 5])  # x / map width
    assert np.array_equal(s[6:19], [0] * 13)  # baskets, staging, hand, Fetch progress
    assert np.array_equal(s[19:], [1, 0, 0, 0, 0] * 3)  # sub-task 0, no progress yet
    ticks(engine, [3, 3, 3], 6)
    ticks(engine, [4, 4, 1], 2)  # pass to TB0 running: tool 0 in hand, 2 of 4 ticks left
    s = d.state()
    assert np.array_equal(s[12:15], [1, 0, 0]) and np.array_equal(s[15:18], [1, 0, 0])
    assert s[18] == pytest.approx(0.5)
    assert s[23] == pytest.approx(1 - 32 / 40)


# -- episodes -------------------------------------------------------------------------------


RETURNS = {"warehouse-single": 250, "warehouse-a": 520, "warehouse-a-fast": 500, "warehouse-b": 520,
           "warehouse-c": 790, "warehouse-d": 770, "warehouse-e": 1040}


@pytest.mark.parametrize("scenario", VARIANTS)
def test_scripted_policy_completes_every_variant(scenario):
    env = twin.make(scenario)
    policy = warehouse.scripted_policy(env.domain)
    space = {a: env.observation_space(a) for a in env.possible_agents}
    dec = env.reset_decision(0)
    policy.reset()
    while not dec.done:
        for a, o in zip(env.possible_agents, dec.obs):
            assert space[a].contains(o)
        assert env.state_space.contains(dec.state)
        before = sum(env.domain.served)
        dec = env.step_decision(policy.act(dec))
    d = env.domain
    assert dec.terminated and not dec.truncated and d.succeeded()
    assert before < d.n_humans  # the episode ends on the tick the last human gets its third tool
    assert all(d.h_step[h] >= 2 and (d.h_step[h] > 2 or d.h_obtained[h]) for h in range(d.n_humans))
    assert env.engine.episode_return >= RETURNS[scenario]
    assert env.engine.t < env.horizon


def test_random_play_is_reproducible_and_ends_at_the_horizon():
    from twin.policies import RandomPolicy

    env = twin.make("warehouse-a")
    a = run_episode(env, RandomPolicy(env.domain, seed=3), seed=1)
    b = run_episode(env, RandomPolicy(env.domain, seed=3), seed=1)
    assert a == b
    assert a.ticks == 200 or a.success


# -- scenario files -------------------------------------------------------------------------


@pytest.mark.parametrize("edit,field", [
    (("speed = 0.8 ", "speed = \"fast\" "), "turtlebots.speed"),
    (("starts = [[3.0, 3.5], [3.0, 1.5]]", "starts = [[3.0, 3.5]]"), "turtlebots.starts"),
    (("human_subtask_ticks = [27, 20, 20, 20]", "human_subtask_ticks = [27, 20, 20]"),
     "workshops[0].human_subtask_ticks"),
    (("staging_capacity = 2", "staging_capacity = 0"), "fetch.staging_capacity"),
    (("position = [0.9, 2.5]", "position = [0.9]"), "fetch.position"),
    (("failed_pass = -10.0", ""), "rewards.failed_pass"),
])
def test_malformed_scenario_file_names_file_and_field(tmp_path, edit, field):
    text = (scenario_dir() / "warehouse-a.toml").read_text()
    assert edit[0] in text
    path = tmp_path / "broken.toml"
    path.write_text(text.replace(edit[0], edit[1], 1))
    with pytest.raises(ScenarioFileError) as err:
        warehouse.build(load_scenario(path), {})
    assert str(path) in str(err.value) and f"'{field}'" in str(err.value)


def test_scenario_file_facts_are_read_not_hard_coded(tmp_path):
    shutil.copy(scenario_dir() / "warehouse-a.toml", tmp_path / "w.toml")
    path = tmp_path / "w.toml"
    text = path.read_text().replace("search_ticks = 6", "search_ticks = 3")
    path.write_text(text.replace("go_tool_wait = 10", "go_tool_wait = 4"))
    d = warehouse.build(load_scenario(path), {})
    from twin.core import MacroEngine

    engine = MacroEngine(d)
    engine.reset(0)
    until_ready(engine, [GO_TR, GO_TOOL, SEARCH0], 2)
    assert engine.t == 3 and d.staged == [0]
    until_ready(engine, [GO_TR, GO_TOOL, WAIT], 1)
    assert engine.t == 7 and d.status[1] == TIMED_OUT  # arrival on tick 3, then 4 waiting ticks
