"""Exploration: linearly decaying ε, ε-soft policies (actor-critic), ε-greedy (Q-learning).

Action distributions are computed as probability rows and drawn with a numpy
``Generator`` owned by the runner, so a run's sampling is one reproducible
stream that a checkpoint can save and restore.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import torch

IMPOSSIBLE = -1e9  # log-probability of an action that cannot be taken


@dataclass(frozen=True)
class LinearSchedule:
    """``start`` at episode 0, moving linearly to ``end`` at episode ``decay_episodes``, then flat."""

    start: float
    end: float
    decay_episodes: int

    def __call__(self, episode: int) -> float:
        if self.decay_episodes <= 0:
            return self.end
        fraction = min(episode / self.decay_episodes, 1.0)
        return self.start + fraction * (self.end - self.start)


def epsilon_soft_log_probs(logits: torch.Tensor, epsilon: float, allowed: torch.Tensor | None = None) -> torch.Tensor:
    """log of (1-ε)·softmax(logits) + ε·uniform, both over the allowed actions (last axis).

    This is the behaviour policy the thesis explores with (a linearly decaying
    ε-soft policy, after COMA); its log-probabilities are also what the policy
    gradient differentiates, as in the reference implementation.  Disallowed
    actions get the finite log-probability ``IMPOSSIBLE`` (probability 0 in
    float32), which keeps every gradient finite.
    """
    if allowed is not None:
        logits = logits.masked_fill(~allowed, IMPOSSIBLE)
    log_pi = torch.log_softmax(logits, dim=-1)
    if epsilon <= 0.0:
        return log_pi
    if allowed is None:
        log_uniform = torch.full_like(log_pi, -float(np.log(logits.shape[-1])))
    else:
        log_uniform = -torch.log(allowed.sum(-1, keepdim=True).to(log_pi.dtype)).expand_as(log_pi)
        log_uniform = log_uniform.masked_fill(~allowed, IMPOSSIBLE)
    keep = float(np.log1p(-epsilon)) if epsilon < 1.0 else IMPOSSIBLE
    return torch.logaddexp(log_pi + keep, log_uniform + float(np.log(epsilon)))


def epsilon_soft_probs(logits: np.ndarray, epsilon: float, allowed: np.ndarray | None = None) -> np.ndarray:
    """Acting-side twin of :func:`epsilon_soft_log_probs` (numpy, probabilities)."""
    if allowed is not None:
        logits = np.where(allowed, logits, -np.inf)
    z = np.exp(logits - logits.max(-1, keepdims=True))
    pi = z / z.sum(-1, keepdims=True)
    if epsilon <= 0.0:
        return pi
    uniform = np.full_like(pi, 1.0 / pi.shape[-1]) if allowed is None else allowed / allowed.sum(-1, keepdims=True)
    return (1.0 - epsilon) * pi + epsilon * uniform


def epsilon_greedy_probs(q: np.ndarray, epsilon: float, allowed: np.ndarray | None = None) -> np.ndarray:
    """(1-ε) on the greedy action, ε spread uniformly over the allowed actions."""
    if allowed is not None:
        q = np.where(allowed, q, -np.inf)
    greedy = np.zeros_like(q, dtype=np.float64)
    greedy[np.arange(len(q)), q.argmax(-1)] = 1.0
    uniform = np.full_like(greedy, 1.0 / q.shape[-1]) if allowed is None else allowed / allowed.sum(-1, keepdims=True)
    return (1.0 - epsilon) * greedy + epsilon * uniform


def epsilon_greedy_sample(q: np.ndarray, epsilon: float, allowed: np.ndarray | None,
                          rng: np.random.Generator) -> np.ndarray:
    """``sample(epsilon_greedy_probs(q, epsilon, allowed), rng)``, the same draws bit for bit, without the arrays.

    Acting in one environment draws for one to three agents at every decision point, where the two functions'
    dozen numpy calls on rows of a few actions cost ≈ 20 µs; here each row's probabilities and their running sum
    are the same double-precision operations in the same order, done on Python floats.
    """
    rows, n = q.shape
    if allowed is not None:
        q = np.where(allowed, q, -np.inf)
    greedy = q.argmax(-1).tolist()
    allowed_rows = [[True] * n] * rows if allowed is None else allowed.tolist()
    draws = rng.random(rows).tolist()
    keep = 1.0 - epsilon
    choices = []
    for best, ok, draw in zip(greedy, allowed_rows, draws):
        uniform = 1.0 / sum(ok)
        total, cumulative = 0.0, []
        for a in range(n):
            total += keep * (1.0 if a == best else 0.0) + epsilon * (uniform if ok[a] else 0.0)
            cumulative.append(total)
        u = draw * total
        choices.append(min(sum(c <= u for c in cumulative), n - 1))
    return np.array(choices, dtype=np.int64)


def sample(probs: np.ndarray, rng: np.random.Generator) -> np.ndarray:
    """One draw per row of a (rows, actions) probability array (inverse-CDF, one uniform per row)."""
    cumulative = np.cumsum(probs, axis=-1)
    u = rng.random(probs.shape[0]) * cumulative[:, -1]
    choice = (cumulative <= u[:, None]).sum(-1)
    return np.minimum(choice, probs.shape[-1] - 1)
