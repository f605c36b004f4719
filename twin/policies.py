"""Policies that act at decision points: random play and the scripted baselines."""

from __future__ import annotations

import random
from typing import Protocol

from twin.core import Decision, Domain


class Policy(Protocol):
    """Chooses a macro-action for every ready agent at a decision point."""

    def reset(self) -> None: ...

    def act(self, decision: Decision) -> list[int]: ...


class RandomPolicy:
    """Uniform over each ready agent's allowed macro-actions."""

    def __init__(self, domain: Domain, seed: int | None = None) -> None:
        self.domain = domain
        self.rng = random.Random(seed)

    def reset(self) -> None:
        pass

    def act(self, decision: Decision) -> list[int]:
        actions = []
        for i, ready in enumerate(decision.ready):
            if not ready:
                actions.append(int(decision.macro[i]))
                continue
            mask = self.domain.action_mask(i)
            n = len(self.domain.action_names[i])
            allowed = range(n) if mask is None else [a for a in range(n) if mask[a]]
            actions.append(self.rng.choice(allowed))
        return actions
