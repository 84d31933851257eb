"""SP-A3C: self-play whose updates are asynchronous advantage actor-critic (worker processes applying
gradients to shared parameters without locks) instead of PPO; everything else is SP's."""
from __future__ import annotations

from defenses.sp import SelfPlay


class SelfPlayA3C(SelfPlay):
    name = "sp_a3c"
    algo = "a3c"
