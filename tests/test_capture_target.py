"""Capture Target rules (thesis Ch. 3; SPEC §3)."""

import numpy as np
import pytest

import twin
from twin.core import MacroEngine
from twin.domains.capture_target import EAST, MOVE_TO_TARGET, NORTH, STAY, CaptureTarget

MACRO_STAY = 1


def domain(flicker=0.3, slip=0.1, primitive=False, grid=10):
    return CaptureTarget(grid=grid, primitive=primitive, slip=slip, flicker=flicker,
                         capture_reward=1.0, gamma=0.95, horizon=60)


def test_flicker_hides_the_target_at_the_configured_rate():
    engine = MacroEngine(domain(primitive=True))
    engine.reset(seed=1)
    hidden = 0
    n = 0
    while n < 4000:
        if engine.done:
            engine.reset()
        engine.tick([STAY, STAY])
        for obs in engine.obs:
            hidden += obs[2] == -1.0
            n += 1
            assert (obs[2] == -1.0) == (obs[3] == -1.0)
    assert 0.27 < hidden / n < 0.33  # 0.3 +- more than 4 standard errors


def test_a_flickering_target_reads_minus_one():
    engine = MacroEngine(domain(flicker=1.0))
    d = engine.reset(seed=0)
    for obs in d.obs:
        assert list(obs[2:]) == [-1.0, -1.0]


def test_capture_needs_both_agents_on_the_target():
    d = domain(slip=0.0, primitive=True, flicker=0.0)
    engine = MacroEngine(d)
    engine.reset(seed=0)
    d.target, d.pos = [5, 5], [[5, 4], [0, 0]]
    assert engine.tick([NORTH, STAY]) == 0.0 and not engine.done  # one agent alone catches nothing
    engine.reset(seed=0)
    d.target, d.pos = [5, 5], [[5, 4], [4, 5]]
    assert engine.tick([NORTH, EAST]) == 1.0
    assert engine.terminated and d.succeeded()


def test_moves_wrap_around_the_torus():
    d = domain(slip=0.0, primitive=True)
    engine = MacroEngine(d)
    engine.reset(seed=0)
    d.pos = [[9, 9], [0, 0]]
    d.target = [5, 5]
    engine.tick([NORTH, 2])  # agent 1 goes west
    assert d.pos == [[9, 0], [9, 0]]


def test_move_to_target_ends_on_arrival_at_the_last_seen_cell():
    d = domain(slip=0.0, flicker=0.0)
    engine = MacroEngine(d)
    engine.reset(seed=3)
    arrivals = 0
    while not engine.done:
        goal = tuple(d.target)  # seen at the end of the previous tick
        engine.tick([MOVE_TO_TARGET, MACRO_STAY])
        if engine.ready[0] and not engine.done:
            assert tuple(d.pos[0]) == goal
            arrivals += 1
    assert arrivals > 0


def test_slip_goes_sideways_never_backwards():
    d = domain(slip=1.0, primitive=True, flicker=0.0)
    engine = MacroEngine(d)
    engine.reset(seed=0)
    seen = set()
    for _ in range(50):
        d.pos = [[5, 5], [0, 0]]
        d._move(0, NORTH)
        seen.add(tuple(d.pos[0]))
    assert seen == {(4, 5), (6, 5)}


def test_macro_and_primitive_stay_are_the_same():
    macro, prim = twin.make("capture-target"), twin.make("capture-target", primitive=True)
    macro.reset_decision(5)
    prim.reset_decision(5)
    for _ in range(10):
        macro.step_decision([1, 1])
        prim.step_decision([STAY, STAY])
        np.testing.assert_array_equal(macro.state(), prim.state())


def test_bad_grid_is_refused():
    with pytest.raises(ValueError, match="grid"):
        twin.make("capture-target", grid=1)
