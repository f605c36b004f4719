"""The networks of the thesis (Table "Number of neurons on each layer").

Every actor, critic and Q-network is FC–FC–GRU–FC–FC with Leaky-ReLU between
layers: two fully connected layers of ``mlp[0]`` units, a GRU of ``gru``
units, a fully connected layer of ``mlp[1]`` units and a linear output layer.
The state critics of Mac-IAICC / Naive Mac-IACC see the global state, which
needs no memory, so there the GRU is replaced by a fully connected layer of
the same width.  Weights are Xavier-uniform with the Leaky-ReLU gain and biases
start at zero, as in the reference implementation.
"""

from __future__ import annotations

import math
from typing import Sequence

import numpy as np
import torch
import torch.nn.functional as F
from torch import nn

from learners.gru import Packing, packed_gru, stacked_gru


def _linear(n_in: int, n_out: int, activation: str = "leaky_relu") -> nn.Linear:
    layer = nn.Linear(n_in, n_out)
    nn.init.xavier_uniform_(layer.weight, gain=nn.init.calculate_gain(activation))
    nn.init.zeros_(layer.bias)
    return layer


class RecurrentNet(nn.Module):
    """FC–FC–GRU–FC–FC over a sequence of inputs (a macro-observation history).

    ``forward`` runs whole padded sequences for training.  Acting advances the
    memory by one input per row at a time; ``snapshot`` returns that step as a
    numpy function of the current weights (small batches run far faster in numpy).
    """

    def __init__(self, n_in: int, n_out: int, mlp: Sequence[int] = (32, 32), gru: int = 32) -> None:
        super().__init__()
        self.n_in, self.n_out, self.memory_size = n_in, n_out, gru
        self.fc1 = _linear(n_in, mlp[0])
        self.fc2 = _linear(mlp[0], mlp[0])
        self.gru = nn.GRU(mlp[0], gru, batch_first=True)
        self.fc3 = _linear(gru, mlp[1])
        self.out = _linear(mlp[1], n_out, "linear")

    def forward(self, x: torch.Tensor, memory: torch.Tensor | None = None) -> torch.Tensor:
        """``x``: (batch, length, n_in) → outputs (batch, length, n_out), from ``memory`` (batch, gru) or an empty one."""
        x = F.leaky_relu(self.fc2(F.leaky_relu(self.fc1(x))))
        x = stacked_gru(x.unsqueeze(0), [self.gru], None if memory is None else memory.unsqueeze(0))[0]
        return self.out(F.leaky_relu(self.fc3(x)))

    def initial_memory(self, rows: int) -> np.ndarray:
        return np.zeros((rows, self.memory_size), np.float32)

    def snapshot(self) -> "RecurrentStep":
        """The one-step recurrence on a numpy copy of the current weights."""
        return RecurrentStep(self)


def _leaky_relu(x: np.ndarray) -> np.ndarray:
    return np.maximum(x, 0.01 * x)


def _sigmoid(x: np.ndarray) -> np.ndarray:
    return 0.5 * (1.0 + np.tanh(0.5 * x))


def _forward(step: "RecurrentStep | StackedStep", x: np.ndarray, memory: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """FC–FC–GRU–FC–FC in numpy on a step's weights; leading axes (a stack of networks) broadcast."""
    for w, b in step.layers:
        x = _leaky_relu(x @ w + b)
    gi = x @ step.w_ih + step.b_ih
    gh = memory @ step.w_hh + step.b_hh
    H = step.memory_size
    rz = _sigmoid(gi[..., :2 * H] + gh[..., :2 * H])
    r, z = rz[..., :H], rz[..., H:]
    n = np.tanh(gi[..., 2 * H:] + r * gh[..., 2 * H:])
    memory = (1.0 - z) * n + z * memory
    (w3, b3), (w4, b4) = step.head
    return _leaky_relu(memory @ w3 + b3) @ w4 + b4, memory


class RecurrentStep:
    """``RecurrentNet.step`` in numpy, on a frozen copy of the network's weights."""

    def __init__(self, net: RecurrentNet) -> None:
        def weights(layer: nn.Linear) -> tuple[np.ndarray, np.ndarray]:
            return layer.weight.detach().numpy().T.copy(), layer.bias.detach().numpy().copy()

        self.layers = [weights(net.fc1), weights(net.fc2)]
        self.head = [weights(net.fc3), weights(net.out)]
        g = net.gru
        self.w_ih = g.weight_ih_l0.detach().numpy().T.copy()
        self.w_hh = g.weight_hh_l0.detach().numpy().T.copy()
        self.b_ih = g.bias_ih_l0.detach().numpy().copy()
        self.b_hh = g.bias_hh_l0.detach().numpy().copy()
        self.memory_size = net.memory_size

    def __call__(self, x: np.ndarray, memory: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        return _forward(self, x, memory)


class StackedStep:
    """:class:`RecurrentStep` of several networks of one layout at once: one batched matmul per layer.

    Acting for several agents costs mostly numpy's per-call overhead, so the
    agents' steps run stacked along a first axis (narrower inputs and outputs
    zero-padded to the widest), which gives each network's own results.
    """

    def __init__(self, nets: Sequence[RecurrentNet]) -> None:
        steps = [RecurrentStep(n) for n in nets]
        if len({s.memory_size for s in steps}) != 1:
            raise ValueError("stacked networks need one memory size")
        self.memory_size = steps[0].memory_size
        self.layers = [_stack_layer([s.layers[k] for s in steps]) for k in range(2)]
        self.head = [_stack_layer([s.head[k] for s in steps]) for k in range(2)]
        self.w_ih = np.stack([s.w_ih for s in steps])
        self.w_hh = np.stack([s.w_hh for s in steps])
        self.b_ih = np.stack([s.b_ih for s in steps])[:, None]
        self.b_hh = np.stack([s.b_hh for s in steps])[:, None]
        self.n_in = self.layers[0][0].shape[1]

    def __call__(self, x: np.ndarray, memory: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """``x`` (G, rows, widest input), ``memory`` (G, rows, H) → scores (G, rows, widest output), memory."""
        return _forward(self, x, memory)


def _stack_layer(layers: Sequence[tuple[np.ndarray, np.ndarray]]) -> tuple[np.ndarray, np.ndarray]:
    """(in, out) weights and (out,) biases, zero-padded to the widest and stacked: (G, in, out), (G, 1, out)."""
    n_in, n_out = max(w.shape[0] for w, _ in layers), max(w.shape[1] for w, _ in layers)
    weights = np.zeros((len(layers), n_in, n_out), np.float32)
    biases = np.zeros((len(layers), 1, n_out), np.float32)
    for g, (w, b) in enumerate(layers):
        weights[g, :w.shape[0], :w.shape[1]] = w
        biases[g, 0, :b.shape[0]] = b
    return weights, biases


class FeedForwardNet(nn.Module):
    """FC–FC–FC–FC–FC: the recurrent layout with the GRU replaced by a fully connected layer."""

    def __init__(self, n_in: int, n_out: int, mlp: Sequence[int] = (32, 32), middle: int = 32) -> None:
        super().__init__()
        self.n_in, self.n_out = n_in, n_out
        self.fc1 = _linear(n_in, mlp[0])
        self.fc2 = _linear(mlp[0], mlp[0])
        self.middle = _linear(mlp[0], middle)
        self.fc3 = _linear(middle, mlp[1])
        self.out = _linear(mlp[1], n_out, "linear")

    def forward(self, x: torch.Tensor, memory: None = None) -> torch.Tensor:
        for layer in (self.fc1, self.fc2, self.middle, self.fc3):
            x = F.leaky_relu(layer(x))
        return self.out(x)


class NetGroup:
    """Several networks of one layout run as one: stacked layers (batched matmuls) and stacked GRUs.

    The actor-critic learners keep one network per agent, each with its own
    optimizer; on CPU their small forwards and backwards cost mostly per-call
    and per-time-step overhead, so running the agents' networks together is
    several times faster.  The result equals running each network on its own
    input (inputs and outputs of different widths are zero-padded; padded
    time steps at a row's end do not affect earlier ones), and gradients reach
    each network's own parameters.
    """

    def __init__(self, nets: Sequence[nn.Module]) -> None:
        self.nets = list(nets)
        kinds = {type(n) for n in self.nets}
        if len(kinds) != 1:
            raise ValueError(f"a NetGroup needs networks of one kind, got {sorted(k.__name__ for k in kinds)}")

    def __call__(self, inputs: Sequence[torch.Tensor],
                 row_lengths: Sequence[torch.Tensor] | None = None) -> list[torch.Tensor]:
        """``inputs[g]`` (batch, length_g, n_in_g) → ``outputs[g]`` (batch, length_g, n_out_g).

        With ``row_lengths[g]`` (batch,), each row's real steps, the rows run
        packed (:class:`learners.gru.Packing`): steps past a row's length are
        mostly not computed, and its outputs there mean nothing (mask them).
        """
        lengths = [x.shape[1] for x in inputs]
        x = torch.stack([_pad_to(x, max(lengths), max(n.n_in for n in self.nets)) for x in inputs])  # (G, B, L, F)
        if row_lengths is not None:
            packing = Packing.of(torch.stack(list(row_lengths)), x.shape[2])
            x = packing.unpack(self._layers(packing.pack(x), lambda h: packed_gru(h, [n.gru for n in self.nets],
                                                                                  packing)))
        else:
            x = self._layers(x, lambda h: stacked_gru(h, [n.gru for n in self.nets]))
        return [x[g, :, :length, :net.n_out] for g, (net, length) in enumerate(zip(self.nets, lengths))]

    def _layers(self, x: torch.Tensor, gru) -> torch.Tensor:
        """The stacked layers on (G, ..., F), the recurrent networks' GRU run by ``gru``."""
        if isinstance(self.nets[0], RecurrentNet):
            x = F.leaky_relu(_grouped_linear(x, [n.fc1 for n in self.nets]))
            x = F.leaky_relu(_grouped_linear(x, [n.fc2 for n in self.nets]))
            x = gru(x)
            x = F.leaky_relu(_grouped_linear(x, [n.fc3 for n in self.nets]))
        else:
            for name in ("fc1", "fc2", "middle", "fc3"):
                x = F.leaky_relu(_grouped_linear(x, [getattr(n, name) for n in self.nets]))
        return _grouped_linear(x, [n.out for n in self.nets])


def _pad_to(x: torch.Tensor, length: int, width: int) -> torch.Tensor:
    if x.shape[1] == length and x.shape[-1] == width:
        return x
    return F.pad(x, (0, width - x.shape[-1], 0, length - x.shape[1]))


def _grouped_linear(x: torch.Tensor, layers: Sequence[nn.Linear]) -> torch.Tensor:
    """(G, ..., n_in) through layer g for group g; narrower layers are zero-padded to the widest."""
    n_in, n_out = max(l.in_features for l in layers), max(l.out_features for l in layers)
    weight = torch.stack([l.weight if l.weight.shape == (n_out, n_in) else
                          F.pad(l.weight, (0, n_in - l.in_features, 0, n_out - l.out_features)) for l in layers])
    bias = torch.stack([l.bias if l.out_features == n_out else F.pad(l.bias, (0, n_out - l.out_features))
                        for l in layers])
    rows = math.prod(x.shape[1:-1])
    y = torch.baddbmm(bias.unsqueeze(1), x[..., :n_in].reshape(x.shape[0], rows, n_in), weight.transpose(1, 2))
    return y.view(*x.shape[:-1], n_out)
