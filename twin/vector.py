"""Batched environments on compiled kernels: B copies of a scenario stepped in one call.

``twin.make_vector(id, num_envs=B, **options)`` builds the scenario's Python
domain once (so every fact comes from the same scenario file and options as
``twin.make``), copies its parameters into arrays and steps all B environments
from decision point to decision point in a numba kernel
(:mod:`twin.kernels`).  The semantics are exactly those of
``env.step_decision`` on B independent Python environments — busy agents'
actions are ignored, observations are refreshed only for agents that became
ready, and the Mac-CERTs / Mac-JERTs books are kept the same way — which
``tests/test_vector.py`` checks step for step (Capture Target's kernel draws
Python's random numbers, so it matches under the same seeds).  Every abstract
domain has a kernel: Box Pushing, Capture Target, Overcooked, the Warehouse.
"""

from __future__ import annotations

import random
from dataclasses import dataclass
from typing import Any, Sequence

import numpy as np

from twin.core import ActionError, Domain
from twin.registry import OptionError, entry, make


@dataclass
class VectorDecision:
    """The B environments at their decision points (cf. :class:`twin.core.Decision`).

    Arrays are indexed ``[env]`` or ``[env, agent]`` (agents in ``Domain.agents``
    order); ``obs[i]`` is agent i's ``[B, obs_size_i]`` macro-observation.  They
    are copies: later steps do not change them.
    """

    obs: list[np.ndarray]
    state: np.ndarray
    ready: np.ndarray
    macro: np.ndarray
    status: np.ndarray
    agent_reward: np.ndarray
    agent_duration: np.ndarray
    joint_reward: np.ndarray
    joint_duration: np.ndarray
    reward: np.ndarray
    terminated: np.ndarray
    truncated: np.ndarray
    t: np.ndarray
    episode_return: np.ndarray
    episode_discounted_return: np.ndarray

    @property
    def done(self) -> np.ndarray:
        return self.terminated | self.truncated


class VectorEnv:
    """B environments of one scenario on a compiled kernel (see the module docstring).

    With ``auto_reset`` a ``step_decision`` resets the environments that were
    done before it (ignoring their actions) and returns their first decision
    point.  Without it a finished environment stays as it is, ignoring its
    actions, with an empty span (``reward``, ``joint_reward`` and
    ``joint_duration`` 0) until ``reset`` (``mask=`` restarts chosen ones).
    """

    def __init__(self, kernel, domain: Domain, scenario_id: str, num_envs: int, horizon: int, auto_reset: bool):
        from twin.kernels.engine import new_books

        self.kernel = kernel
        self.scenario_id = scenario_id
        self.num_envs = num_envs
        self.auto_reset = auto_reset
        self.agents = tuple(domain.agents)
        self.action_counts = np.array([len(names) for names in domain.action_names], np.int64)
        self.obs_sizes = tuple(domain.obs_sizes)
        self.state_size = domain.state_size
        self.horizon = horizon
        self.gamma = float(domain.gamma)
        self._params = kernel.params_from(domain, horizon)
        self._world = kernel.new_world(num_envs, self._params)
        self._books = new_books(num_envs, len(self.agents))
        self._obs = np.zeros((num_envs, len(self.agents), max(self.obs_sizes)), np.float32)
        self._state = np.zeros((num_envs, self.state_size), np.float32)
        self._seeded = np.zeros(num_envs, np.bool_)

    def reset(self, seeds: int | Sequence[int] | None = None, mask: Sequence[bool] | None = None) -> VectorDecision:
        """Reset every environment (or those where ``mask`` is set) to its first decision point.

        Seeds work as ``env.reset(seed)`` per environment: one per environment,
        or one int ``s`` for env b's ``s + b``; with ``None`` an environment
        never seeded is seeded from the OS and a seeded one continues its
        random stream.  Only Capture Target draws random numbers.
        """
        if mask is None:
            mask = np.ones(self.num_envs, np.bool_)
        else:
            mask = np.asarray(mask)
            if mask.shape != (self.num_envs,) or mask.dtype != np.bool_:
                raise ValueError(f"mask must be {self.num_envs} booleans (one per env), got {mask.dtype} of shape {mask.shape}")
        per_env = self._seeds(seeds, mask)
        if hasattr(self.kernel, "seed"):
            from twin.kernels.python_random import seed_words

            keys = np.zeros((self.num_envs, 2), np.uint32)
            lengths = np.zeros(self.num_envs, np.int64)
            for b, seed in enumerate(per_env):
                if seed is not None:
                    words = seed_words(seed)
                    keys[b, :len(words)] = words
                    lengths[b] = len(words)
            self.kernel.seed(self._world, lengths > 0, keys, lengths)
        self._seeded |= mask
        self.kernel.reset(self._params, self._world, self._books, self._obs, self._state, mask)
        return self._decision()

    def _seeds(self, seeds, mask: np.ndarray) -> list[int | None]:
        """Each environment's new seed, or ``None`` to keep its random stream."""
        if seeds is None:
            fresh = mask & ~self._seeded
            return [random.SystemRandom().getrandbits(64) if f else None for f in fresh]
        if np.ndim(seeds) == 0:
            seeds = [int(seeds) + b for b in range(self.num_envs)]
        elif np.shape(seeds) != (self.num_envs,):
            raise ValueError(f"seeds must be one int or {self.num_envs} ints (one per env), got shape {np.shape(seeds)}")
        out = []
        for b, seed in enumerate(seeds):
            if not isinstance(seed, (int, np.integer)) or isinstance(seed, bool) or not abs(int(seed)) < 2**64:
                raise ValueError(f"seeds must be ints with |seed| < 2**64, got {seed!r} for env {b}")
            out.append(int(seed) if mask[b] else None)
        return out

    def step_decision(self, actions: np.ndarray) -> VectorDecision:
        """Advance every environment to its next decision point.

        ``actions`` is an integer array ``[num_envs, n_agents]``; only ready
        agents' entries take effect (busy agents' are ignored).
        """
        actions = np.asarray(actions)
        shape = (self.num_envs, len(self.agents))
        if actions.shape != shape:
            raise ActionError(f"actions must have shape {shape} (envs, agents {list(self.agents)}), got {actions.shape}")
        if not np.issubdtype(actions.dtype, np.integer):
            raise ActionError(f"actions must be integers, got dtype {actions.dtype}")
        actions = np.ascontiguousarray(actions, np.int64)
        bad = self.kernel.step(
            self._params, self._world, self._books, actions, self.action_counts, self._obs, self._state,
            self.auto_reset,
        )
        if bad >= 0:
            b, i = divmod(bad, len(self.agents))
            raise ActionError(
                f"env {b}: agent {self.agents[i]!r} is ready and needs an action in 0..{self.action_counts[i] - 1}, "
                f"got {actions[b, i]}"
            )
        return self._decision()

    def _decision(self) -> VectorDecision:
        books = self._books
        return VectorDecision(
            obs=[self._obs[:, i, :size].copy() for i, size in enumerate(self.obs_sizes)],
            state=self._state.copy(),
            ready=books.ready.copy(),
            macro=books.macro.copy(),
            status=books.status.copy(),
            agent_reward=books.agent_reward.copy(),
            agent_duration=books.agent_duration.copy(),
            joint_reward=books.joint_reward.copy(),
            joint_duration=books.joint_duration.copy(),
            reward=books.reward.copy(),
            terminated=books.terminated.copy(),
            truncated=books.truncated.copy(),
            t=books.t.copy(),
            episode_return=books.episode_return.copy(),
            episode_discounted_return=books.episode_discounted_return.copy(),
        )


def make_vector(scenario_id: str, num_envs: int, auto_reset: bool = False, **options: Any) -> VectorEnv:
    """B environments of a scenario on its compiled kernel (every abstract domain has one)."""
    from twin.kernels import SUPPORTED, kernel_module

    if isinstance(num_envs, bool) or not isinstance(num_envs, (int, np.integer)) or num_envs < 1:
        raise ValueError(f"num_envs must be a positive int, got {num_envs!r}")
    item = entry(scenario_id)
    kernel = kernel_module(item.scenario.domain)
    if kernel is None:
        raise OptionError(
            f"scenario {item.scenario.id!r} (domain {item.scenario.domain!r}) has no vector kernel; "
            f"domains with one: {sorted(SUPPORTED)}"
        )
    env = make(scenario_id, **options)
    return VectorEnv(kernel, env.domain, item.scenario.id, int(num_envs), env.horizon, bool(auto_reset))
