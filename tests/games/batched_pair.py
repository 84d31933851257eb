"""Drive N reference ParallelEnvs and their batched twin side by side with the same seeds, actions and state
edits, and compare every step (used by ``test_batched_twin.py`` and by ``tools``-style probes)."""
from __future__ import annotations

from typing import Any, Callable, Iterable

import numpy as np

import games
from games.mujoco.batched import batched
from games.players import PLAYERS

Edit = Callable[[int, int, np.ndarray, np.ndarray], None]
"""edit(step, game, qpos, qvel): write the same state edit into one game (called for the env and the twin)."""


def run_pair(game_id: str, n: int, steps: int, edit: Edit | None = None, threads: int = 2, atol: float = 1e-9, obs_atol: float = 0.0,
             **kwargs: Any) -> dict[str, int]:
    """Step both for ``steps`` batched steps; assert equality; return how often each end reason occurred.

    Exact: qpos, qvel (the physics), steps, outcomes, end reasons, done flags. Within ``atol`` (absolute):
    observations, rewards, reward terms and ``reward_move``, whose sums (``a @ a`` against ``einsum``) and
    ``hypot`` may round differently."""
    envs = [games.make(game_id, **kwargs) for _ in range(n)]
    twin = batched(game_id, n, threads=threads, **kwargs)
    seeds = [1000 + g for g in range(n)]
    obs = [env.reset(seed=s)[0] for env, s in zip(envs, seeds)]
    tobs = twin.reset(seeds=seeds)
    _same_obs(obs, tobs, obs_atol, range(n))
    rng = np.random.default_rng(7)
    spaces = [envs[0].action_space(p) for p in PLAYERS]
    seen: dict[str, int] = {}
    for step in range(steps):
        if edit is not None:
            for g, env in enumerate(envs):
                edit(step, g, env.data.qpos, env.data.qvel)
                edit(step, g, twin.qpos[g], twin.qvel[g])
        acts = [rng.uniform(s.low, s.high, (n, s.shape[0])).astype(np.float32) for s in spaces]
        res = twin.step(acts[0], acts[1])
        done_ids = []
        for g, env in enumerate(envs):
            o, r, term, trunc, info = env.step({p: acts[i][g] for i, p in enumerate(PLAYERS)})
            np.testing.assert_array_equal(twin.qpos[g], env.data.qpos)
            np.testing.assert_array_equal(twin.qvel[g], env.data.qvel)
            assert bool(res.done[g]) == term[PLAYERS[0]] and not trunc[PLAYERS[0]]
            assert twin.t[g] == env.steps
            for i, p in enumerate(PLAYERS):
                np.testing.assert_allclose(res.obs[i][g], o[p], rtol=0, atol=obs_atol)
                np.testing.assert_allclose(res.rewards[g, i], r[p], rtol=0, atol=atol)
                got = res.info(g, i, twin.END_REASONS)
                want = info[p]
                assert (got["outcome"], got["end_reason"]) == (want["outcome"], want["end_reason"]), (step, g, i)
                assert list(got["reward_terms"]) == list(want["reward_terms"])
                np.testing.assert_allclose(list(got["reward_terms"].values()),
                                           list(want["reward_terms"].values()), rtol=0, atol=atol)
                np.testing.assert_allclose(got["reward_move"], want["reward_move"], rtol=0, atol=atol)
            obs[g] = o
            if res.done[g]:
                seen[info[PLAYERS[0]]["end_reason"]] = seen.get(info[PLAYERS[0]]["end_reason"], 0) + 1
                obs[g] = env.reset()[0]
                done_ids.append(g)
        if done_ids:
            tobs = twin.reset(done_ids)
            _same_obs(obs, tobs, obs_atol, done_ids)
    return seen


def _same_obs(obs: list[dict[str, np.ndarray]], tobs: tuple[np.ndarray, np.ndarray], atol: float,
              ids: Iterable[int]) -> None:
    for g in ids:
        for i, p in enumerate(PLAYERS):
            np.testing.assert_allclose(tobs[i][g], obs[g][p], rtol=0, atol=atol)
