"""Typed run configurations, named presets, and ``--set key=value`` overrides.

A run is fully described by a ``RunConfig``; its resolved form (every default filled in, per-game seed
hyper-parameters applied) is written into the run folder, and its hash names the run. What differs between game
families (learner config class, presets, schedules, payoffs) comes from ``bench.core.families``.
"""
from __future__ import annotations

import hashlib
import json
from dataclasses import asdict, dataclass, field, fields, is_dataclass, replace
from typing import Any

from bench.core.convergence import STOP_RULES
from bench.core.errors import BenchError
from bench.core.exec import EXECUTORS
from bench.core.families import PRESETS, family
from bench.core.gaussian import GaussianConfig
from bench.core.sb3.settings import LEGACY_VEC_ENV, SB3Config


@dataclass(frozen=True)
class DefenseConfig:
    """Pool and schedule settings shared by the defenses (each uses the fields it needs)."""

    pool_size: int = 4
    """K, policies per player (SP and SP-A3C always use 1)."""
    window: int = 10
    """c, iterations per update window (MM-FATROL)."""
    acceleration: int = 1
    """a, minimax updates added per window (MM-FATROL)."""
    speed_limit: int | None = None
    """m, most minimax updates per cycle; None = unrestricted (MM-FATROL)."""
    opponent: str = "latest"
    """SP opponent: ``latest`` or ``random`` (a uniformly sampled past snapshot, Bansal et al.)."""
    updates_per_iteration: int = 2
    """PPO updates per policy per iteration (the reference code's 2 for Euclidean games); each update is one
    batch of ``learner.n_envs * learner.n_steps`` samples (one-step games, or MuJoCo env steps)."""
    meta_solver: str = "nash"
    """PSRO meta-solver (``bench.core.metasolver``): ``nash`` (LP), ``uniform`` (fictitious play), ``last`` (SP)."""
    population: int = 6
    """PSRO population budget: members per player, the untrained initial one included."""
    member_iterations: int | None = None
    """PSRO: iterations each new member trains as a best response to the opponent's meta-strategy; None = the
    run's ``max_iterations`` split evenly over the population's new members (at least 1), so every preset of
    every family trains the whole population within its iteration budget."""

    def __post_init__(self) -> None:
        from bench.core.metasolver import META_SOLVERS

        if self.meta_solver not in META_SOLVERS:
            raise BenchError(f"defense.meta_solver must be one of {', '.join(META_SOLVERS)}, got {self.meta_solver!r}")
        if self.population < 2:
            raise BenchError(f"defense.population must be >= 2 (the initial member and one best response), "
                             f"got {self.population}")
        if self.member_iterations is not None and (isinstance(self.member_iterations, bool)
                                                   or not isinstance(self.member_iterations, int)
                                                   or self.member_iterations < 1):
            raise BenchError(f"defense.member_iterations must be an integer >= 1 or none, got {self.member_iterations!r}")
        for key in ("pool_size", "window", "acceleration", "updates_per_iteration"):
            if getattr(self, key) < 1:
                raise BenchError(f"defense.{key} must be >= 1, got {getattr(self, key)}")
        if self.speed_limit is not None and self.speed_limit < 0:
            raise BenchError(f"defense.speed_limit must be >= 0 or none, got {self.speed_limit}")
        if self.opponent not in ("latest", "random"):
            raise BenchError(f"defense.opponent must be 'latest' or 'random', got {self.opponent!r}")


@dataclass(frozen=True)
class RunConfig:
    """Everything that determines a training run."""

    game: str
    """Registered game id."""
    defense: str
    """Registered defense name."""
    seed: int = 0
    """Master seed; every random stream of the run is derived from it."""
    preset: str = "small"
    """Preset the defaults came from (recorded; overrides are applied on top)."""
    max_iterations: int = 1500
    """Hard cap on iterations."""
    stop_rule: str = "stable"
    """When training ends, without the answer (``bench.core.convergence.StopRule``): ``stable`` outputs, or
    ``budget`` (run all ``max_iterations``)."""
    stop_tol: float = 0.02
    """``stable``: most peak-to-peak movement of every output over the window (half-widths, or a fraction
    of the payoff spread where a learner has no position)."""
    stop_patience: int = 20
    """``stable``: iterations the outputs must stay within ``stop_tol`` (or ``stop_noise``)."""
    stop_noise: float = 4.0
    """``stable``, learners without a position (MuJoCo), cells of several episodes: most peak-to-peak movement of
    every output's pool value over the window, in standard errors of its estimate (the episodes' noise)."""
    stop_resolution: float | None = 0.25
    """``stable``, the same learners: the rule abstains (never stops) where ``stop_noise`` standard errors exceed
    this fraction of the payoff span, since a stop could then hide a drift of that size; ``None``: no such check
    (configs written before this field existed load as ``None``, the rule they ran under)."""
    convergence_tol: float = 0.05
    """Measurement only: tolerance, as a fraction of each domain's half-width, around the reference point."""
    convergence_patience: int = 10
    """Measurement only: consecutive in-tolerance iterations that count as converged."""
    eval_episodes: int = 1
    """Episodes per payoff-matrix cell (1 exact evaluation for Euclidean games)."""
    payoff: str = "return"
    """Payoff entry: mean episodic ``return`` or ``win`` score (1 / 0.5 / 0)."""
    executor: str = "serial"
    """Where independent pool updates and payoff cells run: serial or process."""
    workers: int = 2
    """Worker processes for the process executor."""
    game_kwargs: dict[str, Any] = field(default_factory=dict)
    """Game parameters (e.g. ``clipped`` for euclidean_4)."""
    learner: GaussianConfig | SB3Config = field(default_factory=GaussianConfig)
    """Learner hyper-parameters, of the game family's learner (``bench.core.families.Family.learner_config``)."""
    defense_cfg: DefenseConfig = field(default_factory=DefenseConfig)
    """Defense hyper-parameters."""

    def __post_init__(self) -> None:
        if self.max_iterations < 1:
            raise BenchError(f"max_iterations must be >= 1, got {self.max_iterations}")
        if min(self.eval_episodes, self.workers, self.convergence_patience, self.stop_patience) < 1:
            raise BenchError("eval_episodes, workers, convergence_patience and stop_patience must be >= 1")
        for key in ("convergence_tol", "stop_tol"):
            if not 0 < getattr(self, key) < 1:
                raise BenchError(f"{key} must be in (0, 1), got {getattr(self, key)}")
        if not self.stop_noise > 0:
            raise BenchError(f"stop_noise must be > 0, got {self.stop_noise}")
        if self.stop_resolution is not None and not 0 < self.stop_resolution <= 1:
            raise BenchError(f"stop_resolution must be in (0, 1] or None, got {self.stop_resolution}")
        if self.stop_rule not in STOP_RULES:
            raise BenchError(f"stop_rule must be one of {', '.join(STOP_RULES)}, got {self.stop_rule!r}")
        if self.payoff not in ("return", "win"):
            raise BenchError(f"payoff must be 'return' or 'win', got {self.payoff!r}")
        if self.executor not in EXECUTORS.names():
            raise BenchError(f"executor must be one of {', '.join(EXECUTORS.names())}, got {self.executor!r}")
        if self.preset not in PRESETS:
            raise BenchError(f"unknown preset {self.preset!r}; valid: {', '.join(PRESETS)}")

    def to_dict(self) -> dict[str, Any]:
        return asdict(self)

    def digest(self) -> str:
        """Short hash of the resolved config: same config, same run folder."""
        return hashlib.sha256(json.dumps(self.to_dict(), sort_keys=True).encode()).hexdigest()[:8]


def parse_value(text: str) -> Any:
    """``--set`` values: JSON where it parses (numbers, true/false, null, lists), else the raw string."""
    low = text.strip().lower()
    if low in ("none", "null"):
        return None
    if low in ("true", "false"):
        return low == "true"
    try:
        return json.loads(text)
    except json.JSONDecodeError:
        return text


def _apply(obj: Any, key: str, value: Any) -> Any:
    head, _, rest = key.partition(".")
    aliases = {"defense": "defense_cfg"}
    head = aliases.get(head, head) if rest else head
    names = {f.name: f for f in fields(obj)}
    if head not in names:
        raise BenchError(f"unknown setting {key!r}; valid at this level: {', '.join(sorted(names))}")
    current = getattr(obj, head)
    if rest:
        if head == "game_kwargs":
            return replace(obj, game_kwargs={**current, rest: value})
        if not is_dataclass(current):
            raise BenchError(f"setting {head!r} has no sub-keys")
        return replace(obj, **{head: _apply(current, rest, value)})
    if is_dataclass(current):
        raise BenchError(f"setting {key!r} is a group; set one of its fields, e.g. {key}.<field>=...")
    expected = type(current)
    if current is not None and value is not None and expected is float and isinstance(value, int):
        value = float(value)
    if expected is tuple and isinstance(value, list):  # JSON lists, e.g. learner.net_arch=[128,128]
        value = tuple(value)
    if current is not None and value is not None and not isinstance(value, expected):
        raise BenchError(f"setting {key!r} expects {expected.__name__}, got {value!r}")
    return replace(obj, **{head: value})


def resolve(
    game: str, defense: str, seed: int = 0, preset: str = "small", overrides: dict[str, Any] | None = None
) -> RunConfig:
    """Build the resolved config: dataclass defaults < per-game seed settings < preset < user overrides."""
    fam = family(game)
    if preset not in PRESETS:
        raise BenchError(f"unknown preset {preset!r}; valid: {', '.join(PRESETS)}")
    cfg = RunConfig(game=game, defense=defense, seed=seed, preset=preset, learner=fam.learner_config())
    cfg = replace(cfg, defense_cfg=replace(cfg.defense_cfg, **fam.schedule(game)))
    for key, value in {**fam.presets(preset), **(overrides or {})}.items():
        try:
            cfg = _apply(cfg, key, value)
        except TypeError as err:
            raise BenchError(f"invalid value for {key!r}: {err}") from None
    if cfg.payoff not in fam.payoffs:
        raise BenchError(f"payoff={cfg.payoff} is not allowed on {game}: its outcomes are decided against the "
                         f"known answer, which training must not read; valid: {', '.join(fam.payoffs)}")
    return cfg


def from_dict(data: dict[str, Any]) -> RunConfig:
    """Rebuild a RunConfig from its ``to_dict`` form (``config.json``)."""
    try:
        data = {"stop_resolution": None, **data}  # written before the field existed: the rule without it
        cls = family(data["game"]).learner_config
        learner = cls(**{**_legacy_learner_fields(cls), **data.pop("learner")})
        defense_cfg = DefenseConfig(**data.pop("defense_cfg"))
        return RunConfig(**data, learner=learner, defense_cfg=defense_cfg)
    except (TypeError, KeyError) as err:
        raise BenchError(f"config does not match this version of the suite: {err}") from None


def _legacy_learner_fields(cls: type) -> dict[str, Any]:
    """Learner fields whose default changed since runs were stored: a ``config.json`` without one ran on the old
    value, which it keeps (``vec_env``: ``LEGACY_VEC_ENV``, the in-process DummyVecEnv, not today's batch)."""
    return {"vec_env": LEGACY_VEC_ENV} if "vec_env" in {f.name for f in fields(cls)} else {}
