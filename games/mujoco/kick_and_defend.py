"""KickAndDefend: a kicker tries to score past a keeper into the goal at x = 4 (general-sum).

agent0 / player_0 = kicker at (-3, 0, 1.5) yaw 0; agent1 / player_1 = keeper at (3, 0, 1.5) yaw 180; a free
ball (r 0.15, mass 0.1) is dropped at z 0.35 each reset.
"""
from __future__ import annotations

import math
from typing import ClassVar

import numpy as np

from games.mujoco.base import GOAL_REWARD, LOSS, NON_FINITE, TIE, WIN, CompetitiveMujocoEnv, Outcome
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


class KickAndDefend(CompetitiveMujocoEnv):
    """Kicker (player_0) against keeper (player_1)."""

    metadata = {**CompetitiveMujocoEnv.metadata, "name": "kick_and_defend"}
    SCENE: ClassVar[SceneConfig] = SceneConfig(
        seats=(AgentSeat("humanoid", (-3.0, 0.0, 1.5), 0.0), AgentSeat("humanoid", (3.0, 0.0, 1.5), 180.0)),
        football=True)
    OBS_SIZES: ClassVar[tuple[int, int]] = (384, 384)
    FORWARD_SIGN: ClassVar[tuple[float, float]] = (1.0, 0.0)  # the kicker is paid for moving to +x

    def __init__(self, max_cycles: int = 500, dense_weight: float = 1.0, sparse_weight: float = 1.0,
                 render_mode: str | None = None, render_size: tuple[int, int] = (480, 640),
                 physics: str = PHYSICS[0]) -> None:
        """``max_cycles``: 500 as Bansal et al.; Guo et al. use 1500. ``physics``: the agents' capsule masses
        (the ball keeps its explicit 0.1 kg in both). Other parameters: see the base class."""
        super().__init__(max_cycles=max_cycles, dense_weight=dense_weight, sparse_weight=sparse_weight,
                         render_mode=render_mode, render_size=render_size, physics=physics)
        joint = self.model.joint("ball")
        self._ball_qpos = int(joint.qposadr[0])
        self._ball_qvel = int(joint.dofadr[0])
        self._ball_pos = self.data.qpos[self._ball_qpos:self._ball_qpos + 3]
        self._ball_vel = self.data.qvel[self._ball_qvel:self._ball_qvel + 3]
        ball_geom = np.zeros(self.model.ngeom, dtype=bool)
        ball_geom[self.model.geom("ball").id] = True
        self._ball_codes = self.geom_codes(ball_geom, self.ix[KEEPER].geoms)
        self.keeper_touched_ball = False

    @property
    def ball_xyz(self) -> np.ndarray:
        """Ball position, a live view into qpos."""
        return self._ball_pos

    @property
    def ball_velocity(self) -> np.ndarray:
        """Ball linear velocity, a live view into qvel."""
        return self._ball_vel

    def _place(self, rng: np.random.Generator) -> None:
        """Kicker and keeper x, y in their boxes, then the ball; a ball drifting to -x gets (0.1, 0.1, 0.1)."""
        for i in (KICKER, KEEPER):
            x, y = rng.uniform(*PLACEMENT_X[i]), rng.uniform(*PLACEMENT_Y[i])
            root = self.ix[i].root
            self.data.qpos[root:root + 2] = (x, y)
        self.data.qpos[self._ball_qpos:self._ball_qpos + 3] = (rng.uniform(*BALL_X), rng.uniform(*BALL_Y), BALL_Z)
        if self.ball_velocity[0] < 0:
            self.data.qvel[self._ball_qvel:self._ball_qvel + 3] = 0.1

    def _on_reset(self) -> None:
        self.keeper_touched_ball = False

    def _observe_agent(self, i: int) -> np.ndarray:
        """Own qpos[2:] 22, qvel, cinert, cvel, qfrc_actuator, cfrc_ext, opponent xy - own xy, opponent qpos[2:],
        ball xy - own xy, ball z, then 4 - ball x, 3 - ball y, -3 - ball y (ball velocity is not observed)."""
        own, opp = self.views[i], self.views[1 - i]
        xy = own.qpos[:2]
        bx, by, bz = self._ball_pos.tolist()
        tail = np.array([bz, GOAL_X - bx, GOAL_Y - by, -GOAL_Y - by])
        return np.concatenate([own.qpos[2:], *own.humanoid_body(), opp.qpos[:2] - xy, opp.qpos[2:],
                               self._ball_pos[:2] - xy, tail])

    def _dense(self, i: int, action: np.ndarray, com_before: float) -> dict[str, float]:
        x, y, z = self.torso_floats(i)
        if i == KICKER:
            terms = self._shared_dense(i, action, z >= STANDING_Z, com_before)
            bx, by, _ = self.ball_xyz.tolist()
            terms["distance"] = -math.hypot(bx - x, by - y)
            return terms
        return self._shared_dense(i, action, z >= STANDING_Z and x <= GOAL_BOX_X and abs(y) <= GOAL_Y, com_before)

    def _outcome(self) -> Outcome | None:
        """Goal first; then the kicker's losses (timeout, wide, backwards, both down); then the keeper's foul."""
        if not self.keeper_touched_ball:
            self.keeper_touched_ball = self._any_contact(self._ball_codes)
        bx, by, _ = self.ball_xyz
        if bx > GOAL_X and abs(by) <= GOAL_Y:
            return Outcome("goal", (GOAL_REWARD, -GOAL_REWARD), (WIN, LOSS))
        reason = self._kicker_loss()
        if reason is not None:
            keeper = GOAL_REWARD + 0.5 * GOAL_REWARD * self.keeper_touched_ball
            keeper += 0.5 * GOAL_REWARD * (self.torso_xyz(KEEPER)[2] > KEEPER_STANDING_BONUS_Z)
            return Outcome(reason, (-GOAL_REWARD, float(keeper)), (LOSS, WIN))
        if abs(GOAL_X - self.torso_xyz(KEEPER)[0]) > KEEPER_MAX_ADVANCE:
            return Outcome("keeper_foul", (0.0, -GOAL_REWARD), (TIE, TIE))
        return None

    def _move_edits(self, outcome: Outcome | None) -> tuple[float, float]:
        """The original's info-only edit on steps that end nothing: kicker -|ball x - 4|, keeper +|ball x - 4|."""
        if outcome is not None:
            return 0.0, 0.0
        gap = abs(float(self._ball_pos[0]) - GOAL_X)
        return -gap, gap

    def _kicker_loss(self) -> str | None:
        """Which rule (in the spec's order) makes the kicker lose this step, if any."""
        if self._t >= self.max_cycles:
            return "timeout"
        if self.ball_xyz[0] > GOAL_X:
            return "shot_wide"
        v = self.ball_velocity
        if v[0] < 0 and np.linalg.norm(v) > BACKWARD_SPEED:
            return "ball_backwards"
        if self.torso_xyz(KICKER)[2] < KICKER_DOWN_Z and self.torso_xyz(KEEPER)[2] <= KEEPER_DOWN_Z:
            return "both_down"
        return None


def make_env(**kwargs) -> KickAndDefend:
    """Registry entry point (``games.make('kick_and_defend', ...)``)."""
    return KickAndDefend(**kwargs)
