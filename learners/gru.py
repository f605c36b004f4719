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

Padded batches of sequences of unequal lengths can run packed instead
(:class:`Packing`, :func:`packed_gru`), as torch's packed sequences do: rows
longest first, each step computing only the rows still running, so padded
steps cost nothing.  Their real steps equal the padded run's up to rounding
(sums reassociated); their padded steps are not computed at all.
"""

from __future__ import annotations

from dataclasses import dataclass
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
    Groups not ``live`` (no gradient reaches them) are skipped: their gradients stay zero.
    Rows past ``mm``'s (packed: rows that did not run the next step) take ``mm`` and ``carry`` as zero."""
    G, B, H = dout.shape
    ran_next = mm.shape[1]
    for g in range(G):
        if not live[g]:
            continue
        for b in range(B):
            later = b < ran_next
            for k in range(H):
                dh = dout[g, b, k]
                if later:
                    dh = dh + mm[g, b, k] + carry[g, b, k]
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


@dataclass(frozen=True)
class Packing:
    """Where the real steps of ``G`` groups of ``B`` padded sequences (``L`` steps) go when they run packed.

    Each group's rows are ordered longest first; step ``t`` runs the first
    ``counts[t]`` rows of every group — the most rows any group still has
    running (one batched matmul serves all groups).  Packed positions are
    step-major: step 0's rows, then step 1's, …; ``index`` (G * N,) gives each
    one's flat position ``(g * B + b) * L + t`` in the padded (G, B, L) layout.
    """

    counts: tuple[int, ...]
    index: torch.Tensor
    groups: int
    rows: int
    steps: int

    @classmethod
    def of(cls, lengths: torch.Tensor, steps: int) -> "Packing":
        """``lengths`` (G, B): each row's real steps, at most ``steps``."""
        if lengths.dim() != 2 or bool((lengths < 0).any()) or bool((lengths > steps).any()):
            raise ValueError(f"packing needs (groups, rows) lengths between 0 and {steps}, got {tuple(lengths.shape)} "
                             f"with values {lengths.min().item() if lengths.numel() else None}…"
                             f"{lengths.max().item() if lengths.numel() else None}")
        longest_first, order = lengths.sort(dim=1, descending=True, stable=True)
        running = (longest_first.unsqueeze(-1) > torch.arange(steps)).sum(1).amax(0)   # (steps,), non-increasing
        running = running[running > 0]
        starts = torch.cumsum(running, 0) - running
        total = int(running.sum())
        step = torch.repeat_interleave(torch.arange(len(running)), running)
        row = torch.arange(total) - torch.repeat_interleave(starts, running)
        G, B = lengths.shape
        group = torch.arange(G).unsqueeze(1) * B
        index = ((group + order[:, row]) * steps + step).reshape(-1)
        return cls(tuple(running.tolist()), index, G, B, steps)

    def pack(self, x: torch.Tensor) -> torch.Tensor:
        """(G, B, L, F) padded → (G, N, F) packed."""
        F = x.shape[-1]
        return x.reshape(-1, F).index_select(0, self.index).view(self.groups, -1, F)

    def unpack(self, y: torch.Tensor) -> torch.Tensor:
        """(G, N, F) packed → (G, B, L, F) padded, zero where a row has no step."""
        F = y.shape[-1]
        padded = y.new_zeros(self.groups * self.rows * self.steps, F)
        return padded.index_copy(0, self.index, y.reshape(-1, F)).view(self.groups, self.rows, self.steps, F)


def _packed_recur(gi: torch.Tensor, w_hh: torch.Tensor, b_hh: torch.Tensor, counts: Sequence[int],
                  keep_gates: bool) -> tuple[torch.Tensor, list[tuple[torch.Tensor, ...]]]:
    """The forward steps on packed input gates ``gi`` (G, N, 3H) from zero memory: the hidden states
    (G, N, H), packed, and (``keep_gates``) each step's gates ``rz``, ``n`` and hidden projection ``gh``."""
    G, N, H3 = gi.shape
    H = H3 // 3
    w_t = w_hh.transpose(1, 2).contiguous()
    bias = b_hh.unsqueeze(1)
    out = gi.new_empty(G, N, H)
    # every step's views taken at once (per-step slicing would cost about as much as a step's arithmetic);
    # ``split_with_sizes``, not ``Tensor.split``: the same views without the latter's Python-level dispatch
    # (≈ 10 µs a call here, twice a step)
    gi_rz, gi_n = gi[..., :2 * H].split_with_sizes(counts, 1), gi[..., 2 * H:].split_with_sizes(counts, 1)
    h_out = out.split_with_sizes(counts, 1)
    gates = []
    h = gi.new_zeros(G, counts[0] if counts else 0, H)
    for t, rows in enumerate(counts):
        if h.shape[1] != rows:
            h = h[:, :rows]
        gh = torch.baddbmm(bias, h, w_t)
        gh_rz, gh_n = gh.split_with_sizes((2 * H, H), -1)
        rz = torch.add(gi_rz[t], gh_rz).sigmoid_()
        r, z = rz.split_with_sizes((H, H), -1)
        n = torch.addcmul(gi_n[t], r, gh_n).tanh_()
        h = torch.lerp(n, h, z, out=h_out[t])      # (1 - z) n + z h
        if keep_gates:
            gates.append((rz, n, gh))
    return out, gates


class _PackedRecurrence(torch.autograd.Function):
    """The recurrent part of stacked GRUs over packed input gates ``gi`` (G, N, 3H), from zero memory."""

    @staticmethod
    def forward(ctx, gi: torch.Tensor, w_hh: torch.Tensor, b_hh: torch.Tensor, counts: tuple[int, ...]) -> torch.Tensor:
        out, gates = _packed_recur(gi, w_hh, b_hh, counts, keep_gates=True)
        ctx.counts, ctx.gates = counts, [tuple(g.numpy() for g in step) for step in gates]
        ctx.save_for_backward(w_hh, out)
        return out

    @staticmethod
    def backward(ctx, dout: torch.Tensor):
        w_hh, out = ctx.saved_tensors
        w_hh = w_hh.contiguous()
        counts = ctx.counts
        G, N, H = out.shape
        dout_np, out_np = dout.numpy(), out.numpy()
        live = dout_np.any(axis=(1, 2))
        dgi, dgh = np.zeros((G, N, 3 * H), np.float32), np.zeros((G, N, 3 * H), np.float32)
        carry = np.zeros((G, counts[0] if counts else 0, H), np.float32)
        starts = np.cumsum((0, *counts))
        mm = np.zeros((G, 0, H), np.float32)          # the step after the last: nothing comes back
        dgh_t = torch.from_numpy(dgh)
        # each step's previous hidden state: zero memory first, then the previous step's rows that ran this one
        prev = [np.zeros((G, counts[0], H), np.float32)] if counts else []
        prev += [out_np[:, starts[t - 1]:starts[t - 1] + counts[t]] for t in range(1, len(counts))]
        for t in range(len(counts) - 1, -1, -1):
            s = slice(starts[t], starts[t + 1])
            rz, n, gh = ctx.gates[t]
            _step_backward(live, dout_np[:, s], mm, carry, rz, n, gh, prev[t], dgi[:, s], dgh[:, s])
            mm = torch.bmm(dgh_t[:, s], w_hh).numpy()
        prev_packed = torch.from_numpy(np.concatenate(prev, axis=1)) if prev else out.new_zeros(G, 0, H)
        return torch.from_numpy(dgi), torch.bmm(dgh_t.transpose(1, 2), prev_packed), dgh_t.sum(1), None


def packed_gru(x: torch.Tensor, grus: Sequence[nn.GRU], packing: Packing) -> torch.Tensor:
    """Packed ``x`` (G, N, n_in) (see :class:`Packing`) through GRU ``grus[g]`` for group ``g``, every row from
    zero memory → packed (G, N, H).  Differentiable in the inputs and every GRU's parameters."""
    G, N, n_in = x.shape
    H = grus[0].hidden_size
    if any(g.hidden_size != H or g.input_size != n_in or g.num_layers != 1 or not g.batch_first for g in grus):
        raise ValueError("stacked GRUs need one batch-first layer each and equal input and hidden sizes")
    w_ih = torch.stack([g.weight_ih_l0 for g in grus])
    b_ih = torch.stack([g.bias_ih_l0 for g in grus])
    gi = torch.baddbmm(b_ih.unsqueeze(1), x, w_ih.transpose(1, 2))
    w_hh = torch.stack([g.weight_hh_l0 for g in grus])
    b_hh = torch.stack([g.bias_hh_l0 for g in grus])
    if torch.is_grad_enabled() and any(t.requires_grad for t in (gi, w_hh, b_hh)):
        return _PackedRecurrence.apply(gi, w_hh, b_hh, packing.counts)
    return _packed_recur(gi, w_hh, b_hh, packing.counts, keep_gates=False)[0]
