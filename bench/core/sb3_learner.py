"""The Stable-Baselines3 learner of the MuJoCo games: PPO (DPPO with ``vec_env=subproc``) against a frozen opponent.

A policy is the weights of an SB3 ``ActorCriticPolicy`` (MlpPolicy, separate tanh policy and value towers,
state-independent log-std), held as numpy arrays so it pickles cheaply and is rebuilt lazily. The
observation normaliser is a fixed layer *inside* the torch policy (``ObsNormalizer``: buffers mean, std,
clip), so the state dict carries it, SB3 trains the policy unchanged, and a policy file is self-contained:
identity for fresh policies, the agent zoo's observation filter for zoo-initialised ones.

``train`` folds the opponent into the env (``FrozenOpponentEnv``), builds a fresh ``PPO`` model, loads the
policy's weights into it and runs ``budget`` PPO updates (rollouts of ``n_envs * n_steps`` env steps each).
Adam starts afresh at every ``train`` call (SB3 builds its optimiser with the model), so a policy is its
weights alone and a checkpoint resumes exactly. Stable-Baselines3 and torch are imported lazily: the CLI
and the Euclidean games never pay their import time.
"""
from __future__ import annotations

import contextlib
import copy
import re
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np

from bench.core.errors import BenchError
from bench.core.learner import Learner, PlayResult, TrainStats
from bench.core.policy import Policy, register_kind, save_policy
from bench.core.seeding import derive

PLAYERS = ("player_0", "player_1")
VEC_ENVS = ("dummy", "subproc")
ACTIVATION = "tanh"
ZOO_INIT = re.compile(r"^zoo:v(\d+)$")
ZOO_MIN_VAR = 1e-2
ZOO_OBS_CLIP = 5.0


@dataclass(frozen=True)
class PPOSettings:
    """The SB3 PPO hyper-parameters that the learner and the ``sb3_ppo`` attack share (one definition)."""

    n_envs: int = 8
    """Parallel rollout envs per PPO update (DPPO workers with ``vec_env=subproc``)."""
    n_steps: int = 2048
    """Rollout steps per env per update; one update consumes n_envs * n_steps env steps."""
    n_minibatches: int = 4
    """Minibatches per epoch; SB3's batch_size = n_envs * n_steps / n_minibatches."""
    n_epochs: int = 4
    """Passes over each rollout."""
    learning_rate: float = 3e-4
    """Adam learning rate."""
    ent_coef: float = 0.0
    """Entropy bonus (none, as Bansal et al.)."""
    gamma: float = 0.99
    """Discount factor."""
    gae_lambda: float = 0.95
    """GAE lambda."""
    clip_range: float = 0.2
    """PPO clip range."""
    vec_env: str = "dummy"
    """``dummy`` (envs stepped in-process) or ``subproc`` (one worker process per env = DPPO)."""

    def check(self, where: str) -> None:
        """Raise a BenchError naming ``where`` (e.g. ``learner``) for any invalid value."""
        for key in ("n_envs", "n_steps", "n_minibatches", "n_epochs", "learning_rate", "clip_range"):
            if not getattr(self, key) > 0:
                raise BenchError(f"{where}.{key} must be > 0, got {getattr(self, key)}")
        if self.ent_coef < 0:
            raise BenchError(f"{where}.ent_coef must be >= 0, got {self.ent_coef}")
        for key in ("gamma", "gae_lambda"):
            if not 0 < getattr(self, key) <= 1:
                raise BenchError(f"{where}.{key} must be in (0, 1], got {getattr(self, key)}")
        if self.vec_env not in VEC_ENVS:
            raise BenchError(f"{where}.vec_env must be one of {', '.join(VEC_ENVS)}, got {self.vec_env!r}")
        if self.batch_size % self.n_minibatches:
            raise BenchError(f"{where} batch {self.batch_size} is not divisible by n_minibatches={self.n_minibatches}")
        if self.batch_size < 2 * self.n_minibatches:
            raise BenchError(f"{where} minibatches need at least 2 samples (n_envs * n_steps / n_minibatches >= 2)")

    @property
    def batch_size(self) -> int:
        """Env steps per PPO update."""
        return self.n_envs * self.n_steps

    def ppo_kwargs(self) -> dict[str, Any]:
        """Keyword arguments of ``stable_baselines3.PPO`` for these settings."""
        return {"learning_rate": self.learning_rate, "n_steps": self.n_steps,
                "batch_size": self.batch_size // self.n_minibatches, "n_epochs": self.n_epochs, "gamma": self.gamma,
                "gae_lambda": self.gae_lambda, "clip_range": self.clip_range, "ent_coef": self.ent_coef}


@dataclass(frozen=True)
class SB3Config(PPOSettings):
    """Hyper-parameters of the SB3 PPO learner (Bansal et al. / Gleave et al. scale as defaults)."""

    net_arch: tuple[int, ...] = (64, 64)
    """Hidden widths of each tower (policy and value are separate, as in the zoo MLPs)."""
    eval_deterministic: bool = False
    """Payoff estimation plays mean actions (default: both seats sample, seeded per cell)."""
    init: str | None = None
    """``zoo:v<N>``: every pool member of both players starts from the zoo agent of that version for its
    seat (MLP zoo agents only); None: fresh random initialisation seeded per member."""

    def __post_init__(self) -> None:
        object.__setattr__(self, "net_arch", tuple(int(w) for w in self.net_arch))
        self.check("learner")
        if not self.net_arch or min(self.net_arch) < 1:
            raise BenchError(f"learner.net_arch must be a non-empty list of positive widths, got {self.net_arch}")
        if self.init is not None and not ZOO_INIT.match(self.init):
            raise BenchError(f"learner.init must be none or 'zoo:v<N>', got {self.init!r}")


# -- the torch side (lazy: stable_baselines3 is imported on first use) ---------------------------------
_CLASSES: dict[str, type] = {}


def _normalizer_class() -> type:
    """``ObsNormalizer``: SB3 features extractor computing clip((obs - mean) / std, -clip, clip).

    Its buffers live in the policy's state dict; SB3 never trains buffers, so the normaliser stays fixed.
    """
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
                x = (obs.flatten(1) - self.mean) / self.std
                return torch.maximum(torch.minimum(x, self.clip), -self.clip)

        _CLASSES["norm"] = ObsNormalizer
    return _CLASSES["norm"]


def policy_kwargs(net_arch: tuple[int, ...]) -> dict[str, Any]:
    """SB3 ``policy_kwargs`` of the architecture: separate tanh towers and the built-in normaliser."""
    import torch

    return {"net_arch": {"pi": list(net_arch), "vf": list(net_arch)}, "activation_fn": torch.nn.Tanh,
            "features_extractor_class": _normalizer_class()}


def _spaces(obs_size: int, act_low: np.ndarray, act_high: np.ndarray) -> tuple[Any, Any]:
    from gymnasium import spaces

    return (spaces.Box(-np.inf, np.inf, (obs_size,), np.float64),
            spaces.Box(np.asarray(act_low, np.float32), np.asarray(act_high, np.float32), dtype=np.float32))


def build_torch_policy(obs_size: int, act_low: np.ndarray, act_high: np.ndarray, net_arch: tuple[int, ...]) -> Any:
    """A stand-alone SB3 ``ActorCriticPolicy`` of the architecture (random weights from torch's global RNG)."""
    from stable_baselines3.common.policies import ActorCriticPolicy

    obs_space, act_space = _spaces(obs_size, act_low, act_high)
    return ActorCriticPolicy(obs_space, act_space, lambda _: 0.0, **policy_kwargs(net_arch))


def state_to_numpy(module: Any) -> dict[str, np.ndarray]:
    """A torch state dict as float32 numpy copies (duplicated shared-extractor entries included)."""
    return {k: v.detach().cpu().numpy().copy() for k, v in module.state_dict().items()}


def load_numpy_state(module: Any, weights: dict[str, np.ndarray]) -> None:
    """Load numpy weights into ``module``; names and shapes must match exactly."""
    import torch

    module.load_state_dict({k: torch.from_numpy(np.ascontiguousarray(v)) for k, v in weights.items()}, strict=True)


class SB3Policy:
    """An SB3 MlpPolicy's weights behind the Policy protocol; the torch module is built on first use.

    ``seed`` seeds stochastic ``predict`` (numpy noise on the Gaussian's mean, like ``ZooPolicy``);
    actions are clipped to the action box, as SB3's own ``predict`` does and the rollouts it trained on.
    """

    def __init__(self, weights: dict[str, np.ndarray], obs_size: int, act_low: np.ndarray, act_high: np.ndarray,
                 net_arch: tuple[int, ...], seed: int = 0, origin: str = "random", physics: str | None = None) -> None:
        self.weights = weights
        self.obs_size = int(obs_size)
        self.act_low = np.asarray(act_low, np.float32)
        self.act_high = np.asarray(act_high, np.float32)
        self.net_arch = tuple(int(w) for w in net_arch)
        self.seed = int(seed)
        self.origin = origin
        """``random``, or ``zoo:v<N> (<zoo file>)`` it started from (recorded in policy files)."""
        self.physics = physics
        """The game physics it was trained under (``games.mujoco.PHYSICS``; recorded in policy files)."""
        self._rng = np.random.default_rng(self.seed)
        self._module: Any = None

    @property
    def act_size(self) -> int:
        return int(self.act_low.size)

    def __getstate__(self) -> dict[str, Any]:
        return {k: v for k, v in self.__dict__.items() if k not in ("_module", "_rng")}

    def __setstate__(self, state: dict[str, Any]) -> None:
        self.__dict__.update(state)
        self._rng = np.random.default_rng(self.seed)
        self._module = None

    def __deepcopy__(self, memo: dict[int, Any]) -> "SB3Policy":
        """Copies share the (never mutated) weight arrays and get an independent noise stream."""
        twin = object.__new__(SB3Policy)
        twin.__dict__.update(self.__dict__)
        twin._rng = self._rng.spawn(1)[0]
        twin._module = None
        return twin

    def reseeded(self, seed: int) -> "SB3Policy":
        """A copy whose action noise is seeded by ``seed`` (learners seed the opponents they play)."""
        twin = copy.deepcopy(self)
        twin.seed = int(seed)
        twin._rng = np.random.default_rng(twin.seed)
        return twin

    def with_weights(self, weights: dict[str, np.ndarray]) -> "SB3Policy":
        return SB3Policy(weights, self.obs_size, self.act_low, self.act_high, self.net_arch, self.seed, self.origin,
                         self.physics)

    def module(self) -> Any:
        """The torch ``ActorCriticPolicy`` holding these weights (built once per process)."""
        if self._module is None:
            import torch

            with torch.random.fork_rng():  # its random init is overwritten: keep the global stream untouched
                module = build_torch_policy(self.obs_size, self.act_low, self.act_high, self.net_arch)
            load_numpy_state(module, self.weights)
            module.set_training_mode(False)
            self._module = module
        return self._module

    def mean_action(self, obs: np.ndarray) -> np.ndarray:
        """The Gaussian's mean for ``obs`` (unclipped)."""
        import torch

        module = self.module()
        with torch.no_grad():
            x = torch.as_tensor(np.asarray(obs, np.float32).reshape(1, -1))
            latent = module.mlp_extractor.forward_actor(module.extract_features(x, module.pi_features_extractor))
            return module.action_net(latent)[0].numpy()

    def predict(self, obs: np.ndarray, deterministic: bool = True) -> np.ndarray:
        mean = self.mean_action(obs)
        if not deterministic:
            std = np.exp(self.weights["log_std"]).astype(np.float32)
            mean = mean + std * self._rng.standard_normal(mean.shape).astype(np.float32)
        return np.clip(mean, self.act_low, self.act_high).astype(np.float32)

    def reset(self) -> None:
        return None


def load_sb3(tensors: dict[str, np.ndarray], meta: dict[str, Any]) -> SB3Policy:
    """Loader of kind ``sb3_mlp``: weights = the state dict; meta: sizes, action box, net_arch, activation."""
    if meta.get("activation", ACTIVATION) != ACTIVATION:
        raise ValueError(f"only {ACTIVATION} activation is supported, got {meta.get('activation')!r}")
    act_size = int(meta["act_size"])
    low, high = np.asarray(meta["act_low"], np.float32), np.asarray(meta["act_high"], np.float32)
    if low.shape != (act_size,) or high.shape != (act_size,):
        raise ValueError("act_low / act_high must have act_size entries")
    policy = SB3Policy({k: np.asarray(v, np.float32) for k, v in tensors.items()}, int(meta["obs_size"]), low, high,
                       tuple(meta["net_arch"]), int(meta.get("seed", 0)), str(meta.get("origin", "random")),
                       physics_of(meta))
    try:
        policy.module()
    except RuntimeError as err:  # load_state_dict: missing, unexpected or mis-shaped tensors
        raise ValueError(str(err).splitlines()[0]) from None
    return policy


def physics_of(meta: dict[str, Any]) -> str:
    """The physics a policy file was trained under: its ``physics`` entry; files written before the entry
    existed were trained under the then default, current MuJoCo's masses, unless their game kwargs say
    ``legacy_mass``."""
    if "physics" in meta:
        return str(meta["physics"])
    return "mujoco131" if dict(meta.get("game_kwargs") or {}).get("legacy_mass") else "mujoco4"


register_kind("sb3_mlp", load_sb3)


# -- the zoo MLPs as SB3 policies -------------------------------------------------------------------------
def zoo_mlp_weights(tensors: dict[str, np.ndarray], template: dict[str, np.ndarray]) -> dict[str, np.ndarray]:
    """The state dict of a 64-64 tanh SB3 MlpPolicy carrying a zoo MLP (``bench.zoo.layout`` names).

    TF kernels are [in, out], torch Linear weights [out, in]; the observation filter becomes the normaliser,
    computed in float32 exactly as ``ZooPolicy`` does. ``template`` gives the names (shared extractor
    entries appear under several prefixes) and shapes to check against.
    """
    count = np.float32(np.asarray(tensors["obs/count"]).reshape(-1)[0])
    mean = tensors["obs/sum"].astype(np.float32) / count
    var = tensors["obs/sumsq"].astype(np.float32) / count - mean**2
    std = np.sqrt(np.maximum(var, np.float32(ZOO_MIN_VAR))).astype(np.float32)
    mapped: dict[str, np.ndarray] = {}
    for tower, prefix in (("policy", "mlp_extractor.policy_net"), ("value", "mlp_extractor.value_net")):
        for i, layer in enumerate(("fc1", "fc2")):
            mapped[f"{prefix}.{2 * i}.weight"] = tensors[f"{tower}/{layer}/w"].T
            mapped[f"{prefix}.{2 * i}.bias"] = tensors[f"{tower}/{layer}/b"]
    mapped.update({"action_net.weight": tensors["policy/head/w"].T, "action_net.bias": tensors["policy/head/b"],
                   "value_net.weight": tensors["value/head/w"].T, "value_net.bias": tensors["value/head/b"],
                   "log_std": tensors["logstd"].reshape(-1)})
    out = {}
    for name, ref in template.items():
        leaf = name.rsplit(".", 1)[-1]
        if name.endswith("features_extractor." + leaf) and leaf in ("mean", "std", "clip"):
            value = {"mean": mean, "std": std, "clip": np.array([ZOO_OBS_CLIP], np.float32)}[leaf]
        else:
            value = mapped[name]
        value = np.ascontiguousarray(value, dtype=np.float32)
        if value.shape != ref.shape:
            raise BenchError(f"zoo tensor for {name} has shape {value.shape}, the SB3 policy needs {ref.shape}")
        out[name] = value
    return out


def play_episodes(env: Any, pols: list[Policy], episodes: int, seed: int, deterministic: bool) -> PlayResult:
    """Seat-0 ``pols[0]`` against seat-1 ``pols[1]`` on a ParallelEnv; seat 0's outcome comes from its final
    ``info`` (no verdict at the end counts as a tie)."""
    returns = np.zeros((episodes, 2))
    outcomes, samples = [], 0
    for e in range(episodes):
        obs, _ = env.reset(seed=derive(seed, 3, e))
        for p in pols:
            p.reset()
        outcome = None
        while env.agents:
            actions = {a: pols[i].predict(obs[a], deterministic=deterministic) for i, a in enumerate(PLAYERS)}
            obs, rewards, _, _, infos = env.step(actions)
            samples += 1
            returns[e] += [rewards.get(a, 0.0) for a in PLAYERS]
            outcome = infos.get("player_0", {}).get("outcome") or outcome
        outcomes.append(outcome if outcome in ("win", "loss") else "tie")
    return PlayResult(returns=returns, outcomes=tuple(outcomes), samples=samples)


# -- the learner -----------------------------------------------------------------------------------------


@contextlib.contextmanager
def single_thread() -> Any:
    """Run torch on one thread: 64-wide MLPs gain nothing from intra-op threads, and pool members trained
    side by side by process executors (or test workers) would otherwise oversubscribe the cores."""
    import torch

    before = torch.get_num_threads()
    torch.set_num_threads(1)
    try:
        yield
    finally:
        torch.set_num_threads(before)


class SB3Learner(Learner):
    """PPO (stable-baselines3) on one seat of a MuJoCo game against a frozen opponent."""

    family = "mujoco"
    algo = "ppo"

    def __init__(self, game: str, game_kwargs: dict[str, Any], cfg: SB3Config) -> None:
        import games

        self.game = game
        self.game_kwargs = dict(game_kwargs)
        self.cfg = cfg
        env = games.make(game, **self.game_kwargs)
        self.physics: str | None = getattr(env, "physics", None)
        """Physics of the game this learner trains in; its policies record it."""
        self._version = games.spec(game).version
        self._obs_sizes = tuple(int(env.observation_space(p).shape[0]) for p in PLAYERS)
        self._act_boxes = tuple((env.action_space(p).low, env.action_space(p).high) for p in PLAYERS)
        env.close()
        self._zoo_paths = self._zoo_files() if cfg.init else None
        self._zoo_cache: dict[int, dict[str, np.ndarray]] = {}

    def __getstate__(self) -> dict[str, Any]:
        return {"game": self.game, "game_kwargs": self.game_kwargs, "cfg": self.cfg}

    def __setstate__(self, state: dict[str, Any]) -> None:
        self.__init__(state["game"], state["game_kwargs"], state["cfg"])

    # -- policies -----------------------------------------------------------------------------------
    def _zoo_files(self) -> tuple[Path, Path]:
        """The zoo file of each seat for ``init``; anything that cannot start an SB3 MLP is a BenchError."""
        from bench.zoo.catalog import entry_for
        from bench.zoo.resolve import find_zoo_file

        version = int(ZOO_INIT.match(self.cfg.init).group(1))
        paths = []
        for seat in (0, 1):
            entry = entry_for(self.game, seat)
            if entry.kind != "zoo_mlp":
                raise BenchError(f"learner.init={self.cfg.init}: the {self.game} zoo agents are LSTMs, which an SB3 "
                                 "MLP policy cannot represent; use learner.init=none")
            if version not in entry.versions:
                raise BenchError(f"learner.init={self.cfg.init}: {self.game} has zoo versions "
                                 f"{', '.join(f'v{v}' for v in entry.versions)} for seat {seat}")
            if self.cfg.net_arch != (64, 64):
                raise BenchError(f"learner.init={self.cfg.init} needs learner.net_arch=[64, 64] (the zoo MLPs)")
            path = find_zoo_file(entry, version)
            if path is None or path.suffix == ".json":
                raise BenchError(f"learner.init={self.cfg.init}: original zoo file {entry.prefix}-v{version} "
                                 "(.npy or .pkl) not found; set BENCH_ZOO_DIR")
            paths.append(path)
        return paths[0], paths[1]

    def _template(self, player: int, seed: int) -> SB3Policy:
        import torch

        low, high = self._act_boxes[player]
        with torch.random.fork_rng():
            torch.manual_seed(seed)
            module = build_torch_policy(self._obs_sizes[player], low, high, self.cfg.net_arch)
        return SB3Policy(state_to_numpy(module), self._obs_sizes[player], low, high, self.cfg.net_arch, seed,
                         physics=self.physics)

    def new_policy(self, player: int, seed: int) -> SB3Policy:
        """Seeded SB3 initialisation (orthogonal, identity normaliser), or the seat's zoo agent if ``init``."""
        policy = self._template(player, seed)
        if self._zoo_paths is None:
            return policy
        if player not in self._zoo_cache:
            from bench.zoo.files import load_zoo_file

            tensors, _ = load_zoo_file(self._zoo_paths[player])
            self._zoo_cache[player] = zoo_mlp_weights(tensors, policy.weights)
        policy = policy.with_weights(dict(self._zoo_cache[player]))
        policy.origin = f"{self.cfg.init} ({self._zoo_paths[player].name})"
        return policy

    # -- training -----------------------------------------------------------------------------------
    def _vec_env(self, opponent: Policy, player: int, seed: int) -> Any:
        from stable_baselines3.common.monitor import Monitor
        from stable_baselines3.common.vec_env import DummyVecEnv, SubprocVecEnv

        from bench.core.frozen_env import FrozenOpponentEnv

        def factory(rank: int) -> Any:
            seeded = isinstance(opponent, SB3Policy)  # each env's opponent gets its own seeded noise stream
            opp = opponent.reseeded(derive(seed, 1, rank)) if seeded else copy.deepcopy(opponent)

            def make() -> Any:
                return Monitor(FrozenOpponentEnv(self.game, opp, player, self.game_kwargs))

            return make

        fns = [factory(i) for i in range(self.cfg.n_envs)]
        return SubprocVecEnv(fns) if self.cfg.vec_env == "subproc" else DummyVecEnv(fns)

    def train(self, policy: SB3Policy, opponent: Policy, player: int, budget: int, seed: int
              ) -> tuple[SB3Policy, TrainStats]:
        """``budget`` PPO updates (``budget * n_envs * n_steps`` env steps) against the sampling ``opponent``."""
        import torch
        from stable_baselines3 import PPO

        cfg = self.cfg
        venv = self._vec_env(opponent, player, seed)
        try:
            with torch.random.fork_rng(), single_thread():
                model = PPO("MlpPolicy", venv, **cfg.ppo_kwargs(), policy_kwargs=policy_kwargs(policy.net_arch),
                            seed=seed % 2**31, device="cpu", verbose=0)
                load_numpy_state(model.policy, policy.weights)
                model.learn(total_timesteps=budget * cfg.batch_size)
            new = policy.with_weights(state_to_numpy(model.policy))
            return new, TrainStats(samples=int(model.num_timesteps))
        finally:
            venv.close()

    # -- evaluation ---------------------------------------------------------------------------------
    def play(self, policy_0: Policy, policy_1: Policy, episodes: int, seed: int) -> PlayResult:
        """``episodes`` games on the ParallelEnv itself; episode e is seeded from (seed, e), each seat's
        action noise from (seed, seat)."""
        import games

        pols = [p.reseeded(derive(seed, 2, i)) if isinstance(p, SB3Policy) else p
                for i, p in enumerate((policy_0, policy_1))]
        from bench.core.frozen_env import warn_on_physics_mismatch

        env = games.make(self.game, **self.game_kwargs)
        for role, p in zip(("player_0 policy", "player_1 policy"), pols):
            warn_on_physics_mismatch(p, env, role)
        try:
            with single_thread():
                return play_episodes(env, pols, episodes, seed, self.cfg.eval_deterministic)
        finally:
            env.close()

    # -- files --------------------------------------------------------------------------------------
    def save(self, policy: SB3Policy, stem: Path, meta: dict[str, Any], with_state: bool = False) -> None:
        """Weights are the whole state (Adam restarts per ``train`` call), so ``with_state`` adds nothing."""
        save_policy(stem, policy.weights, {
            **meta, "kind": "sb3_mlp", "learner": f"sb3_{self.algo}", "obs_size": policy.obs_size,
            "act_size": policy.act_size, "act_low": policy.act_low.tolist(), "act_high": policy.act_high.tolist(),
            "net_arch": list(policy.net_arch), "activation": ACTIVATION, "seed": policy.seed, "origin": policy.origin,
            "physics": policy.physics or self.physics, "game_version": self._version,
            "obs_norm": "clip((obs - features_extractor.mean) / features_extractor.std, -clip, clip)"})

    def describe(self, policy: SB3Policy, player: int) -> dict[str, float]:
        """The mean action std: a cheap scalar that tracks how far PPO has moved the policy."""
        return {"std": float(np.exp(policy.weights["log_std"]).mean())}
