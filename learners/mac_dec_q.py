"""Mac-Dec-Q: macro-action-based decentralized Q-learning, Dec-HDDRQN with Mac-CERTs (thesis Ch. 3).

Each agent ``i`` learns its own recurrent ``Q_{theta_i}(h_i, m_i)`` over its own
macro-observation history from its own Mac-CERTs — transitions between its
consecutive decision points, with its cumulative reward ``r^c_i`` and duration
``tau_i`` — using hysteretic double-DQN targets:

    y_i = r^c_i + gamma^tau_i Q_{theta_i^-}(h_i', argmax_m' Q_{theta_i}(h_i', m'))
    L_i = mean( max(beta * delta, delta)^2 ),   delta = y_i - Q_{theta_i}(h_i, m_i)

Agents act ε-greedily on their own Q-values.
"""

from __future__ import annotations

from learners.actors import DecentralizedController, greedy_head
from learners.base import EnvSpec
from learners.networks import RecurrentNet
from learners.value_based import QConfig, ValueBasedLearner, cert_rows, double_q_loss, stacked_rows


class MacDecQ(ValueBasedLearner):
    name = "mac_dec_q"
    Config = QConfig

    def __init__(self, spec: EnvSpec, config: QConfig) -> None:
        self.spec, self.config = spec, config
        super().__init__()
        self.q_nets = [
            self._q_net(f"q_{i}", RecurrentNet(n_obs, n_act, config.mlp, config.gru),
                        RecurrentNet(n_obs, n_act, config.mlp, config.gru))
            for i, (n_obs, n_act) in enumerate(zip(spec.obs_sizes, spec.n_actions))
        ]
        self.controller = DecentralizedController(self.q_nets, greedy_head, config.explore_with_history)

    def train_step(self, beta: float) -> dict[str, float]:
        episodes, windows = self.sample()
        # agent i's Mac-CERTs inside each sampled window; its history starts at the window
        stacks = [stacked_rows([cert_rows(ep, w, i, self.spec.gamma) for ep, w in zip(episodes, windows)])
                  for i in range(self.spec.n_agents)]
        # the agents' networks (and their target networks) run together; each learns from its own loss
        names = [f"q_{i}" for i in range(self.spec.n_agents)]
        q, q_target = self.q_values(names, stacks)
        losses = [double_q_loss(q_i, q_next[:, 1:], s.batch, None, beta) for q_i, q_next, s in zip(q, q_target, stacks)]
        return {f"q_loss_{i}": v for i, v in enumerate(self._optimize_each(names, losses))}
