"""The recurrent SB3 policy: the zoo LSTM agents' structure in sb3-contrib's ``RecurrentActorCriticPolicy``.

Structure (``bench.core.sb3.modules.lstm_kwargs``), the zoo network exactly (``bench.zoo.layout``): per tower a
normaliser and a relu dense D -> 128 (separate extractors), a separate LSTM of 128 for the actor and for the
critic, and linear heads (action mean, value); a state-independent log-std. Files are of kind ``sb3_lstm``.

The actor's recurrent state (h, c) is carried from step to step and zeroed by ``reset`` (episode start),
as the original ``LSTMPolicy.reset``; the batched interface keeps one state row per env.
Only the actor runs at play time: actions do not depend on the critic. It runs in numpy float32
(``bench.core.sb3.cell``: the LSTM as an explicit cell, every product on one thread), several times faster than
the module's torch ops (oneDNN's LSTM) for the batches of a few envs payoff play steps. Its floats differ from
the module's in the last bits (``tests/core/test_sb3_inference.py`` bounds them over episodes).
"""
from __future__ import annotations

from typing import Any

import numpy as np

from bench.core.sb3.cell import Dense, LSTMCell
from bench.core.sb3.modules import LSTM_HIDDEN, build_lstm_policy
from bench.core.sb3.normalize import ObsStats
from bench.core.sb3.policy import HEAD, TorchPolicy

State = tuple[np.ndarray, np.ndarray]
"""(h, c), each float32 [N, 128]."""


class SB3LSTMPolicy(TorchPolicy):
    """A ``RecurrentActorCriticPolicy``'s weights behind the Policy protocol (files of kind ``sb3_lstm``)."""

    kind = "sb3_lstm"
    hidden = LSTM_HIDDEN

    def __init__(self, weights: dict[str, np.ndarray], obs_size: int, act_low: np.ndarray, act_high: np.ndarray,
                 seed: int = 0, origin: str = "random", physics: str | None = None,
                 obs_rms: ObsStats | None = None) -> None:
        super().__init__(weights, obs_size, act_low, act_high, seed, origin, physics, obs_rms)

    def build(self, ortho: bool = True) -> Any:
        return build_lstm_policy(self.obs_size, self.act_low, self.act_high, ortho)

    def initial_state(self, n: int) -> State:
        return np.zeros((n, self.hidden), np.float32), np.zeros((n, self.hidden), np.float32)

    def reset_rows(self, state: State, rows: np.ndarray) -> State:
        for part in state:
            part[rows] = 0.0
        return state

    def select_rows(self, state: State, rows: np.ndarray) -> State:
        return state[0][rows], state[1][rows]

    def actor_keys(self) -> tuple[str, ...]:
        fc = ("pi_features_extractor.fc.weight", "pi_features_extractor.fc.bias")
        lstm = tuple(f"lstm_actor.{name}_l0" for name in ("weight_ih", "weight_hh", "bias_ih", "bias_hh"))
        return HEAD + fc + lstm

    def actor(self) -> tuple[Any, ...]:
        """The action head, the dense layer (``Dense``) and the LSTM (``LSTMCell``), built once per process."""
        if self._actor is None:
            head_w, head_b, fc_w, fc_b, *lstm = (self.weights[k] for k in self.actor_keys())
            self._actor = (Dense.of(np.transpose(head_w), head_b), Dense.of(np.transpose(fc_w), fc_b),
                           LSTMCell.of(*lstm))
        return self._actor

    def mean_actions(self, obs: np.ndarray, state: State) -> tuple[np.ndarray, State]:
        """One step of the actor for a batch: normaliser, dense + relu (``pi_features_extractor``), the actor's
        LSTM, the linear action head (``forward_actor`` is the identity: no layers after the LSTM)."""
        head, fc, cell = self.actor()
        x = fc(self.normalised(obs))
        h, c = cell(np.maximum(x, 0.0, out=x), *state)
        return head(h), (h, c)

    def meta(self) -> dict[str, Any]:
        return {**super().meta(), "lstm_hidden": self.hidden, "activation": "relu",
                "structure": "per tower: normaliser, dense 128 + relu, LSTM 128 (separate actor and critic), "
                             "linear head"}
