"""The single env of the four competitive MuJoCo games: a PettingZoo ParallelEnv that runs its game's rules as a
batch of one.

A game file gives an env subclass (its scene, observation sizes, settings) and the :class:`games.mujoco.rules.Rules`
subclass that holds its rules; the same rules run in the batched twin (``games.mujoco.batched``). The env owns what
the spec (``shared/specs/MUJOCO_GAMES.md``) calls shared: the 5 substeps, ``mj_rnePostConstraint`` (without it
``cfrc_ext`` stays zero in MuJoCo >= 2), the reward weights, ``info`` and rendering.

Speed matters (the learners run millions of steps): the rules read ``mjData``'s arrays through views with a
leading axis of length 1, built once (mjData arrays are fixed views of C memory), and the rewards are summed
in Python floats, which on one game cost less than numpy calls.
"""
from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Any, ClassVar

import mujoco
import numpy as np
from gymnasium import spaces
from pettingzoo import ParallelEnv

from games.mujoco.agents import agent_index
from games.mujoco.rules import (GOAL_REWARD, LOSS, NON_FINITE, RESULTS, TIE, WIN, GameArrays,  # noqa: F401
                                Rules)
from games.mujoco.scene import PHYSICS, SceneConfig, build_model, check_physics
from games.players import PLAYERS

SUBSTEPS = 5
"""Physics steps per env step (dt 0.015 s)."""
STATE_FIELDS = ("qpos", "qvel", "ctrl", "xipos", "cinert", "cvel", "xmat", "qfrc_actuator", "cfrc_ext")
"""The mjData arrays the rules read (``games.mujoco.rules.GameArrays``)."""
_ONE = np.zeros(1, dtype=np.int64)
"""The game ids of a batch of one."""
_GOES_ON = np.full(1, -1, dtype=np.int64)
"""The end code of a batch of one whose episode goes on."""


class FirstGame:
    """An env attribute that reads and writes game 0 of a per-game array (the env is a batch of one): the step
    count, the Sumo radius and contact flag, ... keep their scalar names on the single env."""

    def __init__(self, path: str, kind: type) -> None:
        """``path``: the array from the env, dotted (``rules.radius``); ``kind``: the scalar type read back."""
        self.path, self.kind = path.split("."), kind

    def _array(self, env: Any) -> np.ndarray:
        for name in self.path:
            env = getattr(env, name)
        return env

    def __get__(self, env: Any, owner: type | None = None) -> Any:
        return self if env is None else self.kind(self._array(env)[0])

    def __set__(self, env: Any, value: Any) -> None:
        self._array(env)[0] = value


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
    RULES: ClassVar[type[Rules]]
    """The game's rules (its file's ``Rules`` subclass), which the batched twin runs too."""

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
        self._renderer: mujoco.Renderer | None = None
        self._last_obs: dict[str, np.ndarray] = {}
        self._qpos_all, self._qvel_all = self.data.qpos, self.data.qvel
        self._ones = (np.ones(self.model.nq), np.ones(self.model.nv))
        self._ctrl = tuple(self.data.ctrl[ix.ctrl] for ix in self.ix)
        # the rules on this env's own state as a batch of one (a game sets its own options before calling this
        # constructor: the rules read them)
        d, m = self.data, self.model
        self.arrays = GameArrays({k: getattr(d, k)[None] for k in STATE_FIELDS}, lambda name: getattr(m, name)[None])
        self.rules = self.RULES(self, self.arrays)
        self._codes = {r: k for k, r in enumerate(self.RULES.END_REASONS)}

    # ----------------------------------------------------------------- PettingZoo API
    def observation_space(self, agent: str) -> spaces.Box:
        return self._obs_spaces[agent]

    def action_space(self, agent: str) -> spaces.Box:
        return self._act_spaces[agent]

    @property
    def steps(self) -> int:
        """Env steps taken in the current episode."""
        return int(self.arrays.t[0])

    _t = FirstGame("arrays.t", int)

    def reset(self, seed: int | None = None, options: dict | None = None
              ) -> tuple[dict[str, np.ndarray], dict[str, dict]]:
        if seed is not None:
            self._rng = np.random.default_rng(seed)
        m, d = self.model, self.data
        mujoco.mj_resetData(m, d)
        self.rules.draw_start(0, self._rng)
        mujoco.mj_forward(m, d)
        mujoco.mj_rnePostConstraint(m, d)
        self.arrays.t[0] = 0
        self.agents = list(PLAYERS)
        self.rules.on_reset(_ONE)
        infos = {p: {"outcome": None, "end_reason": None, "reward_terms": {}, "reward_move": 0.0} for p in PLAYERS}
        self._last_obs = self._observe()
        return self._last_obs, infos

    def step(self, actions: dict[str, np.ndarray]
             ) -> tuple[dict[str, np.ndarray], dict[str, float], dict[str, bool], dict[str, bool], dict[str, dict]]:
        if not self.agents:  # the episode is over; PettingZoo envs answer with empty dicts
            return {}, {}, {}, {}, {}
        rules = self.rules
        self._ctrl[0][:] = actions[PLAYERS[0]]
        self._ctrl[1][:] = actions[PLAYERS[1]]
        com_before = rules.com_forward()
        self._advance()
        self.arrays.t[0] += 1  # a batch of one: scalar indexing, cheaper than the in-place ufunc
        if not self._finite():
            return self._non_finite_end()
        rules.refresh()
        rules.contacts(0, self.data)
        dense = rules.dense(com_before)
        outcome = self._outcome()
        o0, o1 = rules.observe()
        self._last_obs = {PLAYERS[0]: o0[0], PLAYERS[1]: o1[0]}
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

    def _outcome(self) -> Outcome | None:
        """The rules' outcome of this step as an :class:`Outcome` (a test game may replace the rules' end)."""
        ends = self.rules.outcome()
        if ends is None or ends.reason[0] < 0:
            return None
        res = ends.results[0].tolist()
        return Outcome(self.RULES.END_REASONS[int(ends.reason[0])], (float(ends.sparse[0, 0]),
                       float(ends.sparse[0, 1])), (RESULTS[res[0]], RESULTS[res[1]]))

    def _package(self, dense: tuple[dict[str, np.ndarray], ...], outcome: Outcome | None
                 ) -> tuple[dict[str, float], dict[str, bool], dict[str, bool], dict[str, dict]]:
        """Weighted reward terms, the reward as their sum, the outcome and ``reward_move`` in ``info`` (the terms
        as the rules' Python floats, ``Rules.term_floats``: the same numbers as ``dense``'s buffers).

        ``reward_move`` is the original's info entry of that name: the unweighted dense reward plus the
        game's info-only edits (``Rules.move_edits``), which shaping code such as Gleave et al.'s reads; it is
        not part of the reward. Sums run in the twin's order (sparse first, then the dense terms as listed)."""
        rewards, infos = {}, {}
        sw, dw = self.sparse_weight, self.dense_weight
        code = _GOES_ON if outcome is None else np.array([self._codes.get(outcome.reason, len(self._codes))])
        edits = self.rules.move_edits(code)
        values = self.rules.term_floats()
        for i, p in enumerate(PLAYERS):
            acc = sw * (outcome.sparse[i] if outcome else 0.0)
            terms, raw = {"sparse": acc}, 0.0
            for k, x in values[i]:
                terms[k] = w = dw * x
                acc += w
                raw += x
            rewards[p] = acc
            infos[p] = {"outcome": outcome.results[i] if outcome else None,
                        "end_reason": outcome.reason if outcome else None, "reward_terms": terms,
                        "reward_move": raw + (e if type(e := edits[i]) is float else float(e[0]))}
        done = outcome is not None
        if done:
            self.agents = []
        return rewards, {PLAYERS[0]: done, PLAYERS[1]: done}, {PLAYERS[0]: False, PLAYERS[1]: False}, infos

    def _finite(self) -> bool:
        """Whether the physics state is finite (the original's ``np.isfinite(state_vector())``).

        MuJoCo's auto-reset is disabled at construction, so a blow-up stays visible here instead of being
        silently replaced by the initial pose. One dot with ones per array is the cheapest sum (a BLAS call, where
        ``ndarray.sum`` dispatches a reduction): NaN and inf propagate into it."""
        ones = self._ones
        return math.isfinite(np.vdot(ones[0], self._qpos_all) + np.vdot(ones[1], self._qvel_all))

    def _non_finite_end(self) -> tuple[dict[str, np.ndarray], dict[str, float], dict[str, bool],
                                       dict[str, bool], dict[str, dict]]:
        """End the episode as the original's ``_get_done`` does when the state is not finite: no winner, zero
        reward, and the last finite observation again (a learner never sees NaN)."""
        self.agents = []
        infos = {p: {"outcome": TIE, "end_reason": NON_FINITE, "reward_terms": {"sparse": 0.0},
                     "reward_move": 0.0} for p in PLAYERS}
        obs = {p: o.copy() for p, o in self._last_obs.items()}
        return (obs, {p: 0.0 for p in PLAYERS}, {p: True for p in PLAYERS}, {p: False for p in PLAYERS}, infos)

    def _observe(self) -> dict[str, np.ndarray]:
        """The observations of the current state (after a reset, or a state a test wrote)."""
        self.rules.refresh()
        o0, o1 = self.rules.observe()
        return {PLAYERS[0]: o0[0], PLAYERS[1]: o1[0]}

    def com_x(self, i: int) -> float:
        """Mass-weighted x of agent ``i``'s bodies (``xipos``, as the original's ``mass_center``)."""
        return float(self.rules.com_x(i)[0])

    def torso_xyz(self, i: int) -> np.ndarray:
        """Root position of agent ``i`` (qpos x, y, z of its free joint), a view into qpos."""
        r = self.ix[i].root
        return self.data.qpos[r:r + 3]

    def torso_floats(self, i: int) -> tuple[float, float, float]:
        """Root x, y, z of agent ``i`` as Python floats."""
        r = self.ix[i].root
        return tuple(self.data.qpos[r:r + 3].tolist())  # type: ignore[return-value]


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
