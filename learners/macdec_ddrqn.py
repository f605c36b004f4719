"""MacDec-DDRQN: decentralized Q-nets whose targets use a centralized Q for action selection (thesis Ch. 4).

A centralized ``Q_phi(h, m)`` is trained exactly as Mac-Cen-Q (Mac-JERTs,
conditional target).  Each agent's decentralized ``Q_{theta_i}(h_i, m_i)`` is
trained on its Mac-CERTs with the double estimator split across the two:
the centralized Q (after its update) picks the next joint macro-action at the
joint history where ``i``'s macro-action ended, keeping still-running agents
on their macro-actions, and ``i``'s target net values ``i``'s part of it:

    y_i = r^c_i + gamma^tau_i Q_{theta_i^-}(h_i', [argmax_m' Q_phi(h', m' | m^undone)]_i)

Exploration is ε-greedy with either the centralized Q (``exploration =
"cen"``) or the decentralized ones (``"dec"``); what is evaluated and deployed
is always the decentralized policies.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import torch

from learners.actors import CentralizedController, DecentralizedController, greedy_head
from learners.base import EnvSpec
from learners.buffers import Episode
from learners.mac_cen_q import joint_rows
from learners.networks import RecurrentNet
from learners.value_based import (QConfig, StackedRows, ValueBasedLearner, Window, cert_rows, double_q_loss,
                                  stacked_rows)


@dataclass
class DDRQNConfig(QConfig):
    cen_mlp: list[int] = field(default_factory=lambda: [32, 32])
    cen_gru: int = 64                      # centralized networks are wider (thesis architecture table)
    conditional: bool = True               # conditional centralized argmax (m^undone kept)


@dataclass
class MacDecDDRQNConfig(DDRQNConfig):
    exploration: str = "dec"               # "cen": explore with Q_phi; "dec": with each Q_{theta_i}

    def __post_init__(self) -> None:
        if self.exploration not in ("cen", "dec"):
            raise ValueError(f"exploration must be 'cen' or 'dec', got {self.exploration!r}")


class MacDecDDRQN(ValueBasedLearner):
    name = "macdec_ddrqn"
    Config = MacDecDDRQNConfig

    def __init__(self, spec: EnvSpec, config: DDRQNConfig, replays: tuple[str, ...] = ("main",)) -> None:
        self.spec, self.config = spec, config
        super().__init__(replays)
        n_joint_in, n_joint = sum(spec.obs_sizes), math.prod(spec.n_actions)
        self.cen_q = self._q_net("cen_q", RecurrentNet(n_joint_in, n_joint, config.cen_mlp, config.cen_gru),
                                 RecurrentNet(n_joint_in, n_joint, config.cen_mlp, config.cen_gru))
        self.dec_q = [
            self._q_net(f"q_{i}", RecurrentNet(n_obs, n_act, config.mlp, config.gru),
                        RecurrentNet(n_obs, n_act, config.mlp, config.gru))
            for i, (n_obs, n_act) in enumerate(zip(spec.obs_sizes, spec.n_actions))
        ]
        self.decentralized = DecentralizedController(self.dec_q, greedy_head, config.explore_with_history)
        self.centralized = CentralizedController(self.cen_q, spec.n_actions, greedy_head,
                                                 config.explore_with_history)
        self.controller = self.centralized if getattr(config, "exploration", "dec") == "cen" else self.decentralized

    @property
    def policy(self):
        return self.decentralized

    def train_step(self, beta: float) -> dict[str, float]:
        episodes, windows = self.sample()
        joint = joint_rows(episodes, windows, self.spec, self.config.conditional)
        stats = self.train_centralized(joint)
        stats.update(self.train_decentralized(episodes, windows, joint, beta))
        return stats

    def train_centralized(self, joint: StackedRows) -> dict[str, float]:
        """The Mac-Cen-Q step on the sampled windows' Mac-JERTs (no hysteresis on the centralized Q)."""
        (q,), (q_target,) = self.q_values(["cen_q"], [joint])
        loss = double_q_loss(q, q_target[:, 1:], joint.batch, joint.next_allowed, 1.0)
        return {"cen_q_loss": self._optimize("cen_q", loss)}

    def train_decentralized(self, episodes: list[Episode], windows: list[Window], joint: StackedRows,
                            beta: float) -> dict[str, float]:
        """Each agent's step on its Mac-CERTs of the same windows, the centralized Q (``joint``: those windows'
        Mac-JERTs) choosing the target actions."""
        choice = self.centralized_choice(joint)
        stacks = [stacked_rows([cert_rows(ep, w, i, self.spec.gamma) for ep, w in zip(episodes, windows)])
                  for i in range(self.spec.n_agents)]
        next_actions = [self.agent_part(choice, joint, s, i) for i, s in enumerate(stacks)]
        # the agents' networks (and their target networks) run together; each learns from its own loss
        names = [f"q_{i}" for i in range(self.spec.n_agents)]
        q, q_target = self.q_values(names, stacks)
        losses = [double_q_loss(q_i, q_next[:, 1:], s.batch, None, beta, next_action)
                  for q_i, q_next, s, next_action in zip(q, q_target, stacks, next_actions)]
        return {f"q_loss_{i}": v for i, v in enumerate(self._optimize_each(names, losses))}

    def centralized_choice(self, joint: StackedRows) -> torch.Tensor:
        """(B, Lj): argmax Q_phi(h', m' | m^undone) at the end of each joint transition of the windows.

        An agent's transition ending in a window ends at one of the window's
        joint decision points, so this is every choice its targets need.
        """
        with torch.no_grad():
            q_next = self.cen_q(joint.history)[:, 1:]
        if self.config.conditional:
            q_next = q_next.masked_fill(~joint.next_allowed, -torch.inf)
        return q_next.argmax(-1)

    def agent_part(self, choice: torch.Tensor, joint: StackedRows, agent_rows: StackedRows,
                   agent: int) -> torch.Tensor:
        """(B, L): the agent's macro-action in the joint choice at the end of each of its transitions (0 on padding).

        Joint transition ``j`` of window ``b`` ends at decision point ``joint.batch.start[b, 0] + j + 1``.
        """
        batch = agent_rows.batch
        real = batch.mask.bool()
        at = torch.where(real, batch.end - joint.batch.start[:, :1] - 1, 0)
        joint_action = choice.gather(1, at)
        stride = math.prod(self.spec.n_actions[agent + 1:])
        return torch.where(real, joint_action // stride % self.spec.n_actions[agent], 0)
