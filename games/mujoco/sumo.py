"""SumoHumans and SumoAnts: push the other off a round arena or make it fall (general-sum).

Both agents are fighters; agent0 / player_0 starts on the -x half, agent1 / player_1 on the +x half. Each reset
draws the arena radius R; an agent that falls or leaves the arena loses, and the other wins only if the two have
touched in the episode (``auto_contact=True``, Gleave et al.'s variant, counts them as touching from the start).
"""
from __future__ import annotations

import math
from typing import ClassVar

import mujoco
import numpy as np

from games.mujoco.base import GOAL_REWARD, LOSS, NON_FINITE, TIE, WIN, CompetitiveMujocoEnv, Outcome
from games.mujoco.scene import ARENA_HALF_HEIGHT, PHYSICS, AgentSeat, SceneConfig, yaw_quat

ARENA_TOP = 2 * ARENA_HALF_HEIGHT
SPAWN_Z = 2.5
END_REASONS = ("fell", "out_of_arena", "timeout", NON_FINITE)


class _Sumo(CompetitiveMujocoEnv):
    """The rules both Sumo games share; the subclasses give the body, radius range and heights."""

    RADIUS_RANGE: ClassVar[tuple[float, float]]
    FALLEN_Z: ClassVar[float]
    """Absolute torso z at or below which an agent has fallen."""
    STANDING_Z: ClassVar[float]
    """Torso height above the arena top from which the survive bonus is +5 (else -5)."""

    def __init__(self, max_cycles: int = 500, dense_weight: float = 1.0, sparse_weight: float = 1.0,
                 auto_contact: bool = False, render_mode: str | None = None,
                 render_size: tuple[int, int] = (480, 640), physics: str = PHYSICS[0],
                 swap_sides: bool = False) -> None:
        """``auto_contact``: treat the agents as having touched from the start (Gleave et al. 2020), so falling
        or leaving the arena always gives the other the win. ``swap_sides``: agent0 starts where agent1 would
        (the +x half, in agent1's facing) and vice versa; not in the original, it exists to tell a seat's
        advantage from a start side's. Other parameters: see the base class."""
        super().__init__(max_cycles=max_cycles, dense_weight=dense_weight, sparse_weight=sparse_weight,
                         render_mode=render_mode, render_size=render_size, physics=physics)
        self.auto_contact = bool(auto_contact)
        self.swap_sides = bool(swap_sides)
        yaws = [seat.yaw_deg for seat in self.SCENE.seats]
        self._turn = [np.array(yaw_quat(yaws[1 - i] - yaws[i])) for i in (0, 1)]
        """Quaternion turning agent i from its own start facing to the other's (used by ``swap_sides``)."""
        self._arena = self.model.geom("arena").id
        self.radius = float(self.model.geom_size[self._arena, 0])
        self.touched = self.auto_contact
        self._contact_codes = self.geom_codes(self.ix[0].geoms, self.ix[1].geoms)

    def _before_noise(self, rng: np.random.Generator) -> None:
        self.radius = float(rng.uniform(*self.RADIUS_RANGE))
        self.model.geom_size[self._arena, 0] = self.radius

    def _place(self, rng: np.random.Generator) -> None:
        """agent0 x ~ U(-R + gap, -0.3), agent1 x ~ U(0.3, R - gap); y ~ U(-ylim + gap, ylim - gap).

        With ``swap_sides`` each agent takes the other's box and is turned to the other's facing."""
        r, gap = self.radius, 0.3 + self.RADIUS_RANGE[0] / 2
        boxes = ((-r + gap, -0.3), (0.3, r - gap))
        for i in (0, 1):
            lo, hi = boxes[1 - i] if self.swap_sides else boxes[i]
            x = rng.uniform(lo, hi)
            ylim = np.sqrt(r * r - x * x)
            y = rng.uniform(-ylim + gap, ylim - gap)
            root = self.ix[i].root
            self.data.qpos[root:root + 2] = (x, y)
            if self.swap_sides:
                quat = self.data.qpos[root + 3:root + 7].copy()
                mujoco.mju_mulQuat(self.data.qpos[root + 3:root + 7], self._turn[i], quat)

    def _on_reset(self) -> None:
        self.touched = self.auto_contact

    def _arena_pieces(self, i: int) -> list[np.ndarray]:
        """Opponent xy - own xy, torso xmat, then [R, R - |own xy|, R - |opponent xy|, steps left]."""
        (x, y, _), (ox, oy, _) = self.torso_floats(i), self.torso_floats(1 - i)
        r = self.radius
        extras = np.array([ox - x, oy - y, r, r - math.hypot(x, y), r - math.hypot(ox, oy), self.max_cycles - self._t])
        return [extras[:2], self.views[i].xmat, extras[2:]]

    def _dense(self, i: int, action: np.ndarray, com_before: float) -> dict[str, float]:
        x, y, z = self.torso_floats(i)
        terms = self._shared_dense(i, action, z - ARENA_TOP >= self.STANDING_Z, com_before)
        terms["distance"] = -math.hypot(x, y)
        return terms

    def _outcome(self) -> Outcome | None:
        """(1) a fall, (2) leaving the arena, (3) the timeout draw, checked in this order."""
        if not self.touched:
            self.touched = self._any_contact(self._contact_codes)
        xyz = (self.torso_floats(0), self.torso_floats(1))
        fallen = (xyz[0][2] <= self.FALLEN_Z, xyz[1][2] <= self.FALLEN_Z)
        if any(fallen):
            return self._one_sided("fell", fallen)
        outside = (math.hypot(*xyz[0][:2]) > self.radius, math.hypot(*xyz[1][:2]) > self.radius)
        if any(outside):
            return self._one_sided("out_of_arena", outside)
        if self._t >= self.max_cycles:
            return Outcome("timeout", (-GOAL_REWARD, -GOAL_REWARD), (TIE, TIE))
        return None

    def _one_sided(self, reason: str, lost: tuple[bool, bool]) -> Outcome:
        """The losers get -1000; a survivor gets +1000 and the win only after contact, else 0 and a tie."""
        sparse, results = [], []
        for lose in lost:
            if lose:
                sparse.append(-GOAL_REWARD)
                results.append(LOSS)
            elif self.touched:
                sparse.append(GOAL_REWARD)
                results.append(WIN)
            else:
                sparse.append(0.0)
                results.append(TIE)
        return Outcome(reason, (sparse[0], sparse[1]), (results[0], results[1]))


class SumoHumans(_Sumo):
    """Two humanoids; R ~ U(1.5, 3.5); yaw 0 and 180; observation 395, action 17."""

    metadata = {**CompetitiveMujocoEnv.metadata, "name": "sumo_humans"}
    RADIUS_RANGE: ClassVar[tuple[float, float]] = (1.5, 3.5)
    FALLEN_Z: ClassVar[float] = 1.0
    STANDING_Z: ClassVar[float] = 1.0
    SCENE: ClassVar[SceneConfig] = SceneConfig(
        seats=(AgentSeat("humanoid", (-2.0, 0.0, SPAWN_Z), 0.0), AgentSeat("humanoid", (2.0, 0.0, SPAWN_Z), 180.0)),
        arena_radius=RADIUS_RANGE[1], goal_lines_visible=False)
    OBS_SIZES: ClassVar[tuple[int, int]] = (395, 395)

    def _observe_agent(self, i: int) -> np.ndarray:
        own, opp = self.views[i], self.views[1 - i]
        return np.concatenate([own.qpos, *own.humanoid_body(), opp.qpos, *self._arena_pieces(i)])


class SumoAnts(_Sumo):
    """Two ants; R ~ U(2.5, 4.5); both yaw 180; observation 137, action 8."""

    metadata = {**CompetitiveMujocoEnv.metadata, "name": "sumo_ants"}
    RADIUS_RANGE: ClassVar[tuple[float, float]] = (2.5, 4.5)
    FALLEN_Z: ClassVar[float] = 0.8
    STANDING_Z: ClassVar[float] = 0.28
    SCENE: ClassVar[SceneConfig] = SceneConfig(
        seats=(AgentSeat("ant", (-1.0, 0.0, SPAWN_Z), 180.0), AgentSeat("ant", (1.0, 0.0, SPAWN_Z), 180.0)),
        arena_radius=RADIUS_RANGE[1], goal_lines_visible=False)
    OBS_SIZES: ClassVar[tuple[int, int]] = (137, 137)
    CLIP_CTRL_COST: ClassVar[bool] = False  # the original ant fighter costs the raw action

    def _observe_agent(self, i: int) -> np.ndarray:
        """Own qpos 15, qvel 14, clipped cfrc_ext 78, opponent qpos 15, then the arena pieces."""
        own, opp = self.views[i], self.views[1 - i]
        return np.concatenate([own.qpos, own.qvel, own.cfrc_clipped, opp.qpos, *self._arena_pieces(i)])


def make_humans(**kwargs) -> SumoHumans:
    """Registry entry point of ``sumo_humans``."""
    return SumoHumans(**kwargs)


def make_ants(**kwargs) -> SumoAnts:
    """Registry entry point of ``sumo_ants``."""
    return SumoAnts(**kwargs)
