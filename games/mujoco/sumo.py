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

from games.mujoco.base import CompetitiveMujocoEnv, FirstGame
from games.mujoco.rules import (GOAL_REWARD, NON_FINITE, Ends, GameArrays, L, Rules, T, W, any_contact,
                                contact_table, humanoid_body)
from games.mujoco.scene import ARENA_HALF_HEIGHT, PHYSICS, AgentSeat, SceneConfig, yaw_quat

ARENA_TOP = 2 * ARENA_HALF_HEIGHT
SPAWN_Z = 2.5
END_REASONS = ("fell", "out_of_arena", "timeout", NON_FINITE)
FELL, OUT_OF_ARENA, TIMEOUT = range(3)


class SumoRules(Rules):
    """The rules of both Sumo games over N games; the arena radius is per game (a per-game ``geom_size``)."""

    END_REASONS: ClassVar[tuple[str, ...]] = END_REASONS
    GAME_TERMS: ClassVar[tuple[tuple[str, ...], tuple[str, ...]]] = (("distance",), ("distance",))

    def __init__(self, env: "_Sumo", arrays: GameArrays) -> None:
        super().__init__(env, arrays)
        self.arena = env.model.geom("arena").id
        self.radius = arrays.per_game("geom_size")[:, self.arena, 0]
        """Each game's arena radius, a view of its ``geom_size``."""
        self.touched = np.full(self.n, env.auto_contact)
        """Whether the agents have touched in each game's episode."""
        self.pairs = contact_table(env.ix[0].geoms, env.ix[1].geoms)
        yaws = [seat.yaw_deg for seat in env.SCENE.seats]
        self.turn = [np.array(yaw_quat(yaws[1 - i] - yaws[i])) for i in (0, 1)]
        """Quaternion turning agent i from its own start facing to the other's (used by ``swap_sides``)."""
        self.dist: list[tuple[float, float]] = []
        """Per game, each root's distance from the arena's centre, as of the last refresh."""
        self._standing: list[tuple[bool, bool]] = []
        self._seen = np.zeros((self.n, 2, 6))
        """Per game and seat, the observation's computed pieces: opponent xy - own xy, then R, own and opponent
        distance from the edge, steps left; written by one assignment per refresh."""
        self._rel = (self._seen[:, 0, :2], self._seen[:, 1, :2])
        self._tail = (self._seen[:, 0, 2:], self._seen[:, 1, 2:])

    def before_noise(self, g: int, rng: np.random.Generator) -> None:
        self.radius[g] = float(rng.uniform(*self.env.RADIUS_RANGE))

    def place(self, g: int, rng: np.random.Generator) -> None:
        """agent0 x ~ U(-R + gap, -0.3), agent1 x ~ U(0.3, R - gap); y ~ U(-ylim + gap, ylim - gap).

        With ``swap_sides`` each agent takes the other's box and is turned to the other's facing."""
        env, r, q = self.env, float(self.radius[g]), self.a.qpos[g]
        gap = 0.3 + env.RADIUS_RANGE[0] / 2
        boxes = ((-r + gap, -0.3), (0.3, r - gap))
        for i in (0, 1):
            lo, hi = boxes[1 - i] if env.swap_sides else boxes[i]
            x = rng.uniform(lo, hi)
            ylim = np.sqrt(r * r - x * x)
            y = rng.uniform(-ylim + gap, ylim - gap)
            root = self.ix[i].root
            q[root:root + 2] = (x, y)
            if env.swap_sides:
                quat = q[root + 3:root + 7].copy()
                mujoco.mju_mulQuat(q[root + 3:root + 7], self.turn[i], quat)

    def on_reset(self, ids: np.ndarray) -> None:
        self.touched[ids] = self.env.auto_contact

    def contacts(self, g: int, d: mujoco.MjData) -> None:
        if not self.touched[g]:
            self.touched[g] = any_contact(d, self.pairs)

    def refresh(self) -> None:
        """Also ``dist``: per game, each root's distance from the arena's centre; and the buffers of the
        observation: opponent xy - own xy, the distance of each root from the edge, the steps left."""
        super().refresh()
        hypot, mc, up = math.hypot, self.max_cycles, self.env.STANDING_Z
        seen: list[float] = []
        dist, standing = [], []
        for ((x0, x1), (y0, y1), (z0, z1)), r, t in zip(self.xyz, self.radius.tolist(), self.a.t.tolist()):
            d0, d1 = hypot(x0, y0), hypot(x1, y1)
            dist.append((d0, d1))
            standing.append((z0 - ARENA_TOP >= up, z1 - ARENA_TOP >= up))
            e0, e1, left = r - d0, r - d1, mc - t
            seen += (x1 - x0, y1 - y0, r, e0, e1, left, x0 - x1, y0 - y1, r, e1, e0, left)
        self.dist, self._standing = dist, standing
        self._seen.reshape(-1)[:] = seen

    def observation(self, i: int) -> list[np.ndarray]:
        """Own body, opponent qpos, opponent xy - own xy, torso xmat, then [R, R - |own xy|, R - |opponent xy|,
        steps left]."""
        own, opp = self.seats[i], self.seats[1 - i]
        body = [own.qpos, *humanoid_body(own)] if self.env.HUMANOID else [own.qpos, own.qvel, own.cfrc_clipped]
        return [*body, opp.qpos, self._rel[i], own.xmat, self._tail[i]]

    def dense(self, com_before: tuple[list[float] | None, list[float] | None]) -> tuple[dict[str, np.ndarray], ...]:
        """The shared terms (standing: torso above the arena top by ``STANDING_Z``), then -|own xy|."""
        dist = self.dist
        self.shared_dense(self._standing, com_before, ([[-d[0] for d in dist]], [[-d[1] for d in dist]]))
        return self.terms

    def outcome(self) -> Ends | None:
        """(1) a fall, (2) leaving the arena, (3) the timeout draw, checked in this order."""
        low, mc = self.env.FALLEN_Z, self.max_cycles
        for (_, _, (z0, z1)), (d0, d1), r, t in zip(self.xyz, self.dist, self.radius.tolist(), self.a.t.tolist()):
            if z0 <= low or z1 <= low or d0 > r or d1 > r or t >= mc:
                break
        else:
            return None
        fallen = [(z[0] <= low, z[1] <= low) for _, _, z in self.xyz]
        outside = [(d[0] > r, d[1] > r) for d, r in zip(self.dist, self.radius.tolist())]
        timeout = [t >= mc for t in self.a.t.tolist()]
        ends = Ends.none(self.n)
        for code, rows in ((FELL, fallen), (OUT_OF_ARENA, outside)):
            lost = np.array(rows, dtype=bool).reshape(self.n, 2)
            sparse, results = self.one_sided([lost[:, 0], lost[:, 1]])
            ends.set(lost[:, 0] | lost[:, 1], code, sparse, results)
        ends.set(np.array(timeout, dtype=bool), TIMEOUT, (-GOAL_REWARD, -GOAL_REWARD), (T, T))
        return ends

    def one_sided(self, lost: list[np.ndarray]) -> tuple[tuple[np.ndarray, np.ndarray], tuple[np.ndarray, np.ndarray]]:
        """The losers get -1000; a survivor gets +1000 and the win only after contact, else 0 and a tie."""
        sparse = [np.where(lost[i], -GOAL_REWARD, np.where(self.touched, GOAL_REWARD, 0.0)) for i in (0, 1)]
        results = [np.where(lost[i], L, np.where(self.touched, W, T)) for i in (0, 1)]
        return (sparse[0], sparse[1]), (results[0], results[1])


class _Sumo(CompetitiveMujocoEnv):
    """The settings both Sumo games share; the subclasses give the body, radius range and heights."""

    RULES = SumoRules
    RADIUS_RANGE: ClassVar[tuple[float, float]]
    FALLEN_Z: ClassVar[float]
    """Absolute torso z at or below which an agent has fallen."""
    STANDING_Z: ClassVar[float]
    """Torso height above the arena top from which the survive bonus is +5 (else -5)."""
    HUMANOID: ClassVar[bool]
    """Humanoid fighters observe their whole body (qvel, cinert, cvel, qfrc_actuator, cfrc_ext), ants less."""
    rules: SumoRules

    def __init__(self, max_cycles: int = 500, dense_weight: float = 1.0, sparse_weight: float = 1.0,
                 auto_contact: bool = False, render_mode: str | None = None,
                 render_size: tuple[int, int] = (480, 640), physics: str = PHYSICS[0],
                 swap_sides: bool = False) -> None:
        """``auto_contact``: treat the agents as having touched from the start (Gleave et al. 2020), so falling
        or leaving the arena always gives the other the win. ``swap_sides``: agent0 starts where agent1 would
        (the +x half, in agent1's facing) and vice versa; not in the original, it exists to tell a seat's
        advantage from a start side's. Other parameters: see the base class."""
        self.auto_contact = bool(auto_contact)
        self.swap_sides = bool(swap_sides)
        super().__init__(max_cycles=max_cycles, dense_weight=dense_weight, sparse_weight=sparse_weight,
                         render_mode=render_mode, render_size=render_size, physics=physics)
        self._arena = self.rules.arena

    radius = FirstGame("rules.radius", float)
    """The arena radius of this episode."""
    touched = FirstGame("rules.touched", bool)
    """Whether the agents have touched in this episode."""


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
    HUMANOID: ClassVar[bool] = True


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
    HUMANOID: ClassVar[bool] = False  # own qpos 15, qvel 14, clipped cfrc_ext 78, then as the humanoids


def make_humans(**kwargs) -> SumoHumans:
    """Registry entry point of ``sumo_humans``."""
    return SumoHumans(**kwargs)


def make_ants(**kwargs) -> SumoAnts:
    """Registry entry point of ``sumo_ants``."""
    return SumoAnts(**kwargs)
