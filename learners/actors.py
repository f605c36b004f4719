"""Acting at decision points, batched over several environments.

A controller holds the recurrent memory of every environment slot and, given
the slots' current decision points, returns one joint action per slot with
one network forward per network (all slots' ready agents together).

* :class:`DecentralizedController` — one network per agent; agent ``i``'s
  memory advances only when ``i`` is ready, i.e. over its own macro-observation
  history (MacDec-POMDP execution).
* :class:`CentralizedController` — one network over the joint macro-observation;
  it chooses a joint macro-action conditioned on the still-running agents'
  macro-actions (Mac-CAC's ``Psi(m | h, m^undone)``, Mac-Cen-Q's conditional argmax).

Modes: ``"explore"`` (the learner's behaviour policy with the current ε),
``"sample"`` (the learned policy without ε) and ``"greedy"`` (its argmax).
A controller built with ``explore_with_history=False`` explores on the current
macro-observation alone (its memory stays at the episode's start), as the
reference's Q-learners do without ``--h_explore``; the other modes always
carry the history.
"""

from __future__ import annotations

from functools import reduce
from typing import Callable, Protocol, Sequence

import numpy as np

from learners.exploration import epsilon_greedy_probs, epsilon_greedy_sample, epsilon_soft_probs, sample
from learners.networks import RecurrentNet, StackedStep
from twin.core import Decision

MODES = ("explore", "sample", "greedy")

# scores (rows, actions), epsilon, allowed mask or None -> probabilities (rows, actions)
PolicyHead = Callable[[np.ndarray, float, "np.ndarray | None"], np.ndarray]

softmax_head: PolicyHead = epsilon_soft_probs   # actor-critic: ε-soft over the actor's logits
greedy_head: PolicyHead = epsilon_greedy_probs  # Q-networks: ε-greedy over the Q-values


class Controller(Protocol):
    def initial_memory(self, slots: int) -> list[np.ndarray]: ...

    def reset(self, memory: list[np.ndarray], slot: int) -> None: ...

    def act(
        self,
        memory: list[np.ndarray],
        slots: Sequence[int],
        decisions: Sequence[Decision],
        mode: str,
        epsilon: float,
        rng: np.random.Generator,
    ) -> np.ndarray: ...


def _choose(scores: np.ndarray, head: PolicyHead, mode: str, epsilon: float,
            allowed: np.ndarray | None, rng: np.random.Generator) -> np.ndarray:
    if mode == "greedy":
        return (scores if allowed is None else np.where(allowed, scores, -np.inf)).argmax(-1)
    epsilon = epsilon if mode == "explore" else 0.0
    if head is greedy_head:
        return epsilon_greedy_sample(scores, epsilon, allowed, rng)
    return sample(head(scores.astype(np.float64), epsilon, allowed), rng)


def _remembers(mode: str, explore_with_history: bool) -> bool:
    """Whether acting in ``mode`` advances the memory (exploring without history keeps it at the start)."""
    return mode != "explore" or explore_with_history


def _busy_actions(decisions: Sequence[Decision]) -> np.ndarray:
    return np.array([d.macro for d in decisions], dtype=np.int64).reshape(len(decisions), -1)


class DecentralizedController:
    """Each agent acts on its own macro-observation history with its own network.

    ``initial_memory`` (called when a round of episodes starts) also takes a
    numpy snapshot of the networks, so acting always uses the latest weights.
    The agents' networks step together (:class:`StackedStep`) over every
    slot of the round; only ready agents' memories advance and only they choose.
    """

    def __init__(self, nets: Sequence[RecurrentNet], head: PolicyHead, explore_with_history: bool = True) -> None:
        self.nets = list(nets)
        self.head = head
        self.explore_with_history = explore_with_history
        widest = max(net.n_out for net in self.nets)
        self.valid = np.arange(widest)[None, :] < np.array([net.n_out for net in self.nets])[:, None]  # (G, widest)
        self.all_valid = bool(self.valid.all())

    def initial_memory(self, slots: int) -> list[np.ndarray]:
        self.step = StackedStep(self.nets)
        return [np.zeros((len(self.nets), slots, self.step.memory_size), np.float32)]

    def reset(self, memory: list[np.ndarray], slot: int) -> None:
        memory[0][:, slot] = 0.0

    def act(self, memory, slots, decisions, mode, epsilon, rng) -> np.ndarray:
        actions = _busy_actions(decisions)
        index = np.asarray(slots)
        ready = np.array([d.ready for d in decisions], dtype=bool).T          # (G, rows)
        x = np.zeros((len(self.nets), len(decisions), self.step.n_in), np.float32)
        for r, d in enumerate(decisions):
            for g, o in enumerate(d.obs):
                x[g, r, :len(o)] = o
        scores, new_memory = self.step(x, memory[0][:, index])
        agent, row = np.nonzero(ready)                                      # agent-major, as drawn before
        if _remembers(mode, self.explore_with_history):
            memory[0][agent, index[row]] = new_memory[agent, row]
        allowed = None if self.all_valid else self.valid[agent]
        actions[row, agent] = _choose(scores[agent, row], self.head, mode, epsilon, allowed, rng)
        return actions


def conditional_mask(ready: np.ndarray, macro: np.ndarray, n_actions: Sequence[int]) -> np.ndarray:
    """(rows, prod n_actions) bool: joint actions that keep every busy agent's running macro-action.

    ``ready`` (rows, n) and ``macro`` (rows, n); joint index order is
    ``np.ravel_multi_index`` (C order, agent 0 most significant).
    """
    rows = ready.shape[0]
    per_agent = []
    for i, size in enumerate(n_actions):
        m = np.zeros((rows, size), dtype=bool)
        m[ready[:, i]] = True
        busy = np.flatnonzero(~ready[:, i])
        m[busy, macro[busy, i]] = True
        shape = [rows] + [1] * len(n_actions)
        shape[1 + i] = size
        per_agent.append(m.reshape(shape))
    return reduce(np.logical_and, per_agent).reshape(rows, int(np.prod(n_actions)))


class CentralizedController:
    """One network over the joint macro-observation chooses the joint macro-action."""

    def __init__(self, net: RecurrentNet, n_actions: Sequence[int], head: PolicyHead,
                 explore_with_history: bool = True) -> None:
        self.net = net
        self.n_actions = tuple(n_actions)
        self.head = head
        self.explore_with_history = explore_with_history

    def initial_memory(self, slots: int) -> list[np.ndarray]:
        self.step = self.net.snapshot()
        return [self.net.initial_memory(slots)]

    def reset(self, memory: list[np.ndarray], slot: int) -> None:
        memory[0][slot] = 0.0

    def act(self, memory, slots, decisions, mode, epsilon, rng) -> np.ndarray:
        x = np.stack([np.concatenate(d.obs) for d in decisions]).astype(np.float32)
        index = np.asarray(slots)
        scores, new_memory = self.step(x, memory[0][index])
        if _remembers(mode, self.explore_with_history):
            memory[0][index] = new_memory
        ready = np.array([d.ready for d in decisions], dtype=bool)
        allowed = conditional_mask(ready, _busy_actions(decisions), self.n_actions)
        joint = _choose(scores, self.head, mode, epsilon, allowed, rng)
        return np.stack(np.unravel_index(joint, self.n_actions), axis=1).astype(np.int64)


class SlotSplitController:
    """Even environment slots act with one controller, odd slots with the other.

    Parallel-MacDec-DDRQN's two environments: one explored centrally, one
    decentrally.  Episodes remember their slot (``Episode.slot``), so the
    learner knows which behaviour policy produced them.
    """

    def __init__(self, even: Controller, odd: Controller) -> None:
        self.halves = (even, odd)

    def initial_memory(self, slots: int) -> list:
        return [half.initial_memory(slots) for half in self.halves]

    def reset(self, memory, slot: int) -> None:
        self.halves[slot % 2].reset(memory[slot % 2], slot)

    def act(self, memory, slots, decisions, mode, epsilon, rng) -> np.ndarray:
        actions = _busy_actions(decisions)
        for parity, half in enumerate(self.halves):
            rows = [r for r, s in enumerate(slots) if s % 2 == parity]
            if rows:
                actions[rows] = half.act(memory[parity], [slots[r] for r in rows], [decisions[r] for r in rows],
                                         mode, epsilon, rng)
        return actions
