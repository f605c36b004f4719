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

import numpy as np
import torch

from learners.actor_critic import TransitionBatch
from learners.actors import CentralizedController, DecentralizedController, conditional_mask, greedy_head
from learners.base import EnvSpec
from learners.buffers import Episode, Transitions, mac_certs, pad
from learners.mac_cen_q import centralized_batch
from learners.networks import RecurrentNet
from learners.value_based import QConfig, ValueBasedLearner, Window, double_q_loss, within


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
        self.decentralized = DecentralizedController(self.dec_q, greedy_head)
        self.centralized = CentralizedController(self.cen_q, spec.n_actions, greedy_head)
        self.controller = self.centralized if getattr(config, "exploration", "dec") == "cen" else self.decentralized

    @property
    def policy(self):
        return self.decentralized

    def train_step(self, beta: float) -> dict[str, float]:
        episodes, windows = self.sample()
        stats = self.train_centralized(episodes, windows)
        stats.update(self.train_decentralized(episodes, windows, beta))
        return stats

    def train_centralized(self, episodes: list[Episode], windows: list[Window]) -> dict[str, float]:
        """The Mac-Cen-Q step (no hysteresis on the centralized Q)."""
        h, batch, allowed, _ = centralized_batch(episodes, windows, self.spec, self.config.conditional)
        (q,), (q_target,) = self.q_values(["cen_q"], [h])
        return {"cen_q_loss": self._optimize("cen_q", double_q_loss(q, q_target[:, 1:], batch, allowed, 1.0))}

    def train_decentralized(self, episodes: list[Episode], windows: list[Window], beta: float) -> dict[str, float]:
        # the centralized Q over each window's joint history (an agent's transition ending in the
        # window ends at one of the window's joint decision points)
        h_joint, _, _, joint = centralized_batch(episodes, windows, self.spec, False)
        first = [int(t.start[0]) if len(t) else 0 for t in joint]
        with torch.no_grad():
            cen_q = self.cen_q(h_joint)
        histories, batches, next_actions = [], [], []
        for i in range(self.spec.n_agents):
            transitions = [within(mac_certs(ep, i), w, ep) for ep, w in zip(episodes, windows)]
            batches.append(TransitionBatch.of(transitions, self.spec.gamma))
            next_actions.append(self._centralized_choice(cen_q, episodes, first, transitions, i))
            points = [np.append(t.start, t.end[-1:]) for t in transitions]
            histories.append(pad([ep.obs[i][p] for ep, p in zip(episodes, points)]))
        # the agents' networks (and their target networks) run together; each learns from its own loss
        names = [f"q_{i}" for i in range(self.spec.n_agents)]
        q, q_target = self.q_values(names, histories)
        losses = [double_q_loss(q_i, q_next[:, 1:], batch, None, beta, next_action)
                  for q_i, q_next, batch, next_action in zip(q, q_target, batches, next_actions)]
        return {f"q_loss_{i}": v for i, v in enumerate(self._optimize_each(names, losses))}

    def _centralized_choice(self, cen_q: torch.Tensor, episodes: list[Episode], first: list[int],
                            transitions: list[Transitions], agent: int) -> torch.Tensor:
        """(B, L): agent's part of argmax Q_phi(h', m' | m^undone) at the end of each of its transitions.

        ``cen_q[b, j]`` is the centralized Q at joint decision point ``first[b] + j``.
        """
        rows = []
        for b, (ep, t) in enumerate(zip(episodes, transitions)):
            end = t.end
            q = cen_q[b, end - first[b]].numpy()
            if self.config.conditional:
                allowed = conditional_mask(ep.ready[end], ep.macro[end - 1], self.spec.n_actions)
                q = np.where(allowed, q, -np.inf)
            rows.append(np.unravel_index(q.argmax(-1), self.spec.n_actions)[agent])
        return pad(rows, dtype=torch.long)
