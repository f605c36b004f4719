"""Calibration by staging slot: the abstract warehouse books the twin's slots and draws each slot's durations (issue 5)."""

import json
import statistics

import numpy as np
import pytest

import twin
from twin import registry
from twin.calibration import Calibration, CalibrationError
from twin.core import RUNNING, SUCCEEDED
from twin.domains.warehouse import piling_policy, scripted_policy, stocked_policy


class SlotProbe:
    """On the twin: at every Fetch start, the abstract staging key from the books beside the controller's slot;
    at every Fetch end, the books' slots beside what the abstract bookkeeping makes of the slots before."""

    def __init__(self) -> None:
        self.starts: list[tuple] = []
        self.ends: list[tuple] = []
        self.before = None

    def episode_started(self, engine) -> None:
        self.before = None

    def macro_started(self, engine, agent: int) -> None:
        d = engine.domain
        if agent != d.fetch:
            return
        key = d.staging_key(d.f_act)
        controller = d.team.controllers[d.fetch]
        name = d.action_names[d.fetch][d.f_act]
        receiver = d.f_act - d.pass_offset if name.startswith("Pass") else None
        load = None if receiver is None else len(d.team.tools_in(d.team.bots[receiver]))
        self.starts.append((name, key, getattr(controller, "slot", None), len(d.team.staged), load))
        self.before = (d.f_act, key, list(d.staged_slots))

    def after_tick(self, engine, reward: float) -> None:
        d = engine.domain
        if self.before is None or d.status[d.fetch] == RUNNING or engine.truncated:
            return
        a, key, slots = self.before
        self.before = None
        if d.status[d.fetch] != SUCCEEDED or key is None:  # a failed or empty macro-action moves no tool
            return
        expected = slots[1:] if a < d.search_offset else slots + [key[0]]
        self.ends.append((d.action_names[d.fetch][a], expected, list(d.staged_slots)))


def test_the_abstract_staging_slots_are_the_twins():
    env = registry.make("warehouse-c", fidelity="physics", horizon=100)
    probe = SlotProbe()
    env.engine.observers.append(probe)
    for seed in range(4):
        decision = env.reset_decision(seed=seed)
        policy = stocked_policy(env.domain)
        while not decision.done:
            decision = env.step_decision(policy.act(decision))
        slot_one = {name[:6] for name, key, *_ in probe.starts if key and key[0] == 1}
        if slot_one == {"Pass-t", "Search"}:
            break
    assert slot_one == {"Pass-t", "Search"}, "no pass from and no search into slot 1 in four episodes"
    for name, key, slot, staged, load in probe.starts:
        if name.startswith("Pass") and slot is not None:
            assert key == (slot, staged, load), name  # the receiving basket's tools, as the twin counts them
        elif name.startswith("Search") and slot is not None:
            assert key == (slot, staged), name
        else:
            assert key is None or name.startswith("Search"), name  # a search that the twin refuses at once
    assert probe.ends and all(expected == got for _, expected, got in probe.ends), probe.ends


def _entry(ticks: int, count: int = 1, **parts) -> dict:
    out = {"count": count, "success_rate": 1.0, "duration": {"histogram": {"ticks": [ticks], "counts": [count]}}}
    return out | parts


def _slot_calibration(tmp_path) -> str:
    """Passes to TurtleBot 0 from slot 0: 3 ticks with one tool staged, 4 with two; from slot 1 with one staged:
    11 onto one tool in the basket, else 9; from slot 1 with two staged: 12.  To TurtleBot 1: 5 (no slot entries).
    Searches into slot 1: 8 ticks, else the pooled 6."""
    slot_1 = _entry(9, 4, per_staged={"1": _entry(9, 3, per_load={"0": _entry(9, 2), "1": _entry(11)}),
                                      "2": _entry(12)})
    to_0 = _entry(3, 6, per_slot={"0": _entry(3, 2, per_staged={"1": _entry(3), "2": _entry(4)}), "1": slot_1})
    passes = _entry(3, 7, per_action={"Pass-to-M0": to_0, "Pass-to-M1": _entry(5)})
    searches = _entry(6, 3, per_action={f"Search-Tool{j}": _entry(6, per_slot={"1": _entry(8)}) for j in range(3)})
    path = tmp_path / "slots.json"
    path.write_text(json.dumps({"scenario": "warehouse-c", "macro_actions": {"Pass-to-M": passes,
                                                                             "Search-Tool": searches}}))
    return str(path)


def _expected_pass_ticks(name: str, key: tuple[int, int, int]) -> int:
    if name == "Pass-to-M1":
        return 5
    slot, staged, load = key
    if slot == 0:
        return {1: 3, 2: 4}[staged]
    return 12 if staged == 2 else 11 if load == 1 else 9  # a load never observed falls back to its staged entry


def _durations_seen(env) -> dict[tuple[str, tuple[int, ...]], set[int]]:
    """The Fetch's macro-action durations by (name, staging key) over stocked and piling teams' episodes."""
    d = env.domain
    seen = {}
    for seed, make_policy in [(0, stocked_policy), (1, stocked_policy), (2, stocked_policy),
                              (0, piling_policy), (1, piling_policy)]:
        decision = env.reset_decision(seed=seed)
        policy = make_policy(d)
        key = None
        while not decision.done:
            actions = policy.act(decision)
            if decision.ready[d.fetch]:
                name, key = d.action_names[d.fetch][actions[d.fetch]], d.staging_key(actions[d.fetch])
            decision = env.step_decision(actions)
            if decision.ready[d.fetch] and not decision.done and key is not None:
                seen.setdefault((name, key), set()).add(decision.agent_duration[d.fetch])
    return seen


def test_a_macro_action_draws_its_slots_entry(tmp_path):
    seen = _durations_seen(twin.make("warehouse-c", calibration=_slot_calibration(tmp_path)))
    passes = {k: v for k, v in seen.items() if k[0].startswith("Pass")}
    to_0 = {key for name, key in passes if name == "Pass-to-M0"}
    assert {(0, 1), (0, 2), (1, 1)} <= {key[:2] for key in to_0}
    assert {0, 1, 2} <= {key[2] for key in to_0}, "no pass onto a pile of one and of two tools"
    assert passes == {k: {_expected_pass_ticks(*k)} for k in passes}
    searches = {key: ticks for (name, key), ticks in seen.items() if name.startswith("Search")}
    assert searches[(0, 0)] == {6} and searches[(1, 1)] == {8}


@pytest.mark.parametrize("min_count, expected", [
    (1, {(1, 1, 1): [11], (0, 2, 0): [4], "Pass-to-M1": [5]}),  # the most specific entry observed, however rarely
    (2, {(1, 1, 1): [9], (0, 2, 0): [3], "Pass-to-M1": [3]}),   # (1, 1) has 3 samples, slot 0 two; M1 one: too few
    (7, {(1, 1, 1): [3], (0, 2, 0): [3], "Pass-to-M1": [3]}),   # nothing below the family (7 samples) has seven
])
def test_a_minimum_count_falls_back_to_the_coarser_entry(tmp_path, min_count, expected):
    calibration = Calibration.load(_slot_calibration(tmp_path))

    def ticks(name: str, key: tuple[int, ...]) -> list[int]:
        return calibration.entry(name, *key, min_count=min_count)["duration"]["histogram"]["ticks"]

    assert {key: ticks("Pass-to-M0", key) for key in [(1, 1, 1), (0, 2, 0)]} | {
        "Pass-to-M1": ticks("Pass-to-M1", (0, 1, 0))} == expected


def test_the_abstract_domain_draws_with_the_minimum_count(tmp_path):
    env = twin.make("warehouse-c", calibration=_slot_calibration(tmp_path), calibration_min_count=2)
    to_1 = {ticks for (name, _), durations in _durations_seen(env).items() if name == "Pass-to-M1" for ticks in durations}
    assert to_1 == {3}  # the family's 3 ticks, not Pass-to-M1's own single sample of 5


def test_a_minimum_count_needs_a_calibration_and_a_positive_count(tmp_path):
    with pytest.raises(registry.OptionError, match="calibration_min_count.*needs option 'calibration'"):
        twin.make("warehouse-c", calibration_min_count=3)
    with pytest.raises(registry.OptionError, match="at least 1 sample"):
        twin.make("warehouse-c", calibration=_slot_calibration(tmp_path), calibration_min_count=0)


def test_piling_turtlebots_leave_the_table_with_three_tools():
    env = twin.make("warehouse-c")
    d = env.domain
    loads = []
    for seed in range(2):
        decision = env.reset_decision(seed=seed)
        policy = piling_policy(d)
        while not decision.done:
            actions = policy.act(decision)
            for i in range(d.n_tbs):
                if decision.ready[i] and d.at_table_spot(i) and actions[i] != d.go_tool:
                    loads.append(sum(d.basket[i]))
            decision = env.step_decision(actions)
        assert env.engine.episode_return > -250, "the piling team delivers"
    assert loads and max(loads) == 3 and statistics.fmean(loads) > 2, loads


def test_nominal_episodes_are_the_kernels_with_the_slots_booked():
    """The slots are bookkeeping only: nominal episodes step exactly as the compiled kernel, which has none."""
    env, vec = twin.make("warehouse-c"), twin.make_vector("warehouse-c", num_envs=1)
    for seed, make_policy in [(0, scripted_policy), (1, stocked_policy)]:
        decision, batch = env.reset_decision(seed=seed), vec.reset(seeds=[seed])
        policy = make_policy(env.domain)
        booked = set()
        while not decision.done:
            actions = policy.act(decision)
            decision, batch = env.step_decision(actions), vec.step_decision(np.array([actions]))
            booked.update(env.domain.staged_slots)
            np.testing.assert_array_equal(batch.state[0], decision.state)
            for i, obs in enumerate(decision.obs):
                np.testing.assert_array_equal(batch.obs[i][0], obs)
            assert float(batch.reward[0]) == decision.reward
        assert batch.done[0] and float(batch.episode_return[0]) == env.engine.episode_return
    assert booked == {0, 1}


@pytest.mark.parametrize("per_slot, problem", [
    ([_entry(4)], "per_slot must map whole numbers"),
    ({"one": _entry(4)}, "per_slot.one is not a whole number"),
    ({"0": {"count": 1}}, "per_slot.0 needs count"),
    ({"0": _entry(4, 2), "1": _entry(4, 2)}, "per_slot sum to 4, more than"),
    ({"0": _entry(4, 2, per_staged={"1": _entry(4)})}, r"per_slot.0.per_staged sum to 1, not"),
    ({"0": _entry(4, 2, per_staged={"1": _entry(4, 2, per_load={"x": _entry(4, 2)})})},
     r"per_slot.0.per_staged.1.per_load.x is not a whole number"),
    ({"0": _entry(4, 2, per_staged={"1": _entry(4, 2, per_load={"0": _entry(4)})})},
     r"per_slot.0.per_staged.1.per_load sum to 1, not"),
])
def test_a_malformed_slot_entry_is_named(tmp_path, per_slot, problem):
    own = _entry(4, 3, per_slot=per_slot)
    path = tmp_path / "bad.json"
    path.write_text(json.dumps({"scenario": "warehouse-c", "macro_actions": {
        "Pass-to-M": _entry(4, 3, per_action={"Pass-to-M0": own})}}))
    with pytest.raises(CalibrationError, match=f"macro_actions.Pass-to-M.per_action.Pass-to-M0.{problem}"):
        twin.make("warehouse-c", calibration=str(path))
