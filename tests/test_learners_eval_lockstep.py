"""Greedy evaluations run all their episodes in lockstep: the same episodes as one slot at a time."""

import numpy as np
import torch

import twin
from learners.base import EnvSpec
from learners.mac_dec_q import MacDecQ
from learners.runner import run_episodes
from learners.sources import VectorSlots
from learners.value_based import QConfig


def test_greedy_episodes_in_lockstep_equal_those_run_one_at_a_time():
    spec = EnvSpec.of(twin.make("warehouse-a"))
    torch.manual_seed(3)
    policy = MacDecQ(spec, QConfig()).controller
    seeds = [11, 12, 13, 14]
    alone = run_episodes(VectorSlots(twin.make_vector("warehouse-a", num_envs=1)), policy, seeds, "greedy", 0.0,
                         np.random.default_rng(0))
    rng = np.random.default_rng(0)
    together = run_episodes(VectorSlots(twin.make_vector("warehouse-a", num_envs=len(seeds))), policy, seeds, "greedy",
                            0.0, rng)
    for a, b in zip(alone, together):
        assert a.discounted_return == b.discounted_return and np.array_equal(a.macro, b.macro)
    assert rng.bit_generator.state == np.random.default_rng(0).bit_generator.state   # greedy play draws nothing
