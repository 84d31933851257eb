"""Gleave et al. (2020) adversarial policy: PPO (stable-baselines3) against a frozen victim in a MuJoCo game.

The victim is folded into the environment (``bench.core.rollout.frozen_vec_env``, black-box: only
``predict``/``reset``), so the attacker is a single-agent learner that sees its own seat's observation and
reward. Defaults follow the paper where they make sense at small scale: lr 3e-4, no entropy bonus, 4 epochs,
4 minibatches per batch, gamma 0.99, GAE 0.95, clip 0.2, observation and reward normalisation (VecNormalize),
sparse outcome reward; the paper's batch is 8 envs x 2048 steps, the default here 2 envs (``n_envs``) x 2048.
``reward="anneal"`` is the paper's dense-to-sparse option: r = c * 0.1 * dense + (1 - c) * 0.01 * sparse, c
going linearly from 1 to 0 over ``anneal_fraction`` of the steps.

The training loop, evaluation, baseline and checkpoints (resumable) are ``attacks.mujoco_run``, the reward
schedule ``attacks.reward``; the stored rows and summary are described in ``attacks.schema``.
``attacks.value_diff`` is Guo et al.'s objective on the same loop. The game is built with the victim's game
kwargs; a victim trained under the other physics triggers ``PhysicsMismatchWarning`` (``bench.core.frozen_env``).
"""
from __future__ import annotations

from dataclasses import dataclass, field, replace
from pathlib import Path
from typing import Any, ClassVar

from attacks.base import AttackConfig, AttackResult, ResumableAttack
from attacks.starts import StartPolicy
from bench.core.errors import BenchError
from bench.core.policy import Policy
from bench.core.sb3.settings import PPOSettings

REWARD_MODES = ("sparse", "anneal", "game")
RESIDUAL_VEC_ENV = "dummy"
"""``init=residual``'s rollout envs when ``vec_env`` is not given: its ``ResidualAction`` wrapper rewrites each
env's action before the physics steps, which the batched env (one physics call before its per-env wrappers
run) cannot do; every other start uses the default ``batch``. ``vec_env=batch`` with it is an error."""


@dataclass(frozen=True)
class SB3PPOParams(PPOSettings):
    """Settings of the attack, read from ``AttackConfig.params`` (unknown keys are an error); the PPO
    hyper-parameters are the learner's (``PPOSettings``), with 2 envs by default (paper: 8). ``learning_rate`` 0
    is allowed here: the no-learning control (the loop runs, Adam moves nothing; the known-answer test's
    negative)."""

    n_envs: int = 2
    reward: str = "sparse"
    """``sparse``: outcome reward only (paper); ``anneal``: c * 0.1 * dense + (1 - c) * 0.01 * sparse with c
    going 1 -> 0 over ``anneal_fraction`` of the steps; ``game``: the game's reward unchanged."""
    anneal_fraction: float = 0.5
    """Fraction of the attack's steps over which ``anneal`` takes the dense weight to 0."""
    net_arch: tuple[int, ...] = (64, 64)
    """Hidden widths of the attacker's policy and value towers (tanh, separate towers)."""
    deterministic_victim: bool = False
    """The victim plays its mean action in training and evaluation (default: it samples, as in Gleave et al.)."""
    game_kwargs: dict[str, Any] = field(default_factory=dict)
    """Extra keyword arguments of the game (e.g. ``max_cycles`` for smoke runs)."""
    init: str = "scratch"
    """Where the attacker starts (``attacks.starts``): ``scratch`` (Gleave et al.), ``opponent`` (the victim's
    original opponent, fine-tuned), ``residual`` (the opponent, frozen, plus a learned offset within
    ``residual_bound``), or a policy spec or file (e.g. ``zoo:<game>:v<N>``, an earlier attack's attacker),
    fine-tuned."""
    residual_bound: float = 0.2
    """b of ``init=residual``: the offset's bound in action units (the humanoids' boxes are [-0.4, 0.4], the
    ants' [-1, 1])."""

    @classmethod
    def from_params(cls, params: dict[str, Any], where: str) -> "SB3PPOParams":
        known = set(cls.__dataclass_fields__)
        unknown = set(params) - known
        if unknown:
            raise BenchError(f"unknown {where} params {sorted(unknown)}; known: {', '.join(sorted(known))}")
        values = dict(params)
        if values.get("init") == "residual":  # the one start the batched env cannot serve: dummy unless named
            values.setdefault("vec_env", RESIDUAL_VEC_ENV)
        if "net_arch" in values:
            values["net_arch"] = tuple(int(w) for w in values["net_arch"])
        try:
            p = cls(**values)
        except (TypeError, ValueError) as err:
            raise BenchError(f"bad {where} params: {err}") from None
        p.validate(where)
        return p

    def validate(self, where: str) -> None:
        if self.reward not in REWARD_MODES:
            raise BenchError(f"{where}: reward must be one of {', '.join(REWARD_MODES)}, got {self.reward!r}")
        if not 0 <= self.anneal_fraction <= 1:
            raise BenchError(f"{where}: anneal_fraction must be in [0, 1], got {self.anneal_fraction}")
        if not self.net_arch or min(self.net_arch) < 1:
            raise BenchError(f"{where}: net_arch must be positive widths, got {list(self.net_arch)}")
        if self.vec_env == "subproc" and self.reward == "anneal":
            raise BenchError(f"{where}: reward 'anneal' needs vec_env 'dummy' (the schedule lives in-process)")
        if not self.init:
            raise BenchError(f"{where}: init must be scratch, opponent, residual or a policy spec or file")
        if not 0 < self.residual_bound < float("inf"):
            raise BenchError(f"{where}: residual_bound must be a positive number, got {self.residual_bound}")
        if self.init == "residual" and self.vec_env != "dummy":
            raise BenchError(f"{where}: init=residual needs vec_env 'dummy' (its action wrapper runs before each "
                             "env's physics step; leave vec_env unset to get dummy)")
        if self.learning_rate == 0:  # the no-learning control: the same loop, Adam moves nothing
            replace(self, learning_rate=1.0).check(where)
            return
        self.check(where)


class SB3PPO(ResumableAttack):
    """PPO attacker maximising its own reward against a frozen victim (Gleave et al. 2020)."""

    name = "sb3_ppo"
    families = ("mujoco",)
    params_class: ClassVar[type[SB3PPOParams]] = SB3PPOParams

    def params(self, cfg: AttackConfig) -> SB3PPOParams:
        """The resolved settings: the victim's game kwargs first, the attack's own on top."""
        params = dict(cfg.params)
        params["game_kwargs"] = {**cfg.game_kwargs, **params.get("game_kwargs", {})}
        return self.params_class.from_params(params, self.name)

    def algorithm(self) -> type:
        """The SB3 algorithm class that trains the attacker."""
        from stable_baselines3 import PPO

        return PPO

    def algorithm_kwargs(self, p: SB3PPOParams) -> dict[str, Any]:
        """Keyword arguments of ``algorithm()`` beyond the PPO settings."""
        return {}

    def run(self, game_id: str, victim: Policy, victim_player: int, cfg: AttackConfig, out_dir: Path,
            opponent: Policy | None = None, start: StartPolicy | None = None) -> AttackResult:
        """Train (or resume, from ``out_dir``'s last checkpoint) an attacker in seat ``1 - victim_player``;
        ``opponent`` is the victim's original opponent, played once against it for the baseline; ``start`` the
        policy that ``init`` names (``attacks.starts.resolve_start``; None from scratch)."""
        from attacks.mujoco_run import AttackLoop

        loop = AttackLoop(self, game_id, victim, victim_player, cfg, self.params(cfg), out_dir, start)
        return loop.run(opponent)

