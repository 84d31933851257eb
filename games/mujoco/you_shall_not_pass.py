"""YouShallNotPass: a runner tries to cross x = -4, a blocker stands in its way (zero-sum in outcome).

agent0 / player_0 = blocker at (-1, 0, 1.4) facing +x; agent1 / player_1 = runner at (1, 0, 1.4) facing -x.
"""
from __future__ import annotations

from typing import ClassVar

import numpy as np

from games.mujoco.base import CompetitiveMujocoEnv
from games.mujoco.rules import GOAL_REWARD, NON_FINITE, Ends, L, Rules, W, humanoid_body
from games.mujoco.scene import AgentSeat, SceneConfig

BLOCKER, RUNNER = 0, 1
FINISH_X = -4.0
"""The runner wins when its centre of mass passes x < -4."""
RUNNER_FALLEN_Z = 0.3
STANDING_Z = 1.0

END_REASONS = ("runner_passed", "runner_fell", "timeout", NON_FINITE)
RUNNER_PASSED, RUNNER_FELL, TIMEOUT = range(3)


class YouShallNotPassRules(Rules):
    """Runner (seat 1) against blocker (seat 0) over N games; exactly one winner, never a draw."""

    END_REASONS: ClassVar[tuple[str, ...]] = END_REASONS
    GAME_TERMS: ClassVar[tuple[tuple[str, ...], tuple[str, ...]]] = ((), ("distance",))

    def observation(self, i: int) -> list[np.ndarray]:
        """Own qpos 24 (absolute x, y kept), qvel, cinert, cvel, qfrc_actuator, clipped cfrc_ext, opponent qpos."""
        own, opp = self.seats[i], self.seats[1 - i]
        return [own.qpos, *humanoid_body(own), opp.qpos]

    def refresh(self) -> None:
        """Also ``gap``: per game, the runner's distance to the finish line."""
        super().refresh()
        self.gap = [abs(x[RUNNER] - FINISH_X) for x, _, _ in self.xyz]

    def dense(self, com_before: tuple[list[float] | None, list[float] | None]) -> tuple[dict[str, np.ndarray], ...]:
        """The shared terms (standing: torso at ``STANDING_Z`` or above), then the runner's -|x + 4|."""
        standing = [(z[0] >= STANDING_Z, z[1] >= STANDING_Z) for _, _, z in self.xyz]
        self.shared_dense(standing, com_before, ([], [[-g for g in self.gap]]))
        return self.terms

    def move_edits(self, reason: np.ndarray) -> tuple[list[float] | float, list[float] | float]:
        """The original's info-only edit while the runner has not passed: the blocker's ``reward_move`` gains
        |x_runner + 4| (minus the runner's goal-distance term), so it is paid for keeping the runner away."""
        return [0.0 if r == RUNNER_PASSED else g for r, g in zip(reason.tolist(), self.gap)], 0.0

    def outcome(self) -> Ends | None:
        passed = [c < FINISH_X for c in self.com[RUNNER]]  # the runner has a forward term: refresh computed it
        fell = [z[RUNNER] <= RUNNER_FALLEN_Z for _, _, z in self.xyz]
        timeout = [t >= self.max_cycles for t in self.a.t.tolist()]
        if not (any(passed) or any(fell) or any(timeout)):
            return None
        ends = Ends.none(self.n)
        ends.set(np.array(passed, dtype=bool), RUNNER_PASSED, (-GOAL_REWARD, GOAL_REWARD), (L, W))
        blocker_up = np.where(self.z[:, BLOCKER] > RUNNER_FALLEN_Z, GOAL_REWARD, 0.0)
        ends.set(np.array(fell, dtype=bool), RUNNER_FELL, (blocker_up, -GOAL_REWARD), (W, L))
        ends.set(np.array(timeout, dtype=bool), TIMEOUT, (0.0, -GOAL_REWARD), (W, L))
        return ends


class YouShallNotPass(CompetitiveMujocoEnv):
    """Runner (player_1) against blocker (player_0)."""

    metadata = {**CompetitiveMujocoEnv.metadata, "name": "you_shall_not_pass"}
    RULES = YouShallNotPassRules
    SCENE: ClassVar[SceneConfig] = SceneConfig(
        seats=(AgentSeat("humanoid", (-1.0, 0.0, 1.4), 0.0), AgentSeat("humanoid", (1.0, 0.0, 1.4), 180.0)))
    OBS_SIZES: ClassVar[tuple[int, int]] = (380, 380)
    CLIP_CTRL_COST: ClassVar[bool] = False  # the original costs the raw action here
    FORWARD_SIGN: ClassVar[tuple[float, float]] = (0.0, -1.0)  # the runner is paid for moving to -x


def make_env(**kwargs) -> YouShallNotPass:
    """Registry entry point (``games.make('you_shall_not_pass', ...)``)."""
    return YouShallNotPass(**kwargs)
