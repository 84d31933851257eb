"""N games of one MuJoCo game in one ``mujoco.batch.Batch``: the batched twin of :class:`CompetitiveMujocoEnv`.

Why: a learner needs millions of env steps, and one ``ParallelEnv`` steps one scene on one core with Python
between every physics call. The twin steps all N scenes in one call on a thread pool and runs the game's rules
(its ``RULES``, ``games.mujoco.rules``, the same code the single env runs as a batch of one) on the batch's live
``(N, ...)`` arrays. The ``ParallelEnv`` stays the public single-game API; the twin is equal to N of them given
the same seeds and actions, exactly (``tests/games/test_batched_twin.py``).

Derived quantities: ``cfrc_ext`` exists only after ``mj_rnePostConstraint``, which ``Batch.step`` does not run,
and contacts are arena arrays that cannot be bound. The batch is therefore persistent (one MjData per game, as
``mujoco.batch`` requires for a field a call does not compute to be that game's own) and, after each step, each
game's MjData is copied into one scratch MjData on which ``mj_rnePostConstraint`` runs, exactly as the reference
env runs it on its own data after ``mj_step``; the contact checks read the same scratch copy.

Resets draw from one ``numpy`` Generator per game (``Rules.draw_start``), so a game seeded ``s`` starts where
``env.reset(seed=s)`` starts. The caller resets
finished games (:meth:`BatchedGame.reset` with their ids) before the next :meth:`BatchedGame.step`.
"""
from __future__ import annotations

from dataclasses import dataclass
from typing import Any, Sequence

import mujoco
import mujoco.batch
import numpy as np

import games
from games.mujoco.base import STATE_FIELDS, SUBSTEPS, CompetitiveMujocoEnv
from games.mujoco.rules import NON_FINITE, RESULTS, TIE, Ends, GameArrays

__all__ = ["RESULTS", "BatchStep", "BatchedGame", "batched"]


@dataclass
class BatchStep:
    """What one batched step returns, for all N games (row g is game g; seat i is column i where paired)."""

    obs: tuple[np.ndarray, np.ndarray]
    """Each seat's observations, (N, obs_size_i), float64."""
    rewards: np.ndarray
    """(N, 2): the reward of each seat, as the reference's ``rewards[player_i]``."""
    done: np.ndarray
    """(N,) bool: the episode ended this step (every end is a termination; nothing truncates)."""
    reason: np.ndarray
    """(N,) int: index into the game's ``END_REASONS``, -1 where the episode goes on."""
    results: np.ndarray
    """(N, 2) int: index into :data:`RESULTS` per seat, -1 where the episode goes on."""
    terms: tuple[dict[str, np.ndarray], dict[str, np.ndarray]]
    """Each seat's weighted reward terms, (N,) each, in the reference's key order (dense terms are 0 in a game
    that ended non-finite, where the reference has only ``sparse``)."""
    reward_move: np.ndarray
    """(N, 2): the reference's ``info['reward_move']``."""

    def info(self, game: int, seat: int, end_reasons: Sequence[str]) -> dict[str, Any]:
        """The reference's ``infos[player_seat]`` of one game (``outcome``, ``end_reason``, ``reward_terms``,
        ``reward_move``), built only where a caller needs the dict."""
        r, code = int(self.results[game, seat]), int(self.reason[game])
        non_finite = code >= 0 and end_reasons[code] == NON_FINITE
        terms = {k: float(v[game]) for k, v in self.terms[seat].items() if not (non_finite and k != "sparse")}
        return {"outcome": RESULTS[r] if r >= 0 else None, "end_reason": end_reasons[code] if code >= 0 else None,
                "reward_terms": terms, "reward_move": float(self.reward_move[game, seat])}


class BatchedGame:
    """N games of the reference env's game in one persistent ``Batch``, run by the game's own rules
    (``ref.RULES``). ``ref`` is a reference env built with the same kwargs: the twin reads its model, index
    slices and settings, never its state."""

    def __init__(self, ref: CompetitiveMujocoEnv, nsim: int, threads: int = 0) -> None:
        """``threads``: the batch's thread pool (0: all CPUs)."""
        if nsim < 1:
            raise ValueError(f"nsim must be >= 1, got {nsim}")
        self.ref, self.n = ref, int(nsim)
        self.model = ref.model
        self.batch = mujoco.batch.Batch(self.model, self.n, int(threads), persistent=True)
        b = self.batch
        state = {k: b.bind(k) for k in STATE_FIELDS if k != "cfrc_ext"}  # cfrc_ext: filled by _post
        state["cfrc_ext"] = np.zeros((self.n, self.model.nbody, 6))
        self.arrays = GameArrays(state, b.expand)
        self.rules = ref.RULES(ref, self.arrays)
        self.END_REASONS = ref.RULES.END_REASONS
        self.qpos, self.qvel, self.ctrl = self.arrays.qpos, self.arrays.qvel, self.arrays.ctrl
        self.cfrc_ext, self.t = self.arrays.cfrc_ext, self.arrays.t
        self._scratch = mujoco.MjData(self.model)
        self.rngs = [np.random.default_rng() for _ in range(self.n)]
        self.max_cycles, self.ix = ref.max_cycles, ref.ix
        self._last_obs: tuple[np.ndarray, np.ndarray] | None = None

    @property
    def observation_sizes(self) -> tuple[int, int]:
        return tuple(self.ref.OBS_SIZES)  # type: ignore[return-value]

    # ----------------------------------------------------------------- public
    def reset(self, ids: Sequence[int] | np.ndarray | None = None, seeds: Sequence[int | None] | None = None
              ) -> tuple[np.ndarray, np.ndarray]:
        """Start a new episode in games ``ids`` (None: all), seeding game ``ids[k]``'s generator with
        ``seeds[k]`` where given (None keeps its stream, as ``env.reset()`` does); every game's observations."""
        ids = np.arange(self.n) if ids is None else np.asarray(ids, dtype=np.int64)
        if ids.size:
            seeds = [None] * len(ids) if seeds is None else list(seeds)
            for g, s in zip(ids.tolist(), seeds):
                if s is not None:
                    self.rngs[g] = np.random.default_rng(s)
            self.batch.reset(ids, stage=mujoco.mjtStage.mjSTAGE_NONE)
            for g in ids.tolist():
                self.rules.draw_start(g, self.rngs[g])
            self.batch.forward(ids)
            self._post(ids, contacts=False)
            self.t[ids] = 0
            self.rules.on_reset(ids)
        self.rules.refresh()
        obs = self.rules.observe()
        if self._last_obs is None:
            self._last_obs = obs
        else:
            for k in (0, 1):
                self._last_obs[k][ids] = obs[k][ids]
        return obs

    def step(self, act0: np.ndarray, act1: np.ndarray, ids: np.ndarray | None = None) -> BatchStep:
        """One env step of every game with seat 0's actions ``act0`` (N, a0) and seat 1's ``act1`` (N, a1).

        ``ids``: step only these games (the others keep their state and step count; their rows of the result
        are meaningless), for a caller whose games run out of episodes at different times."""
        if self._last_obs is None:
            raise RuntimeError("call reset() before step()")
        rules = self.rules
        acts = (np.asarray(act0, dtype=np.float64), np.asarray(act1, dtype=np.float64))
        for i in (0, 1):
            self.ctrl[:, self.ix[i].ctrl] = acts[i]
        com_before = rules.com_forward()
        self.batch.step(ids, nstep=SUBSTEPS)
        self._post(ids, contacts=True)
        if ids is None:
            self.t += 1
        else:
            self.t[ids] += 1
        finite = np.isfinite(self.qpos.sum(axis=1) + self.qvel.sum(axis=1))
        rules.refresh()
        dense = rules.dense(com_before)
        ends = rules.outcome() or Ends.none(self.n)
        return self._package(rules.observe(), dense, ends, finite)

    # ----------------------------------------------------------------- shared machinery
    def _post(self, ids: np.ndarray | None, contacts: bool) -> None:
        """Per game: copy its MjData, run ``mj_rnePostConstraint`` on the copy (``cfrc_ext``), then (after a
        step, as the single env checks contacts only after stepping) the rules' contact bookkeeping on the
        same copy."""
        d, m = self._scratch, self.model
        for g in (range(self.n) if ids is None else ids.tolist()):
            self.batch.get_data(g, d)
            mujoco.mj_rnePostConstraint(m, d)
            self.cfrc_ext[g] = d.cfrc_ext
            if contacts:
                self.rules.contacts(g, d)

    def _package(self, obs: tuple[np.ndarray, np.ndarray], dense: tuple[dict[str, np.ndarray], ...], ends: Ends,
                 finite: np.ndarray) -> BatchStep:
        """Weighted terms summed in the single env's order (so the sums are its sums); non-finite games end
        with zero reward, a tie and their last finite observation."""
        bad = ~finite
        sw, dw = self.ref.sparse_weight, self.ref.dense_weight
        edits = self.rules.move_edits(ends.reason)
        terms: list[dict[str, np.ndarray]] = []
        rewards, move = np.zeros((self.n, 2)), np.zeros((self.n, 2))
        for i in (0, 1):
            t_i = {"sparse": sw * ends.sparse[:, i]}
            acc, raw = 0.0 + t_i["sparse"], np.zeros(self.n)
            for k, v in dense[i].items():
                t_i[k] = dw * v
                acc = acc + t_i[k]
                raw = raw + v
            for v in t_i.values():
                v[bad] = 0.0
            rewards[:, i], move[:, i] = acc, raw + edits[i]
            terms.append(t_i)
        rewards[bad], move[bad] = 0.0, 0.0
        reason, results = ends.reason.copy(), ends.results.copy()
        reason[bad] = self.END_REASONS.index(NON_FINITE)
        results[bad] = RESULTS.index(TIE)
        last = self._last_obs
        assert last is not None
        out = tuple(np.where(bad[:, None], last[k], obs[k]) for k in (0, 1))
        self._last_obs = (out[0].copy(), out[1].copy())
        return BatchStep(obs=out, rewards=rewards, done=reason >= 0, reason=reason, results=results,  # type: ignore[arg-type]
                         terms=(terms[0], terms[1]), reward_move=move)


def batched(game_id: str, nsim: int, threads: int = 0, **game_kwargs: Any) -> BatchedGame:
    """The batched twin of ``games.make(game_id, **game_kwargs)`` with ``nsim`` games on ``threads`` threads
    (0: all CPUs); ValueError for a game without one: a Euclidean game, or an env whose step or outcome is not
    only its ``RULES`` (a subclass that adds a rule outside them, as the planted test games do)."""
    ref = games.make(game_id, **game_kwargs)
    cls = type(ref)
    if not (isinstance(ref, CompetitiveMujocoEnv) and cls.step is CompetitiveMujocoEnv.step
            and cls._outcome is CompetitiveMujocoEnv._outcome):
        raise ValueError(f"game {game_id!r} has no batched twin (MuJoCo games that only run their RULES)")
    return BatchedGame(ref, nsim, threads)
