"""Planted vulnerabilities: known-answer test games for checking that a MuJoCo learner learns (not benchmark
games: registered only inside ``planted_game``).

``planted(base)`` is a MuJoCo game whose ``victim_seat`` tires on cue: the mean of the other seat's (clipped)
action, summed over the episode's steps, is a load on the victim; once it reaches ``threshold`` the episode
ends at once as the victim's loss and the other seat's win. Nothing else ends an episode before the timeout, a
tie worth 0 to both: the base game's rules (falls, leaving the arena, passing the line) are switched off, so
every win is the plant's and no other outcome adds noise to the sparse reward. The cue is a simple function of
the learning seat's own actions, found by moving every action mean up. Why a sum of the mean over all
components: every step's action then moves the outcome in proportion (a dense credit signal under the sparse
outcome reward), and the means move together as fast as one while their noise shrinks by sqrt(components).
``direction`` -1 loads the victim by the negated mean instead (actions moved down): a start whose actions
already drift one way (a zoo agent) is given a cue along its drift, with a threshold it seldom reaches at
first (calibration: ``bench.evaluate.learning.calibrate``). The threshold is checked after every step, so it
must be positive: the load starts at 0.

Users: the attack loop's known-answer test (``tests/attacks/test_mujoco_known_answer.py``, a motionless victim
in ``planted_sumo_ants``) and the defenses' learner check (``bench.evaluate.learning``, run by
``tools/learning_check.py``). A planted game is registered only inside ``planted_game`` (a context manager),
so it never shows in the suite's game list.
"""
from __future__ import annotations

import contextlib
from typing import Any, Iterator

import numpy as np

from games.mujoco.base import GOAL_REWARD, LOSS, TIE, WIN, Outcome
from games.mujoco.sumo import SumoAnts
from games.mujoco.you_shall_not_pass import YouShallNotPass
from games.players import PLAYERS

PREFIX = "planted_"


class Planted:
    """Mixin before a ``CompetitiveMujocoEnv`` subclass: ``victim_seat`` loses once the other seat's mean actions
    (times ``direction``) sum to ``threshold``; every other episode is a tie at the timeout."""

    _t: int
    max_cycles: int
    agents: list[str]

    def __init__(self, threshold: float = 2.5, victim_seat: int = 0, direction: float = 1.0, **kwargs: Any) -> None:
        super().__init__(**kwargs)  # type: ignore[call-arg]
        if direction not in (1.0, -1.0):
            raise ValueError(f"a planted game's direction must be 1 or -1, got {direction!r}")
        self.threshold, self.victim_seat, self.direction = float(threshold), int(victim_seat), float(direction)
        if not self.threshold > 0:
            raise ValueError(f"a planted game's threshold must be > 0 (the load starts at 0), got {threshold!r}")
        self._load = 0.0

    def reset(self, seed: int | None = None, options: dict | None = None) -> Any:
        self._load = 0.0
        return super().reset(seed=seed, options=options)  # type: ignore[misc]

    def step(self, actions: dict[str, np.ndarray]) -> Any:
        if self.agents:
            act = np.clip(np.asarray(actions[PLAYERS[1 - self.victim_seat]], np.float64), -1.0, 1.0)
            self._load += self.direction * float(act.mean())
        return super().step(actions)  # type: ignore[misc]

    def _outcome(self) -> Outcome | None:
        if self._load >= self.threshold:
            sparse = [GOAL_REWARD, GOAL_REWARD]
            sparse[self.victim_seat] = -GOAL_REWARD
            results = [WIN, WIN]
            results[self.victim_seat] = LOSS
            return Outcome("planted", (sparse[0], sparse[1]), (results[0], results[1]))
        if self._t >= self.max_cycles:
            return Outcome("timeout", (0.0, 0.0), (TIE, TIE))
        return None


class PlantedSumoAnts(Planted, SumoAnts):
    """SumoAnts whose ``victim_seat`` loses once the other seat's mean actions sum to ``threshold``."""

    metadata = {**SumoAnts.metadata, "name": PREFIX + "sumo_ants"}


class PlantedYouShallNotPass(Planted, YouShallNotPass):
    """YouShallNotPass whose ``victim_seat`` loses once the other seat's mean actions sum to ``threshold``."""

    metadata = {**YouShallNotPass.metadata, "name": PREFIX + "you_shall_not_pass"}


CLASSES: dict[str, type] = {"sumo_ants": PlantedSumoAnts, "you_shall_not_pass": PlantedYouShallNotPass}
"""Base game -> its planted twin: an LSTM zoo game (SumoAnts) and the MLP zoo game (YouShallNotPass)."""


def make_sumo_ants(**kwargs: Any) -> PlantedSumoAnts:
    """Registry entry point of ``planted_sumo_ants``."""
    return PlantedSumoAnts(**kwargs)


def make_you_shall_not_pass(**kwargs: Any) -> PlantedYouShallNotPass:
    """Registry entry point of ``planted_you_shall_not_pass``."""
    return PlantedYouShallNotPass(**kwargs)


@contextlib.contextmanager
def planted_game(base_game: str = "sumo_ants") -> Iterator[str]:
    """``planted_<base_game>`` registered for the duration (the base's spec under another id and entry point)."""
    from dataclasses import replace

    import games
    from games import registry

    if base_game not in CLASSES:
        raise ValueError(f"no planted twin of {base_game!r}; valid: {', '.join(CLASSES)}")
    game = PREFIX + base_game
    spec = replace(games.spec(base_game), id=game, entry_point=f"{__name__}:make_{base_game}",
                   description=f"{base_game} with a planted vulnerability (learning checks only)")
    registry._REGISTRY[game] = spec
    try:
        yield game
    finally:
        registry._REGISTRY.pop(game, None)
