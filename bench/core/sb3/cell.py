"""The recurrent actor's play-time maths in numpy float32: dense layers and one LSTM step.

Payoff play steps a batch of a few envs per forward pass, between MuJoCo steps that evict the weights from the
caches. There, torch's per-op dispatch and oneDNN's LSTM (which re-arranges both 512 x 128 matrices on every
call) cost several times the arithmetic; numpy's ufuncs and OpenBLAS's small-matrix products cost about half of
the same cell written in torch ops. OpenBLAS hands these products to a second thread, which at these sizes only
adds a hand-off and, under a process executor or a busy neighbour, waits for a core that is taken (figures in
``results/perf/README.md``): ``bench.core.rollout.play_batch`` therefore plays with BLAS limited to one thread
(threadpoolctl).
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np

GATE_ORDER = (0, 1, 3, 2)
"""The cell's gate blocks (input, forget, output, cell) as indices of torch's (input, forget, cell, output):
the three sigmoid gates side by side."""


@dataclass(frozen=True)
class Dense:
    """x @ w + b for a batch x [N, K], with w [K, M] float32 and contiguous (as ``x @ w`` reads it)."""

    weight: np.ndarray
    bias: np.ndarray

    @staticmethod
    def of(w: np.ndarray, b: np.ndarray) -> "Dense":
        """From w [K, M] (as ``x @ w``) and b [M]."""
        return Dense(np.ascontiguousarray(w, np.float32), np.asarray(b, np.float32))

    def __call__(self, x: np.ndarray) -> np.ndarray:
        out = x @ self.weight
        out += self.bias
        return out


@dataclass(frozen=True)
class LSTMCell:
    """One step of an ``nn.LSTM`` layer: c' = f c + i g, h' = o tanh(c') with the gates of [x, h] @ W + b.

    W stacks both of torch's matrices (transposed) and b both biases, in ``GATE_ORDER``; the sigmoid gates'
    columns are pre-scaled by 1/2 (exact: a power of two), so that one tanh over all gates gives tanh(z / 2)
    for them and sigmoid(z) = (1 + tanh(z / 2)) / 2, which cannot overflow as 1 / (1 + exp(-z)) can."""

    gates: Dense
    hidden: int

    @staticmethod
    def of(w_ih: np.ndarray, w_hh: np.ndarray, b_ih: np.ndarray, b_hh: np.ndarray) -> "LSTMCell":
        """From ``nn.LSTM``'s ``weight_ih_l0`` [4H, D], ``weight_hh_l0`` [4H, H] and both biases [4H]."""
        hidden = w_hh.shape[1]
        rows = np.concatenate([np.arange(g * hidden, (g + 1) * hidden) for g in GATE_ORDER])
        scale = np.repeat(np.array([0.5, 0.5, 0.5, 1.0], np.float32), hidden)
        w = np.concatenate([w_ih, w_hh], axis=1)[rows].astype(np.float32) * scale[:, None]
        b = (np.asarray(b_ih, np.float32) + np.asarray(b_hh, np.float32))[rows] * scale
        return LSTMCell(Dense.of(w.T, b), hidden)

    def __call__(self, x: np.ndarray, h: np.ndarray, c: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """(h', c') for a batch: x [N, D], h and c [N, H], all float32."""
        n = self.hidden
        t = self.gates(np.concatenate([x, h], axis=1))
        np.tanh(t, out=t)
        sig = t[:, :3 * n]
        sig *= 0.5
        sig += 0.5
        c = sig[:, n:2 * n] * c
        c += sig[:, :n] * t[:, 3 * n:]
        return sig[:, 2 * n:] * np.tanh(c), c
