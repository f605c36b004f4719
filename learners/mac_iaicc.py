"""Mac-IAICC: independent actors with individual centralized critics (thesis Ch. 5, Algorithm "Mac-IAICC").

Each agent ``i`` has a decentralized policy ``Psi_{theta_i}(m_i | h_i)`` and its
own centralized critic ``V_{w_i}(x)``.  The history critic's recurrent layer
reads the joint macro-observation at *every* joint decision point (any agent
ready), but its TD errors — and the policy updates — exist only where agent
``i``'s own macro-action ends, with ``i``'s cumulative reward (a macro-action
that the episode's end cuts off never ended, so it is left out, as in the
reference; :func:`learners.buffers.terminated_mac_certs`):

    y   = r^c_i + gamma^tau_i V_{w_i^-}(x')       x, x' at i's consecutive decision points
    L   = (y - V_{w_i}(x))^2                       only over i's transitions
    ∇J  = E[∇ log Psi(m_i | h_i) (y - V_{w_i}(x))]

With ``critic = "state"`` the critic is a feed-forward net on the global state
at those points (the reference's Mac-IAISC, used for Box Pushing).
"""

from __future__ import annotations

from learners.actor_critic import (ActorCriticLearner, CentralizedCriticConfig, TransitionBatch, actor_step,
                                   build_critic, critic_step, gather_rows)
from learners.actors import DecentralizedController, softmax_head
from learners.base import EnvSpec
from learners.buffers import Episode, joint_observations, mac_iaicc, pad
from learners.networks import RecurrentNet


class MacIAICC(ActorCriticLearner):
    name = "mac_iaicc"
    Config = CentralizedCriticConfig

    def __init__(self, spec: EnvSpec, config: CentralizedCriticConfig) -> None:
        super().__init__()
        self.spec, self.config = spec, config
        n_critic_in = sum(spec.obs_sizes) if config.critic == "history" else spec.state_size
        self.actors, self.critics = [], []
        for i, (n_obs, n_act) in enumerate(zip(spec.obs_sizes, spec.n_actions)):
            self.actors.append(self._actor(f"actor_{i}", RecurrentNet(n_obs, n_act, config.actor_mlp, config.actor_gru)))
            self.critics.append(self._critic(
                f"critic_{i}",
                build_critic(config.critic, n_critic_in, config),
                build_critic(config.critic, n_critic_in, config),
            ))
        self.controller = DecentralizedController(self.actors, softmax_head)

    def _critic_inputs(self, episodes: list[Episode]):
        """x at every joint decision point: joint macro-observations, or the state."""
        if self.config.critic == "history":
            return pad([joint_observations(ep) for ep in episodes])
        return pad([ep.state for ep in episodes])

    def update(self, episodes: list[Episode], epsilon: float) -> dict[str, float]:
        n = self.spec.n_agents
        x = self._critic_inputs(episodes)
        # agent i's Mac-CERTs, indexed into the joint sequence its critic reads
        transitions = [[mac_iaicc(ep, i).transitions for ep in episodes] for i in range(n)]
        batches = [TransitionBatch.of(t, self.spec.gamma) for t in transitions]
        advantages, critic_losses = critic_step(
            [c for c, _ in self.critics], [t for _, t in self.critics],
            [self.optimizers[f"critic_{i}"] for i in range(n)], [x] * n, batches, self.config)
        # each actor sees only its own decision points
        obs = [gather_rows([ep.obs[i] for ep in episodes], [t.start for t in transitions[i]]) for i in range(n)]
        actor_losses = actor_step(self.actors, [self.optimizers[f"actor_{i}"] for i in range(n)], obs, batches,
                                  advantages, epsilon, self.config)
        return {**{f"critic_loss_{i}": v for i, v in enumerate(critic_losses)},
                **{f"actor_loss_{i}": v for i, v in enumerate(actor_losses)}}

