"""Gymnasium single-agent view: one centralized controller picks the joint macro-action.

Each ``step`` runs to the next decision point (a semi-MDP step).  The reward is
the joint discounted cumulative reward over the ticks it covered (Mac-JERTs);
``info`` carries its duration, which agents are ready (only their entries of
the next joint action take effect) and the undiscounted team reward.
"""

from __future__ import annotations

import gymnasium as gym
import numpy as np

from twin.env import MacroParallelEnv


class CentralizedEnv(gym.Env):
    metadata = {"render_modes": []}

    def __init__(self, env: MacroParallelEnv) -> None:
        self.env = env
        domain = env.domain
        self.action_space = gym.spaces.MultiDiscrete([len(names) for names in domain.action_names])
        self.observation_space = gym.spaces.Box(*domain.obs_bounds, (sum(domain.obs_sizes),), np.float32)

    def _info(self, decision) -> dict:
        return {
            "ready": decision.ready,
            "duration": decision.joint_duration,
            "team_reward": decision.reward,
            "state": decision.state,
        }

    def reset(self, *, seed: int | None = None, options: dict | None = None):
        super().reset(seed=seed)
        decision = self.env.reset_decision(seed)
        return np.concatenate(decision.obs), self._info(decision)

    def step(self, action):
        decision = self.env.step_decision([int(a) for a in action])
        return (
            np.concatenate(decision.obs),
            decision.joint_reward,
            decision.terminated,
            decision.truncated,
            self._info(decision),
        )


def make_centralized(scenario_id: str, **options) -> CentralizedEnv:
    from twin.registry import make

    return CentralizedEnv(make(scenario_id, **options))
