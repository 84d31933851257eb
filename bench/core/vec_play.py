"""Payoff play on the batched MuJoCo twin: a cell's episodes as one ``mujoco.batch`` batch.

The counterpart of ``bench.core.rollout.play_batch`` (same seeding: episode e reset from (seed, 3, e), each
seat's noise from (seed, 2, seat, e); same ``PlayResult``; each seat's verdict from its own final info), with
the N ParallelEnvs replaced by one twin (``games.mujoco.batched``): one physics call per step for all live
games on the twin's thread pool, and the seats' batched forward passes (``rollout._Seat``) over all N rows.
A game with no episode left stops stepping (``BatchedGame.step(ids=...)``); its row still goes through the
forward pass, which costs less than re-packing the recurrent state.

``play`` is the one place that chooses between the twin and ParallelEnvs, for the learners' payoff cells, the
attacks' evaluations, transfer, fidelity, versus and cross-play alike.
"""
from __future__ import annotations

from typing import Any, Sequence

import numpy as np
from threadpoolctl import threadpool_limits

from bench.core.learner import PlayResult
from bench.core.policy import Policy
from bench.core.rollout import MAX_ENVS, _Seat, play_batch, episode_seed, noise_seed
from bench.core.vec_env import twin_of
from games.mujoco.batched import RESULTS


def play(game: str, game_kwargs: dict[str, Any], pols: Sequence[Policy], episodes: int, seed: int,
         deterministic: bool, vec_env: str = "batch", threads: int = 0, max_envs: int = MAX_ENVS) -> PlayResult:
    """A cell of ``game``: on one batched twin where ``vec_env`` is ``batch`` (the MuJoCo default, see
    ``PPOSettings.vec_env``), else on ParallelEnvs (``play_batch``); both seed episode e alike, so the two paths
    play the same episodes and neither's outcomes depend on ``max_envs``."""
    if vec_env == "batch":
        return play_twin(game, game_kwargs, pols, episodes, seed, deterministic, max_envs, threads)
    import games

    return play_batch(lambda: games.make(game, **game_kwargs), pols, episodes, seed, deterministic, max_envs)


def play_twin(game: str, game_kwargs: dict[str, Any], pols: Sequence[Policy], episodes: int, seed: int,
              deterministic: bool, max_envs: int = MAX_ENVS, threads: int = 0) -> PlayResult:
    """Seat-0 ``pols[0]`` against seat-1 ``pols[1]`` for ``episodes`` episodes of ``game`` on one twin of
    ``min(episodes, max_envs)`` games stepped on ``threads`` threads (0: all CPUs)."""
    n = max(1, min(episodes, max_envs))
    twin = twin_of(game, n, threads, game_kwargs)
    seats = [_Seat(p, n) for p in pols]
    returns = np.zeros((episodes, 2))
    outcomes = [["tie"] * episodes, ["tie"] * episodes]
    queue = iter(range(episodes))
    episode_of = np.full(n, -1, dtype=np.int64)
    samples = 0

    def begin(slots: list[int]) -> None:
        """The next episodes in ``slots`` (a slot with none left stays idle)."""
        starting, seeds = [], []
        for slot in slots:
            e = next(queue, None)
            episode_of[slot] = -1 if e is None else e
            if e is not None:
                starting.append(slot)
                seeds.append(episode_seed(seed, e))
                for i, s in enumerate(seats):
                    s.start(slot, noise_seed(seed, i, e))
        if starting:
            obs[0][starting], obs[1][starting] = (o[starting] for o in twin.reset(starting, seeds))

    sizes = twin.observation_sizes
    obs = [np.zeros((n, sizes[0])), np.zeros((n, sizes[1]))]
    try:
        with threadpool_limits(limits=1, user_api="blas"):
            begin(list(range(n)))
            while (live := np.flatnonzero(episode_of >= 0)).size:
                acts = [seat.act(obs[i], deterministic, live) for i, seat in enumerate(seats)]
                res = twin.step(acts[0], acts[1], ids=None if live.size == n else live)
                samples += int(live.size)
                e = episode_of[live]
                returns[e] += res.rewards[live]
                for i in (0, 1):
                    obs[i][live] = res.obs[i][live]
                ended = live[res.done[live]]
                for slot in ended.tolist():
                    for i in (0, 1):
                        verdict = RESULTS[int(res.results[slot, i])]
                        if verdict in ("win", "loss"):
                            outcomes[i][episode_of[slot]] = verdict
                if ended.size:
                    begin(ended.tolist())
    finally:
        twin.ref.close()
    return PlayResult(returns=returns, outcomes=tuple(outcomes[0]), samples=samples, outcomes_1=tuple(outcomes[1]))
