"""The recurrent SB3 policy: the zoo LSTM agents' structure in sb3-contrib's ``RecurrentActorCriticPolicy``.

Structure (``bench.core.sb3.modules.lstm_kwargs``), the zoo network exactly (``bench.zoo.layout``): per tower a
normaliser and a relu dense D -> 128 (separate extractors), a separate LSTM of 128 for the actor and for the
critic, and linear heads (action mean, value); a state-independent log-std. Files are of kind ``sb3_lstm``.

The actor's recurrent state (h, c) is carried from step to step and zeroed by ``reset`` (episode start),
as the original ``LSTMPolicy.reset``; the batched interface keeps one state row per env. Only the actor's LSTM
runs at play time: actions do not depend on the critic.
"""
from __future__ import annotations

from typing import Any

import numpy as np

from bench.core.sb3.modules import LSTM_HIDDEN, build_lstm_policy
from bench.core.sb3.normalize import ObsStats
from bench.core.sb3.policy import TorchPolicy

State = tuple[Any, Any]
"""(h, c), each a torch tensor [1, N, 128]."""


class SB3LSTMPolicy(TorchPolicy):
    """A ``RecurrentActorCriticPolicy``'s weights behind the Policy protocol (files of kind ``sb3_lstm``)."""

    kind = "sb3_lstm"
    hidden = LSTM_HIDDEN

    def __init__(self, weights: dict[str, np.ndarray], obs_size: int, act_low: np.ndarray, act_high: np.ndarray,
                 seed: int = 0, origin: str = "random", physics: str | None = None,
                 obs_rms: ObsStats | None = None) -> None:
        super().__init__(weights, obs_size, act_low, act_high, seed, origin, physics, obs_rms)

    def build(self) -> Any:
        return build_lstm_policy(self.obs_size, self.act_low, self.act_high)

    def initial_state(self, n: int) -> State:
        import torch

        zeros = torch.zeros(1, n, self.hidden)
        return zeros, zeros.clone()

    def reset_rows(self, state: State, rows: np.ndarray) -> State:
        h, c = state[0].clone(), state[1].clone()
        h[:, rows] = 0.0
        c[:, rows] = 0.0
        return h, c

    def select_rows(self, state: State, rows: np.ndarray) -> State:
        return state[0][:, rows], state[1][:, rows]

    def put_rows(self, state: State, rows: np.ndarray, sub: State) -> State:
        h, c = state[0].clone(), state[1].clone()
        h[:, rows] = sub[0]
        c[:, rows] = sub[1]
        return h, c

    def mean_actions(self, obs: np.ndarray, state: State) -> tuple[np.ndarray, State]:
        """One step of the actor for a batch: normaliser, dense + relu, LSTM, action head."""
        import torch

        module = self.module()
        with torch.no_grad():
            x = torch.as_tensor(np.asarray(obs, np.float32).reshape(len(obs), -1))
            features = module.pi_features_extractor(x)
            out, (h, c) = module.lstm_actor(features.unsqueeze(0), state)
            latent = module.mlp_extractor.forward_actor(out[0])
            return module.action_net(latent).numpy(), (h, c)

    def meta(self) -> dict[str, Any]:
        return {**super().meta(), "lstm_hidden": self.hidden, "activation": "relu",
                "structure": "per tower: normaliser, dense 128 + relu, LSTM 128 (separate actor and critic), "
                             "linear head"}
