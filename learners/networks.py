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

from typing import Sequence

import numpy as np
import torch
import torch.nn.functional as F
from torch import nn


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
        """``x``: (batch, length, n_in) → outputs (batch, length, n_out), from an empty memory."""
        x = F.leaky_relu(self.fc2(F.leaky_relu(self.fc1(x))))
        x, _ = self.gru(x, None if memory is None else memory.unsqueeze(0))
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
        for w, b in self.layers:
            x = _leaky_relu(x @ w + b)
        gi = x @ self.w_ih + self.b_ih
        gh = memory @ self.w_hh + self.b_hh
        H = self.memory_size
        r = _sigmoid(gi[:, :H] + gh[:, :H])
        z = _sigmoid(gi[:, H:2 * H] + gh[:, H:2 * H])
        n = np.tanh(gi[:, 2 * H:] + r * gh[:, 2 * H:])
        memory = (1.0 - z) * n + z * memory
        (w3, b3), (w4, b4) = self.head
        return _leaky_relu(memory @ w3 + b3) @ w4 + b4, memory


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
