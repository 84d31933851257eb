"""The SB3 learner of the MuJoCo games: PPO (MLP) or recurrent PPO (LSTM, sb3-contrib) on one seat against a
frozen opponent; DPPO with ``vec_env=subproc``.

``train`` folds the opponent into the env (``bench.core.rollout.frozen_vec_env``), builds a fresh ``PPO`` /
``RecurrentPPO`` model (its LSTM run once per padded minibatch, ``bench.core.sb3.recurrent``), loads the policy's weights into it and runs ``budget`` PPO updates (rollouts of
``n_envs * n_steps`` env steps each). Adam starts afresh at every ``train`` call (SB3 builds its optimiser with
the model), so a policy is its weights (and running normaliser statistics) alone and a checkpoint resumes
exactly. Fresh policies normalise observations by running statistics (``bench.core.sb3.normalize``); rewards
are scaled by a running return std within each call (``norm_reward``). SB3 logs nowhere (a logger with no
outputs: no ``SB3-*`` folders in the temp dir).

Starting points are injected (``start``): a callable that turns a fresh template policy of a seat into the
starting policy; without one, the starting point registered for ``cfg.init`` (``bench.core.starts``:
``bench.zoo.start.ZooStart`` for ``zoo:v<N>``), so the engine never imports the zoo.
"""
from __future__ import annotations

import contextlib
from pathlib import Path
from typing import Any, Callable

import numpy as np

from bench.core.errors import BenchError
from bench.core.learner import Learner, PlayResult, TrainStats
from bench.core.policy import Policy, save_policy
from bench.core.rollout import frozen_vec_env
from bench.core.sb3 import normalize
from bench.core.sb3.lstm_policy import SB3LSTMPolicy
from bench.core.sb3.modules import load_numpy_state, lstm_kwargs, mlp_kwargs, state_to_numpy
from bench.core.sb3.policy import SB3Policy, TorchPolicy
from bench.core.sb3.recurrent import sequence_policy_class
from bench.core.sb3.settings import SB3Config
from bench.core.starts import make_start
from games.players import PLAYERS

Start = Callable[[int, TorchPolicy], TorchPolicy]
"""A starting point: (seat, fresh template policy) -> the seat's starting policy; picklable."""


@contextlib.contextmanager
def single_thread() -> Any:
    """Run torch on one thread: 128-wide networks gain nothing from intra-op threads, and pool members trained
    side by side by process executors (or test workers) would otherwise oversubscribe the cores."""
    import torch

    before = torch.get_num_threads()
    torch.set_num_threads(1)
    try:
        yield
    finally:
        torch.set_num_threads(before)


def silent_logger() -> Any:
    """An SB3 logger with no outputs (``configure(None, [])`` would still create a temp folder)."""
    from stable_baselines3.common.logger import Logger

    return Logger(folder=None, output_formats=[])


class SB3Learner(Learner):
    """PPO / recurrent PPO (stable-baselines3, sb3-contrib) on one seat of a MuJoCo game against a frozen opponent."""

    family = "mujoco"
    algo = "ppo"

    def __init__(self, game: str, game_kwargs: dict[str, Any], cfg: SB3Config, start: Start | None = None) -> None:
        import games

        self.game = game
        self.game_kwargs = dict(game_kwargs)
        self.cfg = cfg
        self.start = start if start is not None else make_start(game, cfg.init)
        """Where new policies start (injected; by default the registered starting point ``cfg.init`` names)."""
        env = games.make(game, **self.game_kwargs)
        self.physics: str | None = getattr(env, "physics", None)
        """Physics of the game this learner trains in; its policies record it."""
        self._version = games.spec(game).version
        self._obs_sizes = tuple(int(env.observation_space(p).shape[0]) for p in PLAYERS)
        self._act_boxes = tuple((env.action_space(p).low, env.action_space(p).high) for p in PLAYERS)
        env.close()
        self.arch = self._resolve_arch()
        """``mlp`` or ``lstm``: the policies this learner makes and trains."""

    def _resolve_arch(self) -> str:
        start_arch = getattr(self.start, "arch", None)
        arch = self.cfg.arch if self.cfg.arch != "auto" else (start_arch or "mlp")
        check = getattr(self.start, "check", None)
        if check is not None:
            check(arch, self.cfg.net_arch)
        return arch

    def __getstate__(self) -> dict[str, Any]:
        return {"game": self.game, "game_kwargs": self.game_kwargs, "cfg": self.cfg, "start": self.start}

    def __setstate__(self, state: dict[str, Any]) -> None:
        self.__init__(state["game"], state["game_kwargs"], state["cfg"], state.get("start"))

    # -- policies -----------------------------------------------------------------------------------
    def _template(self, player: int, seed: int) -> TorchPolicy:
        """A fresh seeded policy of seat ``player`` (SB3's orthogonal init), with fresh running statistics."""
        import torch

        low, high = self._act_boxes[player]
        size = self._obs_sizes[player]
        stats = normalize.ObsStats.fresh(size)
        policy: TorchPolicy
        if self.arch == "lstm":
            policy = SB3LSTMPolicy({}, size, low, high, seed, physics=self.physics, obs_rms=stats)
        else:
            policy = SB3Policy({}, size, low, high, self.cfg.net_arch, seed, physics=self.physics, obs_rms=stats)
        with torch.random.fork_rng():
            torch.manual_seed(seed)
            module = policy.build()
        weights = state_to_numpy(module)
        weights["log_std"] = np.full_like(weights["log_std"], self.cfg.log_std_init)
        return policy.with_weights(normalize.frozen(weights, stats))

    def new_policy(self, player: int, seed: int) -> TorchPolicy:
        """A seeded fresh policy (running normaliser), or the seat's starting point (e.g. its zoo agent)."""
        policy = self._template(player, seed)
        return self.start(player, policy) if self.start is not None else policy

    # -- training -----------------------------------------------------------------------------------
    def _model(self, policy: TorchPolicy, venv: Any, seed: int) -> Any:
        """A fresh PPO / RecurrentPPO model; its initial weights are overwritten at once, so they are drawn
        without SB3's orthogonal init (a QR per layer, a tenth of a smoke run's time)."""
        if isinstance(policy, SB3LSTMPolicy):
            from sb3_contrib import RecurrentPPO

            return RecurrentPPO(sequence_policy_class(), venv, **self.cfg.ppo_kwargs(),
                                policy_kwargs={**lstm_kwargs(), "ortho_init": False}, seed=seed % 2**31,
                                device="cpu", verbose=0)
        from stable_baselines3 import PPO

        return PPO("MlpPolicy", venv, **self.cfg.ppo_kwargs(),
                   policy_kwargs={**mlp_kwargs(policy.net_arch), "ortho_init": False}, seed=seed % 2**31,
                   device="cpu", verbose=0)

    def train(self, policy: TorchPolicy, opponent: Policy, player: int, budget: int, seed: int
              ) -> tuple[TorchPolicy, TrainStats]:
        """``budget`` PPO updates (``budget * n_envs * n_steps`` env steps) against the sampling ``opponent``."""
        import torch

        cfg = self.cfg
        raw = frozen_vec_env(self.game, opponent, player, self.game_kwargs, cfg.n_envs, cfg.vec_env,
                             opponent_seed=seed, threads=cfg.threads)
        venv = normalize.wrap(raw, policy.obs_rms, cfg.norm_reward, cfg.gamma)
        try:
            with torch.random.fork_rng(), single_thread():
                model = self._model(policy, venv, seed)
                model.set_logger(silent_logger())
                weights = normalize.identity(policy.weights) if policy.obs_rms is not None else policy.weights
                load_numpy_state(model.policy, weights)
                model.learn(total_timesteps=budget * cfg.batch_size)
            trained = state_to_numpy(model.policy)
            if policy.obs_rms is None:
                return policy.with_weights(trained), TrainStats(samples=int(model.num_timesteps))
            stats = normalize.read(venv)
            return (policy.with_weights(normalize.frozen(trained, stats), stats),
                    TrainStats(samples=int(model.num_timesteps)))
        finally:
            venv.close()

    # -- evaluation ---------------------------------------------------------------------------------
    def play(self, policy_0: Policy, policy_1: Policy, episodes: int, seed: int) -> PlayResult:
        """``episodes`` games as one vectorised batch on the path ``vec_env`` names (``bench.core.vec_play.play``):
        episode e is seeded from (seed, e), each seat's action noise from (seed, seat, e)."""
        import games
        from bench.core.frozen_env import warn_on_physics_mismatch
        from bench.core.vec_play import play

        probe = games.make(self.game, **self.game_kwargs)
        for role, p in zip(("player_0 policy", "player_1 policy"), (policy_0, policy_1)):
            warn_on_physics_mismatch(p, probe, role)
        probe.close()
        with single_thread():
            return play(self.game, self.game_kwargs, (policy_0, policy_1), episodes, seed,
                        self.cfg.eval_deterministic, self.cfg.vec_env, self.cfg.threads)

    # -- files --------------------------------------------------------------------------------------
    def save(self, policy: TorchPolicy, stem: Path, meta: dict[str, Any], with_state: bool = False) -> None:
        """Weights (and running statistics) are the whole state (Adam restarts per ``train`` call), so
        ``with_state`` adds nothing."""
        if not isinstance(policy, TorchPolicy):
            raise BenchError(f"the SB3 learner cannot save a {type(policy).__name__}")
        save_policy(stem, policy.tensors(), {
            **meta, **policy.meta(), "learner": f"sb3_{self.algo}", "physics": policy.physics or self.physics,
            "game_version": self._version})

    def describe(self, policy: TorchPolicy, player: int) -> dict[str, float]:
        """The mean action std: a cheap scalar that tracks how far PPO has moved the policy."""
        return {"std": float(np.exp(policy.weights["log_std"]).mean())}
