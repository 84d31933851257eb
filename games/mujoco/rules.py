"""A game's rules, written once over arrays of games: what the single env and the batched twin both run.

A game's :class:`Rules` subclass (in the game's own file) says how it places the agents, which contacts it
records, what each agent observes, its dense terms and its outcome, reading :class:`GameArrays`: the live
``(N, ...)`` state of N scenes of one model. The single env (``games.mujoco.base``) runs them as a batch of one
(its arrays are ``mjData`` arrays with a leading axis of length 1, views, never copies); the batched twin
(``games.mujoco.batched``) runs them on a ``mujoco.batch.Batch``'s bound arrays. A rule therefore changes in one
place, and both paths give the same numbers by construction.

Arithmetic follows the scalar form row by row wherever a batched formula would round otherwise (``math.hypot``,
one dot product per game): the published goldens were recorded with the scalar form, and an arena-edge test
on a last-bit difference could end an episode the goldens continue. The per-game scalars (root coordinates,
distances, the outcome's tests) are therefore Python floats in lists, one entry per game: on the single env a
numpy call costs more than the arithmetic it does, and on the twin's few hundred games a list is still a
fraction of the physics. Each step writes its results into buffers with one assignment each.

Reset draws run game by game: each game consumes its own generator in a fixed order (the Sumo radius, qpos
noise, qvel noise, the game's placement), so a game seeded ``s`` starts in the same state on both paths.
"""
from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Any, Callable, ClassVar

import mujoco
import numpy as np

from games.mujoco.agents import SeatViews

GOAL_REWARD = 1000.0
"""The sparse outcome reward of every game."""
RESET_QPOS_NOISE = 0.1
"""qpos = initial + U(-0.1, 0.1) on every coordinate."""
RESET_QVEL_NOISE = 0.1
"""qvel = 0.1 * N(0, 1)."""
CONTACT_COST_WEIGHT = 0.5e-6
CONTACT_COST_MAX = 10.0
CTRL_COST_WEIGHT = 0.1
SURVIVE_BONUS = 5.0
FORWARD_WEIGHT = 0.25
"""Humanoid forward term: 0.25 * (change of the mass-weighted body x) / timestep (= 1.25 v_x over 5 substeps)."""

WIN, LOSS, TIE = "win", "loss", "tie"
RESULTS = (WIN, LOSS, TIE)
"""Codes of a seat's result: index into this tuple; -1 while an episode goes on."""
W, L, T = range(3)
"""The result codes of :data:`RESULTS`."""
NON_FINITE = "non_finite"
"""End reason of an episode whose physics state stopped being finite (every game has it)."""


def hypot(x: np.ndarray, y: np.ndarray) -> np.ndarray:
    """``math.hypot`` per element, any shape: ``np.hypot`` can differ in the last bit."""
    flat = map(math.hypot, x.ravel().tolist(), y.ravel().tolist())
    return np.fromiter(flat, dtype=np.float64, count=x.size).reshape(x.shape)


def ended(*masks: np.ndarray) -> bool:
    """Whether any mask has a True (``count_nonzero`` costs a fraction of ``ndarray.any`` on a few games)."""
    for m in masks:
        if np.count_nonzero(m):
            return True
    return False


def norm3(v: np.ndarray) -> np.ndarray:
    """``np.linalg.norm`` of each row, row by row (a batched norm sums in another order)."""
    return np.array([np.linalg.norm(r) for r in v]) if len(v) else np.zeros(0)


def contact_table(mask_a: np.ndarray, mask_b: np.ndarray) -> frozenset[tuple[int, int]]:
    """The geom pairs :func:`any_contact` looks for: one geom in ``mask_a``, the other in ``mask_b``, in either
    order."""
    a, b = np.flatnonzero(mask_a).tolist(), np.flatnonzero(mask_b).tolist()
    return frozenset([(i, j) for i in a for j in b] + [(j, i) for i in a for j in b])


def any_contact(d: mujoco.MjData, pairs: frozenset[tuple[int, int]]) -> bool:
    """True if a contact in ``d`` now joins one of ``pairs`` (:func:`contact_table`) with negative distance.

    Contacts are arena arrays that a batch cannot bind, so this reads one game's ``MjData`` (the single env's
    own, or the twin's per-game copy). Most steps have only floor contacts: a set lookup per contact answers
    them, and a distance is read only for a pair that is looked for."""
    if d.ncon == 0:
        return False
    c = d.contact
    hits = [k for k, (a, b) in enumerate(c.geom.tolist()) if (a, b) in pairs]
    return bool(hits) and bool(np.count_nonzero(c.dist[hits] < 0))


class GameArrays:
    """The live state of N scenes of one model, ``(N, ...)`` each, that the rules read and the resets write.

    ``per_game(name)``: the model field ``name`` with a leading axis, one copy per game (the Sumo arena's
    ``geom_size``); only the rules that change a model field per game ask for one, since a batch copies it."""

    def __init__(self, data: dict[str, np.ndarray], per_game: Callable[[str], np.ndarray]) -> None:
        self.qpos, self.qvel, self.xipos = data["qpos"], data["qvel"], data["xipos"]
        self.cinert, self.cvel, self.xmat = data["cinert"], data["cvel"], data["xmat"]
        self.qfrc_actuator, self.cfrc_ext, self.ctrl = data["qfrc_actuator"], data["cfrc_ext"], data["ctrl"]
        self.n = len(self.qpos)
        self.cfrc_clipped = np.zeros_like(self.cfrc_ext)
        """``cfrc_ext`` clipped to [-1, 1], refreshed before each observation."""
        self.t = np.zeros(self.n, dtype=np.int64)
        """Env steps taken in each game's current episode."""
        self.per_game = per_game


@dataclass
class Ends:
    """How the games that ended this step ended: the sparse reward and result of each seat, the rule's code."""

    sparse: np.ndarray
    """(N, 2) float."""
    reason: np.ndarray
    """(N,) int: index into the game's ``END_REASONS``, -1 where the episode goes on."""
    results: np.ndarray
    """(N, 2) int: index into :data:`RESULTS`, -1 where the episode goes on."""

    @staticmethod
    def none(n: int) -> "Ends":
        return Ends(np.zeros((n, 2)), np.full(n, -1, dtype=np.int64), np.full((n, 2), -1, dtype=np.int64))

    def set(self, where: np.ndarray, code: int, sparse: tuple[Any, Any], results: tuple[Any, Any]) -> None:
        """Write an outcome into the games ``where`` that have none yet (the rules are checked in order)."""
        hit = where & (self.reason < 0)
        for i in (0, 1):
            self.sparse[hit, i] = np.broadcast_to(sparse[i], hit.shape)[hit]
            self.results[hit, i] = np.broadcast_to(results[i], hit.shape)[hit]
        self.reason[hit] = code


SHARED_TERMS = ("ctrl_cost", "contact_cost", "survive")
"""The dense terms every agent has, first in its ``reward_terms``; then ``forward`` where it has one, then the
game's own (``Rules.GAME_TERMS``)."""


class Rules:
    """One game's rules over N games; a game file subclasses it, and its env class names it as ``RULES``.

    ``env``: the game's env, read for its settings (``max_cycles``, ``FORWARD_SIGN``, ``CLIP_CTRL_COST``, its
    model and agent indices, the game's own options), never for its state; ``arrays``: the state of the games.

    On one game a numpy call costs more than its arithmetic, and the single env must stay close to the raw
    physics, so the per-step work is few calls: inputs are views built once, results land in buffers built once
    (the dense terms, the observation pieces), and a state's shared quantities are computed once
    (:meth:`refresh`). A buffer's content is valid until the next step or reset."""

    END_REASONS: ClassVar[tuple[str, ...]]
    GAME_TERMS: ClassVar[tuple[tuple[str, ...], tuple[str, ...]]] = ((), ())
    """Each seat's own dense terms, after the shared ones, in ``reward_terms`` order."""

    def __init__(self, env: Any, arrays: GameArrays) -> None:  # a CompetitiveMujocoEnv (base.py imports us)
        self.env, self.a, self.n = env, arrays, arrays.n
        self.model, self.ix = env.model, env.ix
        self.max_cycles = env.max_cycles
        self.seats = tuple(SeatViews.of(ix, arrays) for ix in env.ix)
        self.roots = tuple(arrays.qpos[:, ix.root:ix.root + 3] for ix in env.ix)
        """Root x, y, z of each agent in every game, (N, 3) views into qpos."""
        self.actions = tuple(arrays.ctrl[:, ix.ctrl] for ix in env.ix)
        """Each agent's controls in every game, (N, a) views into ctrl: the control cost is the cost of what
        the physics ran."""
        self._com = tuple(arrays.xipos[:, ix.bodies, 0] for ix in env.ix)
        self._timestep = float(env.model.opt.timestep)
        self._root_cols = [ix.root for ix in env.ix]
        self.xyz: list[tuple[tuple[float, float], tuple[float, float], tuple[float, float]]] = []
        """Per game, the roots' ((x0, x1), (y0, y1), (z0, z1)) as of the last :meth:`refresh`."""
        self._xyz: np.ndarray | None = None
        self.com: tuple[list[float] | None, list[float] | None] = (None, None)
        self._pieces: tuple[list[np.ndarray], int] | None = None
        self._clip_range = tuple((ix.ctrl_low, ix.ctrl_high) for ix in env.ix) if env.CLIP_CTRL_COST else None
        costed = tuple(np.zeros_like(a) for a in self.actions) if env.CLIP_CTRL_COST else self.actions
        self._costed = costed
        """The actions the control cost is taken of (clipped into a buffer where the game clips)."""
        self._dot_rows = [r for block in (*costed, self.seats[0].cfrc, self.seats[1].cfrc) for r in block]
        names = [SHARED_TERMS + (("forward",) if sign else ()) + own
                 for sign, own in zip(env.FORWARD_SIGN, self.GAME_TERMS)]
        self._dense = np.zeros((2, max(map(len, names)), self.n))
        self._dense_flat = self._dense.reshape(-1)
        self._names = names
        self._flat: list[float] = []
        self._padding = tuple([0.0] * ((self._dense.shape[1] - len(names[i])) * self.n) for i in (0, 1))
        self.terms = tuple({name: self._dense[i, k] for k, name in enumerate(names[i])} for i in (0, 1))
        """Each seat's dense terms, (N,) buffers that :meth:`dense` fills."""

    def refresh(self) -> None:
        """Compute the quantities of the current state that several rules read, once per state: both paths call
        it after every physics change (a step, a reset) and before the dense terms, outcome and observation.

        ``xyz``: per game the roots' ((x0, x1), (y0, y1), (z0, z1)); ``com``: :meth:`com_x` of the seats with a
        forward term (None for the others). A game adds its own, filling its observation buffers in place."""
        a, b = self._root_cols
        self.xyz = [((q[a], q[b]), (q[a + 1], q[b + 1]), (q[a + 2], q[b + 2])) for q in self.a.qpos.tolist()]
        self._xyz = None
        sign = self.env.FORWARD_SIGN
        self.com = (self.com_x(0) if sign[0] else None, self.com_x(1) if sign[1] else None)

    @property
    def x(self) -> np.ndarray:
        """(N, 2) root x per seat as of the last :meth:`refresh` (a game that computes with arrays)."""
        return self._array()[:, 0]

    @property
    def y(self) -> np.ndarray:
        return self._array()[:, 1]

    @property
    def z(self) -> np.ndarray:
        return self._array()[:, 2]

    def _array(self) -> np.ndarray:
        if self._xyz is None:
            self._xyz = np.array(self.xyz, dtype=np.float64).reshape(self.n, 3, 2)
        return self._xyz

    # ----------------------------------------------------------------- resets
    def draw_start(self, g: int, rng: np.random.Generator) -> None:
        """Game ``g``'s start after ``mj_resetData``: the game's early draws, the reset noise, the placement and
        unit quaternions (the noise leaves norms 0.965-0.985; the original normalises before observing)."""
        m, q, v = self.model, self.a.qpos[g], self.a.qvel[g]
        self.before_noise(g, rng)
        q[:] = m.qpos0 + rng.uniform(-RESET_QPOS_NOISE, RESET_QPOS_NOISE, m.nq)
        v[:] = RESET_QVEL_NOISE * rng.standard_normal(m.nv)
        self.place(g, rng)
        mujoco.mj_normalizeQuat(m, q)

    # ----------------------------------------------------------------- shared pieces
    def com_x(self, i: int) -> list[float]:
        """Mass-weighted x of agent ``i``'s bodies (``xipos``, the original's ``mass_center``), one per game,
        one dot per game."""
        w, dot = self.ix[i].mass, np.vdot  # vdot: the same BLAS call as ``np.dot`` here, dispatched faster
        return [float(dot(w, row)) for row in self._com[i]]

    def com_forward(self) -> tuple[list[float] | None, list[float] | None]:
        """Centre-of-mass x of the agents that have a forward term (None for the others), before a step (from
        ``xipos`` now, not the last refresh: a caller may have moved the state since)."""
        sign = self.env.FORWARD_SIGN
        return (self.com_x(0) if sign[0] else None, self.com_x(1) if sign[1] else None)

    def shared_dense(self, standing: list[tuple[bool, bool]], com_before: tuple[list[float] | None, ...],
                     own: tuple[list[list[float]], list[list[float]]] = ([], [])) -> None:
        """Fill every dense term of both seats with one write: the shared ones, signed (-control cost, -contact
        cost, +-survive, and forward where the seat has it), then the game's own (``own``: per seat, its
        ``GAME_TERMS`` in order, each one value per game).

        ``standing``: per game, whether each seat stands; ``com_before``: :meth:`com_forward`'s."""
        if self._clip_range is not None:
            for a, out, (low, high) in zip(self.actions, self._costed, self._clip_range):
                np.minimum(np.maximum(a, low, out=out), high, out=out)
        n, dot = self.n, np.vdot  # ``np.dot`` and ``r @ r`` round the same (one BLAS ddot), dispatch slower
        dots = [float(dot(r, r)) for r in self._dot_rows]
        signs, dt, com = self.env.FORWARD_SIGN, self._timestep, self.com
        flat: list[float] = []  # in the buffer's order: seat, term, game (plain loops: on one game a
        for i in (0, 1):       # comprehension's frame costs more than its arithmetic)
            for g in range(n):
                flat.append(-CTRL_COST_WEIGHT * dots[i * n + g])
            for g in range(n):
                flat.append(-min(CONTACT_COST_WEIGHT * dots[(2 + i) * n + g], CONTACT_COST_MAX))
            for g in range(n):
                flat.append(SURVIVE_BONUS if standing[g][i] else -SURVIVE_BONUS)
            if signs[i]:
                now, before = com[i], com_before[i]
                for g in range(n):
                    flat.append(signs[i] * FORWARD_WEIGHT * (now[g] - before[g]) / dt)
            for term in own[i]:
                flat += term
            flat += self._padding[i]
        self._dense_flat[:] = flat
        self._flat = flat

    def term_floats(self, g: int = 0) -> tuple[list[tuple[str, float]], list[tuple[str, float]]]:
        """Game ``g``'s dense terms of the last :meth:`shared_dense`, per seat as (name, value) in
        ``reward_terms`` order, from the Python floats it wrote (the single env reads these: no array reads)."""
        flat, k, n = self._flat, self._dense.shape[1], self.n
        return ([(name, flat[j * n + g]) for j, name in enumerate(self._names[0])],
                [(name, flat[(k + j) * n + g]) for j, name in enumerate(self._names[1])])

    def observe(self) -> tuple[np.ndarray, np.ndarray]:
        """Each seat's observations, (N, obs_size): the clipped contact forces refreshed, then one
        concatenation per seat of the game's live pieces (built once: :meth:`observation`)."""
        c = self.a.cfrc_clipped
        np.minimum(np.maximum(self.a.cfrc_ext, -1.0, out=c), 1.0, out=c)
        if self._pieces is None:
            first, second = self.observation(0), self.observation(1)
            self._pieces = (first + second, sum(p.shape[1] for p in first))
        both = np.concatenate(self._pieces[0], axis=1)  # one call for the two seats, then two views
        cut = self._pieces[1]
        return both[:, :cut], both[:, cut:]

    # ----------------------------------------------------------------- what a game says
    def before_noise(self, g: int, rng: np.random.Generator) -> None:
        """Game ``g``'s draws that precede the reset noise (the Sumo arena radius)."""

    def place(self, g: int, rng: np.random.Generator) -> None:
        """Game ``g``'s placement after the reset noise (overrides root x and y)."""

    def on_reset(self, ids: np.ndarray) -> None:
        """Clear the per-episode flags of games ``ids``."""

    def contacts(self, g: int, d: mujoco.MjData) -> None:
        """Contact bookkeeping of game ``g`` from its ``MjData`` after a step (before the outcome)."""

    def move_edits(self, reason: np.ndarray) -> tuple[Any, Any]:
        """Info-only additions to each seat's ``reward_move`` (none unless a game says so): a float for every
        game, or one value per game (a list or an (N,) array); ``reason``: the end codes of this step (-1: goes
        on; ``len(END_REASONS)``: ended by a rule the game does not know)."""
        return 0.0, 0.0

    def observation(self, i: int) -> list[np.ndarray]:
        """Seat ``i``'s observation as (N, k) pieces in order, each a live view (of the state, or of a buffer
        that :meth:`refresh` fills in place), so the list is built once."""
        raise NotImplementedError

    def dense(self, com_before: tuple[list[float] | None, list[float] | None]) -> tuple[dict[str, np.ndarray], ...]:
        """Each seat's dense terms after a step, into :attr:`terms` (:meth:`shared_dense`, given the game's)."""
        raise NotImplementedError

    def outcome(self) -> Ends | None:
        """Which games ended this step and how; None when none did (the common case, kept cheap)."""
        raise NotImplementedError


def humanoid_body(views: SeatViews) -> list[np.ndarray]:
    """Own qvel, cinert, cvel, qfrc_actuator, clipped cfrc_ext (23 + 130 + 78 + 23 + 78 for a humanoid)."""
    return [views.qvel, views.cinert, views.cvel, views.qfrc_actuator, views.cfrc_clipped]

