"""The numpy maths of the recurrent actor (``bench.core.sb3.cell``) against float64 references: the dense
products (one BLAS thread, as payoff play runs them, and the default) and the LSTM cell against
torch's ``nn.LSTMCell`` (gate order, biases, the tanh form of the sigmoid), far into saturation without
overflow warnings."""
from __future__ import annotations

import numpy as np
import pytest
import torch

from threadpoolctl import threadpool_limits

from bench.core.sb3.cell import Dense, LSTMCell


@pytest.mark.parametrize("threads", [1, None])
def test_dense_gives_the_product(threads):
    rng = np.random.default_rng(0)
    w, b = rng.normal(size=(256, 512)), rng.normal(size=512)
    dense = Dense.of(w, b)
    assert dense.weight.dtype == np.float32 and dense.weight.flags.c_contiguous
    with threadpool_limits(limits=threads, user_api="blas"):
        for n in (1, 8, 19):
            x = rng.normal(size=(n, 256)).astype(np.float32)
            np.testing.assert_allclose(dense(x), x.astype(np.float64) @ w + b, rtol=1e-5, atol=1e-4)


@pytest.mark.parametrize("scale", [0.05, 20.0])  # gate inputs of a few units, and past +-100
def test_lstm_cell_matches_torch_lstm_cell(scale):
    rng = np.random.default_rng(1)
    d, hidden, n = 40, 16, 5
    ref = torch.nn.LSTMCell(d, hidden).double()
    with torch.no_grad():
        for p in ref.parameters():
            p.copy_(torch.from_numpy(rng.normal(scale=2.0, size=tuple(p.shape))))
    cell = LSTMCell.of(*(p.detach().numpy() for p in (ref.weight_ih, ref.weight_hh, ref.bias_ih, ref.bias_hh)))
    x = rng.normal(scale=scale, size=(n, d)).astype(np.float32)
    h, c = (rng.normal(size=(n, hidden)).astype(np.float32) for _ in range(2))
    with np.errstate(all="raise"):
        h2, c2 = cell(x, h, c)
    x64, h64, c64 = (torch.from_numpy(a.astype(np.float64)) for a in (x, h, c))
    want_h, want_c = ref(x64, (h64, c64))
    assert h2.dtype == c2.dtype == np.float32
    np.testing.assert_allclose(h2, want_h.detach().numpy(), atol=1e-5)
    np.testing.assert_allclose(c2, want_c.detach().numpy(), atol=1e-5)
