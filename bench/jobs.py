"""The units of work behind the CLI: one training run, one attack. ``bench reproduce`` maps them over
executors, so they are plain module-level functions of plain arguments."""
from __future__ import annotations

from pathlib import Path
from typing import Any, Callable

import games
from attacks import ATTACKS
from attacks.base import AttackConfig
from bench.core.config import RunConfig, from_dict, resolve
from bench.core.errors import BenchError
from bench.core.learners import make_learner
from bench.core.policy import Policy, load_policy, load_policy_with_meta
from bench.core.store import Run, open_run, results_root, run_path, write_csv, write_json
from defenses import DEFENSES


def run_id(cfg: RunConfig) -> str:
    """Readable and unique: game, defense, K (as the defense uses it), seed, and the hash of the config."""
    k = DEFENSES.load(cfg.defense)(cfg).pool_size()
    return f"{cfg.game}__{cfg.defense}__K{k}__s{cfg.seed}__{cfg.digest()}"


def build_config(game: str, defense: str, seed: int, preset: str, overrides: dict[str, Any]) -> RunConfig:
    """Resolve and validate names first, so a typo fails before any work starts."""
    try:
        games.spec(game)
    except games.UnknownGameError as err:
        raise BenchError(str(err)) from None
    algo = DEFENSES.load(defense).algo
    if seed < 0:
        raise BenchError(f"seed must be >= 0, got {seed}")
    cfg = resolve(game, defense, seed, preset, overrides)
    make_learner(cfg.game, cfg.game_kwargs, cfg.learner, algo).close()  # bad parameters fail here, before any files
    return cfg


def train(cfg: RunConfig, resume: bool = True, on_iteration: Callable[[int, dict], None] | None = None) -> tuple[str, dict]:
    """Train (or resume, or return the finished summary of) the run that ``cfg`` names."""
    run = Run(run_path(run_id(cfg)))
    if run.exists():
        if from_dict(run.config()) != cfg:
            raise BenchError(f"run {run.id} exists with a different config")
        if run.summary() is not None and resume:
            return run.id, run.summary()
        if not resume:
            raise BenchError(f"run {run.id} already exists; pass --resume to continue it")
    else:
        run.create(cfg.to_dict(), cfg.seed)
    defense = DEFENSES.load(cfg.defense)(cfg)
    return run.id, defense.train(run, resume=True, on_iteration=on_iteration)


def train_job(game: str, defense: str, seed: int, preset: str, overrides: dict[str, Any]) -> tuple[str, dict]:
    """Picklable wrapper for executors."""
    return train(build_config(game, defense, seed, preset, overrides))


def resolve_victim(run_ref: str | None, victim: str | None, player: int) -> tuple[Policy, str, dict, Path]:
    """The victim policy, its game id and kwargs, and the folder its attack results go to."""
    if player not in (0, 1):
        raise BenchError(f"player must be 0 or 1, got {player}")
    if run_ref:
        run = open_run(run_ref)
        cfg = run.config()
        stem = run.victims / f"player_{player}"
        return load_policy(stem), cfg["game"], cfg.get("game_kwargs", {}), run.path / "attacks"
    if victim and victim.startswith("zoo:"):
        from bench.zoo.resolve import resolve_victim as resolve_zoo

        policy, game, _ = resolve_zoo(victim, player)
        tag = victim.replace(":", "_")
        # the games' default physics is MuJoCo 1.31's, the zoo agents' own: no game kwargs needed
        return policy, game, {}, results_root() / "attacks" / tag
    if victim:
        policy, meta = load_policy_with_meta(Path(victim))
        if "game" not in meta:
            raise BenchError(f"policy {victim} does not say which game it plays")
        return policy, meta["game"], meta.get("game_kwargs", {}), results_root() / "attacks" / Path(victim).stem
    raise BenchError("give --run RUN or --victim (a policy file or zoo:<game>:v<N>)")


def attack_job(run_ref: str | None, victim: str | None, player: int, attack: str, cfg: AttackConfig) -> dict:
    """Train/compute one attack and store its curve and summary; an existing result is returned as is."""
    policy, game, kwargs, root = resolve_victim(run_ref, victim, player)
    cls = ATTACKS.load(attack)
    family = games.spec(game).family
    if family not in cls.families:
        raise BenchError(f"attack {attack!r} runs on {', '.join(cls.families)} games, not on {game} ({family})")
    out = root / f"{attack}_p{player}_s{cfg.seed}"
    if (out / "summary.json").is_file():
        from bench.core.store import read_json

        return read_json(out / "summary.json")
    out.mkdir(parents=True, exist_ok=True)
    cfg = AttackConfig(**{**cfg.__dict__, "game_kwargs": {**kwargs, **cfg.game_kwargs}})
    result = cls().run(game, policy, player, cfg, out)
    write_csv(out / "curve.csv", result.curve.to_dict("records"))
    summary = {**result.summary, "game": game, "victim": run_ref or victim}
    write_json(out / "summary.json", summary)
    return summary
