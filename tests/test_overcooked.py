"""Overcooked-A/B rules, from the thesis (Ch. 5) and the reference gym-macro-overcooked (SPEC §3)."""

import heapq
import random
from types import SimpleNamespace

import numpy as np
import pytest

import twin
from twin.core import FAILED, RUNNING, SUCCEEDED
from twin.domains import overcooked as oc
from twin.domains.overcooked import AGENT, COUNTER, DOWN, LEFT, RIGHT, SPACE, STAY, UP, scripted_policy
from twin.rollout import run_episode
from twin.scenario import ScenarioFileError, load_scenario, scenario_dir

TOMATO, LETTUCE, ONION = 0, 1, 2
A_MACROS = ["Stay", "Get-Tomato", "Get-Lettuce", "Get-Onion", "Get-Plate-1", "Get-Plate-2", "Go-Cut-Board-1",
            "Go-Cut-Board-2", "Deliver", "Chop", "Right", "Down", "Left", "Up"]
B_MACROS = A_MACROS[:10] + ["Go-Counter"] + A_MACROS[10:]
M = {name: k for k, name in enumerate(A_MACROS)}  # map A indices
MB = {name: k for k, name in enumerate(B_MACROS)}  # map B indices


def make(kitchen="a", **options):
    env = twin.make(f"overcooked-{kitchen}", **options)
    env.reset_decision(0)
    return env, env.domain


def cell(d, x, y):
    return x * d.W + y


def xy(d, c):
    return divmod(c, d.W)


def refresh(d):
    """Re-read the beliefs after the test moved things by hand."""
    d._seen_pos = []
    d._update_beliefs()


def teleport(d, i, x, y):
    """Put agent i (and what it holds) at (x, y)."""
    old, new = d.pos[d.A0 + i], cell(d, x, y)
    assert d.map[new] in (SPACE, AGENT)
    d.map[old] = SPACE
    d._move_agent(i, new)
    d.map[new] = AGENT
    refresh(d)


def take(d, j):
    """Lift item j from the counter it lies on (the map cell becomes a bare counter)."""
    c = d.pos[j]
    if d.map[c] != oc.KNIFE:
        d.map[c] = COUNTER
    else:
        d.on_knife[d.knife_at[c]] = -1


def give(d, i, j):
    take(d, j)
    d._pick(i, j)
    refresh(d)


def chop_fully(d, f):
    d.chops[f] = d.chops_needed


def on_board(d, f, k):
    take(d, f)
    d.on_knife[k] = f
    d._move_item(f, d.layout.knives[k])
    refresh(d)


def ticks(env, actions, n=1):
    return [env.engine.tick(actions) for _ in range(n)]


# -- the kitchens --------------------------------------------------------------------------


def test_action_index_orders_follow_the_reference():
    _, a = make("a")
    _, b = make("b")
    assert list(a.action_names[0]) == A_MACROS and len(A_MACROS) == 14
    assert list(b.action_names[0]) == B_MACROS and B_MACROS.index("Go-Counter") == 10 and len(B_MACROS) == 15
    _, p = make("a", primitive=True)
    assert list(p.action_names[0]) == ["Right", "Down", "Left", "Up", "Stay"]


@pytest.mark.parametrize("kitchen", ["a", "b"])
def test_three_agents_really_exist(kitchen):
    env, d = make(kitchen)
    assert env.possible_agents == ["agent_0", "agent_1", "agent_2"]
    assert [xy(d, c) for c in d.pos[d.A0:]] == [(1, 2), (1, 4), (5, 2)]
    assert d.obs_sizes == (32, 32, 32) and d.state_size == 32
    # every agent acts: all three move down at once
    ticks(env, [M["Down"] + (kitchen == "b")] * 3)
    assert [xy(d, c) for c in d.pos[d.A0:]] == [(2, 2), (2, 4), (5, 2)]  # (6, 2) is a counter: agent 2 stays


def test_state_and_observation_layout():
    env, d = make("a")
    s = d.state()
    assert s.shape == (32,) and s.dtype == np.float32
    expect = [0, 5 / 7, 0, 1 / 7, 6 / 7, 0, 2 / 7, 6 / 7, 0,  # tomato, lettuce, onion (x, y, chop progress)
              5 / 7, 6 / 7, 6 / 7, 5 / 7,  # plates 1, 2
              1 / 7, 0, 2 / 7, 0, 3 / 7, 0,  # boards 1, 2, delivery
              1 / 7, 2 / 7, 1 / 7, 4 / 7, 5 / 7, 2 / 7]  # agents 0, 1, 2
    expect += [0] * 6 + [1]  # one-hot task 6 of 7: lettuce-onion-tomato salad
    assert np.allclose(s, expect)
    assert env.state_space.contains(s)


def test_macro_observation_zeroes_items_outside_the_5x5_view():
    env, d = make("a")
    obs = env.engine.obs[0]  # agent 0 at (1, 2) sees rows -1..3, columns 0..4
    assert np.allclose(obs[0:9], 0)  # tomato (0, 5), lettuce (1, 6), onion (2, 6): out of view
    assert np.allclose(obs[9:13], 0)  # plates
    assert np.allclose(obs[13:19], [1 / 7, 0, 2 / 7, 0, 3 / 7, 0])  # boards and the star are in view
    assert np.allclose(obs[19:23], [1 / 7, 2 / 7, 1 / 7, 4 / 7])  # itself and agent 1
    assert np.allclose(obs[23:25], 0)  # agent 2 at (5, 2)
    assert obs[31] == 1.0
    # agent 1 at (1, 4) sees the tomato, lettuce and onion
    assert np.allclose(env.engine.obs[1][0:9], [0, 5 / 7, 0, 1 / 7, 6 / 7, 0, 2 / 7, 6 / 7, 0])


def test_primitive_observation_is_the_memory():
    env, d = make("a", primitive=True)
    obs = env.engine.obs[0]
    assert np.allclose(obs, d.state())  # initial memory: the full true state
    give(d, 1, TOMATO)  # agent 1 (seen by agent 0) picks the tomato up...
    teleport(d, 1, 5, 5)  # ...and walks out of agent 0's view with it
    ticks(env, [STAY] * 3)
    obs = env.engine.obs[0]
    # the believed cell of agent 1 and of the tomato, (1, 4), is in view and empty: back to the initial cells
    assert np.allclose(obs[0:2], [0, 5 / 7]) and np.allclose(obs[21:23], [1 / 7, 4 / 7])


def test_unseen_chop_progress_is_remembered():
    env, d = make("a", primitive=True)
    on_board(d, TOMATO, 0)
    d.chops[TOMATO] = 2
    teleport(d, 2, 3, 2)  # agent 2 sees board 1 at (1, 0)
    ticks(env, [STAY] * 3)
    assert env.engine.obs[2][2] == pytest.approx(2 / 3)
    teleport(d, 2, 5, 4)  # out of view
    ticks(env, [STAY] * 3, n=4)
    assert env.engine.obs[2][2] == pytest.approx(2 / 3)  # carried, not divided by 3 every tick
    assert np.allclose(env.engine.obs[2][0:2], [1 / 7, 0])


# -- primitive dynamics ------------------------------------------------------------------------


def test_chopping_takes_three_interactions_and_pays_on_completion():
    env, d = make("a", primitive=True)
    on_board(d, ONION, 0)
    teleport(d, 0, 1, 1)
    rewards = ticks(env, [LEFT, STAY, STAY], n=3)
    assert rewards == pytest.approx([-0.1, -0.1, 9.9])
    assert d.is_chopped(ONION) and d.on_knife[0] == ONION
    assert ticks(env, [LEFT, STAY, STAY]) == pytest.approx([-0.1])  # the chopped onion is picked up
    assert d.hold[0] == ONION


def test_chopping_a_vegetable_outside_the_task_pays_nothing(tmp_path):
    text = (scenario_dir() / "overcooked-a.toml").read_text().replace("index = 6 ", "index = 0 ")
    path = tmp_path / "tomato-salad.toml"
    path.write_text(text)
    d = oc.build(load_scenario(path), {"primitive": True})
    from twin.core import MacroEngine
    engine = MacroEngine(d)
    engine.reset(0)
    on_board(d, ONION, 0)
    teleport(d, 0, 1, 1)
    assert [engine.tick([LEFT, STAY, STAY]) for _ in range(3)] == pytest.approx([-0.1] * 3)
    assert d.is_chopped(ONION)
    assert list(d.state()[25:]) == [1, 0, 0, 0, 0, 0, 0]


def test_only_chopped_vegetables_go_into_a_plate():
    env, d = make("a", primitive=True)
    teleport(d, 1, 1, 5)
    ticks(env, [STAY, UP, STAY])  # agent 1 picks the tomato at (0, 5)
    assert d.hold[1] == TOMATO
    teleport(d, 1, 5, 5)
    ticks(env, [STAY, RIGHT, STAY])  # into plate 1 at (5, 6): refused, unchopped
    assert d.hold[1] == TOMATO and d.contents[0] == []
    chop_fully(d, TOMATO)
    ticks(env, [STAY, RIGHT, STAY])
    assert d.hold[1] == -1 and d.contents[0] == [TOMATO] and d.pos[TOMATO] == cell(d, 5, 6)
    ticks(env, [STAY, RIGHT, STAY])  # picking the plate up carries the tomato along
    assert d.hold[1] == d.P0 and d.pos[TOMATO] == cell(d, 5, 5)


def test_a_correct_dish_ends_the_episode_with_200():
    env, d = make("a", primitive=True)
    for f in (TOMATO, LETTUCE, ONION):
        chop_fully(d, f)
        take(d, f)
        d.contents[0].append(f)
    give(d, 2, d.P0)
    teleport(d, 2, 3, 1)
    reward = env.engine.tick([STAY, STAY, LEFT])
    assert reward == pytest.approx(199.9)
    assert env.engine.terminated and d.succeeded()


@pytest.mark.parametrize("dish", [[TOMATO], [TOMATO, ONION], [], "bare"])
def test_a_wrong_delivery_costs_5_and_puts_the_items_back(dish):
    env, d = make("a", primitive=True)
    if dish == "bare":
        chop_fully(d, LETTUCE)
        give(d, 2, LETTUCE)
        foods = [LETTUCE]
    else:
        for f in dish:
            chop_fully(d, f)
            take(d, f)
            d.contents[1].append(f)
        give(d, 2, d.P0 + 1)
        foods = dish
    teleport(d, 2, 3, 1)
    reward = env.engine.tick([STAY, STAY, LEFT])
    assert reward == pytest.approx(-5.1)
    assert not env.engine.terminated and not d.succeeded()
    assert d.hold[2] == -1 and d.contents[1] == []
    for f in foods:
        assert d.pos[f] == d.init[f] and d.chops[f] == 0 and d.map[d.init[f]] == oc.VEGETABLE_CODES[f]
    if dish != "bare":
        assert d.pos[d.P0 + 1] == d.init[d.P0 + 1] and d.map[d.init[d.P0 + 1]] == oc.PLATE


def test_agents_swap_when_moving_into_each_other():
    env, d = make("a", primitive=True)
    teleport(d, 0, 3, 2)
    teleport(d, 1, 3, 3)
    ticks(env, [RIGHT, LEFT, STAY])
    assert xy(d, d.pos[d.A0]) == (3, 3) and xy(d, d.pos[d.A0 + 1]) == (3, 2)
    assert d.map[cell(d, 3, 2)] == d.map[cell(d, 3, 3)] == AGENT


def test_the_first_agent_wins_a_contested_cell():
    env, d = make("a", primitive=True)
    teleport(d, 0, 3, 2)
    teleport(d, 1, 3, 4)
    ticks(env, [RIGHT, LEFT, STAY])  # both want (3, 3)
    assert xy(d, d.pos[d.A0]) == (3, 3) and xy(d, d.pos[d.A0 + 1]) == (3, 4)


def test_a_chain_of_agents_moves_in_one_tick_but_a_standing_agent_blocks():
    env, d = make("a", primitive=True)
    teleport(d, 0, 3, 2)
    teleport(d, 1, 3, 3)
    teleport(d, 2, 3, 4)
    ticks(env, [RIGHT, RIGHT, RIGHT])  # agent 0 is resolved after the agents ahead of it moved
    assert [xy(d, c) for c in d.pos[d.A0:]] == [(3, 3), (3, 4), (3, 5)]
    ticks(env, [RIGHT, RIGHT, STAY])  # agent 2 stays: agent 1 is blocked, so is agent 0
    assert [xy(d, c) for c in d.pos[d.A0:]] == [(3, 3), (3, 4), (3, 5)]
    ticks(env, [UP, STAY, STAY])
    assert xy(d, d.pos[d.A0]) == (2, 3)


# -- macro-actions ----------------------------------------------------------------------------


def test_fetch_place_and_chop_through_macro_actions():
    env, d = make("a")
    e = env.engine
    teleport(d, 0, 4, 2)  # out of the way (a standing agent blocks a path: the walker keeps trying)
    # agent 1 at (1, 4): Get-Tomato = one step right, one pick-up
    ticks(env, [M["Stay"], M["Get-Tomato"], M["Stay"]], n=2)
    assert e.ready[1] and d.status[1] == SUCCEEDED and d.hold[1] == TOMATO and e.agent_duration[1] == 2
    # Go-Cut-Board-1 carries it to (1, 1) and puts it on the board at (1, 0)
    n = 0
    while True:
        ticks(env, [M["Stay"], M["Go-Cut-Board-1"] if n == 0 else 0, M["Stay"]])
        n += 1
        if e.ready[1] or n > 20:
            break
    assert d.on_knife[0] == TOMATO and xy(d, d.pos[d.A0 + 1]) == (1, 1)
    # Chop: exactly three ticks, +10 with the third
    rewards = ticks(env, [M["Stay"], M["Chop"], M["Stay"]]) + ticks(env, [0, 0, 0], n=2)
    assert rewards == pytest.approx([-0.1, -0.1, 9.9])
    assert e.ready[1] and e.agent_duration[1] == 3 and d.is_chopped(TOMATO) and d.status[1] == SUCCEEDED
    # nothing left to chop: Chop ends at once, FAILED
    ticks(env, [M["Stay"], M["Chop"], M["Stay"]])
    assert e.ready[1] and d.status[1] == FAILED


def test_chop_counter_restarts_with_every_chop():
    env, d = make("a")
    e = env.engine
    on_board(d, TOMATO, 0)
    d.chops[TOMATO] = 2
    teleport(d, 0, 1, 1)
    ticks(env, [M["Chop"], M["Stay"], M["Stay"]], n=2)  # one chop finishes it, then one "stay" tick
    assert e.ready[0] and e.agent_duration[0] == 2 and d.status[0] == SUCCEEDED and d.is_chopped(TOMATO)
    take(d, TOMATO)
    on_board(d, ONION, 0)
    rewards = ticks(env, [M["Chop"], 0, 0]) + ticks(env, [0, 0, 0], n=2)
    # the reference's leftover count would end this Chop after two chops
    assert rewards == pytest.approx([-0.1, -0.1, 9.9]) and e.agent_duration[0] == 3 and d.is_chopped(ONION)


def test_go_counter_ends_next_to_the_counter_with_empty_hands():
    env, d = make("b")
    e = env.engine
    ticks(env, [MB["Stay"], MB["Go-Counter"], MB["Stay"]])
    t = 1
    while not e.ready[1]:
        ticks(env, [0, 0, 0])
        t += 1
    # target: (3, 3), the first counter of the sequence; agent 1 walks (1, 4) -> (2, 4) -> (3, 4) and stops there
    assert xy(d, d.pos[d.A0 + 1]) == (3, 4) and t == 2 and d.status[1] == SUCCEEDED


def test_go_counter_puts_down_what_it_holds_on_the_first_free_counter():
    env, d = make("b")
    e = env.engine
    give(d, 1, ONION)
    take(d, TOMATO)
    d._move_item(TOMATO, cell(d, 3, 3))  # (3, 3) is taken: the next in the sequence is (2, 3)
    d.map[cell(d, 3, 3)] = oc.TOMATO
    refresh(d)
    ticks(env, [MB["Stay"], MB["Go-Counter"], MB["Stay"]])
    while not e.ready[1]:
        ticks(env, [0, 0, 0])
    assert d.hold[1] == -1 and xy(d, d.pos[ONION]) == (2, 3) and d.map[cell(d, 2, 3)] == oc.ONION


def test_go_counter_without_a_free_counter_ends_at_once():
    env, d = make("b")
    for j, c in zip(range(5), [(3, 3), (2, 3), (4, 3), (1, 3), (5, 3)]):
        take(d, j)
        d._move_item(j, cell(d, *c))
        d.map[cell(d, *c)] = d.item_code[j]
    teleport(d, 1, 3, 4)  # from here agent 1 sees the whole middle column
    ticks(env, [MB["Stay"], MB["Go-Counter"], MB["Stay"]])
    assert env.engine.ready[1] and d.status[1] == FAILED and xy(d, d.pos[d.A0 + 1]) == (3, 4)


def test_macro_moves_only_enter_free_cells():
    env, d = make("a")
    ticks(env, [M["Up"], M["Left"], M["Down"]])  # agent 0: (0, 2) is a counter; agent 1: (1, 3) is free
    assert xy(d, d.pos[d.A0]) == (1, 2) and d.status[0] == FAILED
    assert xy(d, d.pos[d.A0 + 1]) == (1, 3) and d.status[1] == SUCCEEDED
    assert xy(d, d.pos[d.A0 + 2]) == (5, 2) and d.status[2] == FAILED  # (6, 2) is a counter
    ticks(env, [M["Right"], M["Stay"], M["Stay"]])  # (1, 3) now holds agent 1
    assert xy(d, d.pos[d.A0]) == (1, 2) and d.status[0] == FAILED


def test_get_ends_when_the_unseen_item_is_not_where_it_is_believed():
    env, d = make("a")
    teleport(d, 2, 5, 2)  # agent 2 cannot see the tomato at (0, 5)
    take(d, TOMATO)
    d._move_item(TOMATO, cell(d, 3, 6))
    d.map[cell(d, 3, 6)] = oc.TOMATO
    d._seen_pos = []
    d._update_beliefs()
    assert d.belief[2][TOMATO] == cell(d, 0, 5)  # still believed at its start
    ticks(env, [M["Stay"], M["Stay"], M["Get-Tomato"]])
    assert env.engine.ready[2] and d.status[2] == FAILED and d.hold[2] == -1


def test_get_vegetable_already_in_a_plate_ends_at_once():
    env, d = make("a")
    chop_fully(d, ONION)
    take(d, ONION)
    d.contents[0].append(ONION)
    d._move_item(d.P0, d.pos[d.P0])
    teleport(d, 0, 4, 5)  # sees plate 1 at (5, 6)
    ticks(env, [M["Get-Onion"], M["Stay"], M["Stay"]])
    assert env.engine.ready[0] and d.status[0] == FAILED and xy(d, d.pos[d.A0]) == (4, 5)


def test_macro_and_primitive_versions_share_dynamics():
    rng = random.Random(3)
    moves = [[rng.randrange(4) for _ in range(3)] for _ in range(40)]
    macro_env, m = make("a")
    prim_env, p = make("a", primitive=True)
    for step in moves:
        macro_env.engine.tick([M["Right"] + a for a in step])
        # a move macro moves only into believed-free floor; give the primitive agents the same choice
        prim_env.engine.tick([a if m.pos[m.A0 + i] != p.pos[p.A0 + i] else STAY for i, a in enumerate(step)])
        assert m.pos == p.pos and m.map == p.map


@pytest.mark.parametrize("kitchen", ["a", "b"])
def test_scripted_policy_runs_the_same_episode_on_both_versions(kitchen):
    """The primitive version driven through emulated macro-actions retraces the macro episode tick for tick."""
    trajectories = []
    for primitive in (False, True):
        env, d = make(kitchen, primitive=primitive)
        policy = scripted_policy(d)
        decision = env.reset_decision(0)
        policy.reset()
        engine = env.engine
        worlds = []
        while not engine.done:
            engine.tick(policy.act(decision))
            decision = SimpleNamespace(ready=tuple(engine.ready))  # all the policy reads
            worlds.append((list(d.pos), list(d.chops), list(d.hold), engine.episode_return))
        trajectories.append(worlds)
    assert trajectories[0] == trajectories[1]
    assert 20 < len(trajectories[0]) < 200


@pytest.mark.parametrize("kitchen, at_least", [("a", 220.0), ("b", 220.0)])
@pytest.mark.parametrize("primitive", [False, True])
def test_scripted_policy_completes_the_salad(kitchen, at_least, primitive):
    env = twin.make(f"overcooked-{kitchen}", primitive=primitive)
    result = run_episode(env, scripted_policy(env.domain), seed=0)
    assert result.success and result.ticks < 200
    assert result.ret >= at_least


def test_every_macro_action_ends_and_statuses_are_reported():
    env = twin.make("overcooked-b")
    rng = random.Random(0)
    d = env.reset_decision(1)
    seen = set()
    while not d.done:
        d = env.step_decision([rng.randrange(15) for _ in range(3)])
        seen.update(int(s) for s, r in zip(d.status, d.ready) if r)
        if not d.done:  # at the end of the episode every agent is ready, whatever its macro-action
            assert all(s != RUNNING for s, r in zip(d.status, d.ready) if r)
    assert {SUCCEEDED, FAILED} <= seen


# -- navigation ---------------------------------------------------------------------------------


class _Node:
    """A search node ordered as in the reference: by f, then pass-agent flag, with <= (not <)."""

    def __init__(self, x, y, g, f, action, pass_agent):
        self.x, self.y, self.g, self.f, self.action, self.pass_agent = x, y, g, f, action, pass_agent

    def __lt__(self, other):
        if self.f != other.f:
            return self.f <= other.f
        return self.pass_agent <= other.pass_agent


def _reference_search(grid, start, target):
    """Best-first search written from the thesis code description (heapq, expansion right, left, down, up)."""
    steps = [((0, 1), RIGHT), ((0, -1), LEFT), ((1, 0), DOWN), ((-1, 0), UP)]
    tx, ty = target
    heap = [_Node(*start, 0, abs(start[0] - tx) + abs(start[1] - ty), None, 0)]
    seen = {start}
    while heap:
        node = heapq.heappop(heap)
        for (dx, dy), a in steps:
            x, y = node.x + dx, node.y + dy
            if (x, y) in seen:
                continue
            first = a if node.action is None else node.action
            if grid[x][y] in ("space", "agent"):
                g = node.g + 1
                heapq.heappush(heap, _Node(x, y, g, g + abs(x - tx) + abs(y - ty), first, int(grid[x][y] == "agent")))
                seen.add((x, y))
            if (x, y) == (tx, ty):
                return first
    return STAY


def test_navigation_matches_the_reference_search_and_tie_breaking():
    _, d = make("a")
    d._nav_cache = {}
    rng = random.Random(0)
    for _ in range(400):
        grid = [["counter"] * 7 for _ in range(7)]
        for x in range(1, 6):
            for y in range(1, 6):
                grid[x][y] = rng.choice(["space"] * 6 + ["agent", "agent", "counter"])
        start = (rng.randrange(1, 6), rng.randrange(1, 6))
        grid[start[0]][start[1]] = "agent"
        target = (rng.randrange(7), rng.randrange(7))
        if target == start:
            continue
        painted = agents = 0
        for x in range(7):
            for y in range(7):
                if grid[x][y] != "space":
                    painted |= 1 << cell(d, x, y)
                if grid[x][y] == "agent":
                    agents |= 1 << cell(d, x, y)
        base, d.base_free = d.base_free, sum(1 << cell(d, x, y) for x in range(1, 6) for y in range(1, 6))
        got = d._navigate(cell(d, *start), cell(d, *target), painted, agents)
        d.base_free = base
        assert got == _reference_search(grid, start, target)


# -- scenario files -------------------------------------------------------------------------------


@pytest.mark.parametrize(
    "edit, message",
    [
        (lambda t: t.replace('"K.....O",', '"K....O",'), r"field 'map.rows\[2\]' has 6 cells"),
        (lambda t: t.replace('"K.....O",', '"K..X..O",'), r"field 'map.rows\[2\]' column 3: unknown map character 'X'"),
        (lambda t: t.replace('"K.0.1.L",', '"K.1.0.L",'), r"field 'map.rows\[1\]' column 2: agent '1' is agent 0"),
        (lambda t: t.replace('"K.0.1.L",', '"..0.1.L",'), r"field 'map.rows\[1\]' column 0: the border"),
        (lambda t: t.replace('"#####T#",', '"#######",'), r"field 'map.rows' must hold exactly one tomato"),
        (lambda t: t.replace('"K" = "knife"', '"K" = "knives"'), r"field 'map.legend.K' must be one of"),
        (lambda t: t.replace("index = 6 ", "index = 7 "), r"field 'task.index' must be below 7"),
        (lambda t: t.replace('"onion salad"', '"onion soup"'), r"field 'task.names\[2\]'"),
        (lambda t: t.replace("correct_dish = 200.0", 'correct_dish = "lots"'), r"field 'rewards.correct_dish' must be float"),
        (lambda t: t.replace("view_radius = 2", "view_radius = -1"), r"field 'observation.view_radius' must be at least 0"),
        (lambda t: t.replace("at = [3, 1]", "at = [3, 9]"), r"field 'navigation.detours\[1\].at' = \[3, 9\] lies outside"),
        (lambda t: t.replace('macro = "Deliver"', 'macro = "Chop"'), r"field 'navigation.detours\[0\].macro'"),
    ],
)
def test_malformed_files_name_file_and_field(tmp_path, edit, message):
    path = tmp_path / "broken.toml"
    original = (scenario_dir() / "overcooked-a.toml").read_text()
    changed = edit(original)
    assert changed != original
    path.write_text(changed)
    with pytest.raises(ScenarioFileError, match=message) as err:
        oc.build(load_scenario(path), {"primitive": False})
    assert str(path) in str(err.value)


def test_counter_sequence_must_name_counters(tmp_path):
    path = tmp_path / "b.toml"
    path.write_text((scenario_dir() / "overcooked-b.toml").read_text().replace("[3, 3], [2, 3]", "[3, 2], [2, 3]"))
    with pytest.raises(ScenarioFileError, match=r"navigation.counter_sequence\[0\]' = \[3, 2\] is not a counter"):
        oc.build(load_scenario(path), {"primitive": False})
