"""Agents' networks run together (NetGroup) give each network's own outputs and gradients."""

import pytest
import torch

from learners.networks import FeedForwardNet, NetGroup, RecurrentNet


def _grads(nets):
    return [p.grad.clone() for n in nets for p in n.parameters()]


@pytest.mark.parametrize("kind", ["recurrent", "feed-forward"])
def test_a_group_equals_its_networks_run_one_by_one(kind):
    torch.manual_seed(0)
    if kind == "recurrent":   # different input and output widths, sequences of different lengths
        nets = [RecurrentNet(7, 5, [16, 8], 12), RecurrentNet(9, 3, [16, 8], 12), RecurrentNet(9, 4, [16, 8], 12)]
        inputs = [torch.randn(3, 6, 7), torch.randn(3, 11, 9), torch.randn(3, 1, 9)]
    else:
        nets = [FeedForwardNet(6, 1), FeedForwardNet(6, 1)]
        shared = torch.randn(4, 5, 6)
        inputs = [shared, shared]
    weights = [torch.randn(n(x).shape) for n, x in zip(nets, inputs)]

    alone = [n(x) for n, x in zip(nets, inputs)]
    sum((o * w).sum() for o, w in zip(alone, weights)).backward()
    expected_grads = _grads(nets)
    for n in nets:
        n.zero_grad()

    together = NetGroup(nets)(inputs)
    sum((o * w).sum() for o, w in zip(together, weights)).backward()
    for a, b in zip(alone, together):
        assert a.shape == b.shape
        assert torch.allclose(a, b, atol=1e-5)
    for a, b in zip(expected_grads, _grads(nets)):
        assert torch.allclose(a, b, atol=1e-4)


def test_a_group_needs_one_kind_of_network():
    with pytest.raises(ValueError, match="one kind"):
        NetGroup([RecurrentNet(3, 2), FeedForwardNet(3, 2)])
