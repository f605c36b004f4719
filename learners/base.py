"""What every learner shares: the scenario's shape, and the interface the runner drives."""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any, ClassVar, Protocol

import torch
from torch import nn

from learners.actors import Controller
from learners.buffers import Episode


@dataclass(frozen=True)
class EnvSpec:
    """The sizes a learner builds its networks from (checked again when a checkpoint is loaded)."""

    agents: tuple[str, ...]
    obs_sizes: tuple[int, ...]
    n_actions: tuple[int, ...]
    state_size: int
    gamma: float

    @classmethod
    def of(cls, env) -> "EnvSpec":
        domain = env.domain
        return cls(
            agents=tuple(domain.agents),
            obs_sizes=tuple(int(s) for s in domain.obs_sizes),
            n_actions=tuple(len(names) for names in domain.action_names),
            state_size=int(domain.state_size),
            gamma=float(env.gamma),
        )

    @property
    def n_agents(self) -> int:
        return len(self.agents)


class Learner(Protocol):
    """A learning algorithm as the runner sees it.

    ``controller`` chooses macro-actions at decision points while training
    (an optional ``policy`` is what evaluation runs, when that differs, e.g.
    decentralized policies trained with centralized exploration); ``update``
    learns from a batch of finished episodes; ``after_episodes`` runs the
    schedules counted in episodes (target networks).  ``state_dict`` holds
    everything needed to continue bit for bit: networks, target networks,
    optimizers, and for off-policy learners the replay and its sampler.
    An optional static ``check_run(run_config)`` rejects run settings the
    learner cannot work with; an optional ``warm_up_episodes`` holds the
    runner's ε at its start value until that many episodes are collected.
    """

    name: ClassVar[str]
    Config: ClassVar[type]
    controller: Controller

    def __init__(self, spec: EnvSpec, config: Any) -> None: ...

    def update(self, episodes: list[Episode], epsilon: float) -> dict[str, float]: ...

    def after_episodes(self, before: int, after: int) -> None: ...

    def state_dict(self) -> dict[str, Any]: ...

    def load_state_dict(self, state: dict[str, Any]) -> None: ...


def networks_state(modules: dict[str, Any], optimizers: dict[str, Any]) -> dict[str, Any]:
    """The checkpointable part every learner has: its networks and their optimizers, by name."""
    return {
        "modules": {k: m.state_dict() for k, m in modules.items()},
        "optimizers": {k: o.state_dict() for k, o in optimizers.items()},
    }


def load_networks_state(state: dict[str, Any], modules: dict[str, Any], optimizers: dict[str, Any]) -> None:
    """Restore what :func:`networks_state` saved into the same named networks and optimizers."""
    for k, m in modules.items():
        m.load_state_dict(state["modules"][k])
    for k, o in optimizers.items():
        o.load_state_dict(state["optimizers"][k])


def adam(module: nn.Module, lr: float) -> torch.optim.Adam:
    """Adam on torch's fused kernel: one call a step for all of a small network's tensors instead of a
    dozen operations per tensor (the same update up to floating-point rounding)."""
    return torch.optim.Adam(module.parameters(), lr=lr, fused=True)
