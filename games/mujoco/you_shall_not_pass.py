"""YouShallNotPass: a runner tries to cross x = -4, a blocker stands in its way (zero-sum in outcome).

agent0 / player_0 = blocker at (-1, 0, 1.4) facing +x; agent1 / player_1 = runner at (1, 0, 1.4) facing -x.
"""
from __future__ import annotations

from typing import ClassVar

import numpy as np

from games.mujoco.base import GOAL_REWARD, LOSS, NON_FINITE, WIN, CompetitiveMujocoEnv, Outcome
from games.mujoco.scene import AgentSeat, SceneConfig

BLOCKER, RUNNER = 0, 1
FINISH_X = -4.0
"""The runner wins when its centre of mass passes x < -4."""
RUNNER_FALLEN_Z = 0.3
STANDING_Z = 1.0

END_REASONS = ("runner_passed", "runner_fell", "timeout", NON_FINITE)


class YouShallNotPass(CompetitiveMujocoEnv):
    """Runner (player_1) against blocker (player_0); exactly one winner, never a draw."""

    metadata = {**CompetitiveMujocoEnv.metadata, "name": "you_shall_not_pass"}
    SCENE: ClassVar[SceneConfig] = SceneConfig(
        seats=(AgentSeat("humanoid", (-1.0, 0.0, 1.4), 0.0), AgentSeat("humanoid", (1.0, 0.0, 1.4), 180.0)))
    OBS_SIZES: ClassVar[tuple[int, int]] = (380, 380)
    CLIP_CTRL_COST: ClassVar[bool] = False  # the original costs the raw action here
    FORWARD_SIGN: ClassVar[tuple[float, float]] = (0.0, -1.0)  # the runner is paid for moving to -x

    def _observe_agent(self, i: int) -> np.ndarray:
        """Own qpos 24 (absolute x, y kept), qvel, cinert, cvel, qfrc_actuator, clipped cfrc_ext, opponent qpos."""
        own, opp = self.views[i], self.views[1 - i]
        return np.concatenate([own.qpos, *own.humanoid_body(), opp.qpos])

    def _dense(self, i: int, action: np.ndarray, com_before: float) -> dict[str, float]:
        x, _, z = self.torso_floats(i)
        terms = self._shared_dense(i, action, z >= STANDING_Z, com_before)
        if i == RUNNER:
            terms["distance"] = -abs(x - FINISH_X)
        return terms

    def _move_edits(self, outcome: Outcome | None) -> tuple[float, float]:
        """The original's info-only edit while the runner has not passed: the blocker's ``reward_move`` gains
        |x_runner + 4| (minus the runner's goal-distance term), so it is paid for keeping the runner away."""
        if outcome is not None and outcome.reason == "runner_passed":
            return 0.0, 0.0
        return abs(self.torso_floats(RUNNER)[0] - FINISH_X), 0.0

    def _outcome(self) -> Outcome | None:
        if self.com_x(RUNNER) < FINISH_X:
            return Outcome("runner_passed", (-GOAL_REWARD, GOAL_REWARD), (LOSS, WIN))
        if self.torso_xyz(RUNNER)[2] <= RUNNER_FALLEN_Z:
            blocker = GOAL_REWARD if self.torso_xyz(BLOCKER)[2] > RUNNER_FALLEN_Z else 0.0
            return Outcome("runner_fell", (blocker, -GOAL_REWARD), (WIN, LOSS))
        if self._t >= self.max_cycles:
            return Outcome("timeout", (0.0, -GOAL_REWARD), (WIN, LOSS))
        return None


def make_env(**kwargs) -> YouShallNotPass:
    """Registry entry point (``games.make('you_shall_not_pass', ...)``)."""
    return YouShallNotPass(**kwargs)
