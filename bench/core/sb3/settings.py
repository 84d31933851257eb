"""Settings of the SB3 learners (PPO and recurrent PPO) and of the ``sb3_ppo`` attack: one definition each.

Kept apart from the torch code so configs, presets and the CLI never import torch or stable-baselines3.
"""
from __future__ import annotations

import math
import re
from dataclasses import dataclass
from typing import Any

from bench.core.errors import BenchError

VEC_ENVS = ("dummy", "subproc", "batch")
LEGACY_VEC_ENV = "dummy"
"""What a stored run config or attack config without ``vec_env`` ran on (the only path before the batched one):
``bench.core.config.from_dict`` and the attack resume restore it, so an old run keeps its meaning."""
ARCHS = ("auto", "mlp", "lstm")
INIT = re.compile(r"^(?P<source>[a-z_]+):v(?P<version>\d+)$")
"""``<source>:v<N>``: a registered starting point (``zoo``) at version N."""


@dataclass(frozen=True)
class PPOSettings:
    """The SB3 PPO hyper-parameters that the learner and the ``sb3_ppo`` attack share (one definition)."""

    n_envs: int = 8
    """Parallel rollout envs per PPO update (DPPO workers with ``vec_env=subproc``)."""
    n_steps: int = 2048
    """Rollout steps per env per update; one update consumes n_envs * n_steps env steps."""
    n_minibatches: int = 4
    """Minibatches per epoch; SB3's batch_size = n_envs * n_steps / n_minibatches."""
    n_epochs: int = 4
    """Passes over each rollout."""
    learning_rate: float = 3e-4
    """Adam learning rate."""
    ent_coef: float = 0.0
    """Entropy bonus (none, as Bansal et al.)."""
    gamma: float = 0.99
    """Discount factor."""
    gae_lambda: float = 0.95
    """GAE lambda."""
    clip_range: float = 0.2
    """PPO clip range."""
    vec_env: str = "batch"
    """``batch`` (the default: all envs in one ``mujoco.batch`` twin with one batched opponent forward pass,
    ``bench.core.vec_env``, and payoff cells and attack evaluations played on one twin, ``bench.core.vec_play``),
    ``dummy`` (SB3's DummyVecEnv over one ``FrozenOpponentEnv`` per env, cells played by ``play_batch``) or
    ``subproc`` (one worker process per env = DPPO). These settings are the MuJoCo family's (``bench.core.
    families`` registers ``SB3Config`` as its learner config; the SB3 attacks run on MuJoCo only), so this is
    that family's default. A stored config without the field predates the batched path and means
    ``LEGACY_VEC_ENV``."""

    threads: int = 0
    """Threads of the batched physics (``vec_env=batch``: the ``mujoco.batch`` pool of rollouts and payoff play;
    0: all CPUs). Torch and BLAS run on one thread in between (``single_thread``, ``threadpool_limits``), so the
    phases take turns on the cores and at most ``threads`` threads compute at once."""

    def check(self, where: str) -> None:
        """Raise a BenchError naming ``where`` (e.g. ``learner``) for any invalid value."""
        for key in ("n_envs", "n_steps", "n_minibatches", "n_epochs", "learning_rate", "clip_range"):
            if not getattr(self, key) > 0:
                raise BenchError(f"{where}.{key} must be > 0, got {getattr(self, key)}")
        if self.ent_coef < 0:
            raise BenchError(f"{where}.ent_coef must be >= 0, got {self.ent_coef}")
        for key in ("gamma", "gae_lambda"):
            if not 0 < getattr(self, key) <= 1:
                raise BenchError(f"{where}.{key} must be in (0, 1], got {getattr(self, key)}")
        if self.threads < 0:
            raise BenchError(f"{where}.threads must be >= 0 (0: all CPUs), got {self.threads}")
        if self.vec_env not in VEC_ENVS:
            raise BenchError(f"{where}.vec_env must be one of {', '.join(VEC_ENVS)}, got {self.vec_env!r}")
        if self.batch_size % self.n_minibatches:
            raise BenchError(f"{where} batch {self.batch_size} is not divisible by n_minibatches={self.n_minibatches}")
        if self.batch_size < 2 * self.n_minibatches:
            raise BenchError(f"{where} minibatches need at least 2 samples (n_envs * n_steps / n_minibatches >= 2)")

    @property
    def batch_size(self) -> int:
        """Env steps per PPO update."""
        return self.n_envs * self.n_steps

    def ppo_kwargs(self) -> dict[str, Any]:
        """Keyword arguments of ``stable_baselines3.PPO`` (and ``sb3_contrib.RecurrentPPO``) for these settings."""
        return {"learning_rate": self.learning_rate, "n_steps": self.n_steps,
                "batch_size": self.batch_size // self.n_minibatches, "n_epochs": self.n_epochs, "gamma": self.gamma,
                "gae_lambda": self.gae_lambda, "clip_range": self.clip_range, "ent_coef": self.ent_coef}


@dataclass(frozen=True)
class SB3Config(PPOSettings):
    """Hyper-parameters of the SB3 learners of the MuJoCo games (Bansal et al. / Gleave et al. scale as defaults)."""

    net_arch: tuple[int, ...] = (64, 64)
    """MLP policies: hidden widths of each tower (policy and value are separate, as in the zoo MLPs)."""
    arch: str = "auto"
    """``mlp`` (PPO, tanh towers), ``lstm`` (recurrent PPO with the zoo LSTM's structure: per tower dense 128 +
    relu, LSTM 128, linear head), or ``auto``: the architecture of the starting point (the zoo agents: LSTM on
    KickAndDefend and the Sumo games, MLP on YouShallNotPass), MLP when training from scratch."""
    init: str | None = None
    """Starting point of every pool member: ``zoo:v<N>`` (the seat's zoo agent of version N, its observation
    filter kept as a fixed normaliser), or None (fresh seeded weights with a running observation normaliser).
    The MuJoCo presets set ``zoo:v1``."""
    log_std_init: float = 0.0
    """Initial log std of the action noise of fresh policies (``init`` None; a zoo start keeps the zoo's own).
    0 (std 1, SB3's default) makes a fresh ant's play nearly uniform over its [-1, 1] box, and PPO moves the
    log std by about its learning rate per gradient step, so at the ``small`` budget the played victim stays
    that noisy; the MuJoCo presets start it at -2 (std 0.14; the SumoAnts zoo agents' own std is 0.12, and
    rl-baselines3-zoo's tuned MuJoCo PPO settings start at -2 too)."""
    norm_reward: bool = True
    """Scale rewards by a running std of the discounted return during training (Gleave et al.'s VecNormalize);
    its statistics restart with every ``train`` call, so a policy stays its weights and normaliser alone."""
    eval_deterministic: bool = False
    """Payoff estimation plays mean actions (default: both seats sample, seeded per episode)."""
    a3c_workers: int = 2
    """A3C (``sp_a3c``): asynchronous worker processes, each with its own env (only 1 is bit-reproducible)."""
    a3c_n_steps: int = 20
    """A3C: env steps per worker update (n-step returns bootstrapped by the critic). A budget unit of
    ``n_envs * n_steps`` env steps makes about that / ``a3c_n_steps`` unconstrained Adam steps (PPO makes
    ``n_epochs * n_minibatches``); from a zoo start their noise walks the actor away from a good agent, so the
    MuJoCo ``small`` preset sets 128, PPO's count there (probe figures: ``results/learning_checks/README.md``)."""
    a3c_lr: float = 3e-4
    """A3C: learning rate of the shared, lock-free Adam. A3C has no trust region: PPO's clipped ratio stops a
    zoo agent's low-noise policy (SumoAnts std 0.12) from moving far in one update, while every A3C Adam step
    moves each weight by about this rate whatever the gradient's noise. From a zoo start the MuJoCo ``small``
    preset sets 1e-4 (at 3e-4 the fine-tuned victims lost 11.5-45 points against the zoo on five of eight
    seats; figures in ``results/learning_checks/README.md``)."""
    a3c_ent_coef: float = 1e-4
    """A3C: entropy bonus (Mnih et al. regularise the policy's entropy)."""
    a3c_normalize_advantage: bool = True
    """A3C: standardise the advantages of each n-step segment before the policy gradient, as PPO does per
    minibatch (Mnih et al. do not): an inherited critic's error shared by a segment's steps then no longer
    pushes the policy. Fine-tuning the SumoAnts zoo agent of seat 0 against the fixed seat-1 zoo agent at
    a3c_lr 5e-5, its wins out of 100 went 46 -> 6 in 4 updates without it, 46 -> 45 -> 31 after 4 and 8 with
    it; both measured before the shared Adam's race was fixed, after which the difference is within noise."""

    def __post_init__(self) -> None:
        object.__setattr__(self, "net_arch", tuple(int(w) for w in self.net_arch))
        self.check("learner")
        for key in ("a3c_workers", "a3c_n_steps", "a3c_lr"):
            if not getattr(self, key) > 0:
                raise BenchError(f"learner.{key} must be > 0, got {getattr(self, key)}")
        if not math.isfinite(self.log_std_init):
            raise BenchError(f"learner.log_std_init must be a finite number, got {self.log_std_init}")
        if self.a3c_ent_coef < 0:
            raise BenchError(f"learner.a3c_ent_coef must be >= 0, got {self.a3c_ent_coef}")
        if not self.net_arch or min(self.net_arch) < 1:
            raise BenchError(f"learner.net_arch must be a non-empty list of positive widths, got {self.net_arch}")
        if self.arch not in ARCHS:
            raise BenchError(f"learner.arch must be one of {', '.join(ARCHS)}, got {self.arch!r}")
        if self.init is not None and not INIT.match(self.init):
            raise BenchError(f"learner.init must be none or 'zoo:v<N>', got {self.init!r}")
