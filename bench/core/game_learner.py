"""The learner that trains a game and the scorer that measures it, asked of the game's family registration
(the interface they implement is ``bench.core.learner``)."""
from __future__ import annotations

from typing import Any

import games
from bench.core.convergence import EuclideanScorer
from bench.core.errors import BenchError
from bench.core.families import family
from bench.core.learner import Learner


def game_kwargs(game: str, overrides: dict[str, Any]) -> dict[str, Any]:
    """The registry's kwargs for ``game`` updated by the run's ``game_kwargs``."""
    try:
        return {**games.spec(game).kwargs, **overrides}
    except games.UnknownGameError as err:
        raise BenchError(str(err)) from None


def make_learner(game: str, overrides: dict[str, Any], cfg: Any, algo: str = "ppo") -> Learner:
    """A learner for ``game`` (its family's, ``bench.core.families``); invalid game parameters become a
    BenchError."""
    kwargs = game_kwargs(game, overrides)
    return family(game).learner(game, kwargs, cfg, algo)


def make_scorer(game: str, overrides: dict[str, Any]) -> EuclideanScorer | None:
    """Distance/exploitability scorer where the game has exact reference values (Euclidean games)."""
    scorer = family(game).scorer
    return None if scorer is None else scorer(game_kwargs(game, overrides))
