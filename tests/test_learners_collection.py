"""The reference's batch collection: the first episodes to finish on lockstep environments."""

import numpy as np

import twin
from learners.collection import run_first_finished
from learners.runner import run_episodes
from twin.domains.box_pushing import STAY, scripted_policy


class SlotPolicies:
    """Even slots play the scripted optimal team (episodes of a few ticks), odd slots stay put until the horizon."""

    def __init__(self, envs):
        self.scripted = [scripted_policy(env.domain) for env in envs]

    def initial_memory(self, slots):
        return []

    def reset(self, memory, slot):
        pass

    def act(self, memory, slots, decisions, mode, epsilon, rng):
        return np.array([self.scripted[s].act(d) if s % 2 == 0 else [STAY, STAY] for s, d in zip(slots, decisions)])


def test_the_batch_is_the_episodes_that_finish_first():
    envs = [twin.make("box-pushing", grid=4, horizon=20) for _ in range(2)]
    controller = SlotPolicies(envs)
    short = run_episodes(envs[:1], controller, [0], "greedy", 0.0, np.random.default_rng(0))[0]
    assert short.terminated and short.tick[-1] < 10

    seeds = []
    batch, started = run_first_finished(envs, controller, 2, lambda k: seeds.append(k) or k, "greedy", 0.0,
                                        np.random.default_rng(0))
    # slot 0 finishes twice before slot 1's idle episode reaches the horizon, which is dropped
    assert [ep.slot for ep in batch] == [0, 0]
    assert all(ep.terminated and ep.tick[-1] == short.tick[-1] for ep in batch)
    assert seeds == list(range(started)) and started == 4   # the two kept, the dropped one, and slot 0's next

    # every episode of a batch running to its end keeps the idle one
    every = run_episodes(envs, controller, [0, 1], "greedy", 0.0, np.random.default_rng(0))
    assert [ep.slot for ep in every] == [0, 1] and every[1].truncated


def test_on_the_last_tick_every_finishing_episode_stays_and_the_earliest_fall_out():
    envs = [twin.make("box-pushing", grid=4, horizon=20) for _ in range(3)]
    controller = SlotPolicies(envs)
    batch, started = run_first_finished(envs, controller, 3, lambda k: k, "greedy", 0.0, np.random.default_rng(0))
    # slots 0 and 2 finish together at T and again at 2T (slot 1 never in time): by 2T four have
    # finished, in order (T, 0), (T, 2), (2T, 0), (2T, 2); the reference's 3-episode deque keeps the last three
    assert [ep.slot for ep in batch] == [2, 0, 2]
    assert batch[0].tick[-1] == batch[1].tick[-1] == batch[2].tick[-1]
    assert started == 7   # three at the start, two restarts at T, two at 2T
