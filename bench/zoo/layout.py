"""Where each variable sits in a flat agent-zoo parameter vector, and checks that the guess is right.

The zoo files are one flat float32 vector: the TF variables of the original policy in creation order, each
flattened row-major. Nothing in the file names the variables, so the layout is derived here and verified.

MLP (YouShallNotPass; ``MlpPolicyValue``, tanh 64-64)::

    retfilter sum, sumsq, count          3
    obsfilter sum[D], sumsq[D], count    2D + 1
    value:  vffc1 w[D,64] b[64], vffc2 w[64,64] b[64], vffinal w[64,1] b[1]
    policy: polfc1 w[D,64] b[64], polfc2 w[64,64] b[64], polfinal w[64,A] b[A]
    logstd[1,A]
    length = 4 + 2D + 2(64D + 64 + 4160) + 65 + 65A + A = 130D + 66A + 8517  (= 130D + 9639 for A = 17)

LSTM (Sumo, KickAndDefend; ``LSTMPolicy``, hiddens [128, 128])::

    filters as above                                            2D + 4
    per tower: relu dense w[D,128] b[128]                       128D + 128
               BasicLSTMCell kernel[256,512] bias[512]          131072 + 512 = 131584
               linear head w[128,out] b[out]                    129 * out
    logstd[1,A]                                                 A
    length = 2D + 4 + 2(128D + 128 + 131584) + 129 + 129A + A = 258D + 130A + 263557

The length formula pins the block sizes: its A-free constant 263557 = 4 + 2 * (128 + 131584) + 129 holds one
128-bias per dense layer, one 512-bias per LSTM cell and a 1-wide head (the value head, 128 * 1 + 1); its 130A
is one A-wide head (128A + A) plus logstd (A). It cannot say in which order the two towers come, nor whether a
bias precedes its kernel (the formula is symmetric in both). Those two facts are measured by
``verify_layout``: features that are always zero in play (the six free-joint entries of ``qfrc_actuator``)
normalise to exactly 0, so their rows of each tower's first kernel never receive a gradient and stay tiny.
Scanning candidate start offsets, the rows' RMS has a sharp minimum (1e-10 against 1e-4 one element away) at
exactly the offsets of "kernel before bias" and "value tower first, policy tower at +129 after it"; with the
policy tower first the second tower would start 129(A - 1) elements later. The obsfilter count must equal the
retfilter count (both are bumped once per sample), at exactly index 3 + 2D, which pins D.
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np

LSTM_HIDDEN = 128
MLP_HIDDEN = 64


@dataclass(frozen=True)
class ZooLayout:
    """Architecture of one zoo policy: ``kind`` is ``zoo_mlp`` or ``zoo_lstm``."""

    kind: str
    """``zoo_mlp`` (tanh 64-64 towers) or ``zoo_lstm`` (relu dense 128, LSTM 128, linear head)."""
    obs_size: int
    """Observation length D."""
    act_size: int
    """Action length A."""

    @property
    def hidden(self) -> int:
        return LSTM_HIDDEN if self.kind == "zoo_lstm" else MLP_HIDDEN

    def shapes(self) -> list[tuple[str, tuple[int, ...]]]:
        """Variable names and shapes in creation order (the order of the flat vector)."""
        d, a, h = self.obs_size, self.act_size, self.hidden
        out = [("ret/sum", ()), ("ret/sumsq", ()), ("ret/count", ()),
               ("obs/sum", (d,)), ("obs/sumsq", (d,)), ("obs/count", ())]
        for tower, width in (("value", 1), ("policy", a)):
            out += [(f"{tower}/fc1/w", (d, h)), (f"{tower}/fc1/b", (h,))]
            if self.kind == "zoo_lstm":
                out += [(f"{tower}/lstm/kernel", (2 * h, 4 * h)), (f"{tower}/lstm/bias", (4 * h,))]
            else:
                out += [(f"{tower}/fc2/w", (h, h)), (f"{tower}/fc2/b", (h,))]
            out += [(f"{tower}/head/w", (h, width)), (f"{tower}/head/b", (width,))]
        out.append(("logstd", (1, a)))
        return out

    def expected_length(self) -> int:
        """Number of floats the layout consumes (the closed forms in the module docstring)."""
        return sum(int(np.prod(s)) for _, s in self.shapes())

    def offsets(self) -> dict[str, int]:
        """Start index of every variable in the flat vector."""
        pos, out = 0, {}
        for name, shape in self.shapes():
            out[name] = pos
            pos += int(np.prod(shape))
        return out

    def split(self, flat: np.ndarray) -> dict[str, np.ndarray]:
        """Named float32 tensors from the flat vector; the length must match exactly."""
        flat = np.asarray(flat, dtype=np.float32).reshape(-1)
        if flat.size != self.expected_length():
            raise ValueError(f"{self.kind} D={self.obs_size} A={self.act_size} needs "
                             f"{self.expected_length()} floats, the file has {flat.size}")
        out, pos = {}, 0
        for name, shape in self.shapes():
            n = int(np.prod(shape))
            out[name] = flat[pos:pos + n].reshape(shape).copy()
            pos += n
        return out


def filter_stats(tensors: dict[str, np.ndarray]) -> tuple[np.ndarray, np.ndarray]:
    """Observation mean and variance stored in the filter (float64; var may be slightly negative)."""
    count = float(np.asarray(tensors["obs/count"]).reshape(-1)[0])
    mean = tensors["obs/sum"].astype(np.float64) / count
    var = tensors["obs/sumsq"].astype(np.float64) / count - mean**2
    return mean, var


def _dead_features(tensors: dict[str, np.ndarray]) -> np.ndarray:
    """Features that were (almost) always zero in training: their normalised input is ~0."""
    mean, var = filter_stats(tensors)
    return np.where((np.abs(mean) < 1e-3) & (var < 1e-6))[0]


def _dead_row_rms(flat: np.ndarray, start: int, rows: np.ndarray, width: int) -> float:
    return float(np.sqrt(np.mean(np.concatenate([flat[start + r * width:start + (r + 1) * width]
                                                  for r in rows]).astype(np.float64) ** 2)))


def verify_layout(flat: np.ndarray, layout: ZooLayout, scan: int = 3) -> list[str]:
    """Problems found with ``layout`` applied to ``flat`` (empty list: the layout is consistent).

    Checks: exact length; obsfilter count == retfilter count > 0 at index 3 + 2D; sumsq >= 0; variances
    non-negative up to float32 cancellation (1% of E[x^2]); logstd in [-5, 1]; and, where the agent had
    always-zero inputs, that both towers' first kernels have their untouched rows exactly at the predicted
    offsets (a sharp minimum of the rows' RMS over shifts of +-``scan`` elements).
    """
    flat = np.asarray(flat, dtype=np.float32).reshape(-1)
    if flat.size != layout.expected_length():
        return [f"length {flat.size} != {layout.expected_length()} for {layout}"]
    t = layout.split(flat)
    problems = []
    ret_count, obs_count = float(t["ret/count"]), float(t["obs/count"])
    if not (obs_count > 0 and obs_count == ret_count):
        problems.append(f"obsfilter count {obs_count} != retfilter count {ret_count}")
    if (t["obs/sumsq"] < 0).any():
        problems.append("negative obsfilter sumsq")
    _, var = filter_stats(t)
    second = t["obs/sumsq"].astype(np.float64) / obs_count
    if (var < -1e-2 * np.maximum(second, 1e-8)).any():
        problems.append(f"obsfilter variance below zero beyond round-off (min {var.min():.3g})")
    logstd = t["logstd"]
    if not (np.isfinite(logstd).all() and logstd.min() >= -5 and logstd.max() <= 1):
        problems.append(f"implausible logstd range [{logstd.min():.3g}, {logstd.max():.3g}]")
    dead = _dead_features(t)
    if dead.size:
        problems += _check_dead_rows(flat, layout, dead, scan)
    return problems


def _check_dead_rows(flat: np.ndarray, layout: ZooLayout, dead: np.ndarray, scan: int) -> list[str]:
    """Rows of always-zero inputs in the towers' first kernels must sit exactly at the predicted offsets.

    They never receive a gradient, so they keep their initial values, unlike every trained row around them:
    their RMS, as a function of the assumed start offset, has its minimum at the true offset. The policy
    tower is scanned over +-129A (the shift "policy tower first" would cause), so the tower order is tested.
    The value tower's start is fixed by the filter block; in the LSTM files its untouched rows are ~1e-10
    (sharp), in the MLP files they kept a random initialisation and the scan is not informative, so it is
    scanned over +-``scan`` for LSTM files only.
    """
    offs, h, problems = layout.offsets(), layout.hidden, []
    windows = {"policy": (h + 1) * layout.act_size}
    if layout.kind == "zoo_lstm":
        windows["value"] = scan
    for tower, w in windows.items():
        start = offs[f"{tower}/fc1/w"]
        lo = max(-w, -start)
        rms = np.array([_dead_row_rms(flat, start + d, dead, h) for d in range(lo, w + 1)])
        best = int(np.argmin(rms)) + lo
        if best != 0:
            problems.append(f"{tower} tower's first kernel looks {best:+d} elements away from {start}")
    return problems
