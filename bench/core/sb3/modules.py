"""The torch side of the SB3 policies: the in-policy observation normaliser, the zoo LSTM's input layer, and
builders of stand-alone SB3 policy modules (MLP ``ActorCriticPolicy``, recurrent ``RecurrentActorCriticPolicy``).

torch, stable-baselines3 and sb3-contrib are imported on first use (the classes are made lazily), so the CLI
and the Euclidean games never pay their import time. The normaliser's buffers live in the state dict, which
SB3 never trains, so a policy's weights are its whole input mapping too.
"""
from __future__ import annotations

from typing import Any

import numpy as np

LSTM_HIDDEN = 128
"""Width of the zoo LSTM agents' dense layer and LSTM cell."""
_CLASSES: dict[str, type] = {}


def normalizer_class() -> type:
    """``ObsNormalizer``: SB3 features extractor computing clip((obs - mean) / std, -clip, clip)."""
    if "norm" not in _CLASSES:
        import torch
        from stable_baselines3.common.torch_layers import BaseFeaturesExtractor

        class ObsNormalizer(BaseFeaturesExtractor):
            def __init__(self, observation_space: Any) -> None:
                dim = int(np.prod(observation_space.shape))
                super().__init__(observation_space, features_dim=dim)
                self.register_buffer("mean", torch.zeros(dim))
                self.register_buffer("std", torch.ones(dim))
                self.register_buffer("clip", torch.full((1,), float("inf")))  # 1-d: safetensors has no 0-d

            def forward(self, obs: torch.Tensor) -> torch.Tensor:
                return normalised(obs, self.mean, self.std, self.clip, torch)

        _CLASSES["norm"] = ObsNormalizer
    return _CLASSES["norm"]


def normalised(obs: Any, mean: Any, std: Any, clip: Any, xp: Any) -> Any:
    """clip((obs - mean) / std, -clip, clip) of a batch [N, ...] flattened to [N, D], in array library ``xp``:
    the normaliser's maths, for torch tensors (the module, in training) and float32 numpy arrays (the policies'
    inference path: elementwise IEEE float32 maths gives the same floats, at a fraction of torch's per-op
    cost on a batch of a few envs)."""
    x = (obs.reshape(len(obs), -1) - mean) / std
    return xp.maximum(xp.minimum(x, clip), -clip)


def dense_class() -> type:
    """``NormDense``: the normaliser followed by the zoo LSTM towers' relu dense layer (one per tower)."""
    if "dense" not in _CLASSES:
        import torch

        base = normalizer_class()

        class NormDense(base):  # type: ignore[misc, valid-type]
            def __init__(self, observation_space: Any, hidden: int = LSTM_HIDDEN) -> None:
                super().__init__(observation_space)
                self._features_dim = hidden
                self.fc = torch.nn.Linear(int(np.prod(observation_space.shape)), hidden)

            def forward(self, obs: torch.Tensor) -> torch.Tensor:
                return torch.relu(self.fc(super().forward(obs)))

        _CLASSES["dense"] = NormDense
    return _CLASSES["dense"]


def mlp_kwargs(net_arch: tuple[int, ...]) -> dict[str, Any]:
    """SB3 ``policy_kwargs`` of the MLP: separate tanh towers and the built-in normaliser."""
    import torch

    return {"net_arch": {"pi": list(net_arch), "vf": list(net_arch)}, "activation_fn": torch.nn.Tanh,
            "features_extractor_class": normalizer_class()}


def lstm_kwargs() -> dict[str, Any]:
    """sb3-contrib ``policy_kwargs`` of the zoo LSTM's structure: a separate normaliser + relu dense 128 per
    tower (``share_features_extractor=False``), separate actor and critic LSTMs of 128 (``shared_lstm=False,
    enable_critic_lstm=True``), no further layers (``net_arch`` empty), linear action and value heads."""
    return {"net_arch": {"pi": [], "vf": []}, "features_extractor_class": dense_class(),
            "features_extractor_kwargs": {"hidden": LSTM_HIDDEN}, "share_features_extractor": False,
            "lstm_hidden_size": LSTM_HIDDEN, "n_lstm_layers": 1, "shared_lstm": False, "enable_critic_lstm": True}


def spaces(obs_size: int, act_low: np.ndarray, act_high: np.ndarray) -> tuple[Any, Any]:
    """Observation and action spaces of a seat (the games' own dtypes: float64 observations)."""
    from gymnasium import spaces as gs

    return (gs.Box(-np.inf, np.inf, (obs_size,), np.float64),
            gs.Box(np.asarray(act_low, np.float32), np.asarray(act_high, np.float32), dtype=np.float32))


def build_torch_policy(obs_size: int, act_low: np.ndarray, act_high: np.ndarray, net_arch: tuple[int, ...],
                       ortho: bool = True) -> Any:
    """A stand-alone SB3 ``ActorCriticPolicy`` (MLP; random weights from torch's global RNG, SB3's orthogonal
    init unless ``ortho`` is False: a QR per layer, wasted where the weights are overwritten at once)."""
    from stable_baselines3.common.policies import ActorCriticPolicy

    obs_space, act_space = spaces(obs_size, act_low, act_high)
    return ActorCriticPolicy(obs_space, act_space, lambda _: 0.0, **mlp_kwargs(net_arch), ortho_init=ortho)


def build_lstm_policy(obs_size: int, act_low: np.ndarray, act_high: np.ndarray, ortho: bool = True) -> Any:
    """A stand-alone sb3-contrib ``RecurrentActorCriticPolicy`` of the zoo LSTM's structure (``ortho``: as
    ``build_torch_policy``)."""
    from sb3_contrib.common.recurrent.policies import RecurrentActorCriticPolicy

    obs_space, act_space = spaces(obs_size, act_low, act_high)
    return RecurrentActorCriticPolicy(obs_space, act_space, lambda _: 0.0, **lstm_kwargs(), ortho_init=ortho)


def state_to_numpy(module: Any) -> dict[str, np.ndarray]:
    """A torch state dict as float32 numpy copies (duplicated shared-extractor entries included)."""
    return {k: v.detach().cpu().numpy().copy() for k, v in module.state_dict().items()}


def torch_copies(weights: dict[str, np.ndarray], keys: tuple[str, ...]) -> tuple[Any, ...]:
    """The named weights as torch tensors in torch's own memory, as a module's parameters are after
    ``load_numpy_state``: not views of the numpy arrays, which may be read-only (as loaded from a file) and are
    shared between a policy's copies. They never require grad, so no autograd graph is built."""
    import torch

    return tuple(torch.from_numpy(np.ascontiguousarray(weights[k])).clone() for k in keys)


def load_numpy_state(module: Any, weights: dict[str, np.ndarray]) -> None:
    """Load numpy weights into ``module``; names and shapes must match exactly."""
    import torch

    module.load_state_dict({k: torch.from_numpy(np.ascontiguousarray(v)) for k, v in weights.items()}, strict=True)
