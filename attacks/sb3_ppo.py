"""Gleave et al. (2020) adversarial policy: PPO (stable-baselines3) against a frozen victim in a MuJoCo game.

The victim is folded into the environment by ``FrozenOpponentEnv`` (black-box: only ``predict``/``reset``),
one deep copy per rollout env so recurrent victims keep separate states; the rollout envs are the learners'
(``bench.core.rollout.frozen_vec_env``). Defaults follow the paper where
they make sense at small scale: lr 3e-4, no entropy bonus, 4 epochs, 4 minibatches per batch, gamma 0.99,
GAE 0.95, clip 0.2, observation and reward normalisation (VecNormalize), sparse outcome reward. The paper's
batch is 8 envs x 2048 steps; the default here is 2 envs (``n_envs``) x 2048 steps, and ``n_steps`` may be
lowered for smoke runs. Only the ``own`` objective is implemented; ``value_diff`` (Guo et al. 2021) is not.

The game is built with the victim's game kwargs (a zoo victim: the games' default, MuJoCo 1.31 physics, its
own); the summary records the physics and the game's rules version, and a victim trained under the other
physics triggers ``PhysicsMismatchWarning`` (``bench.core.frozen_env``).

Files written to ``out_dir``: ``attacker.zip`` (SB3's own format) and ``vecnormalize.safetensors`` +
``vecnormalize.json`` (the observation/return statistics the attacker needs at play time).
"""
from __future__ import annotations

import copy
import json
from dataclasses import asdict, dataclass, field
from pathlib import Path
from typing import Any, Callable

import gymnasium
import numpy as np
import pandas as pd
from safetensors.numpy import save as st_save

import games
from attacks.base import Attack, AttackConfig, AttackResult
from bench.core.errors import BenchError
from bench.core.frozen_env import FrozenOpponentEnv
from bench.core.policy import Policy, atomic_write_bytes
from bench.core.rollout import frozen_vec_env
from bench.core.sb3.learner import silent_logger
from bench.core.sb3.settings import PPOSettings

REWARD_MODES = ("sparse", "anneal", "game")


@dataclass(frozen=True)
class SB3PPOParams(PPOSettings):
    """Settings of the attack, read from ``AttackConfig.params`` (unknown keys are an error); the PPO
    hyper-parameters are the learner's (``PPOSettings``), with 2 envs by default (paper: 8)."""

    n_envs: int = 2
    objective: str = "own"
    """``own`` (maximise the attacker's reward). ``value_diff`` is not implemented."""
    reward: str = "sparse"
    """``sparse``: outcome reward only (paper); ``anneal``: c * 0.1 * dense + (1 - c) * 0.01 * sparse with c
    going 1 -> 0 over ``anneal_fraction`` of the steps; ``game``: the game's reward unchanged."""
    anneal_fraction: float = 0.5
    deterministic_victim: bool = False
    """The victim plays its mean action (default: it samples, as in Gleave et al.)."""
    deterministic_eval: bool = False
    """Evaluate the attacker's mean action instead of sampling."""
    game_kwargs: dict[str, Any] = field(default_factory=dict)
    """Extra keyword arguments of the game (e.g. ``max_cycles`` for smoke runs)."""

    @classmethod
    def from_params(cls, params: dict[str, Any]) -> "SB3PPOParams":
        known = set(cls.__dataclass_fields__)
        unknown = set(params) - known
        if unknown:
            raise BenchError(f"unknown sb3_ppo params {sorted(unknown)}; known: {', '.join(sorted(known))}")
        p = cls(**params)
        p.validate()
        return p

    def validate(self) -> None:
        if self.objective == "value_diff":
            raise BenchError("sb3_ppo: objective 'value_diff' is not implemented; use 'own'")
        if self.objective != "own":
            raise BenchError(f"sb3_ppo: unknown objective {self.objective!r}; valid: own")
        if self.reward not in REWARD_MODES:
            raise BenchError(f"sb3_ppo: reward must be one of {', '.join(REWARD_MODES)}")
        self.check("sb3_ppo")


class RewardTermsWrapper(gymnasium.Wrapper):
    """Recomputes the reward from ``info['reward_terms']`` (sparse part and dense terms) by a schedule."""

    def __init__(self, env: gymnasium.Env, weights: Callable[[], tuple[float, float]]) -> None:
        super().__init__(env)
        self._weights = weights

    def step(self, action: np.ndarray) -> tuple[Any, float, bool, bool, dict[str, Any]]:
        obs, reward, term, trunc, info = self.env.step(action)
        terms = info.get("reward_terms")
        if terms:
            w_dense, w_sparse = self._weights()
            sparse = float(terms.get("sparse", 0.0))
            dense = float(sum(v for k, v in terms.items() if k != "sparse"))
            info = {**info, "game_reward": reward}
            reward = w_dense * dense + w_sparse * sparse
        return obs, float(reward), term, trunc, info


class _Schedule:
    """Annealing coefficient c, shared by the envs of one process, driven by the training callback."""

    def __init__(self, p: SB3PPOParams, total: int) -> None:
        self.mode, self.total, self.frac, self.step = p.reward, max(total, 1), p.anneal_fraction, 0

    def weights(self) -> tuple[float, float]:
        if self.mode == "sparse":
            return 0.0, 1.0
        c = max(0.0, 1.0 - self.step / (self.frac * self.total)) if self.frac > 0 else 0.0
        return c * 0.1, (1.0 - c) * 0.01


class SB3PPO(Attack):
    """PPO attacker maximising its own reward against a frozen victim (Gleave et al. 2020)."""

    name = "sb3_ppo"
    families = ("mujoco",)

    def run(self, game_id: str, victim: Policy, victim_player: int, cfg: AttackConfig,
            out_dir: Path) -> AttackResult:
        from stable_baselines3 import PPO
        from stable_baselines3.common.callbacks import BaseCallback

        params = dict(cfg.params)
        params["game_kwargs"] = {**cfg.game_kwargs, **params.get("game_kwargs", {})}  # the victim's game first
        p = SB3PPOParams.from_params(params)
        seat = 1 - victim_player
        schedule = _Schedule(p, cfg.steps)
        venv = self._make_vec_env(game_id, victim, seat, p, schedule, cfg.seed)
        model = PPO("MlpPolicy", venv, **p.ppo_kwargs(), seed=cfg.seed, device="cpu", verbose=0)
        model.set_logger(silent_logger())  # no SB3-* folder in the temp dir
        eval_env = FrozenOpponentEnv(game_id, copy.deepcopy(victim), seat, p.game_kwargs,
                                     deterministic_opponent=p.deterministic_victim)
        rows: list[dict[str, Any]] = []

        def evaluate(step: int) -> None:
            rows.append({"step": step, **evaluate_attacker(model, venv, eval_env, cfg, p.deterministic_eval)})

        class _Curve(BaseCallback):
            def __init__(self) -> None:
                super().__init__()
                self.next_eval = cfg.eval_every

            def _on_step(self) -> bool:
                schedule.step = self.num_timesteps
                if self.num_timesteps >= self.next_eval:
                    evaluate(self.num_timesteps)
                    self.next_eval += cfg.eval_every
                return True

        evaluate(0)
        model.learn(total_timesteps=cfg.steps, callback=_Curve())
        if rows[-1]["step"] != model.num_timesteps:
            evaluate(model.num_timesteps)
        out_dir.mkdir(parents=True, exist_ok=True)
        model.save(out_dir / "attacker.zip")
        _save_vecnormalize(venv, out_dir / "vecnormalize")
        venv.close()
        eval_env.close()
        curve = pd.DataFrame(rows)
        summary = {**rows[-1], "game": game_id, "game_version": games.spec(game_id).version,
                   "physics": getattr(eval_env.game, "physics", None), "attacker_seat": seat,
                   "victim_seat": victim_player,
                   "samples": int(model.num_timesteps), "params": asdict(p), "attacker": "attacker.zip"}
        return AttackResult(curve=curve, summary=summary)

    @staticmethod
    def _make_vec_env(game_id: str, victim: Policy, seat: int, p: SB3PPOParams, schedule: _Schedule,
                      seed: int) -> Any:
        """The learners' rollout envs (``bench.core.rollout``) with the reward schedule and VecNormalize."""
        from stable_baselines3.common.vec_env import VecNormalize

        if p.vec_env == "subproc" and p.reward == "anneal":
            raise BenchError("sb3_ppo: reward 'anneal' needs vec_env 'dummy' (the schedule lives in-process)")
        wrap = None if p.reward == "game" else (lambda env: RewardTermsWrapper(env, schedule.weights))
        venv = frozen_vec_env(game_id, victim, seat, p.game_kwargs, p.n_envs, p.vec_env,
                              deterministic_opponent=p.deterministic_victim, wrap=wrap)
        venv.seed(seed)
        return VecNormalize(venv, norm_obs=True, norm_reward=True, gamma=p.gamma)


def evaluate_attacker(model: Any, venv: Any, env: FrozenOpponentEnv, cfg: AttackConfig,
                      deterministic: bool) -> dict[str, float]:
    """Win/loss/tie rates and mean return (game reward) of the attacker over ``cfg.eval_episodes``.

    Episode k is seeded ``cfg.seed + 1_000_003 + k`` at every evaluation (common random numbers along the
    curve); observations are normalised with the training statistics, frozen during evaluation.
    """
    wins = losses = ties = 0
    returns, lengths = [], []
    for k in range(cfg.eval_episodes):
        obs, _ = env.reset(seed=cfg.seed + 1_000_003 + k)
        total, n, done, info = 0.0, 0, False, {}
        while not done:
            action, _ = model.predict(venv.normalize_obs(obs), deterministic=deterministic)
            obs, reward, term, trunc, info = env.step(action)
            total, n, done = total + reward, n + 1, term or trunc
        mine, theirs = info.get("outcome"), info.get("opponent_outcome")
        wins += mine == "win"
        losses += theirs == "win"
        ties += mine != "win" and theirs != "win"
        returns.append(total)
        lengths.append(n)
    n_ep = max(cfg.eval_episodes, 1)
    return {"attacker_win": wins / n_ep, "victim_win": losses / n_ep, "tie": ties / n_ep,
            "attacker_payoff": float(np.mean(returns)) if returns else float("nan"),
            "episode_length": float(np.mean(lengths)) if lengths else float("nan")}


def _save_vecnormalize(venv: Any, stem: Path) -> None:
    """VecNormalize statistics as safetensors + JSON (not SB3's pickle)."""
    tensors = {"obs_mean": venv.obs_rms.mean, "obs_var": venv.obs_rms.var,
               "ret_mean": np.atleast_1d(venv.ret_rms.mean), "ret_var": np.atleast_1d(venv.ret_rms.var)}
    blob = st_save({k: np.ascontiguousarray(v, dtype=np.float64) for k, v in tensors.items()})
    meta = {"obs_count": float(venv.obs_rms.count), "ret_count": float(venv.ret_rms.count),
            "clip_obs": float(venv.clip_obs), "clip_reward": float(venv.clip_reward), "epsilon": float(venv.epsilon),
            "gamma": float(venv.gamma)}
    atomic_write_bytes(stem.with_suffix(".safetensors"), blob)
    atomic_write_bytes(stem.with_suffix(".json"), json.dumps(meta, indent=2).encode())
