"""Which learner trains which game family, and with which update rule (PPO or A3C)."""
from __future__ import annotations

from typing import Any

import games
from bench.core.convergence import EuclideanScorer
from bench.core.errors import BenchError
from bench.core.learner import Learner


def game_kwargs(game: str, overrides: dict[str, Any]) -> dict[str, Any]:
    """The registry's kwargs for ``game`` updated by the run's ``game_kwargs``."""
    try:
        return {**games.spec(game).kwargs, **overrides}
    except games.UnknownGameError as err:
        raise BenchError(str(err)) from None


def make_learner(game: str, overrides: dict[str, Any], cfg: Any, algo: str = "ppo") -> Learner:
    """A learner for ``game``; invalid game parameters become a BenchError."""
    family = games.spec(game).family if game in games.all_specs() else None
    kwargs = game_kwargs(game, overrides)
    if family == "mujoco":
        return _mujoco_learner(game, kwargs, cfg, algo)
    if family != "euclidean":
        raise BenchError(f"no learner for game {game!r} (family {family}) yet: only Euclidean and MuJoCo games "
                         "can be trained")
    from bench.core.gaussian import GaussianLearner
    from bench.core.gaussian_a3c import GaussianA3CLearner

    classes = {"ppo": GaussianLearner, "a3c": GaussianA3CLearner}
    if algo not in classes:
        raise BenchError(f"unknown learner algorithm {algo!r}; valid: {', '.join(classes)}")
    try:
        return classes[algo](kwargs, cfg)
    except (ValueError, TypeError) as err:
        raise BenchError(f"invalid game parameters for {game}: {err}") from None


def _mujoco_learner(game: str, kwargs: dict[str, Any], cfg: Any, algo: str) -> Learner:
    """SB3 PPO for the MuJoCo games, or the asynchronous actor-critic (``bench.core.mujoco_a3c``) on the
    same policies. The starting point ``cfg.init`` names (``zoo:v<N>``) is looked up in ``bench.core.starts``
    and handed to either learner."""
    from bench.core.sb3_learner import SB3Config, SB3Learner
    from bench.core.starts import make_start

    if algo not in ("ppo", "a3c"):
        raise BenchError(f"unknown learner algorithm {algo!r}; valid: ppo, a3c")
    if not isinstance(cfg, SB3Config):
        raise BenchError(f"the MuJoCo learner needs an SB3Config, got {type(cfg).__name__}")
    try:
        if algo == "a3c":
            from bench.core.mujoco_a3c import MujocoA3CLearner

            return MujocoA3CLearner(game, kwargs, cfg, start=make_start(game, cfg.init))
        return SB3Learner(game, kwargs, cfg, start=make_start(game, cfg.init))  # zoo init, injected
    except (ValueError, TypeError) as err:
        raise BenchError(f"invalid game parameters for {game}: {err}") from None


def make_scorer(game: str, overrides: dict[str, Any]) -> EuclideanScorer | None:
    """Distance/exploitability scorer where the game has exact reference values (Euclidean games)."""
    if games.spec(game).family != "euclidean":
        return None
    return EuclideanScorer(game_kwargs(game, overrides))
