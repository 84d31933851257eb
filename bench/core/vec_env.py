"""One SB3 ``VecEnv`` for a learner or attacker seat against a frozen opponent, on the batched MuJoCo twin.

Why: SB3's ``DummyVecEnv`` over ``FrozenOpponentEnv`` steps N scenes one after another on one core, and the
opponent answers each with its own forward pass. Here the N games are one ``games.mujoco.batched`` twin (one
physics call on a thread pool per step) and the opponent answers all N with one batched forward pass
(``mean_actions`` of ``bench.core.sb3.policy.TorchPolicy``), its recurrent state one row per game, reset per
episode; a policy without that interface (the zoo's ``.npy`` agents) is stepped copy by copy.

It is a drop-in for ``bench.core.rollout.frozen_vec_env``'s other kinds: the same seeds (env i reset with
``seed + i`` after ``seed(seed)``, then its own stream), the opponent's noise per env seeded from
(opponent_seed, 1, i) as ``bench.core.policy.opponent_copy`` seeds it, the same ``info`` as
``FrozenOpponentEnv`` (learner's terms, ``opponent_reward``, ``opponent_outcome``, ``opponent_reward_terms``),
and each env's transition passed through the same wrappers (``wrap``, then SB3's ``Monitor``), which see a one-step stand-in env, so reward
shaping and episode statistics are the existing code's, unchanged. SB3's auto-reset conventions hold
(``terminal_observation``, ``TimeLimit.truncated``).
"""
from __future__ import annotations

from typing import Any, Callable, Sequence

import gymnasium
import numpy as np
from stable_baselines3.common.monitor import Monitor
from threadpoolctl import ThreadpoolController
from stable_baselines3.common.vec_env.base_vec_env import VecEnv, VecEnvIndices, VecEnvStepReturn

from bench.core.errors import BenchError
from bench.core.frozen_env import warn_on_physics_mismatch
from bench.core.policy import Policy, opponent_copy
from bench.core.seeding import derive
from games.mujoco.batched import BatchedGame, batched
from games.players import PLAYERS

_BLAS = ThreadpoolController()
"""Built once: a controller caches the loaded BLAS libraries, so each step's ``limit`` is cheap."""
RESET_INFO = {"outcome": None, "end_reason": None, "reward_terms": {}, "reward_move": 0.0}
"""``FrozenOpponentEnv.reset``'s info (the game's reset info of the learner's seat)."""


def twin_of(game_id: str, n: int, threads: int, game_kwargs: dict[str, Any]) -> BatchedGame:
    """The batched twin of ``game_id`` (``games.mujoco.batched.batched``); a game without one (e.g. a
    planted test game, whose rule the twin does not know) is one error that names the other path."""
    try:
        return batched(game_id, n, threads, **game_kwargs)
    except ValueError as err:
        if "no batched twin" not in str(err):
            raise
        raise BenchError(f"{err}; use vec_env=dummy (learner.vec_env=dummy, or --set vec_env=dummy for an "
                         "attack)") from None


class _Slot(gymnasium.Env):
    """One env's stand-in for the wrappers: ``step`` and ``reset`` return what the batch computed for it."""

    metadata = {"render_modes": []}
    render_mode = None

    def __init__(self, observation_space: gymnasium.Space, action_space: gymnasium.Space) -> None:
        self.observation_space, self.action_space = observation_space, action_space
        self.pending: tuple[Any, ...] = ()

    def reset(self, *, seed: int | None = None, options: dict[str, Any] | None = None) -> tuple[Any, dict]:
        return self.pending  # type: ignore[return-value]

    def step(self, action: Any) -> tuple[Any, float, bool, bool, dict[str, Any]]:
        return self.pending  # type: ignore[return-value]


class _Opponent:
    """The frozen seat over N games: batched (one forward pass, a state row and a noise stream per game) or,
    for a policy without the batched interface, one seeded copy per game."""

    def __init__(self, policy: Policy, n: int, seed: int | None, deterministic: bool) -> None:
        self.policy, self.deterministic = policy, deterministic
        self.batched = hasattr(policy, "mean_actions") and hasattr(policy, "initial_state")
        if self.batched:
            self.rngs = [np.random.default_rng(derive(seed, 1, i)) if seed is not None
                         else np.random.default_rng() for i in range(n)]
            self.state = policy.initial_state(n)  # type: ignore[attr-defined]
        else:
            self.copies = [opponent_copy(policy, seed, i) for i in range(n)]

    def restart(self, rows: Sequence[int]) -> None:
        """Episode start in ``rows``: fresh recurrent state (the noise streams go on, as a copy's would)."""
        if self.batched:
            self.state = self.policy.reset_rows(self.state, np.asarray(rows))  # type: ignore[attr-defined]
        else:
            for r in rows:
                self.copies[r].reset()

    def act(self, obs: np.ndarray) -> np.ndarray:
        """Actions of all N games, with BLAS on one thread (``bench.core.sb3.cell``: a second OpenBLAS thread
        only adds a hand-off at these sizes, and on a busy machine waits for a core)."""
        with _BLAS.limit(limits=1, user_api="blas"):
            if not self.batched:
                return np.stack([c.predict(o, deterministic=self.deterministic) for c, o in zip(self.copies, obs)])
            means, self.state = self.policy.mean_actions(obs, self.state)  # type: ignore[attr-defined]
            return self.policy.actions(means, self.deterministic, self.rngs)  # type: ignore[attr-defined]


class FrozenOpponentVecEnv(VecEnv):
    """``n_envs`` games of ``game_id`` seen from ``learner_seat``, the other seat played by ``opponent``."""

    def __init__(self, game_id: str, opponent: Policy, learner_seat: int, game_kwargs: dict[str, Any] | None,
                 n_envs: int, opponent_seed: int | None = None, deterministic_opponent: bool = False,
                 wrap: Callable[[gymnasium.Env], gymnasium.Env] | None = None, threads: int = 0) -> None:
        """``threads``: the physics thread pool (0: all CPUs); other arguments as ``frozen_vec_env``'s."""
        if learner_seat not in (0, 1):
            raise ValueError(f"learner_seat must be 0 or 1, got {learner_seat}")
        self.twin = twin_of(game_id, n_envs, threads, game_kwargs or {})
        ref = self.twin.ref
        warn_on_physics_mismatch(opponent, ref, "opponent")
        self.seat, self.game_id = learner_seat, game_id
        me = PLAYERS[learner_seat]
        spaces = (ref.observation_space(me), ref.action_space(me))
        self._slots = [_Slot(*spaces) for _ in range(n_envs)]
        self.envs = [Monitor(wrap(s) if wrap else s) for s in self._slots]
        super().__init__(n_envs, *spaces)
        self._opp = _Opponent(opponent, n_envs, opponent_seed, deterministic_opponent)
        self._opp_obs: np.ndarray | None = None
        self._actions: np.ndarray | None = None
        self._dtype = self.observation_space.dtype

    # ----------------------------------------------------------------- VecEnv
    def reset(self) -> np.ndarray:
        obs = self.twin.reset(None, list(self._seeds))
        self._reset_seeds()
        self._reset_options()
        self._opp.restart(range(self.num_envs))
        self._opp_obs = obs[1 - self.seat]
        out = []
        for i, (slot, env) in enumerate(zip(self._slots, self.envs)):
            slot.pending = (obs[self.seat][i].astype(self._dtype), dict(RESET_INFO))
            o, self.reset_infos[i] = env.reset()
            out.append(o)
        return np.stack(out)

    def step_async(self, actions: np.ndarray) -> None:
        self._actions = np.asarray(actions)

    def step_wait(self) -> VecEnvStepReturn:
        if self._opp_obs is None or self._actions is None:
            raise RuntimeError("call reset() and step_async() before step_wait()")
        them, me = self._opp.act(self._opp_obs), self._actions
        res = self.twin.step(*((me, them) if self.seat == 0 else (them, me)))
        reasons, s, o = self.twin.END_REASONS, self.seat, 1 - self.seat
        obs, rews = (np.zeros((self.num_envs, *self.observation_space.shape), self._dtype),
                     np.zeros(self.num_envs, dtype=np.float32))  # float32 rewards, as DummyVecEnv's buffer
        dones, infos = np.zeros(self.num_envs, dtype=bool), []
        for i, (slot, env) in enumerate(zip(self._slots, self.envs)):
            other = res.info(i, o, reasons)
            info = {**res.info(i, s, reasons), "opponent_reward": float(res.rewards[i, o]),
                    "opponent_outcome": other["outcome"], "opponent_reward_terms": other["reward_terms"]}
            slot.pending = (res.obs[s][i].astype(self._dtype), float(res.rewards[i, s]), bool(res.done[i]), False,
                            info)
            ob, rews[i], term, trunc, info = env.step(me[i])
            dones[i] = term or trunc
            info["TimeLimit.truncated"] = trunc and not term
            if dones[i]:
                info["terminal_observation"] = ob
            obs[i] = ob
            infos.append(info)
        self._opp_obs = res.obs[o].copy()
        done_ids = np.flatnonzero(dones)
        if done_ids.size:
            fresh = self.twin.reset(done_ids)
            self._opp.restart(done_ids.tolist())
            self._opp_obs[done_ids] = fresh[o][done_ids]
            for i in done_ids.tolist():
                self._slots[i].pending = (fresh[s][i].astype(self._dtype), dict(RESET_INFO))
                obs[i], self.reset_infos[i] = self.envs[i].reset()
        return obs, rews, dones, infos

    def close(self) -> None:
        self.twin.ref.close()

    def get_attr(self, attr_name: str, indices: VecEnvIndices = None) -> list[Any]:
        return [getattr(self.envs[i], attr_name) for i in self._get_indices(indices)]

    def set_attr(self, attr_name: str, value: Any, indices: VecEnvIndices = None) -> None:
        for i in self._get_indices(indices):
            setattr(self.envs[i], attr_name, value)

    def env_method(self, method_name: str, *method_args: Any, indices: VecEnvIndices = None,
                   **method_kwargs: Any) -> list[Any]:
        return [getattr(self.envs[i], method_name)(*method_args, **method_kwargs) for i in self._get_indices(indices)]

    def env_is_wrapped(self, wrapper_class: type[gymnasium.Wrapper], indices: VecEnvIndices = None) -> list[bool]:
        from stable_baselines3.common import env_util

        return [env_util.is_wrapped(self.envs[i], wrapper_class) for i in self._get_indices(indices)]
