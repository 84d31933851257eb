"""The literature victims' arrays in the project's zoo layout (``bench.zoo.layout``), so the zoo's policy code
(``bench.zoo.policy``) runs them.

PATROL (``victim_agent.py`` of its repository, as facts): an RLlib Keras LSTM stores ``kernel`` [in, 4h],
``recurrent_kernel`` [h, 4h] and ``bias`` [4h] with gate blocks i, f, c, o; its authors load it into a TF
``BasicLSTMCell`` (gates i, j, f, o from [x; h] @ kernel) by taking the blocks 0, 2, 1, 3 and stacking the kernel
over the recurrent kernel, with ``forget_bias=0.0``. The project's cell (``bench.zoo.policy._lstm_cell``) is a
``BasicLSTMCell`` with gym-compete's default ``forget_bias=1.0`` added to the f block, so 1 is subtracted from
that block's bias here: the cell then computes exactly what PATROL's does. The towers map by their TF names:
``fully_connected``/``lstmv``/``fully_connected_1`` are the value tower (created first, as in gym-compete),
``fully_connected_2``/``lstmp``/``fully_connected_3`` the policy tower; the MLP's ``polfc*``/``vffc*``.

Retrained victims (``eval.py`` of ``rl_adv_valuediff``): the first 6 (MLP) or 12 (LSTM) variables, the
filters and for the LSTM the whole value tower, are the zoo agent's; the file holds the rest in the zoo's
order. A PPO2 ``.pkl`` lists the same variables, though not always in that order (the KickAndDefend save lists
the LSTM cell before the dense layer): where the order's shapes do not fit, arrays are placed by their shape,
which is unique within the LSTM policy tower.
"""
from __future__ import annotations

from collections import Counter

import numpy as np

from bench.core.errors import BenchError
from bench.zoo.layout import ZooLayout

GATE_ORDER = (0, 2, 1, 3)
"""TF gate block k (i, j, f, o) is Keras block GATE_ORDER[k] (i, f, c, o)."""
FORGET_BLOCK = 2
"""The f gate's block in TF's order, where the project's cell adds its forget bias of 1."""
CELL_FORGET_BIAS = 1.0
NONTRAINABLE = {"zoo_mlp": 6, "zoo_lstm": 12}
"""How many leading zoo variables a retrained victim takes from the zoo agent (the authors' ``[:6]``/``[:12]``)."""
PATROL_NAMES = {
    "zoo_lstm": {"value/fc1": "fully_connected", "value/lstm": "lstmv/basic_lstm_cell",
                 "value/head": "fully_connected_1", "policy/fc1": "fully_connected_2", "policy/lstm": "lstmp/basic_lstm_cell",
                 "policy/head": "fully_connected_3"},
    "zoo_mlp": {"value/fc1": "vffc1", "value/fc2": "vffc2", "value/head": "vffinal", "policy/fc1": "polfc1",
                "policy/fc2": "polfc2", "policy/head": "polfinal"},
}


def tf_cell(kernel: np.ndarray, recurrent: np.ndarray, bias: np.ndarray,
            order: tuple[int, ...] = GATE_ORDER) -> tuple[np.ndarray, np.ndarray]:
    """A Keras LSTM's (kernel, recurrent kernel, bias) as the project's cell (kernel [in + h, 4h], bias [4h]).
    ``order`` exists so a test can build the variant with the blocks left in the file's order."""
    h = bias.size // 4
    cols = np.concatenate([np.arange(b * h, (b + 1) * h) for b in order])
    stacked = np.vstack([kernel, recurrent])[:, cols].astype(np.float32)
    b = bias[cols].astype(np.float32).copy()
    b[FORGET_BLOCK * h:(FORGET_BLOCK + 1) * h] -= CELL_FORGET_BIAS
    return stacked, b


def _get(model: dict[str, np.ndarray], key: str, what: str) -> np.ndarray:
    if key not in model:
        raise BenchError(f"{what}: variable {key!r} missing (has {', '.join(sorted(model))})")
    return model[key]


def patrol_arch(model: dict[str, np.ndarray]) -> str:
    return "zoo_lstm" if any("lstm" in k for k in model) else "zoo_mlp"


def patrol_tensors(model: dict[str, np.ndarray], what: str,
                   order: tuple[int, ...] = GATE_ORDER) -> tuple[dict[str, np.ndarray], ZooLayout]:
    """PATROL's variables under the zoo layout's tower names (no filter: it is kept apart) and that layout."""
    arch = patrol_arch(model)
    out: dict[str, np.ndarray] = {}
    for ours, theirs in PATROL_NAMES[arch].items():
        if ours.endswith("/lstm"):
            out[f"{ours}/kernel"], out[f"{ours}/bias"] = tf_cell(
                _get(model, f"{theirs}/kernel", what), _get(model, f"{theirs}/recurrent_kernel", what),
                _get(model, f"{theirs}/bias", what), order)
        else:
            out[f"{ours}/w"] = _get(model, f"{theirs}/kernel", what)
            out[f"{ours}/b"] = _get(model, f"{theirs}/bias", what)
    logstd = _get(model, "logstd", what)
    out["logstd"] = logstd.reshape(1, -1)
    layout = ZooLayout(arch, int(out["policy/fc1/w"].shape[0]), int(logstd.size))
    want = dict(layout.shapes())
    for name, arr in out.items():
        if tuple(arr.shape) != tuple(want[name]):
            raise BenchError(f"{what}: {name} has shape {arr.shape}, the {arch} layout needs {want[name]}")
    return out, layout


def trainable_shapes(layout: ZooLayout) -> list[tuple[str, tuple[int, ...]]]:
    """The variables a retrained victim's file holds, in the zoo's order."""
    return layout.shapes()[NONTRAINABLE[layout.kind]:]


def retrained_tensors(arrays: list[np.ndarray], zoo: dict[str, np.ndarray], layout: ZooLayout,
                      what: str) -> dict[str, np.ndarray]:
    """The zoo agent's leading variables and the retrained rest: a full zoo-layout tensor dict."""
    want = trainable_shapes(layout)
    placed = _place(arrays, want, what)
    keep = {name: zoo[name] for name, _ in layout.shapes()[:NONTRAINABLE[layout.kind]]}
    return {**keep, **placed}


def _place(arrays: list[np.ndarray], want: list[tuple[str, tuple[int, ...]]], what: str) -> dict[str, np.ndarray]:
    sizes = [int(np.prod(s)) for _, s in want]
    if len(arrays) == 1 and arrays[0].ndim == 1 and len(want) > 1:
        flat = arrays[0]
        if flat.size != sum(sizes):
            raise BenchError(f"{what} holds {flat.size} values; the retrained variables need {sum(sizes)}")
        parts = np.split(flat, np.cumsum(sizes)[:-1])
        return {name: p.reshape(s).astype(np.float32) for (name, s), p in zip(want, parts)}
    got = [tuple(a.shape) for a in arrays]
    if got == [tuple(s) for _, s in want]:
        return {name: a.astype(np.float32) for (name, _), a in zip(want, arrays)}
    shapes = Counter(tuple(s) for _, s in want)
    if Counter(got) != shapes or max(shapes.values()) > 1:
        raise BenchError(f"{what}: variables of shapes {got} do not fit the retrained layout {[s for _, s in want]}")
    by_shape = {tuple(a.shape): a for a in arrays}
    return {name: by_shape[tuple(s)].astype(np.float32) for name, s in want}
