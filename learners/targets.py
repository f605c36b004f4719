"""TD targets over squeezed macro-level transitions, and target-network updates.

Transition ``j`` of a padded batch row has reward ``r_j`` (already discounted
within its macro-action by the core) and discount ``d_j = gamma**tau_j``, its
duration in ticks; ``v_j`` is the target network's value of the history it
ends in, zeroed when that is the task's terminal state.  Then

* one-step:  ``G_j = r_j + d_j v_j``  (the thesis's ``y = r^c + gamma^tau V^-(h')``),
* n-step:    ``G_j = r_j + d_j r_{j+1} + … + (d_j … d_{j+n-1}) v_{j+n-1}``,
  cut at the end of the episode (where it bootstraps with the last ``v``),
* TD(λ):     ``G_j = r_j + d_j ((1-λ) v_j + λ G_{j+1})``, ``G_last = r + d v``.

These are the reference implementation's ``n_step_TD`` / ``TD_lambda`` targets
(``n_step`` of 0 or 1 both mean one-step).
"""

from __future__ import annotations

import torch
from torch import nn


def _shift_left(x: torch.Tensor) -> torch.Tensor:
    return torch.cat([x[:, 1:], torch.zeros_like(x[:, :1])], dim=1)


def n_step_returns(
    reward: torch.Tensor, discount: torch.Tensor, next_value: torch.Tensor, mask: torch.Tensor, n_step: int
) -> torch.Tensor:
    """(batch, length) n-step returns; ``mask`` marks real transitions (rows are left-aligned)."""
    has_next = _shift_left(mask.to(torch.bool)) & mask.to(torch.bool)
    one_step = reward + discount * next_value
    returns = one_step
    for _ in range(max(n_step, 1) - 1):
        returns = torch.where(has_next, reward + discount * _shift_left(returns), one_step)
    return returns * mask


def lambda_returns(
    reward: torch.Tensor, discount: torch.Tensor, next_value: torch.Tensor, mask: torch.Tensor, lam: float
) -> torch.Tensor:
    """(batch, length) TD(λ) returns, computed backwards through each row."""
    mask_b = mask.to(torch.bool)
    has_next = _shift_left(mask_b) & mask_b
    returns = torch.zeros_like(reward)
    following = torch.zeros_like(reward[:, 0])
    for j in range(reward.shape[1] - 1, -1, -1):
        blended = torch.where(has_next[:, j], (1 - lam) * next_value[:, j] + lam * following, next_value[:, j])
        following = reward[:, j] + discount[:, j] * blended
        returns[:, j] = following
    return returns * mask


def td_targets(
    reward: torch.Tensor,
    discount: torch.Tensor,
    next_value: torch.Tensor,
    mask: torch.Tensor,
    n_step: int = 1,
    td_lambda: float = 0.0,
) -> torch.Tensor:
    """TD(λ) returns when ``td_lambda`` > 0, otherwise n-step returns."""
    if td_lambda > 0.0:
        return lambda_returns(reward, discount, next_value, mask, td_lambda)
    return n_step_returns(reward, discount, next_value, mask, n_step)


def hard_update(target: nn.Module, source: nn.Module) -> None:
    """Copy ``source``'s parameters into ``target`` (the thesis's ``w^- <- w``)."""
    target.load_state_dict(source.state_dict())


def soft_update(target: nn.Module, source: nn.Module, tau: float) -> None:
    """Polyak averaging ``w^- <- (1-tau) w^- + tau w``."""
    with torch.no_grad():
        for t, s in zip(target.parameters(), source.parameters()):
            t.mul_(1.0 - tau).add_(s, alpha=tau)


def crossed(before: int, after: int, every: int) -> bool:
    """Whether a counter moving from ``before`` to ``after`` passed a multiple of ``every``."""
    return every > 0 and after // every > before // every
