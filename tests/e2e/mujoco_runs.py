"""Finished MuJoCo run folders made without training: a resolved smoke config, a summary, and exported victims
that are fresh SB3 policies (no zoo files needed).

Known answer: YouShallNotPass episodes of 12 steps are too short for any runner (seat 1) to reach the finish
line, and the game gives the blocker (seat 0) the win at a timeout or when the runner falls, so every battle
is a seat-0 win; a swapped seat or outcome would show as losses.
"""
from __future__ import annotations

import json
from pathlib import Path

from bench.core.config import resolve
from bench.core.sb3.learner import SB3Learner

GAME = "you_shall_not_pass"
MAX_CYCLES = 12


def fake_run(root: Path, defense: str, seed: int) -> Path:
    """A finished run folder of ``defense`` on YouShallNotPass (smoke preset, 12-step episodes)."""
    cfg = resolve(GAME, defense, seed, "smoke", {"game_kwargs.max_cycles": MAX_CYCLES, "learner.init": None})
    folder = root / "runs" / f"{GAME}__{defense}__s{seed}__{cfg.digest()}"
    (folder / "victims").mkdir(parents=True)
    (folder / "config.json").write_text(json.dumps(cfg.to_dict()))
    (folder / "meta.json").write_text(json.dumps({"git_commit": "c" * 40, "started": 0.0, "ended": 1.0}))
    (folder / "summary.json").write_text(json.dumps({"game": GAME, "defense": defense, "seed": seed}))
    learner = SB3Learner(GAME, cfg.game_kwargs, cfg.learner)
    for player in (0, 1):
        policy = learner.new_policy(player, 100 * seed + player)
        learner.save(policy, folder / "victims" / f"player_{player}", {"game": GAME, "player": player})
    return folder
