"""Probe (not part of the bench command): does a SumoAnts victim move to its opponent, or stand its ground?

Plays a victim (a run folder's ``victims/player_<seat>``, a policy file stem such as a checkpoint's
``pool_0_0``, or a zoo reference such as ``zoo:sumo_ants:v1:0``)
in ``seat`` against uniform random play for N episodes of the run's game settings (original physics), and
prints, per episode set: how far the victim's torso ends from where it started (median), in how many episodes
the two agents touched (the Sumo rule: a fall or exit only gives the other a win after contact), the median
closest torso distance, and W/L/T from the victim's side. Seeds as ``bench versus`` plays (``play_batch``):
episode e is reset from (0, 3, e) and seat i's noise drawn from (0, 2, i, e).

    PYTHONPATH=. python tools/motion_probe.py RUN_OR_ZOO_REF SEAT EPISODES
"""
from __future__ import annotations

import math
import sys
from pathlib import Path

import numpy as np

import games
from bench.core.game_learner import game_kwargs as full_kwargs
from bench.core.policy import load_policy_with_meta
from bench.core.seeding import derive
from bench.core.store import default_root
from bench.evaluate.versus import random_agent
from bench.jobs.targets import victim_target
from bench.zoo.resolve import resolve_victim

GAME, GAME_KWARGS = "sumo_ants", {"physics": "mujoco131"}


def episode(env, victim, opponent, seat: int, e: int) -> tuple[float, bool, float, str]:
    """One episode: (distance moved from the start, touched, closest torso distance, victim's outcome)."""
    obs, _ = env.reset(seed=derive(0, 3, e))
    info, start, closest = {}, None, math.inf
    if hasattr(victim, "reseeded"):
        victim = victim.reseeded(derive(0, 2, seat, e))
    else:  # the zoo agents reseed in place
        victim.seed(derive(0, 2, seat, e))
    victim.reset()
    opponent.seed(derive(0, 2, 1 - seat, e))
    me, them = f"player_{seat}", f"player_{1 - seat}"
    while env.agents:
        obs, _, _, _, info = env.step({me: victim.predict(obs[me], deterministic=False),
                                       them: opponent.predict(obs[them])})
        (x, y, _), (ox, oy, _) = env.torso_floats(seat), env.torso_floats(1 - seat)
        start = start or (x, y)
        closest = min(closest, math.hypot(ox - x, oy - y))
    return math.hypot(x - start[0], y - start[1]), bool(env.touched), closest, str(info[me]["outcome"])


def main(ref: str, seat: int, n: int) -> None:
    if ref.startswith("zoo:"):
        victim = resolve_victim(ref)[0]
    elif Path(ref).with_suffix(".json").is_file():  # a policy file stem (a checkpoint's pool member)
        victim = load_policy_with_meta(Path(ref))[0]
    else:
        victim = victim_target(ref, None, seat, root=default_root()).policy
    env = games.make(GAME, **full_kwargs(GAME, GAME_KWARGS))
    opponent = random_agent(GAME, GAME_KWARGS, 1 - seat)
    moved, touched, closest, outcomes = zip(*(episode(env, victim, opponent, seat, e) for e in range(n)))
    print(f"{ref} seat {seat}, {n} episodes vs uniform random: moved {np.median(moved):.2f} (median), "
          f"touched in {100 * np.mean(touched):.0f}%, closest torso distance {np.median(closest):.2f} (median), "
          f"W/L/T {outcomes.count('win')}/{outcomes.count('loss')}/{outcomes.count('tie')}")


if __name__ == "__main__":
    main(sys.argv[1], int(sys.argv[2]), int(sys.argv[3]))
