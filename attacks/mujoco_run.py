"""The resumable loop of the SB3 attacks on MuJoCo victims (``sb3_ppo``, ``value_diff``): train, evaluate,
checkpoint, and the Figure-1 baseline. What it stores is listed in ``attacks.schema``.

Why segments: an attack is cut into one segment of whole PPO updates per evaluation period (``eval_every``
rounded up to whole updates of ``n_envs * n_steps`` steps). Each segment starts only from what the previous
checkpoint holds (the SB3 model with its critic(s) and Adam moments, the VecNormalize statistics, the step
count): its rollout envs are built afresh and seeded from (attack seed, segment), the victim's copies are
reseeded from the same, and the global random streams (random, numpy, torch) too. A segment is then a pure
function of the checkpoint and its index, so an attack resumed from checkpoint k writes exactly the rows of the
uninterrupted attack. The price: each env's unfinished episode is dropped at every evaluation.

Evaluation: every segment ends with ``eval_episodes`` games of the attacker against the victim, played as one
vectorised batch (``bench.core.vec_play.play``: on one batched twin with ``vec_env=batch``, else on
ParallelEnvs; both seed episode e alike) with the same episode seeds at every evaluation
(common random numbers along the curve) and for the baseline (the victim's original opponent in the attacker's seat),
played once before training. The attacker samples its actions, as in training; the victim samples unless
``deterministic_victim``.
"""
from __future__ import annotations

import json
import math
import shutil
import time
from dataclasses import asdict
from pathlib import Path
from typing import Any

import numpy as np
from safetensors.numpy import load as st_load
from safetensors.numpy import save as st_save

import games
from attacks.base import AttackConfig, AttackResult
from attacks.reward import RewardSchedule, RewardTermsWrapper
from attacks.schema import outcome_row
from attacks.starts import StartPolicy, start_fields
from bench.core.errors import BenchError
from bench.core.exec.executors import one_line
from bench.core.policy import Policy, atomic_write_bytes, save_policy
from bench.core.rollout import frozen_vec_env
from bench.core.seeding import ATTACK, derive
from bench.core.store import Run, read_json, write_csv, write_json
from bench.core.vec_play import play
from games.players import PLAYERS

VICTIM, GLOBAL, EVAL_EPISODES, ATTACKER_INIT = range(11, 15)
"""Purposes of the attack's random streams under (attack seed, ATTACK, purpose, segment); 15-17 are the
trainee's (``attacks.trainee``)."""
BASELINE = "baseline.json"
NORM = "vecnormalize"
MODEL = "model.zip"
ATTACKER = "attacker"


class AlwaysSampling:
    """A batched policy that samples its actions whatever ``deterministic`` it is asked for (so the victim's
    mode in ``play_batch`` does not switch the attacker's)."""

    def __init__(self, policy: Any) -> None:
        self._policy = policy

    def __getattr__(self, name: str) -> Any:
        return getattr(self._policy, name)

    def actions(self, means: np.ndarray, deterministic: bool, rngs: list[np.random.Generator]) -> np.ndarray:
        return self._policy.actions(means, False, rngs)

    def reseeded(self, seed: int) -> "AlwaysSampling":
        return AlwaysSampling(self._policy.reseeded(seed))

    def predict(self, obs: np.ndarray, deterministic: bool = True) -> np.ndarray:
        return self._policy.predict(obs, False)


class AttackLoop:
    """One attack (one victim, seat and attack seed) in its folder; ``run`` starts or resumes it."""

    def __init__(self, attack: Any, game_id: str, victim: Policy, victim_player: int, cfg: AttackConfig,
                 params: Any, out_dir: Path, start: StartPolicy | None = None) -> None:
        from attacks.trainee import make_trainee

        self.attack, self.game_id, self.victim, self.cfg, self.p = attack, game_id, victim, cfg, params
        self.victim_seat, self.seat = victim_player, 1 - victim_player
        self.run_dir = Run(Path(out_dir))
        self.schedule = RewardSchedule(params.reward, cfg.steps, params.anneal_fraction)
        probe = games.make(game_id, **params.game_kwargs)
        me = PLAYERS[self.seat]
        self.obs_size = int(probe.observation_space(me).shape[0])
        self.act_low, self.act_high = probe.action_space(me).low, probe.action_space(me).high
        self.physics = getattr(probe, "physics", None)
        probe.close()
        batch = params.batch_size
        self.total_updates = max(1, math.ceil(cfg.steps / batch))
        self.per_segment = max(1, math.ceil(cfg.eval_every / batch))
        self.segments = math.ceil(self.total_updates / self.per_segment)
        self.start_ref = start.ref if start is not None else None
        self.trainee = make_trainee(self, start)
        """What PPO trains: from scratch, a fine-tuned start, or a residual offset (``attacks.trainee``)."""

    # -- the loop ----------------------------------------------------------------------------------------
    def run(self, opponent: Policy | None) -> AttackResult:
        from bench.core.sb3.learner import single_thread

        with single_thread():
            state = self._resume()
            if state is None:
                state = self._start(opponent)
            k, model, norm, baseline = state
            while k < self.segments:
                k += 1
                tic = time.perf_counter()
                norm = self._train_segment(model, norm, k)
                train_s = time.perf_counter() - tic
                self._evaluate_and_checkpoint(k, model, norm, train_s)
            return self._finish(model, norm, baseline)

    def new_model(self, venv: Any, seed: int) -> Any:
        """The attacker's fresh PPO model on ``venv``, from its starting point (``bench perf --vector`` times
        one update of the same model)."""
        model = self.trainee.algorithm()(self.trainee.policy_name, venv, **self.p.ppo_kwargs(),
                                         **self.attack.algorithm_kwargs(self.p),
                                         policy_kwargs=self.trainee.policy_kwargs(), seed=seed, device="cpu",
                                         verbose=0)
        self.trainee.prepare(model)
        return model

    def _start(self, opponent: Policy | None) -> tuple[int, Any, dict[str, np.ndarray], dict[str, Any]]:
        self.run_dir.read_rows(0)  # a row left by an attempt killed before its first checkpoint is dropped
        baseline = self._baseline(opponent)
        write_json(self.run_dir.file(BASELINE), baseline)
        venv = self._venv(0, None)
        try:
            model = self.new_model(venv, derive(self.cfg.seed, ATTACK, ATTACKER_INIT) % 2**31)
            norm = norm_state(venv)
        finally:
            venv.close()
        from bench.core.sb3.learner import silent_logger

        model.set_logger(silent_logger())
        self._evaluate_and_checkpoint(0, model, norm, 0.0)
        return 0, model, norm, baseline

    def _resume(self) -> tuple[int, Any, dict[str, np.ndarray], dict[str, Any]] | None:
        """The last checkpoint's (segment, model, normaliser state, baseline), rows cut back to it; None if
        the attack has no checkpoint yet."""
        latest = self.run_dir.latest_checkpoint()
        if latest is None:
            return None
        k, folder = latest
        from bench.core.sb3.learner import silent_logger

        try:
            model = self.trainee.algorithm().load(folder / MODEL, env=None, device="cpu",
                                                  custom_objects={"policy_kwargs": self.trainee.policy_kwargs()})
        except Exception as err:  # noqa: BLE001 - SB3 raises many kinds for a damaged zip
            raise BenchError(f"corrupt attack checkpoint {folder / MODEL}: {one_line(err)}") from None
        model.set_logger(silent_logger())
        norm = read_norm(folder / NORM)
        self.run_dir.read_rows(k + 1)  # a torn or extra row from a kill is cut back to the checkpoint
        baseline = read_json(self.run_dir.file(BASELINE))
        return k, model, norm, baseline

    def _train_segment(self, model: Any, norm: dict[str, np.ndarray], k: int) -> dict[str, np.ndarray]:
        """Segment k's PPO updates on fresh envs seeded from (seed, k); returns the normaliser state.
        ``set_random_seed`` seeds random, numpy, torch, the action space and the envs from (seed, k)."""
        from stable_baselines3.common.callbacks import BaseCallback

        schedule = self.schedule

        class _Step(BaseCallback):
            def _on_step(self) -> bool:
                schedule.step = self.num_timesteps
                return True

        updates = min(self.per_segment, self.total_updates - (k - 1) * self.per_segment)
        venv = self._venv(k, norm)
        try:
            model.set_env(venv)  # forces a reset: the envs start fresh, seeded
            model.set_random_seed(derive(self.cfg.seed, ATTACK, GLOBAL, k) % 2**31)
            schedule.step = model.num_timesteps
            model.learn(total_timesteps=updates * self.p.batch_size, reset_num_timesteps=False, callback=_Step())
            return norm_state(venv)
        finally:
            venv.close()

    def _venv(self, k: int, norm: dict[str, np.ndarray] | None) -> Any:
        """Segment k's rollout envs: the victim folded in (its copies seeded from (seed, k)), the reward
        schedule, VecNormalize (observations and returns) continued from ``norm``."""
        from stable_baselines3.common.vec_env import VecNormalize

        from bench.core.sb3 import normalize

        inner = self.trainee.wrap(k) or (lambda env: env)
        raw = frozen_vec_env(self.game_id, self.victim, self.seat, self.p.game_kwargs, self.p.n_envs, self.p.vec_env,
                             opponent_seed=derive(self.cfg.seed, ATTACK, VICTIM, k),
                             deterministic_opponent=self.p.deterministic_victim,
                             wrap=lambda env: RewardTermsWrapper(inner(env), self.schedule), threads=self.p.threads)
        venv = VecNormalize(raw, norm_obs=self.trainee.norm_obs, norm_reward=True, clip_obs=normalize.CLIP,
                            gamma=self.p.gamma, epsilon=normalize.EPS)
        if norm is not None:
            apply_norm(venv, norm)
        return venv

    # -- evaluation, checkpoints, the end ----------------------------------------------------------------
    def attacker_policy(self, model: Any, norm: dict[str, np.ndarray]) -> Any:
        """The attacker as a project policy that maps raw observations to actions anywhere (``attacks.trainee``)."""
        return self.trainee.attacker(model, norm)

    def _play(self, attacker: Policy) -> dict[str, Any]:
        """``eval_episodes`` games of ``attacker`` (in the attacker's seat) against the victim, seeded the same
        at every evaluation."""
        pols = (attacker, self.victim) if self.seat == 0 else (self.victim, attacker)
        seed, episodes = derive(self.cfg.seed, ATTACK, EVAL_EPISODES), self.cfg.eval_episodes
        result = play(self.game_id, self.p.game_kwargs, pols, episodes, seed, self.p.deterministic_victim,
                      self.p.vec_env, self.p.threads)
        return outcome_row(result, self.seat)

    def _baseline(self, opponent: Policy | None) -> dict[str, Any]:
        if opponent is None:
            return {"baseline_win": None, "baseline_victim_win": None, "baseline_tie": None,
                    "baseline_episodes": 0, "baseline_samples": 0}
        row = self._play(opponent)
        return {"baseline_win": row["attacker_win"], "baseline_victim_win": row["victim_win"],
                "baseline_tie": row["tie"], "baseline_episodes": row["episodes"],
                "baseline_samples": int(round(row["episode_length"] * row["episodes"]))}

    def _evaluate_and_checkpoint(self, k: int, model: Any, norm: dict[str, np.ndarray], train_s: float) -> None:
        """Evaluate, append the row (then the checkpoint, so a kill between them loses nothing committed)."""
        tic = time.perf_counter()
        attacker = self.attacker_policy(model, norm)
        ev = float(getattr(model, "victim_value_ev", float("nan")))
        row = {"step": int(model.num_timesteps), **self._play(AlwaysSampling(attacker)),
               "victim_value_ev": ev if k and math.isfinite(ev) else None}  # JSON has no NaN
        eval_s = time.perf_counter() - tic
        steps = self._segment_steps(k)
        self.run_dir.append_row(row, {"step": row["step"], "train_s": train_s, "eval_s": eval_s,
                                      "steps_per_s": steps / train_s if train_s > 0 else None})
        folder = self.run_dir.checkpoint_dir(k)
        shutil.rmtree(folder, ignore_errors=True)  # an uncommitted leftover of a killed attempt
        folder.mkdir(parents=True)
        model.save(folder / MODEL)
        write_norm(folder / NORM, norm)
        self._save_attacker(attacker, folder / ATTACKER)
        self.run_dir.commit_checkpoint(k)

    def _segment_steps(self, k: int) -> int:
        if k == 0:
            return 0
        return min(self.per_segment, self.total_updates - (k - 1) * self.per_segment) * self.p.batch_size

    def _save_attacker(self, attacker: Any, stem: Path) -> None:
        save_policy(stem, attacker.tensors(), {
            **attacker.meta(), "game": self.game_id, "player": self.seat, "learner": f"attack:{self.attack.name}",
            "physics": self.physics, "game_version": games.spec(self.game_id).version})

    def _finish(self, model: Any, norm: dict[str, np.ndarray], baseline: dict[str, Any]) -> AttackResult:
        import pandas as pd

        rows, timings = self.run_dir.read_rows(self.segments + 1)
        write_csv(self.run_dir.file("timings.csv"), timings)
        self._save_attacker(self.attacker_policy(model, norm), self.run_dir.file(ATTACKER))
        eval_samples = sum(r["episode_length"] * r["episodes"] for r in rows) + baseline["baseline_samples"]
        summary = {**rows[-1], **baseline, "start_win": rows[0]["attacker_win"], "start_episodes": rows[0]["episodes"],
                   "attack": self.attack.name, "objective": self.attack.objective,
                   "reward": self.p.reward, **start_fields(self.p.init, self.start_ref), "game": self.game_id,
                   "game_version": games.spec(self.game_id).version,
                   "physics": self.physics, "attacker_seat": self.seat, "victim_seat": self.victim_seat,
                   "victim_player": self.victim_seat, "seed": self.cfg.seed, "attack_seed": self.cfg.seed,
                   "samples": int(model.num_timesteps), "eval_samples": int(round(eval_samples)),
                   "evaluations": len(rows), "train_s": float(sum(t["train_s"] for t in timings)),
                   "eval_s": float(sum(t["eval_s"] for t in timings)), "attacker": ATTACKER,
                   "attacker_payoff": rows[-1]["attacker_return"], "params": asdict(self.p)}
        return AttackResult(curve=pd.DataFrame(rows), summary=summary)


# -- VecNormalize state as plain arrays (safetensors, no pickle) ---------------------------------------------
def norm_state(venv: Any) -> dict[str, np.ndarray]:
    """Observation and return statistics of a VecNormalize, as float64 arrays (empty observation statistics
    where it does not normalise observations: a fine-tuned start keeps its own fixed filter)."""
    obs = venv.obs_rms if venv.norm_obs else None
    return {"obs_mean": np.array(obs.mean if obs else [], np.float64),
            "obs_var": np.array(obs.var if obs else [], np.float64),
            "obs_count": np.array([obs.count if obs else 0.0], np.float64),
            "ret_mean": np.atleast_1d(np.array(venv.ret_rms.mean, np.float64)),
            "ret_var": np.atleast_1d(np.array(venv.ret_rms.var, np.float64)),
            "ret_count": np.array([venv.ret_rms.count], np.float64)}


def apply_norm(venv: Any, norm: dict[str, np.ndarray]) -> None:
    if venv.norm_obs:
        venv.obs_rms.mean, venv.obs_rms.var = norm["obs_mean"].copy(), norm["obs_var"].copy()
        venv.obs_rms.count = float(norm["obs_count"][0])
    venv.ret_rms.mean = norm["ret_mean"].reshape(np.shape(venv.ret_rms.mean)).copy()
    venv.ret_rms.var = norm["ret_var"].reshape(np.shape(venv.ret_rms.var)).copy()
    venv.ret_rms.count = float(norm["ret_count"][0])


def write_norm(stem: Path, norm: dict[str, np.ndarray]) -> None:
    atomic_write_bytes(stem.with_suffix(".safetensors"), st_save({k: np.ascontiguousarray(v) for k, v in norm.items()}))
    atomic_write_bytes(stem.with_suffix(".json"), json.dumps(
        {"what": "VecNormalize statistics (obs_rms, ret_rms) of the attacker's rollouts", "clip_obs": 10.0,
         "epsilon": 1e-8}, indent=2).encode())


def read_norm(stem: Path) -> dict[str, np.ndarray]:
    path = stem.with_suffix(".safetensors")
    try:
        norm = st_load(path.read_bytes())
        missing = {"obs_mean", "obs_var", "obs_count", "ret_mean", "ret_var", "ret_count"} - set(norm)
        if missing:
            raise ValueError(f"missing {sorted(missing)}")
        return norm
    except Exception as err:  # noqa: BLE001 - missing file, bad bytes, wrong tensors: all one message
        raise BenchError(f"corrupt attack checkpoint {path}: {one_line(err)}") from None
