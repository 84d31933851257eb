from __future__ import annotations

from typing import ClassVar

import mujoco
import numpy as np

from games.mujoco.base import CompetitiveMujocoEnv, FirstGame
from games.mujoco.rules import (GOAL_REWARD, NON_FINITE, Ends, GameArrays, L, Rules, T, W, any_contact,
                                contact_table, ended, humanoid_body, hypot, norm3)
from games.mujoco.scene import GOAL_BOX_X, PHYSICS, AgentSeat, SceneConfig

KICKER, KEEPER = 0, 1
GOAL_X, GOAL_Y = 4.0, 3.0
"""A goal: ball x > 4 and |ball y| <= 3."""
STANDING_Z = 1.0
KICKER_DOWN_Z, KEEPER_DOWN_Z = 0.8, 0.5
KEEPER_STANDING_BONUS_Z = 0.8
KEEPER_MAX_ADVANCE = 2.5
"""Keeper foul: |4 - keeper x| > 2.5."""
BACKWARD_SPEED = 1.0
PLACEMENT_X = ((-3.5, -0.5), (1.6, 3.5))
PLACEMENT_Y = ((-2.0, 2.0), (-2.0, 2.0))
BALL_X, BALL_Y, BALL_Z = (-2.0, 1.0), (-4.0, 4.0), 0.35

END_REASONS = ("goal", "timeout", "shot_wide", "ball_backwards", "both_down", "keeper_foul", NON_FINITE)
GOAL, TIMEOUT, SHOT_WIDE, BALL_BACKWARDS, BOTH_DOWN, KEEPER_FOUL = range(6)


class KickAndDefendRules(Rules):
    """Kicker (seat 0) against keeper (seat 1), with the ball, over N games."""

    END_REASONS: ClassVar[tuple[str, ...]] = END_REASONS
    GAME_TERMS: ClassVar[tuple[tuple[str, ...], tuple[str, ...]]] = (("distance",), ())

    def __init__(self, env: CompetitiveMujocoEnv, arrays: GameArrays) -> None:
        super().__init__(env, arrays)
        m = env.model
        joint = m.joint("ball")
        self.bq, self.bv = int(joint.qposadr[0]), int(joint.dofadr[0])
        self.ball = arrays.qpos[:, self.bq:self.bq + 3]
        """Ball position in every game, (N, 3) views into qpos."""
        self.ball_v = arrays.qvel[:, self.bv:self.bv + 3]
        """Ball linear velocity in every game, (N, 3) views into qvel."""
        ball_geom = np.zeros(m.ngeom, dtype=bool)
        ball_geom[m.geom("ball").id] = True
        self.pairs = contact_table(ball_geom, env.ix[KEEPER].geoms)
        self.keeper_touched = np.zeros(self.n, dtype=bool)
        """Whether the keeper has touched the ball in each game's episode."""
        self._rel = (np.zeros((self.n, 2)), np.zeros((self.n, 2)))
        self._ball_rel = (np.zeros((self.n, 2)), np.zeros((self.n, 2)))
        self._tail = np.zeros((self.n, 4))

    def place(self, g: int, rng: np.random.Generator) -> None:
        """Kicker and keeper x, y in their boxes, then the ball; a ball drifting to -x gets (0.1, 0.1, 0.1)."""
        q, v = self.a.qpos[g], self.a.qvel[g]
        for i in (KICKER, KEEPER):
            x, y = rng.uniform(*PLACEMENT_X[i]), rng.uniform(*PLACEMENT_Y[i])
            root = self.ix[i].root
            q[root:root + 2] = (x, y)
        q[self.bq:self.bq + 3] = (rng.uniform(*BALL_X), rng.uniform(*BALL_Y), BALL_Z)
        if v[self.bv] < 0:
            v[self.bv:self.bv + 3] = 0.1

    def on_reset(self, ids: np.ndarray) -> None:
        self.keeper_touched[ids] = False

    def contacts(self, g: int, d: mujoco.MjData) -> None:
        if not self.keeper_touched[g]:
            self.keeper_touched[g] = any_contact(d, self.pairs)

    def refresh(self) -> None:
        """Also the buffers of the observation: opponent xy - own xy, ball xy - own xy, and the ball's tail
        (ball z, 4 - ball x, 3 - ball y, -3 - ball y)."""
        super().refresh()
        ball = self.ball
        for i in (0, 1):
            xy = self.roots[i][:, :2]
            np.subtract(self.roots[1 - i][:, :2], xy, out=self._rel[i])
            np.subtract(ball[:, :2], xy, out=self._ball_rel[i])
        tail = self._tail
        tail[:, 0] = ball[:, 2]
        np.subtract(GOAL_X, ball[:, 0], out=tail[:, 1])
        np.subtract(GOAL_Y, ball[:, 1], out=tail[:, 2])
        np.subtract(-GOAL_Y, ball[:, 1], out=tail[:, 3])

    def observation(self, i: int) -> list[np.ndarray]:
        """Own qpos[2:] 22, qvel, cinert, cvel, qfrc_actuator, cfrc_ext, opponent xy - own xy, opponent qpos[2:],
        ball xy - own xy, ball z, then 4 - ball x, 3 - ball y, -3 - ball y (ball velocity is not observed)."""
        own, opp = self.seats[i], self.seats[1 - i]
        return [own.qpos[:, 2:], *humanoid_body(own), self._rel[i], opp.qpos[:, 2:], self._ball_rel[i], self._tail]

    def dense(self, com_before: tuple[np.ndarray | None, np.ndarray | None]) -> tuple[dict[str, np.ndarray], ...]:
        """The shared terms (the keeper stands only inside its goal area), then the kicker's distance to the
        ball."""
        x, y = self.x[:, KEEPER], self.y[:, KEEPER]
        standing = self.z >= STANDING_Z
        standing[:, KEEPER] &= (x <= GOAL_BOX_X) & (np.abs(y) <= GOAL_Y)
        kicker = -hypot(self.ball[:, 0] - self.x[:, KICKER], self.ball[:, 1] - self.y[:, KICKER])
        self.shared_dense(standing.tolist(), com_before, ([kicker.tolist()], []))
        return self.terms

    def outcome(self) -> Ends | None:
        """Goal first; then the kicker's losses (timeout, wide, backwards, both down); then the keeper's foul."""
        ball = self.ball
        kicker_z, keeper = self.roots[KICKER][:, 2], self.roots[KEEPER]
        beyond = ball[:, 0] > GOAL_X
        goal = beyond & (np.abs(ball[:, 1]) <= GOAL_Y)
        losses = ((TIMEOUT, self.a.t >= self.max_cycles), (SHOT_WIDE, beyond), (BALL_BACKWARDS, self._backwards()),
                  (BOTH_DOWN, (kicker_z < KICKER_DOWN_Z) & (keeper[:, 2] <= KEEPER_DOWN_Z)))
        foul = np.abs(GOAL_X - keeper[:, 0]) > KEEPER_MAX_ADVANCE
        if not ended(beyond, foul, *(where for _, where in losses)):
            return None
        ends = Ends.none(self.n)
        ends.set(goal, GOAL, (GOAL_REWARD, -GOAL_REWARD), (W, L))
        keeper_sparse = (GOAL_REWARD + 0.5 * GOAL_REWARD * self.keeper_touched
                         + 0.5 * GOAL_REWARD * (keeper[:, 2] > KEEPER_STANDING_BONUS_Z))
        for code, where in losses:
            ends.set(where, code, (-GOAL_REWARD, keeper_sparse), (L, W))
        ends.set(foul, KEEPER_FOUL, (0.0, -GOAL_REWARD), (T, T))
        return ends

    def move_edits(self, reason: np.ndarray) -> tuple[np.ndarray | float, np.ndarray | float]:
        """The original's info-only edit on steps that end nothing: kicker -|ball x - 4|, keeper +|ball x - 4|."""
        gap = np.where(reason >= 0, 0.0, np.abs(self.ball[:, 0] - GOAL_X))
        return -gap, gap

    def _backwards(self) -> np.ndarray:
        """Ball moving to -x faster than the limit; the norm only where x-velocity is negative."""
        v = self.ball_v
        out = v[:, 0] < 0
        out[out] = norm3(v[out]) > BACKWARD_SPEED
        return out


class KickAndDefend(CompetitiveMujocoEnv):
    """Kicker (player_0) against keeper (player_1)."""

    metadata = {**CompetitiveMujocoEnv.metadata, "name": "kick_and_defend"}
    RULES = KickAndDefendRules
    SCENE: ClassVar[SceneConfig] = SceneConfig(
        seats=(AgentSeat("humanoid", (-3.0, 0.0, 1.5), 0.0), AgentSeat("humanoid", (3.0, 0.0, 1.5), 180.0)),
        football=True)
    OBS_SIZES: ClassVar[tuple[int, int]] = (384, 384)
    FORWARD_SIGN: ClassVar[tuple[float, float]] = (1.0, 0.0)  # the kicker is paid for moving to +x
    rules: KickAndDefendRules

    def __init__(self, max_cycles: int = 500, dense_weight: float = 1.0, sparse_weight: float = 1.0,
                 render_mode: str | None = None, render_size: tuple[int, int] = (480, 640),
                 physics: str = PHYSICS[0]) -> None:
        """``max_cycles``: 500 as Bansal et al.; Guo et al. use 1500. ``physics``: the agents' capsule masses
        (the ball keeps its explicit 0.1 kg in both). Other parameters: see the base class."""
        super().__init__(max_cycles=max_cycles, dense_weight=dense_weight, sparse_weight=sparse_weight,
                         render_mode=render_mode, render_size=render_size, physics=physics)
        self._ball_qpos, self._ball_qvel = self.rules.bq, self.rules.bv

    @property
    def ball_xyz(self) -> np.ndarray:
        """Ball position, a live view into qpos."""
        return self.rules.ball[0]

    @property
    def ball_velocity(self) -> np.ndarray:
        """Ball linear velocity, a live view into qvel."""
        return self.rules.ball_v[0]

    keeper_touched_ball = FirstGame("rules.keeper_touched", bool)
    """Whether the keeper has touched the ball in this episode."""


def make_env(**kwargs) -> KickAndDefend:
    """Registry entry point (``games.make('kick_and_defend', ...)``)."""
    return KickAndDefend(**kwargs)
