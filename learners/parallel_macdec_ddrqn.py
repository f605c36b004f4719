"""Parallel-MacDec-DDRQN: MacDec-DDRQN with a centrally and a decentrally explored environment (thesis Ch. 4).

Two environments run side by side (even and odd slots; run it with an even
number of environments): in one the agents explore cen-ε-greedily with the
centralized ``Q_phi``, in the other dec-ε-greedily with their own
``Q_{theta_i}``.  Their experiences stay apart: ``Q_phi`` is trained as in
Mac-Cen-Q only on the centralized experiences (Mac-JERTs), each ``Q_{theta_i}``
only on the decentralized ones (Mac-CERTs), with MacDec-DDRQN's target
``r^c_i + gamma^tau_i Q_{theta_i^-}(h_i', [argmax_m' Q_phi(h', m' | m^undone)]_i)``.
Training and target updates follow the decentralized environment's ticks.
Episode counts (the run's length, warm-up, ε and hysteresis schedules) are the
runner's, over both environments; the reference counts the decentralized
environment's episodes only, so its presets give twice the thesis's counts.
"""

from __future__ import annotations

from learners.actors import SlotSplitController
from learners.base import EnvSpec
from learners.buffers import Episode
from learners.mac_cen_q import joint_rows
from learners.macdec_ddrqn import DDRQNConfig, MacDecDDRQN


def explored_centrally(episode: Episode) -> bool:
    return episode.slot % 2 == 0


class ParallelMacDecDDRQN(MacDecDDRQN):
    name = "parallel_macdec_ddrqn"
    Config = DDRQNConfig

    def __init__(self, spec: EnvSpec, config: DDRQNConfig) -> None:
        super().__init__(spec, config, replays=("cen", "dec"))
        self.controller = SlotSplitController(even=self.centralized, odd=self.decentralized)

    @staticmethod
    def check_run(run) -> None:
        """Both kinds of environment must run: at least two slots, each batch using both."""
        if min(run.slots, run.episodes_per_train) < 2:
            raise ValueError("parallel_macdec_ddrqn needs two environments (one explored centrally, one "
                             f"decentrally): set envs and episodes_per_train to at least 2, got envs={run.slots}, "
                             f"episodes_per_train={run.episodes_per_train}")

    def store(self, episodes: list[Episode]) -> None:
        for ep in episodes:
            self.replays["cen" if explored_centrally(ep) else "dec"].add(ep)

    def training_ticks(self, episodes: list[Episode]) -> int:
        return sum(int(ep.tick[-1]) for ep in episodes if not explored_centrally(ep))

    def train_step(self, beta: float) -> dict[str, float]:
        conditional = self.config.conditional
        stats = self.train_centralized(joint_rows(*self.sample("cen"), self.spec, conditional))
        episodes, windows = self.sample("dec")
        stats.update(self.train_decentralized(episodes, windows, joint_rows(episodes, windows, self.spec, conditional),
                                              beta))
        return stats
