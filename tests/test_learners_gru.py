"""The stacked GRU (numba backward) gives torch's GRU outputs and gradients."""

import pytest
import torch
from torch import nn

from learners.gru import stacked_gru


def _grads(tensors):
    return [t.grad.clone() for t in tensors]


@pytest.mark.parametrize("groups,batch,length,memory", [(3, 4, 17, False), (1, 2, 5, True), (2, 1, 1, False)])
def test_stacked_gru_equals_torch_gru(groups, batch, length, memory):
    torch.manual_seed(groups * 100 + length)
    grus = [nn.GRU(7, 6, batch_first=True) for _ in range(groups)]
    x = torch.randn(groups, batch, length, 7, requires_grad=True)
    h0 = torch.randn(groups, batch, 6, requires_grad=True) if memory else None
    weight = torch.randn(groups, batch, length, 6)
    leaves = [x] + ([h0] if memory else []) + [p for g in grus for p in g.parameters()]

    expected = torch.stack([g(x[i], None if h0 is None else h0[i].unsqueeze(0))[0] for i, g in enumerate(grus)])
    (expected * weight).sum().backward()
    expected_grads = _grads(leaves)
    for t in leaves:
        t.grad = None

    out = stacked_gru(x, grus, h0)
    (out * weight).sum().backward()
    assert out.shape == expected.shape
    assert torch.allclose(out, expected, atol=1e-6)
    for a, b in zip(expected_grads, _grads(leaves)):
        assert torch.allclose(a, b, atol=1e-5)


def test_without_autograd_it_gives_the_same_outputs():
    torch.manual_seed(1)
    grus = [nn.GRU(4, 5, batch_first=True) for _ in range(2)]
    x = torch.randn(2, 3, 9, 4)
    with_grad = stacked_gru(x, grus)
    with torch.no_grad():
        assert torch.equal(stacked_gru(x, grus), with_grad.detach())


def test_stacked_grus_must_match():
    with pytest.raises(ValueError, match="equal input and hidden sizes"):
        stacked_gru(torch.zeros(2, 1, 3, 4), [nn.GRU(4, 5, batch_first=True), nn.GRU(4, 6, batch_first=True)])


def test_gradients_do_not_depend_on_the_layout_they_arrive_in():
    """Backward reads the incoming gradient as it is strided (batch-major, time-major, broadcast), copying nothing."""
    torch.manual_seed(2)
    grus = [nn.GRU(4, 5, batch_first=True) for _ in range(3)]
    x = torch.randn(3, 6, 8, 4, requires_grad=True)
    weight = torch.randn(3, 6, 8, 5)
    leaves = [x] + [p for g in grus for p in g.parameters()]

    def grads(loss_of) -> list[torch.Tensor]:
        for t in leaves:
            t.grad = None
        loss_of(stacked_gru(x, grus)).backward()
        return _grads(leaves)

    batch_major = grads(lambda out: (out * weight).sum())
    time_major = grads(lambda out: (out.transpose(1, 2).contiguous() * weight.transpose(1, 2)).sum())
    assert all(torch.equal(a, b) for a, b in zip(batch_major, time_major))
    broadcast = grads(lambda out: out.sum())                 # a stride-0 gradient
    ones = grads(lambda out: (out * torch.ones_like(out)).sum())
    assert all(torch.equal(a, b) for a, b in zip(broadcast, ones))
