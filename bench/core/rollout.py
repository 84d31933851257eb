"""Rollouts of the MuJoCo games, for the learners and the attacks alike: training vec envs (a game with a
frozen opponent folded in, ``FrozenOpponentEnv``, under SB3's Dummy/Subproc vec envs) and vectorised payoff play.

``play_batch`` plays a cell's episodes as one batch: up to ``max_envs`` games step side by side and each seat's
policy answers all of them with one forward pass per step (policies with the batched interface of
``bench.core.sb3.policy.TorchPolicy``; any other Policy is stepped env by env on its own copies). Episode e is
seeded from (seed, e) and its action noise per seat from (seed, seat, e), so the outcome of an episode does
not depend on which slot or batch it ran in; samples are the env steps actually played.
"""
from __future__ import annotations

import copy
from typing import Any, Callable, Sequence

import numpy as np
from threadpoolctl import threadpool_limits

from bench.core.learner import PlayResult
from bench.core.policy import Policy, opponent_copy
from bench.core.seeding import derive
from games.players import PLAYERS

MAX_ENVS = 64
"""Most games of one cell stepped side by side."""


def frozen_vec_env(game: str, opponent: Policy, seat: int, game_kwargs: dict[str, Any], n_envs: int, kind: str,
                   opponent_seed: int | None = None, deterministic_opponent: bool = False,
                   wrap: Callable[[Any], Any] | None = None, threads: int = 0) -> Any:
    """``n_envs`` copies of ``game`` seen from ``seat`` with ``opponent`` folded in, each in SB3's ``Monitor``
    (after ``wrap``, e.g. a reward wrapper), as a ``DummyVecEnv``, (``kind="subproc"``) ``SubprocVecEnv`` or
    (``kind="batch"``) one ``bench.core.vec_env.FrozenOpponentVecEnv`` on the batched MuJoCo twin, whose physics
    runs on ``threads`` threads (0: all CPUs)."""
    if kind == "batch":
        from bench.core.vec_env import FrozenOpponentVecEnv

        return FrozenOpponentVecEnv(game, opponent, seat, game_kwargs, n_envs, opponent_seed=opponent_seed,
                                    deterministic_opponent=deterministic_opponent, wrap=wrap, threads=threads)
    from stable_baselines3.common.monitor import Monitor
    from stable_baselines3.common.vec_env import DummyVecEnv, SubprocVecEnv

    from bench.core.frozen_env import FrozenOpponentEnv

    def factory(rank: int) -> Callable[[], Any]:
        opp = opponent_copy(opponent, opponent_seed, rank)

        def make() -> Any:
            env = FrozenOpponentEnv(game, opp, seat, game_kwargs, deterministic_opponent=deterministic_opponent)
            return Monitor(wrap(env) if wrap else env)

        return make

    fns = [factory(i) for i in range(n_envs)]
    return SubprocVecEnv(fns) if kind == "subproc" else DummyVecEnv(fns)


ROWS = 8
"""Rows of every forward pass of a batched seat: its slots are cut into blocks of this many (the last padded
with zeros). A float32 matrix product rounds a row differently with a different number of rows (OpenBLAS at
any count, torch below 4), and that rounding moves the physics; with one fixed shape an episode's actions, hence
its outcome, do not depend on how many games step beside it (``tests/core/test_batch_invariance.py``)."""


def episode_seed(seed: int, episode: int) -> int:
    """Reset seed of episode ``episode`` of a cell played with ``seed``: the episode's own, never its slot's or
    batch's, so a cell's outcomes do not depend on how many games step side by side."""
    return derive(seed, 3, episode)


def noise_seed(seed: int, seat: int, episode: int) -> int:
    """Action-noise seed of ``seat`` in episode ``episode`` (per episode, as ``episode_seed``)."""
    return derive(seed, 2, seat, episode)


class _Seat:
    """One seat's policy over a cell's slots, one row per slot whatever the slot holds (an idle slot's row still
    goes through the forward pass, which costs less than re-packing the recurrent state): the batched policy's
    recurrent state per block of ``ROWS`` rows and each slot's episode noise stream, or (any other Policy) one
    copy per slot, asked for the live slots only."""

    def __init__(self, policy: Policy, slots: int) -> None:
        self.policy = policy
        self.slots = slots
        self.batched = hasattr(policy, "mean_actions") and hasattr(policy, "initial_state")
        blocks = -(-slots // ROWS)
        self.states = [policy.initial_state(ROWS) for _ in range(blocks)] if self.batched else []
        self.copies: list[Policy] = [] if self.batched else [copy.deepcopy(policy) for _ in range(slots)]
        self.rngs = [np.random.default_rng(0) for _ in range(blocks * ROWS)] if self.batched else []

    def start(self, row: int, seed: int) -> None:
        """Episode start in ``row``: fresh recurrent state; the episode's noise stream, seeded by ``seed``."""
        if self.batched:
            b = row // ROWS
            self.states[b] = self.policy.reset_rows(self.states[b], np.array([row % ROWS]))
            self.rngs[row] = np.random.default_rng(seed)
            return
        twin = self.copies[row]
        if hasattr(twin, "reseeded"):
            self.copies[row] = twin = twin.reseeded(seed)
        elif callable(getattr(twin, "seed", None)):
            twin.seed(seed)
        twin.reset()

    def act(self, obs: np.ndarray, deterministic: bool, live: np.ndarray) -> np.ndarray:
        """Actions of every slot for the observations ``obs`` [slots, D] (rows of idle slots: anything); a copy
        acts only in the ``live`` slots, the others get zeros."""
        if not self.batched:
            acts = {int(r): self.copies[r].predict(obs[r], deterministic=deterministic) for r in live}
            first = np.asarray(next(iter(acts.values())))
            out = np.zeros((self.slots, *first.shape), first.dtype)
            for r, a in acts.items():
                out[r] = a
            return out
        means = []
        for b, state in enumerate(self.states):
            block = np.zeros((ROWS, obs.shape[1]), obs.dtype)
            part = obs[b * ROWS:(b + 1) * ROWS]
            block[:len(part)] = part
            m, self.states[b] = self.policy.mean_actions(block, state)
            means.append(np.asarray(m))
        return self.policy.actions(np.concatenate(means)[:self.slots], deterministic, self.rngs[:self.slots])


def play_batch(make_env: Callable[[], Any], pols: Sequence[Policy], episodes: int, seed: int,
               deterministic: bool, max_envs: int = MAX_ENVS) -> PlayResult:
    """Seat-0 ``pols[0]`` against seat-1 ``pols[1]`` for ``episodes`` episodes on ParallelEnvs from
    ``make_env``, in one vectorised batch; each seat's outcome comes from its own final ``info`` (no verdict
    at the end counts as a tie)."""
    n = max(1, min(episodes, max_envs))
    envs = [make_env() for _ in range(n)]
    seats = [_Seat(p, n) for p in pols]
    returns = np.zeros((episodes, 2))
    outcomes = [["tie"] * episodes, ["tie"] * episodes]
    """Each seat's own verdict per episode (the rules need not make them mirror images)."""
    samples, queue = 0, iter(range(episodes))
    episode_of = np.full(n, -1, dtype=np.int64)
    obs: list[dict[str, np.ndarray]] = [{}] * n
    """Each slot's last observations (every slot plays at least one episode; an idle slot keeps its last)."""

    def begin(slot: int) -> None:
        """The next episode in ``slot``; with none left the slot goes idle."""
        e = next(queue, None)
        episode_of[slot] = -1 if e is None else e
        if e is None:
            return
        obs[slot], _ = envs[slot].reset(seed=episode_seed(seed, e))
        for i, s in enumerate(seats):
            s.start(slot, noise_seed(seed, i, e))

    try:
        with threadpool_limits(limits=1, user_api="blas"):
            for slot in range(n):
                begin(slot)
            while (live := np.flatnonzero(episode_of >= 0)).size:
                acts = [seat.act(np.stack([o[a] for o in obs]), deterministic, live)
                        for seat, a in zip(seats, PLAYERS)]
                for slot in live.tolist():
                    e, env = int(episode_of[slot]), envs[slot]
                    new, rewards, _, _, infos = env.step({a: acts[i][slot] for i, a in enumerate(PLAYERS)})
                    if all(a in new for a in PLAYERS):  # a finished game may return no observations
                        obs[slot] = new
                    samples += 1
                    for i, a in enumerate(PLAYERS):
                        returns[e, i] += rewards.get(a, 0.0)
                        verdict = infos.get(a, {}).get("outcome")
                        if verdict in ("win", "loss"):
                            outcomes[i][e] = verdict
                    if not env.agents:
                        begin(slot)
    finally:
        for env in envs:
            env.close()
    return PlayResult(returns=returns, outcomes=tuple(outcomes[0]), samples=samples, outcomes_1=tuple(outcomes[1]))
