"""PettingZoo Parallel API over the macro-action core (SPEC §2).

``step`` advances one tick.  Only agents that are ready (``infos[a]["ready"]``
from the previous step, or every agent after ``reset``) start a new
macro-action; the actions given for busy agents are ignored.  Learners use
``step_decision``, which advances to the next decision point in one call.
"""

from __future__ import annotations

from typing import Any, Mapping, Sequence

import numpy as np
from gymnasium import spaces
from pettingzoo import ParallelEnv

from twin.core import STATUS_NAMES, Decision, Domain, MacroEngine, actions_from_mapping


class MacroParallelEnv(ParallelEnv):
    """One scenario as a PettingZoo ``ParallelEnv`` with decision-point stepping."""

    metadata = {"render_modes": [], "is_parallelizable": True}

    def __init__(self, domain: Domain, scenario_id: str, version: str, options: dict[str, Any],
                 fidelity: str = "abstract") -> None:
        self.domain = domain
        self.fidelity = fidelity
        self.engine = MacroEngine(domain, horizon=options.get("horizon"))
        self.scenario_id = scenario_id
        self.version = version
        self.options = dict(options)
        self.metadata = {**self.metadata, "name": scenario_id, "version": version, "fidelity": fidelity}
        self.possible_agents = list(domain.agents)
        self.agents: list[str] = []
        self.render_mode = None
        low, high = domain.obs_bounds
        self.observation_spaces = {
            a: spaces.Box(low, high, (size,), np.float32) for a, size in zip(domain.agents, domain.obs_sizes)
        }
        self.action_spaces = {a: spaces.Discrete(len(names)) for a, names in zip(domain.agents, domain.action_names)}
        self.state_space = spaces.Box(*domain.state_bounds, (domain.state_size,), np.float32)

    @property
    def horizon(self) -> int:
        return self.engine.horizon

    @property
    def gamma(self) -> float:
        return self.engine.gamma

    def observation_space(self, agent: str) -> spaces.Space:
        return self.observation_spaces[agent]

    def action_space(self, agent: str) -> spaces.Space:
        return self.action_spaces[agent]

    def state(self) -> np.ndarray:
        return self.domain.state()

    def reset(self, seed: int | None = None, options: dict | None = None):
        self.last_decision = self.engine.reset(seed)
        self.agents = list(self.possible_agents)
        return self._obs(), self._infos()

    def reset_decision(self, seed: int | None = None) -> Decision:
        """Reset and return the first decision point (every agent ready)."""
        self.reset(seed)
        return self.last_decision

    def step(self, actions: Mapping[str, int]):
        engine = self.engine
        reward = engine.tick(actions_from_mapping(self.possible_agents, actions, engine.ready))
        obs, infos = self._obs(), self._infos()
        rewards = {a: reward for a in self.agents}
        terminations = {a: engine.terminated for a in self.agents}
        truncations = {a: engine.truncated for a in self.agents}
        if engine.done:
            self.agents = []
        return obs, rewards, terminations, truncations, infos

    def step_decision(self, actions: Sequence[int] | Mapping[str, int]) -> Decision:
        """Advance to the next tick where some agent is ready (see :class:`Decision`)."""
        if isinstance(actions, Mapping):
            actions = actions_from_mapping(self.possible_agents, actions, self.engine.ready)
        self.last_decision = self.engine.step(actions)
        if self.last_decision.done:
            self.agents = []
        return self.last_decision

    def _obs(self) -> dict[str, np.ndarray]:
        return {a: self.engine.obs[i] for i, a in enumerate(self.possible_agents)}

    def _infos(self) -> dict[str, dict]:
        engine, domain = self.engine, self.domain
        infos = {}
        for i, a in enumerate(self.possible_agents):
            n_actions = len(domain.action_names[i])
            if engine.ready[i]:
                mask = domain.action_mask(i)
                mask = np.ones(n_actions, np.int8) if mask is None else np.asarray(mask, np.int8)
            else:
                mask = np.zeros(n_actions, np.int8)
                mask[engine.macro[i]] = 1
            infos[a] = {
                "ready": engine.ready[i],
                "macro": engine.macro[i],
                "macro_status": STATUS_NAMES[domain.status[i]] if engine.macro[i] >= 0 else "none",
                "macro_reward": engine.agent_reward[i],
                "macro_duration": engine.agent_duration[i],
                "action_mask": mask,
                "t": engine.t,
                **domain.info(i),
            }
        return infos
