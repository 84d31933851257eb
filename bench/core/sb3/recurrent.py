"""sb3-contrib's recurrent policy with one LSTM call per padded minibatch instead of one per time step, and a
written-out acting step for the rollout.

``RecurrentPPO``'s minibatches are padded sequences (``RecurrentRolloutBuffer``): the rollout cut at every
episode start and env boundary, each piece starting from the LSTM state stored at its first step. A piece's
first step is the only one that can carry an episode start (the buffer cuts there), yet sb3-contrib's
``_process_sequence`` steps the LSTM one time step at a time, resetting the state by the step's flag, as soon
as any flag in the minibatch is set: at the ``small`` scale that is a few hundred single-step LSTM calls per
minibatch and per tower: the PPO epochs were 77% of a SumoAnts training update's CPU time, the backward pass
through that graph 39% (``results/perf/recurrent_profile.md``).

Here the reset is applied once, to the initial state (zeroed where the first step starts an episode), and the
LSTM runs over the whole padded sequence in one call, forward and backward; steps past a piece's end are
padding that sb3-contrib masks out of the loss, and they come after every real step, so they change nothing.
The maths is sb3-contrib's exactly (the same minibatches, states, losses and Adam steps); only the kernels'
floating-point rounding may differ (one sequence call instead of per-step calls). A sequence with an episode
start after its first step (never one of the buffer's, a caller's own) is handed to sb3-contrib's stepping
loop unchanged.

The rollout's acting step (``forward`` without autograd: one step of every env) is written out too: the dense
towers, both LSTM cells as explicit gate maths (a single-step ``nn.LSTM`` call costs several times the same
cell in torch ops: oneDNN's LSTM re-lays out its weights on every call; figures in ``results/perf/README.md``), the
value head, and the diagonal Gaussian's sample and log-probability with the formulas and the random draws of
SB3's ``DiagGaussianDistribution`` (``Normal.rsample``: loc + eps * scale, eps from ``normal_``), so the same
torch seed draws the same noise. It computes sb3-contrib's ``forward`` up to the cells' float rounding
(seen: 1.8e-7), without building a ``torch.distributions.Normal`` (argument checks) per step. Anything else
(autograd on, a shared or absent critic LSTM, stacked LSTMs, another action distribution) goes through
sb3-contrib's ``forward``.
"""
from __future__ import annotations

import math
from typing import Any

_CLASS: list[type] = []


def sequence_policy_class() -> type:
    """``SequenceLSTMPolicy``: ``RecurrentActorCriticPolicy`` with the one-call ``_process_sequence`` and the
    written-out acting ``forward`` (made on first use, so importing this module does not import torch)."""
    if not _CLASS:
        import torch
        from sb3_contrib.common.recurrent.policies import RecurrentActorCriticPolicy

        class SequenceLSTMPolicy(RecurrentActorCriticPolicy):
            @staticmethod
            def _process_sequence(features: torch.Tensor, lstm_states: tuple[torch.Tensor, torch.Tensor],
                                  episode_starts: torch.Tensor, lstm: torch.nn.LSTM
                                  ) -> tuple[torch.Tensor, tuple[torch.Tensor, torch.Tensor]]:
                return process_sequence(features, lstm_states, episode_starts, lstm)

            def forward(self, obs: torch.Tensor, lstm_states: Any, episode_starts: torch.Tensor,
                        deterministic: bool = False) -> tuple[torch.Tensor, torch.Tensor, torch.Tensor, Any]:
                if not lean_step_applies(self, obs, lstm_states):
                    return super().forward(obs, lstm_states, episode_starts, deterministic)
                return acting_step(self, obs, lstm_states, episode_starts, deterministic)

        _CLASS.append(SequenceLSTMPolicy)
    return _CLASS[0]


def process_sequence(features: Any, lstm_states: tuple[Any, Any], episode_starts: Any, lstm: Any
                     ) -> tuple[Any, tuple[Any, Any]]:
    """The LSTM over padded sequences: features [n_seq * L, D] (sequence-major, as the buffer pads them),
    states ([1, n_seq, H], [1, n_seq, H]) at each sequence's first step, episode starts [n_seq * L]; returns
    the outputs [n_seq * L, H] in the same order and the final states."""
    from sb3_contrib.common.recurrent.policies import RecurrentActorCriticPolicy

    n_seq = lstm_states[0].shape[1]
    starts = episode_starts.reshape((n_seq, -1))
    if starts.shape[1] > 1 and bool(starts[:, 1:].any()):
        return RecurrentActorCriticPolicy._process_sequence(features, lstm_states, episode_starts, lstm)
    keep = (1.0 - starts[:, 0]).view(1, n_seq, 1)
    sequence = features.reshape((n_seq, -1, lstm.input_size)).swapaxes(0, 1)
    output, states = lstm(sequence, (keep * lstm_states[0], keep * lstm_states[1]))
    return output.transpose(0, 1).flatten(start_dim=0, end_dim=1), states


def lean_step_applies(policy: Any, obs: Any, lstm_states: Any) -> bool:
    """Whether ``acting_step`` computes ``policy.forward``: no autograd, one step per env, separate one-layer
    actor and critic LSTMs, a diagonal Gaussian."""
    import torch
    from stable_baselines3.common.distributions import DiagGaussianDistribution

    return (not torch.is_grad_enabled() and policy.lstm_critic is not None and policy.lstm_actor.num_layers == 1
            and isinstance(policy.action_dist, DiagGaussianDistribution) and not policy.share_features_extractor
            and obs.shape[0] == lstm_states.pi[0].shape[1])


def cell_step(x: Any, state: tuple[Any, Any], keep: Any, lstm: Any) -> tuple[Any, Any]:
    """One step of a one-layer ``nn.LSTM`` for a batch x [N, D] from states ([1, N, H], [1, N, H]) zeroed
    where ``keep`` [1, N, 1] is 0: torch's gate order (input, forget, cell, output)."""
    import torch
    from torch.nn.functional import linear

    h, c = keep * state[0], keep * state[1]
    gates = linear(x, lstm.weight_ih_l0, lstm.bias_ih_l0) + linear(h[0], lstm.weight_hh_l0, lstm.bias_hh_l0)
    i, f, g, o = gates.chunk(4, dim=1)
    c_next = torch.sigmoid(f) * c[0] + torch.sigmoid(i) * torch.tanh(g)
    h_next = torch.sigmoid(o) * torch.tanh(c_next)
    return h_next.unsqueeze(0), c_next.unsqueeze(0)


def acting_step(policy: Any, obs: Any, lstm_states: Any, episode_starts: Any, deterministic: bool
                ) -> tuple[Any, Any, Any, Any]:
    """sb3-contrib's ``RecurrentActorCriticPolicy.forward`` for one step of N envs: (actions, values,
    log-probabilities, next ``RNNStates``)."""
    import torch
    from sb3_contrib.common.recurrent.type_aliases import RNNStates

    pi_features, vf_features = policy.extract_features(obs)
    keep = (1.0 - episode_starts).view(1, -1, 1)
    pi_state = cell_step(pi_features, lstm_states.pi, keep, policy.lstm_actor)
    vf_state = cell_step(vf_features, lstm_states.vf, keep, policy.lstm_critic)
    latent_pi = policy.mlp_extractor.forward_actor(pi_state[0][0])
    values = policy.value_net(policy.mlp_extractor.forward_critic(vf_state[0][0]))
    mean = policy.action_net(latent_pi)
    std = torch.ones_like(mean) * policy.log_std.exp()
    actions = mean if deterministic else mean + torch.empty_like(mean).normal_() * std
    log_prob = (-((actions - mean) ** 2) / (2 * std**2) - std.log() - math.log(math.sqrt(2 * math.pi))).sum(dim=1)
    return actions.reshape((-1, *policy.action_space.shape)), values, log_prob, RNNStates(pi_state, vf_state)
