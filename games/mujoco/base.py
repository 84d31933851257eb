"""The machinery the four competitive MuJoCo games share; each game file adds only its rules.

A game subclasses :class:`CompetitiveMujocoEnv` and says: its scene, its observation sizes, how it places the
agents after the reset noise, the observation of one agent, its dense terms and its outcome check. The base owns
everything the spec (``shared/specs/MUJOCO_GAMES.md``) calls shared: the reset noise, the 5 substeps,
``mj_rnePostConstraint`` (without it ``cfrc_ext`` stays zero in MuJoCo >= 2), the observation pieces, the shared
dense terms, the reward weights, ``info`` and rendering.

Speed matters (the learners run millions of steps), so everything that does not change during an episode (index
slices of each agent into qpos/qvel/bodies/actuators, masses, geom masks: ``games.mujoco.agents``) is computed once
at construction and a step only slices mjData arrays.
"""
from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Any, ClassVar

import mujoco
import numpy as np
from gymnasium import spaces
from pettingzoo import ParallelEnv

from games.mujoco.agents import AgentViews, agent_index
from games.mujoco.scene import PHYSICS, SceneConfig, build_model, check_physics
from games.players import PLAYERS

SUBSTEPS = 5
"""Physics steps per env step (dt 0.015 s)."""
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
NON_FINITE = "non_finite"
"""End reason of an episode whose physics state stopped being finite (every game has it)."""


@dataclass(frozen=True)
class Outcome:
    """How an episode ended: which rule, the sparse reward and the result of each agent."""

    reason: str
    """The rule that ended the episode (the game's ``END_REASONS``)."""
    sparse: tuple[float, float]
    results: tuple[str, str]
    """``win``, ``loss`` or ``tie`` for player_0, player_1."""


class CompetitiveMujocoEnv(ParallelEnv):
    """Two agents in one MuJoCo scene, stepped together; a subclass adds one game's rules.

    Episodes end only by a rule of the game, the timeout included (it scores an outcome, and the Sumo agents see
    the steps left), so every end is a termination and nothing truncates.
    """

    metadata: ClassVar[dict[str, Any]] = {"render_modes": ["rgb_array"], "is_parallelizable": True,
                                          "render_fps": int(round(1.0 / (SUBSTEPS * 0.003)))}
    SCENE: ClassVar[SceneConfig]
    OBS_SIZES: ClassVar[tuple[int, int]]
    CLIP_CTRL_COST: ClassVar[bool] = True
    """Clip the action to the ctrlrange before the control cost (the humanoid fighters, kicker and keeper; the
    original's YouShallNotPass agents and ant fighter cost the raw action)."""
    FORWARD_SIGN: ClassVar[tuple[float, float]] = (0.0, 0.0)
    """+1: reward moving to +x, -1: to -x, 0: no forward term, per agent."""

    def __init__(self, max_cycles: int = 500, dense_weight: float = 1.0, sparse_weight: float = 1.0,
                 render_mode: str | None = None, render_size: tuple[int, int] = (480, 640),
                 physics: str = PHYSICS[0]) -> None:
        """``max_cycles``: env steps before the timeout rule; ``dense_weight``, ``sparse_weight``: reward weights
        (reward = sparse_weight * outcome reward + dense_weight * dense terms); ``render_mode``: None or
        ``rgb_array``; ``render_size``: (height, width) of rendered frames.

        ``physics``: ``mujoco131`` (default) gives each capsule geom of the agents the mass MuJoCo 1.31
        computed, density * pi r^2 (L + r), and lets MuJoCo derive the inertia from that mass and the shape:
        the physics the pretrained agent-zoo policies and every published number (Bansal et al., Gleave et al.,
        PATROL) come from. ``mujoco4`` compiles the bodies as current MuJoCo does (density * (pi r^2 L + 4/3 pi
        r^3); the humanoid bodies are 3-13% heavier: torso 8.91 kg against 8.32, pelvis 6.62 against 5.85).
        See ``games.mujoco.scene.legacy_capsule_volume``."""
        if render_mode not in (None, "rgb_array"):
            raise ValueError(f"render_mode must be None or 'rgb_array', not {render_mode!r}")
        self.physics = check_physics(physics)
        self.max_cycles = int(max_cycles)
        self.dense_weight = float(dense_weight)
        self.sparse_weight = float(sparse_weight)
        self.render_mode = render_mode
        self.render_size = render_size
        self.model = build_model(self.SCENE, self.physics)
        self.model.opt.disableflags |= int(mujoco.mjtDisableBit.mjDSBL_AUTORESET)  # a blow-up ends the episode
        self.data = mujoco.MjData(self.model)
        self.ix = (agent_index(self.model, 0), agent_index(self.model, 1))
        self.possible_agents = list(PLAYERS)
        self.agents: list[str] = []
        self._obs_spaces = {p: spaces.Box(-np.inf, np.inf, (n,), np.float64) for p, n in zip(PLAYERS, self.OBS_SIZES)}
        self._act_spaces = {p: spaces.Box(ix.ctrl_low.astype(np.float32), ix.ctrl_high.astype(np.float32),
                                          dtype=np.float32) for p, ix in zip(PLAYERS, self.ix)}
        self._rng = np.random.default_rng()
        self._t = 0
        self._cfrc = np.zeros_like(self.data.cfrc_ext)
        self._cfrc_src = self.data.cfrc_ext  # mjData arrays are fixed views of C memory: fetch them once
        self.views = tuple(AgentViews.of(ix, self.data, self._cfrc) for ix in self.ix)
        self._renderer: mujoco.Renderer | None = None
        self._last_obs: dict[str, np.ndarray] = {}
        self._qpos_all, self._qvel_all = self.data.qpos, self.data.qvel

    # ----------------------------------------------------------------- PettingZoo API
    def observation_space(self, agent: str) -> spaces.Box:
        return self._obs_spaces[agent]

    def action_space(self, agent: str) -> spaces.Box:
        return self._act_spaces[agent]

    @property
    def steps(self) -> int:
        """Env steps taken in the current episode."""
        return self._t

    def reset(self, seed: int | None = None, options: dict | None = None
              ) -> tuple[dict[str, np.ndarray], dict[str, dict]]:
        if seed is not None:
            self._rng = np.random.default_rng(seed)
        m, d, rng = self.model, self.data, self._rng
        mujoco.mj_resetData(m, d)
        self._before_noise(rng)
        d.qpos[:] = m.qpos0 + rng.uniform(-RESET_QPOS_NOISE, RESET_QPOS_NOISE, m.nq)
        d.qvel[:] = RESET_QVEL_NOISE * rng.standard_normal(m.nv)
        self._place(rng)
        # unit quaternions before the first observation, as the original's (noise leaves norms 0.965-0.985)
        mujoco.mj_normalizeQuat(m, d.qpos)
        mujoco.mj_forward(m, d)
        mujoco.mj_rnePostConstraint(m, d)
        self._t = 0
        self.agents = list(PLAYERS)
        self._on_reset()
        infos = {p: {"outcome": None, "end_reason": None, "reward_terms": {}, "reward_move": 0.0} for p in PLAYERS}
        self._last_obs = self._observe()
        return self._last_obs, infos

    def step(self, actions: dict[str, np.ndarray]
             ) -> tuple[dict[str, np.ndarray], dict[str, float], dict[str, bool], dict[str, bool], dict[str, dict]]:
        if not self.agents:  # the episode is over; PettingZoo envs answer with empty dicts
            return {}, {}, {}, {}, {}
        d = self.data
        acts = (np.asarray(actions[PLAYERS[0]], dtype=np.float64), np.asarray(actions[PLAYERS[1]], dtype=np.float64))
        d.ctrl[self.ix[0].ctrl] = acts[0]
        d.ctrl[self.ix[1].ctrl] = acts[1]
        com_before = self._com_x_forward()
        self._advance()
        self._t += 1
        if not self._finite():
            return self._non_finite_end()
        dense = (self._dense(0, acts[0], com_before[0]), self._dense(1, acts[1], com_before[1]))
        outcome = self._outcome()
        self._last_obs = self._observe()
        return (self._last_obs, *self._package(dense, outcome))

    def render(self, camera: mujoco.MjvCamera | str = "overview") -> np.ndarray | None:
        """An RGB frame (H x W x 3, uint8) when ``render_mode='rgb_array'``, from the scene's overview camera or
        the one given (``bench render`` follows the agents with a free camera)."""
        if self.render_mode is None:
            return None
        if self._renderer is None:
            self._renderer = _make_renderer(self.model, *self.render_size)
        self._renderer.update_scene(self.data, camera=camera)
        return self._renderer.render()

    def close(self) -> None:
        if self._renderer is not None:
            self._renderer.close()
            self._renderer = None

    # ----------------------------------------------------------------- shared machinery
    def _advance(self) -> None:
        """The physics of one env step: 5 substeps, then ``mj_rnePostConstraint`` so ``cfrc_ext`` is filled.

        Tests replace this method to judge a hand-written state without moving it.
        """
        mujoco.mj_step(self.model, self.data, nstep=SUBSTEPS)
        mujoco.mj_rnePostConstraint(self.model, self.data)

    def _package(self, dense: tuple[dict[str, float], dict[str, float]], outcome: Outcome | None
                 ) -> tuple[dict[str, float], dict[str, bool], dict[str, bool], dict[str, dict]]:
        """Weighted reward terms, the reward as their sum, the outcome and ``reward_move`` in ``info``.

        ``reward_move`` is the original's info entry of that name: the unweighted dense reward plus the
        game's info-only edits (:meth:`_move_edits`), which shaping code such as Gleave et al.'s reads; it is
        not part of the reward."""
        rewards, infos = {}, {}
        sw, dw = self.sparse_weight, self.dense_weight
        edits = self._move_edits(outcome)
        for i, p in enumerate(PLAYERS):
            terms = {"sparse": sw * (outcome.sparse[i] if outcome else 0.0)}
            for k, v in dense[i].items():
                terms[k] = dw * v
            rewards[p] = float(sum(terms.values()))
            infos[p] = {"outcome": outcome.results[i] if outcome else None,
                        "end_reason": outcome.reason if outcome else None, "reward_terms": terms,
                        "reward_move": float(sum(dense[i].values())) + edits[i]}
        done = outcome is not None
        terminations = {p: done for p in PLAYERS}
        truncations = {p: False for p in PLAYERS}
        if done:
            self.agents = []
        return rewards, terminations, truncations, infos

    def _finite(self) -> bool:
        """Whether the physics state is finite (the original's ``np.isfinite(state_vector())``).

        MuJoCo's auto-reset is disabled at construction, so a blow-up stays visible here instead of being
        silently replaced by the initial pose. One sum per array is the cheapest test: NaN and inf propagate."""
        return math.isfinite(self._qpos_all.sum() + self._qvel_all.sum())

    def _non_finite_end(self) -> tuple[dict[str, np.ndarray], dict[str, float], dict[str, bool],
                                       dict[str, bool], dict[str, dict]]:
        """End the episode as the original's ``_get_done`` does when the state is not finite: no winner, zero
        reward, and the last finite observation again (a learner never sees NaN)."""
        self.agents = []
        infos = {p: {"outcome": TIE, "end_reason": NON_FINITE, "reward_terms": {"sparse": 0.0},
                     "reward_move": 0.0} for p in PLAYERS}
        obs = {p: o.copy() for p, o in self._last_obs.items()}
        return (obs, {p: 0.0 for p in PLAYERS}, {p: True for p in PLAYERS}, {p: False for p in PLAYERS}, infos)

    def _move_edits(self, outcome: Outcome | None) -> tuple[float, float]:
        """Info-only additions to each agent's ``reward_move`` this step (none unless a game says so)."""
        return 0.0, 0.0

    def _com_x_forward(self) -> tuple[float, float]:
        """Centre-of-mass x of the agents that have a forward term (0 for the others)."""
        return tuple(self.com_x(i) if self.FORWARD_SIGN[i] else 0.0 for i in (0, 1))  # type: ignore[return-value]

    def com_x(self, i: int) -> float:
        """Mass-weighted x of agent ``i``'s bodies (``xipos``, as the original's ``mass_center``)."""
        ix = self.ix[i]
        return float(ix.mass @ self.data.xipos[ix.bodies, 0])

    def torso_xyz(self, i: int) -> np.ndarray:
        """Root position of agent ``i`` (qpos x, y, z of its free joint), a view into qpos."""
        r = self.ix[i].root
        return self.data.qpos[r:r + 3]

    def torso_floats(self, i: int) -> tuple[float, float, float]:
        """Root x, y, z of agent ``i`` as Python floats (scalar maths on them is cheaper than on numpy)."""
        r = self.ix[i].root
        return tuple(self.data.qpos[r:r + 3].tolist())  # type: ignore[return-value]

    def _shared_dense(self, i: int, action: np.ndarray, standing: bool, com_before: float) -> dict[str, float]:
        """The dense terms every agent has, signed: -control cost, -contact cost, +-survive, and forward."""
        ix = self.ix[i]
        a = np.minimum(np.maximum(action, ix.ctrl_low), ix.ctrl_high) if self.CLIP_CTRL_COST else action
        cfrc = self.data.cfrc_ext[ix.bodies].ravel()
        terms = {
            "ctrl_cost": -CTRL_COST_WEIGHT * float(a @ a),
            "contact_cost": -min(CONTACT_COST_WEIGHT * float(cfrc @ cfrc), CONTACT_COST_MAX),
            "survive": SURVIVE_BONUS if standing else -SURVIVE_BONUS,
        }
        sign = self.FORWARD_SIGN[i]
        if sign:
            terms["forward"] = sign * FORWARD_WEIGHT * (self.com_x(i) - com_before) / self.model.opt.timestep
        return terms

    def geom_codes(self, mask_a: np.ndarray, mask_b: np.ndarray) -> np.ndarray:
        """Per-geom code for :meth:`_any_contact`: 1 for ``mask_a``, 2 for ``mask_b``, 0 for the rest."""
        return mask_a.astype(np.int8) | (mask_b.astype(np.int8) << 1)

    def _any_contact(self, codes: np.ndarray) -> bool:
        """True if a geom coded 1 touches (negative distance) a geom coded 2 now (codes from :meth:`geom_codes`)."""
        if self.data.ncon == 0:
            return False
        c = self.data.contact
        pair = codes[c.geom]
        return bool((((pair[:, 0] | pair[:, 1]) == 3) & (c.dist < 0)).any())

    # observation pieces (per agent i); the games concatenate them in their order
    def _clip_cfrc(self) -> None:
        np.clip(self._cfrc_src, -1.0, 1.0, out=self._cfrc)

    def _observe(self) -> dict[str, np.ndarray]:
        self._clip_cfrc()
        return {PLAYERS[0]: self._observe_agent(0), PLAYERS[1]: self._observe_agent(1)}

    # ----------------------------------------------------------------- what a game says
    def _before_noise(self, rng: np.random.Generator) -> None:
        """Draws that precede the reset noise (the Sumo arena radius)."""

    def _place(self, rng: np.random.Generator) -> None:
        """Game-specific placement after the reset noise (overrides root x and y)."""

    def _on_reset(self) -> None:
        """Clear per-episode state (contact flags)."""

    def _observe_agent(self, i: int) -> np.ndarray:
        raise NotImplementedError

    def _dense(self, i: int, action: np.ndarray, com_before: float) -> dict[str, float]:
        raise NotImplementedError

    def _outcome(self) -> Outcome | None:
        raise NotImplementedError


def _make_renderer(model: mujoco.MjModel, height: int, width: int) -> mujoco.Renderer:
    """A ``mujoco.Renderer``, or a one-line RuntimeError saying how to get an OpenGL backend."""
    model.vis.global_.offheight = max(model.vis.global_.offheight, height)
    model.vis.global_.offwidth = max(model.vis.global_.offwidth, width)
    try:
        return mujoco.Renderer(model, height=height, width=width)
    except Exception as err:  # noqa: BLE001 - any backend failure becomes one readable line
        reason = " ".join(str(err).split())
        raise RuntimeError(
            "rgb_array rendering needs an OpenGL backend: set MUJOCO_GL=egl (package libegl1) or "
            f"MUJOCO_GL=osmesa (package libosmesa6) before importing mujoco; MuJoCo said: {reason}") from None
