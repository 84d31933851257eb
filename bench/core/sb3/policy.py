"""SB3 policies behind the Policy protocol: weights as numpy arrays, the torch module rebuilt lazily.

``TorchPolicy`` holds what every SB3 policy shares (sizes, action box, noise stream, origin, physics, the running
observation statistics of fresh policies) and the batched interface the vectorised payoff play uses
(``initial_state`` / ``mean_actions``: one forward pass for many envs). ``SB3Policy`` is the MLP
(``ActorCriticPolicy``, separate tanh towers, state-independent log-std), files of kind ``sb3_mlp``.

Acting does not go through the SB3 module: ``mean_actions`` runs the actor's maths on copies of its weights
(``actor``). The MLP's are torch tensors run through the module's own kernels in the same order, so its floats
are the module's exactly (the normaliser's elementwise maths in numpy, which rounds the same); the LSTM's run in
numpy (``bench.core.sb3.lstm_policy``), whose floats differ in the last bits. Payoff play calls it once per
seat and step for a batch of a few envs, where nn.Module dispatch, per-op overhead and the normaliser's tensor
ops cost about as much as the matrix products; building an SB3 module (slow beside a step) is skipped too. The
module (``module``) is built for training (A3C) and for checking a loaded file.

Weights are held as numpy arrays so a policy pickles cheaply; ``weights`` is exactly the module's state dict
(the normaliser's buffers included). Actions are clipped to the action box, as SB3's own ``predict`` does and
the rollouts it trained on.
"""
from __future__ import annotations

import copy
from typing import Any, ClassVar

import numpy as np

from bench.core.policy import FeedForwardRows
from bench.core.sb3.modules import build_torch_policy, load_numpy_state, normalised, torch_copies
from bench.core.sb3.normalize import ObsStats

ACTIVATION = "tanh"
NORMALISER = tuple(f"pi_features_extractor.{leaf}" for leaf in ("mean", "std", "clip"))
"""The actor's normaliser buffers (the state-dict names of both SB3 policies)."""
HEAD = ("action_net.weight", "action_net.bias")
"""The action mean's linear head."""


class TorchPolicy(FeedForwardRows):
    """Shared state and behaviour of the SB3 policies; subclasses build the module and run its actor."""

    kind: ClassVar[str]
    """Policy-file kind (``sb3_mlp``, ``sb3_lstm``)."""

    def __init__(self, weights: dict[str, np.ndarray], obs_size: int, act_low: np.ndarray, act_high: np.ndarray,
                 seed: int = 0, origin: str = "random", physics: str | None = None,
                 obs_rms: ObsStats | None = None) -> None:
        self.weights = weights
        self.obs_size = int(obs_size)
        self.act_low = np.asarray(act_low, np.float32)
        self.act_high = np.asarray(act_high, np.float32)
        self.seed = int(seed)
        self.origin = origin
        """``random``, or ``zoo:v<N> (<zoo file>)`` it started from (recorded in policy files)."""
        self.physics = physics
        """The game physics it was trained under (``games.mujoco.PHYSICS``; recorded in policy files)."""
        self.obs_rms = obs_rms
        """Running observation statistics that training continues (fresh policies); None: the normaliser in
        ``weights`` is fixed (zoo-initialised policies keep the zoo filter)."""
        self._rng = np.random.default_rng(self.seed)
        self._module: Any = None
        self._actor: tuple[Any, ...] | None = None
        self._state: Any = None

    @property
    def act_size(self) -> int:
        return int(self.act_low.size)

    def __getstate__(self) -> dict[str, Any]:
        return {k: v for k, v in self.__dict__.items() if k not in ("_module", "_actor", "_rng", "_state")}

    def __setstate__(self, state: dict[str, Any]) -> None:
        self.__dict__.update(state)
        self._rng = np.random.default_rng(self.seed)
        self._module = None
        self._actor = None
        self._state = None

    def __deepcopy__(self, memo: dict[int, Any]) -> "TorchPolicy":
        """Copies share the (never mutated) weight arrays and get an independent noise stream and state."""
        twin = object.__new__(type(self))
        twin.__dict__.update(self.__dict__)
        twin._rng = self._rng.spawn(1)[0]
        twin._module = None
        twin._actor = None
        twin._state = None
        return twin

    def reseeded(self, seed: int) -> "TorchPolicy":
        """A copy whose action noise is seeded by ``seed`` (learners seed the opponents they play)."""
        twin = copy.deepcopy(self)
        twin.seed = int(seed)
        twin._rng = np.random.default_rng(twin.seed)
        return twin

    def with_weights(self, weights: dict[str, np.ndarray], obs_rms: ObsStats | None = None) -> "TorchPolicy":
        """The same policy with new weights (and, for fresh policies, new running statistics)."""
        twin = copy.deepcopy(self)
        twin.weights = weights
        twin.obs_rms = obs_rms if obs_rms is not None else self.obs_rms
        twin._rng = np.random.default_rng(self.seed)
        return twin

    # -- the module ------------------------------------------------------------------------------
    def build(self, ortho: bool = True) -> Any:
        """A torch module of this architecture (random weights, SB3's orthogonal init unless ``ortho`` is False;
        ``module`` overwrites them, so it skips that init)."""
        raise NotImplementedError

    def module(self) -> Any:
        """The torch module holding these weights (built once per process)."""
        if self._module is None:
            import torch

            with torch.random.fork_rng():  # its random init is overwritten: keep the global stream untouched
                module = self.build(ortho=False)
            load_numpy_state(module, self.weights)
            module.set_training_mode(False)
            self._module = module
        return self._module

    def actor_keys(self) -> tuple[str, ...]:
        """State-dict names of the layers ``mean_actions`` reads, in the order it unpacks them."""
        raise NotImplementedError

    def actor(self) -> tuple[Any, ...]:
        """The actor's layers (``actor_keys``) as torch tensors (built once per process; a subclass may hold
        them otherwise)."""
        if self._actor is None:
            self._actor = torch_copies(self.weights, self.actor_keys())
        return self._actor

    def normalised(self, obs: np.ndarray) -> np.ndarray:
        """A batch of raw observations [N, D] normalised, in numpy float32 as the module's buffers."""
        mean, std, clip = (np.asarray(self.weights[k], np.float32) for k in NORMALISER)
        return normalised(np.asarray(obs, np.float32), mean, std, clip, np)

    # -- batched acting (vectorised payoff play) -------------------------------------------------
    def mean_actions(self, obs: np.ndarray, state: Any) -> tuple[np.ndarray, Any]:
        """The Gaussian's means for a batch ``obs`` [N, D] (unclipped) and the next state: one forward pass."""
        raise NotImplementedError

    def actions(self, means: np.ndarray, deterministic: bool, rngs: list[np.random.Generator]) -> np.ndarray:
        """Clipped actions from means [N, A]; row i samples its noise from ``rngs[i]``."""
        if not deterministic:
            std = np.exp(self.weights["log_std"]).astype(np.float32)
            noise = np.array([r.standard_normal(self.act_size) for r in rngs], np.float32)
            means = means + std * noise
        # np.clip's maths (max, then min) without its Python wrapper, a tenth of this call's time
        return np.minimum(np.maximum(means, self.act_low), self.act_high).astype(np.float32, copy=False)

    # -- the Policy protocol ---------------------------------------------------------------------
    def mean_action(self, obs: np.ndarray) -> np.ndarray:
        """The Gaussian's mean for ``obs`` (unclipped); advances a recurrent policy's state by one step."""
        if self._state is None:
            self._state = self.initial_state(1)
        means, self._state = self.mean_actions(np.asarray(obs).reshape(1, -1), self._state)
        return means[0]

    def predict(self, obs: np.ndarray, deterministic: bool = True) -> np.ndarray:
        return self.actions(self.mean_action(obs)[None], deterministic, [self._rng])[0]

    def reset(self) -> None:
        """Start of an episode: a recurrent policy's state goes back to zeros."""
        self._state = None

    def meta(self) -> dict[str, Any]:
        """Architecture entries of this policy's file (the learner adds game, player, ...)."""
        return {"kind": self.kind, "obs_size": self.obs_size, "act_size": self.act_size,
                "act_low": self.act_low.tolist(), "act_high": self.act_high.tolist(), "seed": self.seed,
                "origin": self.origin, "physics": self.physics,
                "obs_norm": ("running mean/std (VecNormalize) frozen into features_extractor.{mean,std,clip}; "
                             "statistics in obs_rms/*" if self.obs_rms is not None else
                             "fixed: clip((obs - features_extractor.mean) / features_extractor.std, -clip, clip)")}

    def tensors(self) -> dict[str, np.ndarray]:
        """What a policy file stores: the weights, plus the running statistics of a fresh policy."""
        return {**self.weights, **(self.obs_rms.tensors() if self.obs_rms is not None else {})}


class SB3Policy(TorchPolicy):
    """An SB3 MlpPolicy's weights behind the Policy protocol (files of kind ``sb3_mlp``)."""

    kind = "sb3_mlp"

    def __init__(self, weights: dict[str, np.ndarray], obs_size: int, act_low: np.ndarray, act_high: np.ndarray,
                 net_arch: tuple[int, ...], seed: int = 0, origin: str = "random", physics: str | None = None,
                 obs_rms: ObsStats | None = None) -> None:
        super().__init__(weights, obs_size, act_low, act_high, seed, origin, physics, obs_rms)
        self.net_arch = tuple(int(w) for w in net_arch)

    def build(self, ortho: bool = True) -> Any:
        return build_torch_policy(self.obs_size, self.act_low, self.act_high, self.net_arch, ortho)

    def actor_keys(self) -> tuple[str, ...]:
        layers = tuple(f"mlp_extractor.policy_net.{2 * i}.{leaf}" for i in range(len(self.net_arch))
                       for leaf in ("weight", "bias"))  # Sequential(Linear, Tanh, Linear, Tanh, ...)
        return HEAD + layers

    def mean_actions(self, obs: np.ndarray, state: Any) -> tuple[np.ndarray, Any]:
        """The module's ``action_net(forward_actor(extract_features(obs)))``: the tanh tower, linear head."""
        import torch
        from torch.nn.functional import linear

        head_w, head_b, *layers = self.actor()
        x = torch.from_numpy(self.normalised(obs))
        for w, b in zip(layers[::2], layers[1::2]):
            x = torch.tanh(linear(x, w, b))
        return linear(x, head_w, head_b).numpy(), None

    def meta(self) -> dict[str, Any]:
        return {**super().meta(), "net_arch": list(self.net_arch), "activation": ACTIVATION}
