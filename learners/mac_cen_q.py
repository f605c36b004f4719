"""Mac-Cen-Q: macro-action-based centralized Q-learning, Cen-DDRQN with Mac-JERTs (thesis Ch. 3).

One recurrent ``Q_phi(h, m)`` over the joint macro-observation history and the
joint macro-action, trained on Mac-JERTs (a joint macro-action ends when any
agent's does) with double-DQN targets.  With *conditional target prediction*
(the default) the argmax at ``h'`` keeps the agents whose macro-actions are
still running on those macro-actions, as they will be:

    y = r^c + gamma^tau Q_{phi^-}(h', argmax_m' Q_phi(h', m' | m^undone))

``conditional = false`` gives the unconditional variant (argmax over all
joint macro-actions).  Acting is ε-greedy over the joint macro-actions
consistent with the busy agents.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import Sequence

import numpy as np

from learners.actors import CentralizedController, conditional_mask, greedy_head
from learners.base import EnvSpec
from learners.buffers import Episode, Transitions, joint_observations, terminated_mac_jerts
from learners.networks import RecurrentNet
from learners.value_based import (QConfig, Rows, StackedRows, ValueBasedLearner, Window, double_q_loss, stacked_rows,
                                  window_rows)


@dataclass
class CenQConfig(QConfig):
    hysteresis_start: float = 1.0          # the reference trains Cen-Q without hysteresis
    hysteresis_end: float = 1.0
    gru: int = 64                          # centralized networks are wider (thesis architecture table)
    mlp: list[int] = field(default_factory=lambda: [32, 32])
    conditional: bool = True               # conditional target prediction


def next_point_masks(episode: Episode, transitions: Transitions, n_actions: Sequence[int]) -> np.ndarray:
    """For joint transition k: the joint actions possible at k+1 with the still-busy agents' macros kept."""
    k = transitions.start
    return conditional_mask(episode.ready[k + 1], episode.macro[k], n_actions)


def jert_rows(episode: Episode, window: Window, spec: EnvSpec, conditional: bool) -> Rows:
    """The Mac-JERTs inside ``window``, with the joint history and (``conditional``) the next-point masks, over
    the joint macro-actions that terminated (the reference's squeezing: the last falls out when the episode's
    end cut off every agent's macro-action).

    The kept joint transitions of a window are consecutive, so the joint
    history runs over the decision points from the first one's start to the
    last one's end.
    """
    def build(t: Transitions) -> Rows:
        return Rows.of(t, joint_observations(episode), spec.gamma, np.ravel_multi_index(t.action.T, spec.n_actions),
                       next_point_masks(episode, t, spec.n_actions) if conditional else None)
    return window_rows(episode, window, ("jert_rows", spec.gamma, spec.n_actions, conditional),
                       terminated_mac_jerts(episode), build)


def joint_rows(episodes: list[Episode], windows: list[Window], spec: EnvSpec, conditional: bool) -> StackedRows:
    """The mini-batch of Mac-JERTs rows, one per sampled window."""
    return stacked_rows([jert_rows(ep, w, spec, conditional) for ep, w in zip(episodes, windows)])


class MacCenQ(ValueBasedLearner):
    name = "mac_cen_q"
    Config = CenQConfig

    def __init__(self, spec: EnvSpec, config: CenQConfig) -> None:
        self.spec, self.config = spec, config
        super().__init__()
        n_in, n_joint = sum(spec.obs_sizes), math.prod(spec.n_actions)
        self.q_net = self._q_net("q", RecurrentNet(n_in, n_joint, config.mlp, config.gru),
                                 RecurrentNet(n_in, n_joint, config.mlp, config.gru))
        self.controller = CentralizedController(self.q_net, spec.n_actions, greedy_head,
                                                config.explore_with_history)

    def train_step(self, beta: float) -> dict[str, float]:
        episodes, windows = self.sample()
        joint = joint_rows(episodes, windows, self.spec, self.config.conditional)
        (q,), (q_target,) = self.q_values(["q"], [joint])
        return {"q_loss": self._optimize("q", double_q_loss(q, q_target[:, 1:], joint.batch, joint.next_allowed, beta))}
