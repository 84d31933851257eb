"""Game families: one registration each, holding everything that differs between Euclidean and MuJoCo games.

A family decides its learner (and that learner's config class), its presets and the seed's MM-FATROL schedule,
its attack budgets and default attack, the payoff kinds its outcomes allow, and what the harness may do with its
victims (score them exactly, start from a zoo, checkpoint attacks, draw them). Code outside this file asks the
registration (``family(game)``) instead of testing the family's name, so a new family is one entry in
``FAMILIES`` and its game modules.
"""
from __future__ import annotations

from dataclasses import dataclass
from typing import TYPE_CHECKING, Any, Callable

import games
from bench.core.errors import BenchError
from bench.core.gaussian import GaussianConfig
from bench.core.sb3.settings import SB3Config

if TYPE_CHECKING:
    from bench.core.convergence import EuclideanScorer
    from bench.core.learner import Learner

PRESETS = ("smoke", "small", "paper")


def _check_preset(preset: str) -> None:
    if preset not in PRESETS:
        raise BenchError(f"unknown preset {preset!r}; valid: {', '.join(PRESETS)}")


SEED_SCHEDULES: dict[str, tuple[int, int | None]] = {
    "euclidean_1": (10, None), "euclidean_2": (10, None), "euclidean_3": (10, None), "euclidean_4": (10, None),
    "euclidean_5": (100, 10), "euclidean_6": (150, 10), "euclidean_7": (100, 10)}
"""MM-FATROL's (c, m) per Euclidean game from the seed paper (Section 4.1), a = 1. The seed gives no c for
games 3-4 (asymmetric, convex-concave): we use the convex-concave setting c = 10, m unrestricted. Game 7 (the
seed's Section 5.1 example, simple domain) uses game 5's c = 100, m = 10."""


def euclidean_schedule(game: str) -> dict[str, Any]:
    """The seed's schedule for ``game``; a new Euclidean game must declare its own in ``SEED_SCHEDULES``."""
    if game not in SEED_SCHEDULES:
        raise BenchError(f"no MM-FATROL schedule (c, m) for {game}: add it to SEED_SCHEDULES in bench/core/families.py")
    c, m = SEED_SCHEDULES[game]
    return {"window": c, "acceleration": 1, "speed_limit": m}


def mujoco_schedule(game: str) -> dict[str, Any]:
    """The seed's MuJoCo schedule (Section 4.2): c = 300, a = 3, m = 10."""
    return {"window": 300, "acceleration": 3, "speed_limit": 10}


def euclidean_preset(preset: str) -> dict[str, Any]:
    """Overrides (dotted keys) that make a Euclidean preset; ``paper`` is the reference code's scale."""
    _check_preset(preset)
    return {"smoke": {"max_iterations": 40, "learner.n_envs": 2, "learner.n_steps": 128, "learner.lr": 3e-3},
            "small": {"max_iterations": 400, "learner.n_envs": 8, "learner.n_steps": 128, "learner.lr": 1e-3},
            "paper": {"max_iterations": 2441}}[preset]


def mujoco_preset(preset: str) -> dict[str, Any]:
    """The MuJoCo presets; every one starts each seat from its zoo agent (``learner.init=zoo:v1``: every pool
    member of a seat from version 1, as PATROL's code starts all its members from one pretrained agent; ``--init
    none`` trains from scratch, with the action noise of fresh policies starting at log std -2, see
    ``SB3Config.log_std_init``) and names the game physics, so each run's resolved config records them.

    - ``smoke``: a seconds-long plumbing check for CI: K = 2, 2 iterations, 50-step episodes, one 1 x 64-step
      update per member and iteration, 2 episodes per payoff cell.
    - ``small``: one game x one defense in at most 30 minutes on 2 cores, from the zoo: K = 2, 12 iterations
      of one 4 x 512-step update per member, 8 full-length episodes per cell, MM-FATROL windows of c = 4
      iterations (a = 3, m = 10), so its minimax updates start within the budget; A3C (``sp_a3c``) updates
      every 128 steps, so a 4 x 512-step budget makes 16 gradient steps, as PPO's 4 epochs x 4 minibatches,
      at lr 1e-4 (A3C has no clipped ratio to keep a fine-tuned zoo agent near its start); the stop rule's
      patience is 5 iterations, so it could stop inside the budget, but the 8-episode cells' standard errors
      put its tolerance above ``stop_resolution`` of the payoff span, so it abstains and runs reach the budget.
    - ``paper``: the MM-FATROL paper's K = 4, a = 3, m = 10, c = 300 at the PATROL code's PPO scale (lr 1e-3, 5 epochs) on
      Bansal et al.'s 8 x 2048-step batches, 1500 iterations, 50 episodes per cell: for a cluster, not run here.
    """
    from games.mujoco import DEFAULT_PHYSICS

    _check_preset(preset)
    common = {"game_kwargs.physics": DEFAULT_PHYSICS, "learner.init": "zoo:v1", "learner.log_std_init": -2.0}
    if preset == "smoke":
        return {**common, "max_iterations": 2, "eval_episodes": 2, "learner.n_envs": 1, "learner.n_steps": 64,
                "defense.updates_per_iteration": 1, "defense.pool_size": 2, "game_kwargs.max_cycles": 50}
    if preset == "small":
        return {**common, "max_iterations": 12, "stop_patience": 5, "eval_episodes": 8, "learner.n_envs": 4,
                "learner.n_steps": 512,
                "defense.updates_per_iteration": 1, "defense.pool_size": 2, "defense.window": 4,
                "learner.a3c_n_steps": 128, "learner.a3c_lr": 1e-4}
    return {**common, "max_iterations": 1500, "eval_episodes": 50, "defense.pool_size": 4,
            "learner.learning_rate": 1e-3, "learner.n_epochs": 5, "learner.n_envs": 8, "learner.n_steps": 2048}


ATTACK_SEEDS = {"smoke": 1, "small": 1, "paper": 5}
"""Attack seeds per victim that ``bench attack`` runs when ``--seeds`` is not given (``paper``: Gleave et al.'s 5)."""


SMALL_MUJOCO_ATTACK: dict[str, Any] = {"init": "opponent", "n_envs": 8, "n_steps": 512}
"""The ``small`` MuJoCo attack starts from the victim's original opponent (``init=opponent``), the only starting
point measured to gain on YouShallNotPass's zoo runner within this budget (``results/attack_starts/README.md``
has the curves of each start; from scratch the attack barely moves at this scale). Each 4,096-step PPO update is
8 envs x 512 steps, Gleave et al.'s number of envs: the batched twin steps all 8 games in one call and the victim
answers them in one forward pass, where 2 envs left the twin's pool idle. ``--set init=scratch`` gives Gleave et
al.'s attack, which ``paper`` (20M steps, their 8 x 2048-step batch) keeps as its default; ``smoke`` keeps
scratch too, so it needs no opponent."""


def euclidean_attack(preset: str) -> dict[str, Any]:
    """Euclidean attack budgets per preset, in samples of the one-step games."""
    _check_preset(preset)
    batch = {"smoke": 256, "small": 1024, "paper": 8192}[preset]
    updates = {"smoke": 40, "small": 300, "paper": 500}[preset]
    params = {"smoke": {"n_envs": 2, "n_steps": 128}, "small": {"n_envs": 8, "n_steps": 128}, "paper": {}}[preset]
    return {"steps": batch * updates, "eval_every": batch * max(1, updates // 20), "eval_episodes": 1,
            "params": params}


def mujoco_attack(preset: str) -> dict[str, Any]:
    """MuJoCo attack budgets: ``smoke`` 1 update, seconds; ``small`` 589,824 steps = 144 updates of 4,096 steps
    (``SMALL_MUJOCO_ATTACK``: its batch and start) with 4 evaluations after step 0, each of 200 episodes on the
    same episode seeds as step 0's and the baseline's (``attacks.mujoco_run``), so a row's change from step 0 is
    measured on common random numbers and its interval is a few points wide; the budget at which the attack from
    the opponent first ended 10 points above the zoo blocker (``results/attack_starts/README.md``). Training
    segments are reseeded at every evaluation, so ``eval_every`` is part of the training (36 updates a
    segment). ``paper``: Gleave et al.'s 20M steps with their 8 x 2048-step batch, 5 seeds (``ATTACK_SEEDS``)."""
    _check_preset(preset)
    steps = {"smoke": 2048, "small": 144 * 4096, "paper": 20_000_000}[preset]
    eval_every = {"smoke": 1024, "small": 36 * 4096, "paper": 1_000_000}[preset]
    return {"steps": steps, "eval_every": eval_every,
            "eval_episodes": {"smoke": 2, "small": 200, "paper": 1000}[preset],
            "params": dict(SMALL_MUJOCO_ATTACK) if preset == "small" else {"n_envs": 8} if preset == "paper" else {}}


def _invalid_parameters(game: str, build: Callable[[], Learner]) -> Learner:
    """``build()``, with invalid game parameters turned into one BenchError."""
    try:
        return build()
    except (ValueError, TypeError) as err:
        raise BenchError(f"invalid game parameters for {game}: {err}") from None


def euclidean_learner(game: str, kwargs: dict[str, Any], cfg: Any, algo: str) -> Learner:
    """The Gaussian policy learner of the one-step games, with PPO or A3C updates."""
    from bench.core.gaussian import GaussianLearner
    from bench.core.a3c.gaussian import GaussianA3CLearner

    classes = {"ppo": GaussianLearner, "a3c": GaussianA3CLearner}
    if algo not in classes:
        raise BenchError(f"unknown learner algorithm {algo!r}; valid: {', '.join(classes)}")
    return _invalid_parameters(game, lambda: classes[algo](kwargs, cfg))


def mujoco_learner(game: str, kwargs: dict[str, Any], cfg: Any, algo: str) -> Learner:
    """SB3 PPO for the MuJoCo games, or the asynchronous actor-critic (``bench.core.a3c``) on the same policies.
    The starting point ``cfg.init`` names (``zoo:v<N>``) is looked up in ``bench.core.starts`` and handed to
    either learner."""
    from bench.core.sb3.learner import SB3Learner
    from bench.core.starts import make_start

    if algo not in ("ppo", "a3c"):
        raise BenchError(f"unknown learner algorithm {algo!r}; valid: ppo, a3c")
    if not isinstance(cfg, SB3Config):
        raise BenchError(f"the MuJoCo learner needs an SB3Config, got {type(cfg).__name__}")
    if algo == "a3c":
        from bench.core.a3c.mujoco import MujocoA3CLearner

        return _invalid_parameters(game, lambda: MujocoA3CLearner(game, kwargs, cfg, start=make_start(game, cfg.init)))
    return _invalid_parameters(game, lambda: SB3Learner(game, kwargs, cfg, start=make_start(game, cfg.init)))


def euclidean_scorer(kwargs: dict[str, Any]) -> EuclideanScorer:
    """Distance and exploitability against the game's known minimax and maximin points."""
    from bench.core.convergence import EuclideanScorer

    return EuclideanScorer(kwargs)


@dataclass(frozen=True)
class Family:
    """What one game family brings to the suite. A new family registers here once."""

    title: str
    """How reports name the family's games (its page's heading)."""
    learner_config: type
    """Config class of the family's learner (``RunConfig.learner``)."""
    learner: Callable[[str, dict[str, Any], Any, str], Learner]
    """(game, game kwargs, learner config, algorithm ``ppo``/``a3c``) -> a learner."""
    presets: Callable[[str], dict[str, Any]]
    """Preset name -> dotted-key overrides of a run."""
    schedule: Callable[[str], dict[str, Any]]
    """Game -> the seed's MM-FATROL window settings (``defense.window``, ``acceleration``, ``speed_limit``)."""
    payoffs: tuple[str, ...]
    """Payoff kinds training may use."""
    attack_budgets: Callable[[str], dict[str, Any]]
    """Preset name -> ``AttackConfig`` fields (steps, evaluations, params) but the seed."""
    default_attack: str
    """Registered attack ``bench attack`` runs when none is named."""
    scorer: Callable[[dict[str, Any]], EuclideanScorer] | None
    """Game kwargs -> exact scorer, where victims are measured against known answers; None where they are
    measured by play against opponents (``bench versus``)."""
    zoo: bool
    """Pretrained zoo agents exist for its games (``--init zoo:v<N>``, ``--against zoo``)."""
    checkpointed_attacks: bool
    """Attacks are resumable run folders with a checkpoint per evaluation (``attacks.schema``), not one-shot
    folders written at the end."""
    rendered: bool
    """Its games can be drawn (``bench render``, the report's videos)."""


FAMILIES: dict[str, Family] = {
    # Euclidean outcomes (win/loss/tie) are decided against the known values V_x, V_y: ``win`` payoffs would
    # let training read the answer, so only returns are allowed there.
    "euclidean": Family("Euclidean games", GaussianConfig, euclidean_learner, euclidean_preset, euclidean_schedule,
                        ("return",), euclidean_attack, "ppo", euclidean_scorer,
                        zoo=False, checkpointed_attacks=False, rendered=False),
    # SB3Config's defaults are this family's: rollouts, payoff cells and attacks on the batched twin
    # (``vec_env="batch"``; the SB3 attacks' ``PPOSettings`` are the same class's base), ``dummy`` by choice.
    "mujoco": Family("MuJoCo games", SB3Config, mujoco_learner, mujoco_preset, mujoco_schedule, ("return", "win"),
                     mujoco_attack, "sb3_ppo", None, zoo=True, checkpointed_attacks=True, rendered=True),
}


def family(game: str) -> Family:
    """The registered family of ``game``; an unknown game or family is one clear error."""
    return FAMILIES[family_name(game)]


def family_name(game: str) -> str:
    """The registered family name of ``game`` (its key in ``FAMILIES``); an unknown one is one clear error."""
    try:
        name = games.spec(game).family
    except games.UnknownGameError as err:
        raise BenchError(str(err)) from None
    if name not in FAMILIES:
        raise BenchError(f"game {game!r} is of family {name!r}, which has no run settings; "
                         f"registered: {', '.join(FAMILIES)}")
    return name


def games_of(name: str) -> list[str]:
    """The registered game ids of family ``name``, sorted."""
    return sorted(g for g, s in games.all_specs().items() if s.family == name)


def attack_defaults(preset: str, name: str) -> dict[str, Any]:
    """The attack budgets of family ``name`` at ``preset`` (``Family.attack_budgets``)."""
    _check_preset(preset)
    if name not in FAMILIES:
        raise BenchError(f"unknown game family {name!r}; registered: {', '.join(FAMILIES)}")
    return FAMILIES[name].attack_budgets(preset)
