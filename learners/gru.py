"""The GRU over whole sequences that training runs: a stack of GRUs, one step loop, a hand-written backward.

The learners' recurrent layers are small (32–64 units, a few to a few dozen
rows, ≈ 100 decision points), so on CPU torch's GRU costs almost only its
per-time-step operator and autograd overhead, twice over backward.  Here the
``G`` GRUs of a group of networks (one per agent) run side by side as stacked
weights (batched matmuls, no block-diagonal padding): the input projections of
all steps are one matmul (differentiated by autograd as usual); the recurrence
is six tensor operations a step, outside autograd; backward through time is
one compiled (numba) step and one batched matmul a step, from the gates the
forward kept.  It computes torch's GRU equations

    r = σ(W_ir x + b_ir + W_hr h + b_hr)
    z = σ(W_iz x + b_iz + W_hz h + b_hz)
    n = tanh(W_in x + b_in + r ⊙ (W_hn h + b_hn))
    h' = (1 − z) ⊙ n + z ⊙ h

so its results equal ``nn.GRU``'s up to floating-point rounding.
"""

from __future__ import annotations

from typing import Sequence

import numpy as np
import torch
from numba import njit
from torch import nn


@njit(cache=True)
def _step_backward(live, dout, mm, carry, rz, n, gh, prev, dgi, dgh):
    """One step back for every (group, row): ``dh = dout + mm + carry``, with ``mm`` the next step's
    ``dgh @ W_hh`` and ``carry`` its ``dh ⊙ z``; writes the gate gradients ``dgi`` (input side),
    ``dgh`` (hidden side) and this step's ``carry``, from the step's gates ``rz``, ``n`` and hidden
    projections ``gh`` (``W_h h + b_h``).
    Groups not ``live`` (no gradient reaches them) are skipped: their gradients stay zero."""
    G, B, H = dout.shape
    for g in range(G):
        if not live[g]:
            continue
        for b in range(B):
            for k in range(H):
                dh = dout[g, b, k] + mm[g, b, k] + carry[g, b, k]
                r, z, nk, hn = rz[g, b, k], rz[g, b, H + k], n[g, b, k], gh[g, b, 2 * H + k]
                dn = dh * (1.0 - z) * (1.0 - nk * nk)
                dz = dh * (prev[g, b, k] - nk) * z * (1.0 - z)
                dr = dn * hn * r * (1.0 - r)
                dgi[g, b, k], dgi[g, b, H + k], dgi[g, b, 2 * H + k] = dr, dz, dn
                dgh[g, b, k], dgh[g, b, H + k], dgh[g, b, 2 * H + k] = dr, dz, dn * r
                carry[g, b, k] = dh * z


def _recur(gi: torch.Tensor, w_hh: torch.Tensor, b_hh: torch.Tensor, h0: torch.Tensor,
           keep_gates: bool) -> tuple[torch.Tensor, tuple[torch.Tensor, ...]]:
    """The forward steps: every hidden state (L + 1, G, B, H), ``h0`` first, and the gates backward needs.

    Every step writes into buffers allocated once (without ``keep_gates`` the
    gates share one step's scratch), through views taken once: at these sizes
    a step's cost is mostly per-operator overhead.
    """
    L, G, B, H3 = gi.shape
    H = H3 // 3
    w_t = w_hh.transpose(1, 2).contiguous()
    bias = b_hh.unsqueeze(1)
    hs = gi.new_empty(L + 1, G, B, H)
    hs[0] = h0
    kept = L if keep_gates else 1
    ghs, rzs, ns = gi.new_empty(kept, G, B, H3), gi.new_empty(kept, G, B, 2 * H), gi.new_empty(kept, G, B, H)
    h = hs.unbind(0)
    gi_rz, gi_n = gi[..., :2 * H].unbind(0), gi[..., 2 * H:].unbind(0)
    gh, gh_rz, gh_n = ghs.unbind(0), ghs[..., :2 * H].unbind(0), ghs[..., 2 * H:].unbind(0)
    rz, r, z, n = rzs.unbind(0), rzs[..., :H].unbind(0), rzs[..., H:].unbind(0), ns.unbind(0)
    for t in range(L):
        s = t if keep_gates else 0
        torch.baddbmm(bias, h[t], w_t, out=gh[s])
        torch.add(gi_rz[t], gh_rz[s], out=rz[s]).sigmoid_()
        torch.addcmul(gi_n[t], r[s], gh_n[s], out=n[s]).tanh_()
        torch.lerp(n[s], h[t], z[s], out=h[t + 1])      # (1 - z) n + z h
    return hs, (rzs, ns, ghs) if keep_gates else ()


class _Recurrence(torch.autograd.Function):
    """The recurrent part of stacked GRUs, given every step's input gates ``gi`` (L, G, B, 3H)."""

    @staticmethod
    def forward(ctx, gi: torch.Tensor, w_hh: torch.Tensor, b_hh: torch.Tensor, h0: torch.Tensor) -> torch.Tensor:
        out, gates = _recur(gi, w_hh, b_hh, h0, keep_gates=True)
        ctx.arrays = (w_hh.contiguous(), out.numpy(), *(g.numpy() for g in gates))
        return out[1:]

    @staticmethod
    def backward(ctx, dout: torch.Tensor):
        w_hh, out, rz, n, gh = ctx.arrays
        L1, G, B, H = out.shape
        L = L1 - 1
        dout_np = dout.numpy()                              # (L, G, B, H), strided as it comes
        live = dout_np.any(axis=(0, 2, 3))                  # e.g. target networks run in the same group
        # laid out as their consumers read them, so that no gradient is copied to another layout:
        # dgi as ``gi`` was computed (G, B, L, 3H), dgh as the weight gradient sums it (G, L, B, 3H)
        dgi, dgh = np.zeros((G, B, L, 3 * H), np.float32), np.zeros((G, L, B, 3 * H), np.float32)
        mm, carry = np.zeros((G, B, H), np.float32), np.zeros((G, B, H), np.float32)
        mm_t, dgh_t = torch.from_numpy(mm), torch.from_numpy(dgh)
        for t in range(L - 1, -1, -1):
            _step_backward(live, dout_np[t], mm, carry, rz[t], n[t], gh[t], out[t], dgi[:, :, t], dgh[:, t])
            torch.bmm(dgh_t[:, t], w_hh, out=mm_t)
        flat = dgh_t.view(G, L * B, 3 * H)
        prev = torch.from_numpy(out[:-1]).transpose(0, 1).reshape(G, L * B, H)
        return (torch.from_numpy(dgi).permute(2, 0, 1, 3), torch.bmm(flat.transpose(1, 2), prev), flat.sum(1),
                torch.from_numpy(mm + carry))


def stacked_gru(x: torch.Tensor, grus: Sequence[nn.GRU], h0: torch.Tensor | None = None) -> torch.Tensor:
    """``x`` (G, B, L, n_in) through one-layer GRU ``grus[g]`` for group ``g`` → (G, B, L, H), from ``h0`` or zeros.

    Differentiable in the inputs, every GRU's parameters and ``h0``.
    """
    G, B, L, n_in = x.shape
    H = grus[0].hidden_size
    if any(g.hidden_size != H or g.input_size != n_in or g.num_layers != 1 or not g.batch_first for g in grus):
        raise ValueError("stacked GRUs need one batch-first layer each and equal input and hidden sizes")
    w_ih = torch.stack([g.weight_ih_l0 for g in grus])
    b_ih = torch.stack([g.bias_ih_l0 for g in grus])
    gi = torch.baddbmm(b_ih.unsqueeze(1), x.reshape(G, B * L, n_in), w_ih.transpose(1, 2))
    gi = gi.view(G, B, L, 3 * H).permute(2, 0, 1, 3)   # time-major: every step's gates contiguous
    if h0 is None:
        h0 = x.new_zeros(G, B, H)
    w_hh = torch.stack([g.weight_hh_l0 for g in grus])
    b_hh = torch.stack([g.bias_hh_l0 for g in grus])
    if torch.is_grad_enabled() and any(t.requires_grad for t in (gi, w_hh, b_hh, h0)):
        out = _Recurrence.apply(gi, w_hh, b_hh, h0)
    else:  # targets, advantages: no autograd, no gates kept
        out = _recur(gi, w_hh, b_hh, h0, keep_gates=False)[0][1:]
    return out.permute(1, 2, 0, 3)
