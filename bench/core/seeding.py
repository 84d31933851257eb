"""Every random stream of a run is derived from (master seed, purpose, indices), never from shared state.

That is what makes runs reproducible across executors and resumable: iteration t of a resumed run draws
exactly the numbers it would have drawn uninterrupted, with no generator state to save.
"""
from __future__ import annotations

import numpy as np

INIT, TRAIN, EVAL, SNAPSHOT, ATTACK = range(5)


def derive(seed: int, *keys: int) -> int:
    """A 32-bit seed for the stream named by ``keys`` under master ``seed``."""
    return int(np.random.SeedSequence(entropy=seed, spawn_key=tuple(int(k) for k in keys)).generate_state(1)[0])
