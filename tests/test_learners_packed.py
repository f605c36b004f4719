"""Packed histories (the Q-learners' online pass): the padded run's values and gradients, padded steps ignored.

The padded :class:`NetGroup` run is the reference: packing only skips steps
past each row's length, so real outputs match it and gradients of a loss that
masks the padded steps match it up to the reassociated sums.
"""

import copy

import numpy as np
import pytest
import torch

from learners.gru import Packing
from learners.networks import NetGroup, RecurrentNet
from learners.value_based import Window, cert_rows, double_q_loss, stacked_rows
from tests.test_learners_q_batch import random_replay


def groups_and_batch():
    torch.manual_seed(0)
    nets = [RecurrentNet(n_in, n_out, [16, 16], 8) for n_in, n_out in [(5, 4), (7, 4), (5, 3)]]
    lengths = [torch.tensor([9, 3, 0, 7, 9]), torch.tensor([2, 8, 8, 1, 0]), torch.tensor([5, 9, 6, 0, 1])]
    inputs = [torch.randn(5, 9, 5), torch.randn(5, 8, 7), torch.randn(5, 9, 5)]
    for x, n in zip(inputs, lengths):
        x[torch.arange(x.shape[1]) >= n[:, None]] = 0.0
    return nets, inputs, lengths


def real(out, n):
    return torch.arange(out.shape[1]) < n[:, None]


def masked_loss_and_grads(nets, inputs, lengths, packed):
    for net in nets:
        net.zero_grad()
    outs = NetGroup(nets)(inputs, lengths if packed else None)
    weights = [torch.randn(o.shape, generator=torch.Generator().manual_seed(g)) for g, o in enumerate(outs)]
    loss = sum((o * w * real(o, n).unsqueeze(-1)).sum() for o, w, n in zip(outs, weights, lengths))
    loss.backward()
    return outs, loss.detach(), [p.grad.clone() for net in nets for p in net.parameters()]


def test_packing_orders_rows_longest_first_and_runs_the_most_rows_any_group_still_has():
    packing = Packing.of(torch.tensor([[2, 0, 3], [1, 1, 0]]), 3)
    assert packing.counts == (2, 2, 1)   # group 0 runs 2, 2, 1 rows; group 1 runs 2, 0, 0 (padded up to group 0)
    x = torch.arange(2 * 3 * 3, dtype=torch.float32).view(2, 3, 3, 1)
    packed = packing.pack(x)
    # step-major: step 0 of rows 2, 0 (group 0) / 0, 1 (group 1), then step 1, then step 2 of the longest
    assert packed[0, :, 0].tolist() == [6, 0, 7, 1, 8]
    assert packed[1, :, 0].tolist() == [9, 12, 10, 13, 11]
    back = packing.unpack(packed)
    ran = back != 0
    assert torch.equal(back[ran], x[ran]) and not bool(ran[0, 1].any())   # row 1 of group 0 never ran


def test_packing_rejects_lengths_beyond_the_padded_steps():
    with pytest.raises(ValueError, match="lengths between 0 and 3"):
        Packing.of(torch.tensor([[4, 1]]), 3)


def test_packed_group_matches_the_padded_run_on_real_steps_and_in_every_gradient():
    nets, inputs, lengths = groups_and_batch()
    padded_out, padded_loss, padded_grads = masked_loss_and_grads(nets, inputs, lengths, packed=False)
    packed_out, packed_loss, packed_grads = masked_loss_and_grads(nets, inputs, lengths, packed=True)
    for a, b, n in zip(padded_out, packed_out, lengths):
        assert a.shape == b.shape
        torch.testing.assert_close(b[real(b, n)], a[real(a, n)], rtol=0, atol=1e-6)
    torch.testing.assert_close(packed_loss, padded_loss, rtol=1e-6, atol=1e-6)
    for a, b in zip(padded_grads, packed_grads):
        torch.testing.assert_close(b, a, rtol=1e-5, atol=1e-6)


def test_padded_steps_never_influence_the_packed_loss_or_its_gradients():
    nets, inputs, lengths = groups_and_batch()
    _, clean_loss, clean_grads = masked_loss_and_grads(nets, inputs, lengths, packed=True)
    noisy = [x.clone() for x in inputs]
    for x, n in zip(noisy, lengths):
        pad = torch.arange(x.shape[1]) >= n[:, None]
        x[pad] = 1e3 * torch.randn(int(pad.sum()), x.shape[-1])
    _, noisy_loss, noisy_grads = masked_loss_and_grads(nets, noisy, lengths, packed=True)
    assert torch.equal(noisy_loss, clean_loss)
    assert all(torch.equal(a, b) for a, b in zip(clean_grads, noisy_grads))


def test_a_mac_dec_q_loss_on_packed_histories_equals_the_padded_one_with_its_gradients():
    replay, spec, agent = random_replay("warehouse-a", 3)
    episodes = list(replay.episodes)
    windows = [Window(0, int(ep.tick[-1]) - 1) for ep in episodes]
    stacks = [stacked_rows([cert_rows(ep, w, i, spec.gamma) for ep, w in zip(episodes, windows)])
              for i in range(spec.n_agents)]
    assert len({int(n) for s in stacks for n in s.history_lengths}) > 1   # unequal lengths: some steps are padded
    nets = agent.dec_q
    targets = [copy.deepcopy(net).requires_grad_(False) for net in nets]
    results = []
    for packed in (False, True):
        for net in nets:
            net.zero_grad()
        q = NetGroup(nets)([s.history for s in stacks], [s.history_lengths for s in stacks] if packed else None)
        with torch.no_grad():
            q_target = NetGroup(targets)([s.history for s in stacks])
        loss = sum(double_q_loss(q_i, t_i[:, 1:], s.batch, None, 0.3) for q_i, t_i, s in zip(q, q_target, stacks))
        loss.backward()
        results.append((loss.detach(), [p.grad.clone() for net in nets for p in net.parameters()]))
    (padded_loss, padded_grads), (packed_loss, packed_grads) = results
    torch.testing.assert_close(packed_loss, padded_loss, rtol=1e-6, atol=0)
    for a, b in zip(padded_grads, packed_grads):   # float32 sums reassociated: cancellations leave ~1e-7
        torch.testing.assert_close(b, a, rtol=1e-5, atol=1e-6)


def test_random_lengths_keep_matching():
    rng = np.random.default_rng(1)
    nets, inputs, _ = groups_and_batch()
    lengths = [torch.from_numpy(rng.integers(0, x.shape[1] + 1, size=x.shape[0])) for x in inputs]
    for x, n in zip(inputs, lengths):
        x[torch.arange(x.shape[1]) >= n[:, None]] = 0.0
    _, padded_loss, padded_grads = masked_loss_and_grads(nets, inputs, lengths, packed=False)
    _, packed_loss, packed_grads = masked_loss_and_grads(nets, inputs, lengths, packed=True)
    torch.testing.assert_close(packed_loss, padded_loss, rtol=1e-6, atol=1e-6)
    for a, b in zip(padded_grads, packed_grads):
        torch.testing.assert_close(b, a, rtol=1e-5, atol=1e-6)
